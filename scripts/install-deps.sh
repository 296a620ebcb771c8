#!/usr/bin/env bash
# Installs the Debian 12 (bookworm) packages that rubble needs to build, test and plot.
# Idempotent: packages already present are skipped, so `make demo` and `make test` can
# call it every time. Runs apt-get through sudo when not root.
set -euo pipefail
pkgs=(
  build-essential cmake ninja-build pkg-config
  libfmt-dev libspdlog-dev libcli11-dev libyaml-cpp-dev
  zlib1g-dev librandom123-dev libboost-math-dev
  nlohmann-json3-dev libtinyobjloader-dev libnlopt-dev libnlopt-cxx-dev
  libopenmpi-dev openmpi-bin
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-matplotlib python3-numpy python3-vtk9
)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
