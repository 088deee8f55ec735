#!/usr/bin/env bash
# Every test of the project: installs the system libraries a fresh machine lacks, runs
# the Rust workspace's tests, the MPI tests, the long hot-spot checks in release, then yt
# reading the program's plotfiles (a Python virtual
# environment under target/, created on first use).
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/install_system_packages.sh
cargo test --workspace
# Distributed runs: the same bytes on 1-4 MPI ranks (MPICH, oversubscribed), restarts
# across rank counts.
cargo test -p apps --features mpi --test mpi

cargo build --release -p apps --bin amr
# The long hot-spot checks (the 2-D cylinder's critical temperature, the bisections,
# the hydrodynamic hot spot): about 5 minutes in release.
cargo test --release -p verification --test hot_spot -- --ignored
venv=target/yt-venv
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet "yt>=4.4,<5" "pytest>=8"
fi
AMR_BIN="$PWD/target/release/amr" "$venv/bin/python" -m pytest -q tests/python
