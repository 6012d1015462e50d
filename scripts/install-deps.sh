#!/usr/bin/env bash
# Installs the Debian 12 packages the project builds, tests and runs with (only what is missing).
# Run as root or as a user with sudo. The one list of dependencies: README and CI call this.
set -euo pipefail
packages=(
  cmake ninja-build g++ git clang-format python3
  libyaml-cpp-dev libspdlog-dev nlohmann-json3-dev libcli11-dev zlib1g-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libbox2d-dev libopencv-dev
  libavformat-dev libavcodec-dev libavutil-dev libswscale-dev pkg-config   # the report's H.264 video (framework/report/h264.cpp)
  libtorch-dev libopenblas0-openmp
  libhdf5-dev
  gnuplot-nox
  dpkg-dev                                      # dpkg-shlibdeps: the .deb's Depends (--target package, tests/package)
  pybind11-dev python3-dev python3-numpy python3-pytest   # the Python package il (python/, tests/python)
  python3-pandas python3-h5py python3-torch     # optional for il: DataFrames, il.Dataset, the TorchScript test
  slurm-wlm munge                               # the real single-node Slurm test of `runner sweep` (tests/sweep)
  chromium                                      # test only: the report's video plays in a browser (tests/report; skipped without it; ~120 MB, ~35 s)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
