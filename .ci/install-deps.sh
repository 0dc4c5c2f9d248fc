#!/usr/bin/env bash
# Installs micromacro's build and test dependencies from Debian's packages (run as root).
# Only what is missing is installed; a machine that has them all is not touched.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libeigen3-dev libhdf5-dev hdf5-tools libcgal-dev libfftw3-dev
  libcli11-dev libtoml11-dev libfmt-dev zlib1g-dev
  libgtest-dev googletest libbenchmark-dev
  python3 python3-matplotlib python3-numpy python3-h5py
  voro++
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
