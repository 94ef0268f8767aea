#!/usr/bin/env bash
# Installs the Debian 12 packages ehsteer needs, only those missing (README "Dependencies").
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config      # compiler and build
  lld                                              # a faster linker (cmake/linker.cmake)
  libfmt-dev libspdlog-dev nlohmann-json3-dev      # formatting, logging, JSON
  libtomlplusplus-dev libcli11-dev                 # scenario files, CLI
  libgeographiclib-dev                             # WGS84 <-> local frames
  libgtest-dev libgmock-dev libbenchmark-dev       # tests and benchmarks
  gnuplot-nox                                      # plots
  tshark can-utils                                 # checking CAN traffic with tools nobody here wrote
  python3                                          # CLI test helpers
  libcpp-httplib-dev                               # the VT's HTTP server (ehsteer vt / live)
  chromium                                         # the VT's browser test (headless)
)
# The browser test's driver (playwright-core) comes from npm: node and npm are needed. A node
# that is already installed (with its own npm) is kept; otherwise Debian's packages.
command -v node >/dev/null 2>&1 || packages+=(nodejs)
command -v npm >/dev/null 2>&1 || packages+=(npm)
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
# playwright-core for the VT browser test, pinned by web/test/package-lock.json; it drives
# Debian's /usr/bin/chromium and never downloads a browser of its own.
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ ! -f "$here/web/test/node_modules/playwright-core/package.json" ] ||
   [ "$here/web/test/package-lock.json" -nt "$here/web/test/node_modules/.package-lock.json" ]; then
  echo "installing web/test/node_modules (npm ci)" >&2
  (cd "$here/web/test" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error >/dev/null)
fi
