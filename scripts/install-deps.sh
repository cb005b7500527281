#!/usr/bin/env bash
# Installs every Debian 12 package rnsim needs to build, test, benchmark and plot.
# Idempotent: packages already present are left alone; runs apt-get only when something is missing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev
  libsundials-dev
  libsuitesparse-dev
  libhdf5-dev hdf5-tools
  libopenmpi-dev openmpi-bin
  libtinyxml2-dev
  libyaml-cpp-dev
  libcli11-dev
  nlohmann-json3-dev
  libgtest-dev libgmock-dev googletest
  libbenchmark-dev
  libmujoco-dev libqhull-dev libgl-dev libopengl-dev
  python3 python3-h5py python3-numpy python3-matplotlib
  pybind11-dev python3-pybind11 python3-pytest python3-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
