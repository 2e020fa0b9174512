#!/usr/bin/env bash
# The code style CI enforces: the layout of .clang-format (clang-format --dry-run) and the naming
# conventions of .clang-tidy (readability-identifier-naming over every translation unit of a built
# tree: the generated kernels' headers must exist). Exits 1 on any violation. CI runs it after the
# test suite, on that build.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD_DIR:-$here/build}"
"$here/scripts/setup-deps.sh" --lint
cd "$here"

mapfile -t sources < <(git ls-files '*.h' '*.cpp' '*.c' | grep -v '^generated/')
if ! clang-format --style=file --dry-run --Werror "${sources[@]}"; then
  echo "check-style: layout differs from .clang-format (fix: clang-format -i <file>)" >&2
  exit 1
fi

if [[ ! -f "$build/compile_commands.json" ]]; then
  echo "check-style: $build/compile_commands.json is missing; run scripts/test.sh first" >&2
  exit 2
fi
tidy=$(command -v run-clang-tidy || command -v run-clang-tidy-14)
log=$(mktemp)
trap 'rm -f "$log"' EXIT
if ! "$tidy" -p "$build" -j "$(nproc)" -quiet "^$here/(cli|runtime|generator|tests|bench|fuzz|python)/" >"$log" 2>&1 ||
  grep -q 'error:' "$log"; then
  sed 's/\x1b\[[0-9;]*m//g' "$log" | grep -A3 'error:' | head -200 >&2
  echo "check-style: violations of the naming conventions (.clang-tidy); see above" >&2
  exit 1
fi
echo "check-style: layout and naming follow .clang-format and .clang-tidy"
