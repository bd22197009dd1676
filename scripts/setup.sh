#!/usr/bin/env bash
# Installs the Debian packages reodesic needs (only those missing), then configures and builds the
# library, the command line (build/reodesic), the tests and the benchmarks into build/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# The README's "Dependencies" section says why each is needed.
packages=(
  cmake ninja-build g++
  libeigen3-dev libspectra-dev
  libtbb-dev libcli11-dev nlohmann-json3-dev libfmt-dev libnanoflann-dev libboost-dev
  libgtest-dev libgmock-dev libbenchmark-dev
)

missing=()
for package in "${packages[@]}"; do
  if ! dpkg -s "$package" 2>/dev/null | grep -q '^Status: install ok installed'; then
    missing+=("$package")
  fi
done

# The HTML report's viewer (viewer/) is bundled with npm at build time: Debian's nodejs and npm,
# unless a node and an npm are already on the PATH (installed some other way).
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  for package in nodejs npm; do
    dpkg -s "$package" 2>/dev/null | grep -q '^Status: install ok installed' || missing+=("$package")
  done
fi
# The browser test (tests/viz) renders a report in headless Chromium and checks the screenshot with
# python3. Chromium is large (about 300 MB): installed only when missing; REODESIC_NO_BROWSER=1
# skips it outside CI (the test then skips itself).
if [[ ${CI:-} == true || ${REODESIC_NO_BROWSER:-0} != 1 ]]; then
  for package in chromium python3; do
    dpkg -s "$package" 2>/dev/null | grep -q '^Status: install ok installed' || missing+=("$package")
  done
fi

if ((${#missing[@]} > 0)); then
  echo "setup: installing ${missing[*]}"
  sudo=()
  if [[ $(id -u) -ne 0 ]]; then sudo=(sudo); fi
  "${sudo[@]}" apt-get update
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -G Ninja -DREODESIC_STRICT=ON -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
