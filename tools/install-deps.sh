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
# Optional: without them the fuzz harnesses (fuzz/) skip, saying why; everything else works.
optional=(
  clang libclang-rt-14-dev                         # libFuzzer (clang 14 is Debian 12's clang)
)
missing_of() {
  local p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
}
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
mapfile -t missing < <(missing_of "${packages[@]}")
mapfile -t missing_optional < <(missing_of "${optional[@]}")
if ((${#missing[@]} + ${#missing_optional[@]})); then
  $SUDO apt-get update -qq || ((${#missing[@]} == 0))  # only optional ones missing: go on
fi
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}" >&2
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
if ((${#missing_optional[@]})); then
  echo "installing (optional): ${missing_optional[*]}" >&2
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing_optional[@]}" >/dev/null ||
    echo "warning: could not install ${missing_optional[*]}: the fuzz harnesses will skip" >&2
fi
