#!/usr/bin/env bash
# Installs the Debian 12 packages torsim needs, and nothing else.
# Idempotent: quiet and fast when everything is already there.
#   --sanitizers  also Debian's clang and its runtimes (libFuzzer, ASan, TSan),
#                 for cmake/sanitizers.sh
set -euo pipefail

PKGS=(
  build-essential cmake pkg-config
  libeigen3-dev
  libboost-dev libboost-program-options-dev libboost-filesystem-dev
  libyaml-cpp-dev
  libhdf5-dev zlib1g-dev nlohmann-json3-dev
  libgtest-dev googletest libbenchmark-dev
  python3 python3-h5py python3-numpy python3-matplotlib python3-xarray
  python3-h5netcdf python3-pandas python3-scipy
  python3-dev pybind11-dev python3-pybind11 python3-pytest
  libjs-three chromium ffmpeg
  slurm-wlm munge netcdf-bin
  lintian
)
if [ "${1:-}" = --sanitizers ]; then PKGS+=(clang libclang-rt-14-dev); fi

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "torsim: installing missing Debian packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
# Package scripts start no daemons (slurm-wlm, munge: the Slurm test starts its
# own cluster and stops it): a policy-rc.d for the install, removed after.
policy=/usr/sbin/policy-rc.d
own_policy=0
if [ ! -e "$policy" ]; then
  printf '#!/bin/sh\nexit 101\n' | $SUDO tee "$policy" >/dev/null
  $SUDO chmod +x "$policy"
  own_policy=1
fi
cleanup() { if [ $own_policy = 1 ]; then $SUDO rm -f "$policy"; fi; }
trap cleanup EXIT
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "torsim: packages installed"
