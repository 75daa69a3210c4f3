#!/usr/bin/env bash
# Installs everything sphns needs to build, test, benchmark and plot, from Debian's packages.
# Run as root on Debian 12 (bookworm). Idempotent.
set -euo pipefail
packages=(
  build-essential g++ cmake ninja-build git
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libfmt-dev libhwy-dev libnanoflann-dev libtomlplusplus-dev nlohmann-json3-dev
  # Closed meshes' inside test (src/cases/mesh_solid.cpp): CGAL, header-only, with GMP.
  libcgal-dev
  clang-format
  # The clang pass of CI (.ci/run, the clang preset): clang-16 and its OpenMP runtime, so that
  # code that only GCC accepts fails CI.
  clang-16 libomp-16-dev
  python3 python3-matplotlib
  # The Python package (docs/python.md): pybind11, NumPy; SciPy and pytest for its tests and
  # benchmark; venv, pip and setuptools for the pip route.
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-scipy python3-pytest
  python3-venv python3-pip python3-setuptools
  # The distributed domain sphns::mpi (docs/mpi.md): Open MPI's headers and mpirun, so that CI
  # builds the component and runs its tests under mpirun.
  libopenmpi-dev openmpi-bin
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "setup: all ${#packages[@]} packages present"
