#!/usr/bin/env bash
# Installs the Debian packages ViscoDEM needs. Idempotent; silent when everything is there.
set -euo pipefail
# Open MPI (libopenmpi-dev, openmpi-bin) lets oil_sand_cyclic spread its cases over MPI ranks; the
# build without it stays complete (docs/oil-sand.md, "On MPI ranks").
packages=(cmake ninja-build g++ libeigen3-dev libboost-dev doctest-dev libbenchmark-dev
          libtomlplusplus-dev libcli11-dev libstb-dev nlohmann-json3-dev zlib1g-dev python3-matplotlib python3-numpy python3-vtk9
          libopenmpi-dev openmpi-bin)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "setup: installing ${missing[*]}" >&2
sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq >/dev/null
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
