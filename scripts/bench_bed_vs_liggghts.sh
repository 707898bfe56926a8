#!/usr/bin/env bash
# Side-by-side speed of polydem-solver and LIGGGHTS 3.8 on the same dense settled bed.
#
#   scripts/bench_bed_vs_liggghts.sh [N=10000] [CORES=1] [REPEATS=1] [STEPS=1000] [SKIN_M=2e-4]
#   MODE=instructions scripts/bench_bed_vs_liggghts.sh N 1 1 STEPS   # callgrind counts instead
#
# The bed is `bench_bed`'s: N polydisperse spheres (d uniform in 1-3 mm, ratio 3, 2500 kg/m^3)
# poured and settled in a box of five planes (x = 0, L; y = 0, L; floor z = 0), cached as
# /tmp/polydem_bed_N.csv (the first call pours it: seconds at 1e4, minutes at 1e5). It is
# written out as a LIGGGHTS data file, so both codes start from the same positions.
# Both run the same contact law: linear spring-dashpot, kn = 1000 N/m, kt = 2/7 kn, MFiX's
# nominal-mass damping for e = 0.5 from a 2 mm reference diameter (LIGGGHTS hooke/stiffness,
# absolute_damping on, as in the peer's in.hopper), eta_t = 0.5 eta_n, mu = 0.5, pair and
# wall; velocity Verlet (nve/sphere), gravity 9.80665 m/s^2 in -z; the same dt (t_c/50 of the
# two smallest spheres, as in.hopper computes it) and the same skin. Each code runs 200
# warm-up steps, then STEPS timed steps. CORES = LIGGGHTS MPI ranks = polydem threads.
# Alternating repeats as in bench_solver_vs_liggghts.sh: median of per-pair ratios and the
# ratio of the best runs. The kinetic energy at the end is printed by both as a sanity check.
set -euo pipefail
n=${1:-10000}
cores=${2:-1}
repeats=${3:-1}
steps=${4:-1000}
skin=${5:-2e-4}
root=$(cd "$(dirname "$0")/.." && pwd)
if ! command -v liggghts >/dev/null; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends liggghts >/dev/null
fi
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$root/target}
cargo build -q --release --locked -p polydem-solver --example bench_bed --manifest-path "$root/Cargo.toml"
bin="$CARGO_TARGET_DIR/release/examples/bench_bed"
"$bin" bed "$n" lsd 2 1 > /dev/null # pour and cache the bed if it is not there yet
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The data file, the box side L (bench_bed: ceil(sqrt(N/20)) lattice sites of 1.05 d_max)
# and dt = t_c/50 for the two smallest spheres with the damping LIGGGHTS applies to them.
read -r side dt <<<"$(python3 - "$n" "/tmp/polydem_bed_$n.csv" "$work/bed.data" <<'PY'
import csv, math, sys
n, src, dst = int(sys.argv[1]), sys.argv[2], sys.argv[3]
rows = list(csv.DictReader(open(src)))
assert len(rows) == n, (len(rows), n)
side = max(math.ceil(math.sqrt(n / 20.0)), 2) * 1.05 * 3e-3
top = max(float(r["z"]) + float(r["d"]) for r in rows) + 1e-3
with open(dst, "w") as f:
    f.write(f"polydem bench_bed settled bed, {n} spheres\n\n{n} atoms\n2 atom types\n\n")
    f.write(f"-0.001 {side + 0.001!r} xlo xhi\n-0.001 {side + 0.001!r} ylo yhi\n-0.001 {top!r} zlo zhi\n\nAtoms\n\n")
    for k, r in enumerate(rows):
        f.write(f"{k + 1} 1 {r['d']} 2500 {r['x']} {r['y']} {r['z']}\n")
kn, e = 1000.0, 0.5
beta = -math.log(e) / math.sqrt(math.pi**2 + math.log(e) ** 2)
mref = math.pi / 6 * 2e-3**3 * 2500
c = 2 * math.sqrt(kn * mref / 2) * beta
dmin = min(float(r["d"]) for r in rows)
meff = 0.5 * math.pi / 6 * dmin**3 * 2500
tc = math.pi / math.sqrt(kn / meff - (c / (2 * meff)) ** 2)
print(f"{side!r} {tc / 50!r}")
PY
)"
cat > "$work/in.bed" <<EOF
units           si
atom_style      granular
atom_modify     map array
boundary        f f f
newton          off
communicate     single vel yes
read_data       bed.data
variable kn     equal 1000.0
variable kt     equal 2.0/7.0*v_kn
variable en     equal 0.5
variable beta   equal -ln(v_en)/sqrt(PI^2+ln(v_en)^2)
variable m1     equal PI/6.0*(2.0e-3)^3*2500.0
variable g11    equal 2.0*sqrt(v_kn*v_m1/2.0)*v_beta
variable g1w    equal 2.0*sqrt(v_kn*v_m1)*v_beta
variable t11    equal 0.5*v_g11
variable t1w    equal 0.5*v_g1w
fix m_kn all property/global kn peratomtypepair 2 \${kn} \${kn} \${kn} \${kn}
fix m_kt all property/global kt peratomtypepair 2 \${kt} \${kt} \${kt} \${kt}
fix m_mu all property/global coefficientFriction peratomtypepair 2 0.5 0.5 0.5 0.5
fix m_gn all property/global gamman_abs peratomtypepair 2 \${g11} \${g1w} \${g1w} \${g11}
fix m_gt all property/global gammat_abs peratomtypepair 2 \${t11} \${t1w} \${t1w} \${t11}
pair_style      gran model hooke/stiffness tangential history absolute_damping on
pair_coeff      * *
timestep        $dt
neighbor        $skin bin
neigh_modify    delay 0
fix gravi all gravity 9.80665 vector 0.0 0.0 -1.0
fix w1 all wall/gran model hooke/stiffness tangential history primitive type 2 xplane 0.0 absolute_damping on
fix w2 all wall/gran model hooke/stiffness tangential history primitive type 2 xplane $side absolute_damping on
fix w3 all wall/gran model hooke/stiffness tangential history primitive type 2 yplane 0.0 absolute_damping on
fix w4 all wall/gran model hooke/stiffness tangential history primitive type 2 yplane $side absolute_damping on
fix w5 all wall/gran model hooke/stiffness tangential history primitive type 2 zplane 0.0 absolute_damping on
fix integr all nve/sphere
compute rke all erotate/sphere
thermo_style    custom step time atoms ke c_rke
thermo          $steps
thermo_modify   lost warn norm no
run             200
run             $steps
EOF
if [ "$cores" -gt 1 ]; then
  launch=(mpirun --allow-run-as-root --oversubscribe -np "$cores" ${MPI_FLAGS:-})
else
  launch=()
fi
if [ "${MODE:-time}" = instructions ]; then
  # Instructions per particle-step, independent of the machine's load: each code runs under
  # callgrind twice, with STEPS and 2*STEPS timed steps; the difference of the two totals over
  # N*STEPS excludes reading, pouring, the warm-up and exit. One core only.
  [ "$cores" -eq 1 ] || { echo "MODE=instructions runs one core" >&2; exit 2; }
  cg() { valgrind --tool=callgrind --cache-sim=no --callgrind-out-file="$work/cg.out" "$@" > "$work/cg.stdout" 2> "$work/cg.log"
    sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$work/cg.log"; }
  cd "$work"
  sed -i "s/^run             $steps\$/run             \${steps}/" in.bed
  lig1=$(cg liggghts -in in.bed -log log.1 -var steps "$steps")
  lig2=$(cg liggghts -in in.bed -log log.2 -var steps "$((2 * steps))")
  our1=$(cg "$bin" bed "$n" lsd-mfix 1 "$steps" "$dt" "$skin")
  kernel=$(sed -n 's/.*kernel \([^ ]*\).*/\1/p' "$work/cg.stdout")
  our2=$(cg "$bin" bed "$n" lsd-mfix 1 "$((2 * steps))" "$dt" "$skin")
  python3 - "$n" "$steps" "$lig1" "$lig2" "$our1" "$our2" "$kernel" <<'PY'
import sys
n, s, l1, l2, o1, o2 = (int(x) for x in sys.argv[1:7])
lig, our = (l2 - l1) / (n * s), (o2 - o1) / (n * s)
print(f"instructions per particle-step: LIGGGHTS {lig:.0f}, polydem ({sys.argv[7]}) {our:.0f}; "
      f"ratio LIGGGHTS/polydem {lig / our:.2f}")
PY
  exit 0
fi
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'); load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "bed: $n spheres, box side $side m, dt $dt s, skin $skin m, $steps timed steps after 200, cores $cores"
TIMEFORMAT='%R %U %S'
lig_all=()
our_all=()
for rep in $(seq 1 "$repeats"); do
  cd "$work"
  "${launch[@]}" liggghts -in in.bed -log log.liggghts > screen.txt 2>&1
  # The second "Loop time" line is the timed run.
  lig_loop=$(grep '^Loop time of' log.liggghts | sed -n 2p | awk '{print $4}')
  lig_atoms=$(grep '^Loop time of' log.liggghts | sed -n 2p | awk '{print $12}')
  lig_ke=$(awk '$1=="Step"{h=1;next} /^Loop time/{h=0} h&&NF>=5&&$1~/^[0-9]+$/{ke=$4+$5} END{print ke}' log.liggghts)
  lig_ps=$(python3 -c "print(f'{$lig_atoms*$steps/$lig_loop:.4e}')")
  echo "LIGGGHTS ranks $cores atoms $lig_atoms steps $steps loop_s $lig_loop psteps_per_s $lig_ps ke(trans+rot) $lig_ke"
  ours=$("$bin" bed "$n" lsd-mfix "$cores" "$steps" "$dt" "$skin")
  echo "$ours"
  our_ps=$(echo "$ours" | sed -n 's/.*psteps_per_s \([^ ]*\).*/\1/p')
  python3 -c "print(f'ratio polydem/LIGGGHTS: {$our_ps/$lig_ps:.2f}x (load now: $(cut -d' ' -f1-3 /proc/loadavg))')"
  lig_all+=("$lig_ps")
  our_all+=("$our_ps")
done
if [ "$repeats" -gt 1 ]; then
  python3 "$root/scripts/alternating_summary.py" "${lig_all[*]}" "${our_all[*]}"
fi
