#!/usr/bin/env bash
# Installs, with apt-get, every Debian package SmartWay C++ needs that is not installed yet.
# Idempotent: a second run installs nothing and takes about a second.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config ccache lld
  libtorch-dev libopenblas0-openmp
  libopencv-dev libeigen3-dev libhdf5-dev libyaml-cpp-dev libspdlog-dev libfmt-dev
  libcurl4-openssl-dev libgtest-dev libgmock-dev libbenchmark-dev
  libembree-dev libassimp-dev librecast-dev
  nlohmann-json3-dev libcli11-dev libsqlite3-dev zlib1g-dev libgloo-dev libssl-dev libcpp-httplib-dev
  chromium clang libclang-rt-14-dev clang-format clang-tidy
  python3 python3-numpy python3-torch python3-torchvision python3-h5py python3-scipy
)

missing=()
for pkg in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$pkg")
done

if ((${#missing[@]} == 0)); then
  echo "install_deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install_deps: installing ${#missing[@]} missing package(s): ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
