#!/usr/bin/env bash
# Installs every system package pipescan needs, from Debian 12's archive only.
# Idempotent: packages already present are skipped and apt is not touched at all.
# Usage: scripts/install-deps.sh   (as root, or through sudo otherwise)
set -euo pipefail

# The single list of what the project needs. Keep it sorted; docs/building.md says what needed care.
packages=(
  build-essential
  clang
  clang-format
  cmake
  libassimp-dev
  libbenchmark-dev
  libceres-dev
  libclang-rt-14-dev
  libcli11-dev
  libeigen3-dev
  libembree-dev
  libgeometry-msgs-dev
  libgmock-dev
  libgtest-dev
  liblz4-dev
  libnav-msgs-dev
  libpcl-dev
  librosbag-storage-dev
  libsensor-msgs-dev
  libstb-dev
  libtbb-dev
  libtf2-dev
  libtf2-msgs-dev
  libtinygltf-dev
  libtorch-dev
  libyaml-cpp-dev
  munge
  ninja-build
  nlohmann-json3-dev
  pkg-config
  pybind11-dev
  python3-dev
  python3-geometry-msgs
  python3-nav-msgs
  python3-numpy
  python3-pytest
  python3-rosbag
  python3-sensor-msgs
  python3-tf2-msgs
  python3-torch
  slurm-wlm
  snakemake
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: not root and no sudo to install: ${missing[*]}" >&2; exit 2; }
  sudo_cmd=(sudo)
fi

echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
