#!/usr/bin/env bash
# MFiX 21.3.2's DEM tutorial `hopper_custom_psd` run to its tstop (0.2 s) by polydem and by
# MFiX itself, compared frame by frame (docs/validation/hopper_custom_psd.md).
#
#   scripts/validate_hopper_custom_psd_vs_mfix.sh DECK_DIR MFIX_SRC [WORK]
#
# DECK_DIR: the tutorial's folder from MFiX's sources (tutorials/dem/hopper_custom_psd:
#   hopper_dem_custom_psd.mfx, hopper.stl, bimodal_psd.txt; never copied into this repository).
# MFIX_SRC: MFiX 21.3.2's source tree (CMakeLists.txt and model/), e.g. from
#   `git --git-dir=…/MFiX-21.3.2 archive HEAD CMakeLists.txt model | tar -x -C SRC`.
# WORK: scratch folder (default /tmp/hopper_custom_psd_vs_mfix).
# Environment: NO_BUILD=1 skips both builds; MAX_OVERLAP (default 5.0) is polydem's
# `--max-overlap` (the guard stops this deck at 0.34 by default, and at 0.95 at t = 0.0625 s
# on a pair overlap of 0.991 of the smaller diameter; MFiX has no such guard); JOBS (make -j,
# default 2). Needs gfortran, cmake (≥ 3.5; with CMake 4 the policy floor is set below), numpy.
set -euo pipefail
deck_dir=$(realpath "$1")
mfix_src=$(realpath "$2")
work=${3:-/tmp/hopper_custom_psd_vs_mfix}
repo=$(cd "$(dirname "$0")/.." && pwd)
max_overlap=${MAX_OVERLAP:-5.0}
mkdir -p "$work"

if [ -z "${NO_BUILD:-}" ]; then
  (cd "$repo" && cargo build --release --locked --workspace --all-targets --features dem-run/mpi)
  mkdir -p "$work/mfix-build"
  (cd "$work/mfix-build" &&
    cmake "$mfix_src" -DCMAKE_POLICY_VERSION_MINIMUM=3.5 -DCMAKE_BUILD_TYPE=Release \
      -DENABLE_MPI=OFF -DENABLE_OpenMP=OFF > cmake.log &&
    nice -n 10 make -j"${JOBS:-2}" mfixsolver > make.log)
fi

# polydem: the deck as it is, the guard's overlap limit raised as its error message says.
rm -rf "$work/polydem" && mkdir -p "$work/polydem"
uptime > "$work/polydem/load_start.txt"
(cd "$deck_dir" && /usr/bin/time -v nice -n 10 "$repo/target/release/dem-run" \
  hopper_dem_custom_psd.mfx --max-overlap "$max_overlap" \
  --snapshots "$work/polydem/snaps" -o "$work/polydem/final.csv" \
  2> "$work/polydem/run.err")
uptime > "$work/polydem/load_end.txt"

# MFiX: the files its GUI would write beside the deck (geometry_0005.stl for the CG_NSW BC 5,
# IC_PSD_0002_0001.txt for IC 2's custom PSD).
rm -rf "$work/mfix" && mkdir -p "$work/mfix"
cp "$deck_dir/hopper_dem_custom_psd.mfx" "$work/mfix/"
cp "$deck_dir/hopper.stl" "$work/mfix/geometry_0005.stl"
cp "$deck_dir/bimodal_psd.txt" "$work/mfix/IC_PSD_0002_0001.txt"
uptime > "$work/mfix/load_start.txt"
(cd "$work/mfix" && /usr/bin/time -v nice -n 10 "$work/mfix-build/mfixsolver" \
  -f hopper_dem_custom_psd.mfx > mfix.out 2> mfix.err)
uptime > "$work/mfix/load_end.txt"

python3 "$repo/scripts/compare_hopper_custom_psd.py" "$work/polydem/snaps" "$work/mfix" --every 0.02
grep -h "Elapsed (wall clock)" "$work/polydem/run.err" "$work/mfix/mfix.err"
cat "$work/polydem/load_start.txt" "$work/polydem/load_end.txt" "$work/mfix/load_start.txt" "$work/mfix/load_end.txt"
