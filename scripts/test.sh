#!/usr/bin/env bash
# Runs every test of polydem: unit, integration, CLI, pipeline and analysis (polars) checks.
# The only set-up besides the Rust toolchain is the independent .rrd reader, the `rerun`
# CLI shipped by rerun-sdk 0.36.3 on PyPI, which the recording tests use, and VTK's own
# XML reader (the `vtk` package on PyPI), which reads back the ParaView files.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! rerun --version 2>/dev/null | grep -q "0\.36\.3"; then
  python3 -m pip install --quiet --disable-pip-version-check --root-user-action=ignore rerun-sdk==0.36.3
fi
if ! python3 -c "import vtkmodules.vtkIOXML" 2>/dev/null; then
  python3 -m pip install --quiet --disable-pip-version-check --root-user-action=ignore vtk==9.7.2
fi
export RERUN_ANALYTICS=off
cargo test --release --locked --workspace
