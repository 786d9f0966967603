#!/usr/bin/env bash
# Runs every test: setup, configure, build, ctest. --sanitize: the same under ASan + UBSan.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
build="$root/build"; type=Release; extra=()
if [ "${1:-}" = "--sanitize" ]; then
  build="$root/build-sanitize"; type=RelWithDebInfo; extra=(-DVISCODEM_SANITIZE=ON)
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1
fi
jobs=$(nproc)
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=$type "${extra[@]}" >/dev/null
cmake --build "$build" -j "$jobs"
cd "$build"
ctest --output-on-failure -j "$jobs"
# The MPI tests (tests/oil_sand_cyclic.cmake) are registered where CMake found MPI.
if ctest -N -R oil_sand_cyclic_quick_mpi2 | grep -q "oil_sand_cyclic_quick_mpi2$"; then
  echo "test: the MPI tests ran (oil_sand_cyclic on 2 and 4 ranks, a killed rank)"
else
  echo "test: no MPI tests: CMake found no MPI (scripts/setup.sh installs libopenmpi-dev)"
fi
# A few seconds of each input-loader fuzzer (docs/reliability.md), where clang's libFuzzer is
# installed. VISCODEM_FUZZ_SECONDS: seconds per harness (default 5; 0 skips the run).
fuzz_seconds=${VISCODEM_FUZZ_SECONDS:-5}
if [ "$fuzz_seconds" = 0 ]; then
  echo "test: fuzz run skipped (VISCODEM_FUZZ_SECONDS=0)"
elif "$root/scripts/fuzz.sh" --available; then
  "$root/scripts/fuzz.sh" "$fuzz_seconds"
else
  echo "test: fuzz run skipped: it needs clang++ with libFuzzer (Debian package clang)"
fi
