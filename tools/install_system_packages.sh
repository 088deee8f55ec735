#!/usr/bin/env bash
# Installs the system libraries the build and tests need that a fresh machine lacks
# (Debian): HDF5 for checkpoints; MPICH and libclang (for rsmpi's bindings) for the
# `mpi` feature and its tests. Does nothing for what is present.
set -euo pipefail
packages=()
if [ ! -f /usr/include/hdf5/serial/hdf5.h ] && [ ! -f /usr/include/hdf5.h ]; then
    packages+=(libhdf5-dev)
fi
if ! command -v mpicc >/dev/null || ! command -v mpirun >/dev/null; then
    packages+=(mpich libmpich-dev)
fi
bindgen_needs=()
if ! compgen -G "/usr/lib/llvm-*/lib/libclang.so" >/dev/null; then
    bindgen_needs+=(libclang-dev)
fi
if [ ${#packages[@]} -eq 0 ] && [ ${#bindgen_needs[@]} -eq 0 ]; then
    exit 0
fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then
    sudo="sudo"
fi
# install [--no-install-recommends] PACKAGE...
install() {
    echo "installing ${*#--no-install-recommends}" >&2
    $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@" >/dev/null
}
$sudo apt-get update -qq
if [ ${#packages[@]} -gt 0 ]; then
    install "${packages[@]}"
fi
if [ ${#bindgen_needs[@]} -gt 0 ]; then
    install --no-install-recommends "${bindgen_needs[@]}"
fi
