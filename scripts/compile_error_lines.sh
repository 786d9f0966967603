#!/usr/bin/env bash
# Counts the lines g++ prints for each compile-fail test's mistake (tests/compile_fail/*.cpp built
# with VISCODEM_SHOULD_FAIL), and shows the first error line: the numbers of the before/after
# table in docs/user-guide.md. Usage: scripts/compile_error_lines.sh [CXX] [INCLUDE_DIR]
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cxx=${1:-g++}
include=${2:-$root/include}
printf '%-28s %6s  %s\n' test lines "first error"
for src in "$root"/tests/compile_fail/*.cpp; do
  name=$(basename "$src" .cpp)
  out=$("$cxx" -std=gnu++20 -fopenmp -fsyntax-only -DVISCODEM_SHOULD_FAIL -I"$include" \
        -isystem /usr/include/eigen3 "$src" 2>&1)
  first=$(printf '%s\n' "$out" | grep -m1 'error:' | sed 's/^.*error: //' | cut -c1-110)
  printf '%-28s %6s  %s\n' "$name" "$(printf '%s\n' "$out" | wc -l)" "$first"
done
