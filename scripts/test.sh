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
