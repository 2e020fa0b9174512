#!/usr/bin/env bash
# Builds the libFuzzer harnesses of fuzz/ (clang, ASan + UBSan, only the sources and libraries they
# need, in build-fuzz/) and runs each for a bounded time from its seed corpus fuzz/corpus/<harness>/.
# New corpus entries and any crashing input go to a scratch directory outside the repository
# (printed; removed after a clean run unless FUZZ_OUT names it, kept with the findings). Prints, per harness, the executions, the coverage (cov, ft) and
# corpus size of libFuzzer's final status, and the crashes. Exits 1 if any harness found a crash, a
# leak, a timeout or an out-of-memory, 2 if it could not build or run them.
#   FUZZ_SECONDS  seconds per harness (default 60)
#   FUZZ_HARNESSES  which ones (default: "link_table care_input gait_file")
#   FUZZ_OUT      the scratch directory (default: a new one under $TMPDIR or /tmp)
#   BUILD_DIR     the fuzz build tree (default build-fuzz)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD_DIR:-$here/build-fuzz}"
seconds="${FUZZ_SECONDS:-60}"
harnesses=(${FUZZ_HARNESSES:-link_table care_input gait_file})
out="${FUZZ_OUT:-$(mktemp -d "${TMPDIR:-/tmp}/bipedlqr-fuzz.XXXXXX")}"
mkdir -p "$out"
# Far above the seeds (the shipped link tables have ~2 KB) yet small enough that the pre-scan
# limits, not the input's length, decide what reaches the parsers.
max_len=16384

"$here/scripts/setup-deps.sh" --fuzz
if ! command -v clang++ >/dev/null; then
  echo "fuzz: clang++ is missing (apt-get install clang libclang-rt-dev)" >&2
  exit 2
fi
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# RelWithDebInfo defines NDEBUG as the release does: the libraries' assertions are off (README.md,
# "Known issues"), and the reports have line numbers.
cmake -S "$here" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBIPEDLQR_FUZZ=ON \
  "${launcher[@]}" >/dev/null
targets=()
for h in "${harnesses[@]}"; do targets+=("fuzz_$h"); done
cmake --build "$build" -j2 --target "${targets[@]}"

export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
echo "fuzz: ${seconds} s per harness; new corpus entries and findings in $out"
failed=0
summary=()
for h in "${harnesses[@]}"; do
  mkdir -p "$out/$h/corpus" "$out/$h/findings"
  log="$out/$h/fuzz.log"
  start=$(date +%s)
  status=0
  # -timeout: one input running longer is a hang (a finding); -rss_limit_mb: so is growing beyond
  # 2 GiB. The first directory receives the new entries, the seeds are read from the second.
  "$build/fuzz/fuzz_$h" -max_total_time="$seconds" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
    -use_value_profile=1 -print_final_stats=1 -artifact_prefix="$out/$h/findings/" \
    "$out/$h/corpus" "$here/fuzz/corpus/$h" >"$log" 2>&1 || status=$?
  elapsed=$(($(date +%s) - start))
  final=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  # "-" where a run that ended early printed no final figure.
  final_stat() { local v; v=$(sed -n "s/^stat::$1: *//p" "$log" | tail -1); echo "${v:--}"; }
  status_field() { local v; v=$(sed -n "s/.* $1: \([^ ]*\).*/\1/p" <<<"$final"); echo "${v:--}"; }
  findings=$(find "$out/$h/findings" -type f ! -name 'slow-unit-*' | wc -l)
  line=$(printf '%-11s execs %s, %s exec/s, cov %s, ft %s, corpus %s, crashes %d, %d s' "$h" \
    "$(final_stat number_of_executed_units)" "$(final_stat average_exec_per_sec)" "$(status_field cov)" \
    "$(status_field ft)" "$(status_field corp)" "$findings" "$elapsed")
  summary+=("$line")
  if ((status != 0 || findings > 0)); then
    failed=1
    echo "fuzz: $h: libFuzzer exited $status; its report:" >&2
    grep -E -A40 'ERROR: |runtime error|==ERROR|deadly signal|uncaught exception|Test unit written' "$log" |
      head -80 >&2 || tail -40 "$log" >&2
    find "$out/$h/findings" -type f ! -name 'slow-unit-*' -exec echo "fuzz: $h: finding {}" \; >&2
  fi
done
printf 'fuzz: %s\n' "${summary[@]}"
if ((failed)); then
  echo "fuzz: FAILED (reproduce: build-fuzz/fuzz/fuzz_<harness> <finding>)" >&2
  exit 1
fi
echo "fuzz: no crash, leak, timeout or out-of-memory"
if [[ -z "${FUZZ_OUT:-}" ]]; then rm -rf "$out"; fi
