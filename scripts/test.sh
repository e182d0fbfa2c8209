#!/bin/sh
# Builds ommpc and runs every test.
#   scripts/test.sh             Release build in build/, all tests (the README's test command)
#   scripts/test.sh --sanitize  the same tests in build-asan/ under AddressSanitizer + UBSan
# Installs missing Debian packages first (scripts/setup.sh). Exits non-zero on any failure.
set -eu
cd "$(dirname "$0")/.."
./scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
if [ "${1:-}" = "--sanitize" ]; then
  dir=build-asan
  # Every test, the closed loops and the command line included, under AddressSanitizer +
  # UndefinedBehaviorSanitizer (+ float-cast-overflow with clang). clang++ (installed by
  # setup.sh) compiles this template-heavy code ~30 % faster than g++ under the sanitizers and
  # checks its warnings too; -O1 without debug info (-O2 -g takes several times longer to
  # compile). The benchmarks are left out: they time, they do not check.
  # With clang the libFuzzer targets are built too and `ctest` replays their corpora and
  # regressions (fuzz.replay.*) against this sanitized library.
  cxx=$(command -v clang++ || command -v c++)
  fuzz=OFF
  case "$cxx" in *clang*) fuzz=ON ;; esac
  cmake -S . -B "$dir" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=Debug \
    -DCMAKE_CXX_FLAGS_DEBUG=-O1 -DOMMPC_SANITIZE=ON -DOMMPC_BUILD_BENCH=OFF \
    -DOMMPC_FUZZ="$fuzz"
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
else
  dir=build
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$dir" -j "$jobs"
ctest --test-dir "$dir" --output-on-failure -j "$jobs"
