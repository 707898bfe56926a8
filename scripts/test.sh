#!/usr/bin/env bash
# Runs every test of polydem: unit, integration, CLI, pipeline and analysis (polars) checks.
# The only set-up besides the Rust toolchain is the independent .rrd reader, the `rerun`
# CLI shipped by rerun-sdk 0.36.3 on PyPI, which the recording tests use, and VTK's own
# XML reader (the `vtk` package on PyPI), which reads back the ParaView files, and for the
# MPI tests Debian's OpenMPI and libclang.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! rerun --version 2>/dev/null | grep -q "0\.36\.3"; then
  python3 -m pip install --quiet --disable-pip-version-check --root-user-action=ignore rerun-sdk==0.36.3
fi
if ! python3 -c "import vtkmodules.vtkIOXML" 2>/dev/null; then
  python3 -m pip install --quiet --disable-pip-version-check --root-user-action=ignore vtk==9.7.2
fi
# The MPI tests (bins/dem-run/tests/mpi.rs): rsmpi builds against the system's OpenMPI and
# generates its bindings with libclang; mpirun starts the ranks. Installed when missing (as
# root, or through sudo). Where they cannot be installed the run says so loudly and tests
# everything else without the MPI feature.
MPI_PKGS="libopenmpi-dev openmpi-bin libclang-dev"
have_mpi() { dpkg -s $MPI_PKGS >/dev/null 2>&1; }
if ! have_mpi; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && command -v sudo >/dev/null && SUDO="sudo -n"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get install -y -q $MPI_PKGS >/dev/null 2>&1 \
    || { $SUDO apt-get update -q >/dev/null 2>&1 && $SUDO apt-get install -y -q $MPI_PKGS >/dev/null 2>&1; } \
    || true
fi
FEATURES=(--features dem-run/mpi)
if ! have_mpi; then
  echo "scripts/test.sh: WARNING: could not install $MPI_PKGS; the MPI tests do not run" >&2
  FEATURES=()
fi
export RERUN_ANALYTICS=off
# `--features dem-run/mpi` changes only our crates (dem-run, polydem-mpi) and adds rsmpi's:
# the rest of the tree is the one README's first command builds.
cargo test --release --locked --workspace "${FEATURES[@]}"
