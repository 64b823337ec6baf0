#!/bin/bash
# Installs the Debian packages Lamina needs (when missing) and builds build/ (Release).
# Sourced by scripts/run.sh and scripts/test.sh; safe to run again.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PACKAGES=(build-essential cmake pkg-config petsc-dev libhdf5-openmpi-dev libopenmpi-dev openmpi-bin
          libmetis-dev hdf5-tools libgtest-dev python3-numpy python3-h5py python3-matplotlib
          libpetsc3.18-dev-examples paraview xvfb)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
# Open MPI refuses root and more ranks than cores without these.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# A copied or moved tree carries a build cache that names the old source path: CMake's own
# files of this tree's build directory are made again for this path.
if [ -f "$ROOT/build/CMakeCache.txt" ] && ! grep -qx "CMAKE_HOME_DIRECTORY:INTERNAL=$ROOT" "$ROOT/build/CMakeCache.txt"; then
  echo "setup: build/ was configured for another source path; configuring it again for $ROOT"
  rm -rf "$ROOT/build/CMakeCache.txt" "$ROOT/build/CMakeFiles"
fi
cmake -S "$ROOT" -B "$ROOT/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$ROOT/build" -j"$(nproc)"
