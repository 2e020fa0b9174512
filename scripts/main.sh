#!/usr/bin/env bash
# Installs what is missing, builds bipedlqr and runs its main job on the embedded default model.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
"$here/scripts/setup-deps.sh"
build="${BUILD_DIR:-$here/build}"
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# The same interpreter as scripts/test.sh's for the Python module (the two share the build tree).
python=()
if [[ -x /usr/bin/python3 ]]; then python=(-DPython_EXECUTABLE=/usr/bin/python3); fi
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" "${python[@]}" >/dev/null
cmake --build "$build" -j2 --target bipedlqr
# The main job: the thesis' experimental programme; the report goes to stdout and ./reproduce/.
exec "$build/cli/bipedlqr" reproduce "$@"
