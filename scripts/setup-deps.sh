#!/usr/bin/env bash
# Installs the Debian packages bipedlqr builds with, if any are missing.
# Runs apt-get as root, or through sudo; otherwise prints the exact command and fails.
set -euo pipefail

packages=(
  build-essential cmake ccache pkg-config
  libeigen3-dev liblapacke-dev libopenblas-dev
  libsuitesparse-dev libnlopt-cxx-dev libsundials-dev
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev doctest-dev
  python3-dev pybind11-dev python3-numpy
  libopenmpi-dev openmpi-bin
)
# The test suite's tools (scripts/test.sh installs them): rsvg-convert renders every SVG the plot
# tests write; headless Chromium plays the walk animation (SMIL); pytest runs the Python module's
# tests (python/tests), pandas its to_pandas, SciPy the peer its care is checked against (the drop-in
# for solve_continuous_are, CAREX). Installed with --test.
test_packages=(librsvg2-bin chromium python3-pytest python3-pandas python3-scipy)
# Benchmark peers only (bench/): SLICOT, SymPy and SciPy. Installed with --bench.
bench_packages=(libslicot-dev libbenchmark-dev python3-sympy python3-scipy)
# The style check (scripts/check-style.sh) only: clang-format and clang-tidy. Installed with --lint.
lint_packages=(clang-format clang-tidy)
# The fuzz harnesses (scripts/fuzz.sh) only: clang and its libFuzzer runtime. Installed with --fuzz.
fuzz_packages=(clang libclang-rt-dev)
case "${1:-}" in
  --test) packages+=("${test_packages[@]}") ;;
  --bench) packages+=("${bench_packages[@]}") ;;
  --lint) packages+=("${lint_packages[@]}") ;;
  --fuzz) packages+=("${fuzz_packages[@]}") ;;
esac

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [[ ${#missing[@]} -eq 0 ]]; then exit 0; fi

echo "setup: installing missing packages: ${missing[*]}" >&2
cmd=(apt-get install -y --no-install-recommends "${missing[@]}")
if [[ $(id -u) -eq 0 ]]; then sudo_=(); elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then sudo_=(sudo); else
  echo "setup: cannot install as this user; run:" >&2
  echo "  sudo apt-get update && sudo ${cmd[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_[@]}" apt-get update -qq
"${sudo_[@]}" "${cmd[@]}"
