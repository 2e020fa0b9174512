#!/usr/bin/env bash
# Checks the naming conventions of .clang-tidy (readability-identifier-naming) over every
# translation unit of a configured and built tree; exits 1 on any violation. CI runs it after the
# test suite, on that build (the generated kernels must exist).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD_DIR:-$here/build}"
"$here/scripts/setup-deps.sh" --lint
if [[ ! -f "$build/compile_commands.json" ]]; then
  echo "check-naming: $build/compile_commands.json is missing; run scripts/test.sh first" >&2
  exit 2
fi
tidy=$(command -v run-clang-tidy || command -v run-clang-tidy-14)
log=$(mktemp)
trap 'rm -f "$log"' EXIT
# Only this repository's sources (the compile database also lists nothing else, but be explicit).
if ! "$tidy" -p "$build" -j "$(nproc)" -quiet "^$here/(cli|runtime|generator|tests|bench)/" >"$log" 2>&1 ||
   grep -q 'error:' "$log"; then
  grep -E 'error:|^\s' "$log" | head -200 >&2
  echo "check-naming: violations of the naming conventions (.clang-tidy); see above" >&2
  exit 1
fi
echo "check-naming: every translation unit follows .clang-tidy's naming conventions"
