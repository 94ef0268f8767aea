#!/usr/bin/env bash
# Installs the Debian 12 packages ehsteer needs, only those missing (README "Dependencies").
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config      # compiler and build
  libfmt-dev libspdlog-dev nlohmann-json3-dev      # formatting, logging, JSON
  libtomlplusplus-dev libcli11-dev                 # scenario files, CLI
  libgeographiclib-dev                             # WGS84 <-> local frames
  libgtest-dev libgmock-dev libbenchmark-dev       # tests and benchmarks
  gnuplot-nox                                      # plots
  tshark can-utils                                 # checking CAN traffic with tools nobody here wrote
  python3                                          # CLI test helpers
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
