#!/usr/bin/env bash
# Side-by-side speed of polydem-solver and LIGGGHTS 3.8 on the same bed, same parameters.
#
#   scripts/bench_solver_vs_liggghts.sh [TEND_S=0.1] [CORES=1] [REPEATS=1]
#
# With REPEATS > 1 the two codes run alternately that many times and the last line gives the
# median of the per-pair ratios and the ratio of the best runs: on a shared machine one run
# of either code can be 35 % off (seen on 2026-12-16: LIGGGHTS 12.3 s, then 16.8 s, same
# input), so a single pair does not settle a ratio.
#
# The bed is the LIGGGHTS peer's bed.data (3970 spheres of the MFiX hopper tutorial, at rest
# on a HEXA lattice, falling into hopper.stl with a bottom plane at y = -0.013) from
# ../shared/peers/liggghts (copied to a temp dir; nothing is committed). Both codes run the
# same contact law (linear spring-dashpot, kn = 1000 N/m, kt = 2/7 kn, MFiX's nominal-mass
# damping for e = 0.5, eta_t = 0.5 eta_n, mu = 0.5 pair and wall), dt = 2.716609e-6 s,
# skin 0.5 mm, velocity Verlet, gravity 9.80665 m/s^2 in -y, no inflow (the peer's
# insert/stream fix is removed, so both run exactly the 3970 spheres), from t = 0 to TEND.
# CORES = LIGGGHTS MPI ranks = polydem threads. Prints particle-steps per second of each and
# the ratio; also the kinetic energy at TEND of both as a sanity check that they simulate
# the same thing (they differ in details, see the peer README: torque arm, cap rule).
set -euo pipefail
tend=${1:-0.1}
cores=${2:-1}
repeats=${3:-1}
root=$(cd "$(dirname "$0")/.." && pwd)
peer="$root/../shared/peers/liggghts"
[ -d "$peer" ] || { echo "missing $peer" >&2; exit 1; }
if ! command -v liggghts >/dev/null; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends liggghts >/dev/null
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$peer"/. "$work"/
chmod -R u+w "$work"
cd "$work"
# Drop the phase-2 inflow (insert/stream and its inlet face) and the dumps.
sed -i -e '/^include         psd_inflow.in/d' -e '/^fix inface/d' -e '/^fix ins inflow/,/extrude_length/d' \
       -e '/^dump /d' -e '/^dump_modify/d' in.hopper
mkdir -p out
if [ "$cores" -gt 1 ]; then
  launch=(mpirun --allow-run-as-root --oversubscribe -np "$cores" ${MPI_FLAGS:-})
else
  launch=()
fi
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'); load: $(cut -d' ' -f1-3 /proc/loadavg)"
TIMEFORMAT='%R %U %S'
CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-/tmp/target-solver} cargo build -q --release -p polydem-solver --example bench_hopper --manifest-path "$root/Cargo.toml"
lig_all=()
our_all=()
for rep in $(seq 1 "$repeats"); do
cd "$work"
t0=$(date +%s.%N)
{ time "${launch[@]}" liggghts -in in.hopper -log out/log.liggghts -var tend "$tend" -var outdir out \
  -var thermodt "$tend" > out/screen.txt 2>&1 ; } 2> out/time_liggghts.txt
t1=$(date +%s.%N)
lig_cpu=$(awk '{print $2+$3}' out/time_liggghts.txt)
lig_loop=$(grep -m1 '^Loop time of' out/log.liggghts | awk '{print $4}')
lig_steps=$(grep -m1 '^Loop time of' out/log.liggghts | awk '{print $9}')
lig_ke=$(awk '$1=="Step"{h=1;next} /^Loop time/{h=0} h&&NF>=7&&$1~/^[0-9]+$/{ke=$6+$7} END{print ke}' out/log.liggghts)
lig_ps=$(python3 -c "print(f'{3970*$lig_steps/$lig_loop:.4e}')")
echo "LIGGGHTS ranks $cores steps $lig_steps loop_s $lig_loop psteps_per_s $lig_ps ke(trans+rot) $lig_ke (launch wall $(python3 -c "print(f'{$t1-$t0:.2f}')") s, cpu $lig_cpu s)"
{ time "${CARGO_TARGET_DIR:-/tmp/target-solver}"/release/examples/bench_hopper "$work/bed.data" "$work/hopper.stl" \
  "$tend" "$cores" > "$work/ours.txt" ; } 2> "$work/time_ours.txt"
ours=$(cat "$work/ours.txt")
our_cpu=$(awk '{print $2+$3}' "$work/time_ours.txt")
echo "$ours (cpu $our_cpu s)"
our_ps=$(echo "$ours" | sed -n 's/.*psteps_per_s \([^ ]*\).*/\1/p')
python3 -c "print(f'ratio polydem/LIGGGHTS: {$our_ps/$lig_ps:.2f}x by wall time, {$lig_cpu/$our_cpu:.2f}x by CPU time (whole process, both; load now: $(cut -d' ' -f1-3 /proc/loadavg))')"
lig_all+=("$lig_ps")
our_all+=("$our_ps")
done
if [ "$repeats" -gt 1 ]; then
  python3 "$root/scripts/alternating_summary.py" "${lig_all[*]}" "${our_all[*]}"
fi
