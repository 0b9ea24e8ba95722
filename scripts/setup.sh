#!/usr/bin/env bash
# Installs everything clshade needs to build, run and test on a fresh Debian 12 machine (as root).
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends \
  build-essential cmake pkg-config ca-certificates \
  pocl-opencl-icd ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers clinfo \
  libglm-dev libopenimageio-dev openimageio-tools \
  libtinyobjloader-dev libfast-float-dev nlohmann-json3-dev libcli11-dev libembree-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  blender-data assimp-testmodels assimp-utils clang-format python3 chromium \
  slurm-wlm munge parallel clang-15
