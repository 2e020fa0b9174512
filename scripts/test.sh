#!/usr/bin/env bash
# Installs what is missing (with the test tools: setup-deps.sh --test), builds bipedlqr and runs the
# whole test suite: ctest, then the Python module's pytest suite.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
"$here/scripts/setup-deps.sh" --test
build="${BUILD_DIR:-$here/build}"
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# The Python module is built for Debian's interpreter, whose NumPy and pytest setup-deps.sh installs
# (another python3 may come first on PATH).
python=()
if [[ -x /usr/bin/python3 ]]; then python=(-DPython_EXECUTABLE=/usr/bin/python3); fi
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" "${launcher[@]}" "${python[@]}" \
  ${CMAKE_EXTRA_ARGS:-}
cmake --build "$build" -j2
ctest --test-dir "$build" --output-on-failure -j2
# Then the Python module's tests (python/tests), when the module is built (BIPEDLQR_PYTHON).
if [[ -f "$build/python/interpreter" ]]; then
  PYTHONPATH="$build/python" BIPEDLQR_CLI="$build/cli/bipedlqr" "$(cat "$build/python/interpreter")" -m pytest -q \
    -p no:cacheprovider "$here/python/tests"
fi
