#!/usr/bin/env bash
# Installs the Debian packages demfe needs, only when one is missing.
# Safe to run repeatedly: it checks with dpkg first and calls apt-get only when needed.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libdeal.ii-dev      # deal.II 9.4 (PETSc, METIS, MPI, p4est inside): membrane FE, parameter files
  libeigen3-dev       # small dense algebra in the DEM kernel
  libvtk9-dev         # VTK formats
  petsc-dev           # implicit solves
  libmetis-dev        # partitioning
  libgtest-dev googletest
  libbenchmark-dev
  python3-matplotlib  # PNG plots of the standard curves
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all Debian packages present"
  exit 0
fi

echo "install_deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
