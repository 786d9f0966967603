#!/usr/bin/env bash
# The flagship: setup, Release build, the oil-sand cyclic compression study with its default
# config, figures. Outputs under out/ (calibration/ and oil_sand_cyclic/).
#   scripts/demo.sh [CONFIG.toml]      (default examples/oil_sand_cyclic/oil_sand_cyclic.toml)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
config=${1:-$root/examples/oil_sand_cyclic/oil_sand_cyclic.toml}
"$root/scripts/setup.sh"
build="$root/build-release"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DVISCODEM_BUILD_TESTS=OFF -DVISCODEM_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target calibrate_bitumen oil_sand_cyclic
out="$root/out"
mkdir -p "$out"
echo "== bitumen calibration (SYNTHETIC DSR data) -> $out/calibration"
"$build/examples/calibrate_bitumen" --data "$root/data/bitumen_dsr.csv" --out "$out/calibration" \
    --config "$root/examples/calibrate_bitumen/config.toml"
/usr/bin/python3 "$root/examples/calibrate_bitumen/plot.py" "$out/calibration"
echo "== oil-sand cyclic study -> $out/oil_sand_cyclic"
"$build/examples/oil_sand_cyclic" --config "$config" --out "$out/oil_sand_cyclic"
/usr/bin/python3 "$root/examples/oil_sand_cyclic/plot.py" "$out/oil_sand_cyclic"
echo "== done: $out/oil_sand_cyclic/report.md and its figures"
