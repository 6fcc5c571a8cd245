#!/usr/bin/env bash
# Installs formsim's build and run dependencies from Debian 12 packages (no downloads at build time).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
PACKAGES=(
  build-essential cmake pkg-config git
  libbullet-dev liburdfdom-dev libeigen3-dev libspdlog-dev libyaml-cpp-dev
  libtbb-dev nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev libassimp-dev
  libosmesa6-dev libpng-dev libfreetype-dev fonts-dejavu-core ffmpeg python3-matplotlib python3-numpy
  python3-scipy python3-cvxopt python3-pandas parallel slurm-wlm munge libspectra-dev
  pybind11-dev python3-dev python3-pytest  # the Python package (python/, docs/python.md)
  python3-mypy                                             # its stubgen regenerates python/formsim/_formsim.pyi
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi
