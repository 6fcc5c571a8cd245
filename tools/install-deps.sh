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
  chromium                                                 # formsim view's pages tested in a browser (headless)
)
# Node.js and npm for formsim view's npm packages (below). Debian 12's own (nodejs 18, npm 9) only where
# the machine has none: this project's machines come with Node.js 20, whose npm Debian's would replace.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then PACKAGES+=(nodejs npm); fi
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi

# formsim view's npm packages, pinned by viewer/package-lock.json: uPlot (pasted into every page; installed
# with formsim into share/formsim/viewer), and for the tests playwright-core (drives the chromium above; it
# downloads no browser) and eslint. `npm ci` again only when the lock file changed since the last install.
viewer="$(cd "$(dirname "$0")/.." && pwd)/viewer"
stamp="$viewer/node_modules/.formsim-package-lock.json"
if ! cmp -s "$viewer/package-lock.json" "$stamp"; then
  (cd "$viewer" && npm ci --no-audit --no-fund --loglevel=error)
  cp "$viewer/package-lock.json" "$stamp"
fi
