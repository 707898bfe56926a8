#!/usr/bin/env bash
# Beverloo's correlation over a series of flat-bottomed cylindrical silos with circular
# orifices (docs/validation.md, "Beverloo"): one dem-run per orifice size, the monitors'
# samples collected into docs/validation/beverloo_runs.csv, then C and k fitted and the chart
# drawn by `validation_charts DIR beverloo` (crates/study/examples/validation_charts.rs).
#
#   scripts/validate_beverloo.sh [RATIOS="6 8 11 15 20"] [SEED=1] [THREADS=2] [OUT=docs/validation]
#
# Particles and contact law are those of data/scenes/silo_discharge.toml: d = 3 mm +- 5 %
# (normal, clipped to [2.7, 3.3] mm), 2500 kg/m^3, LSD kn = 2000 N/m with per-pair-mass damping
# for e = 0.5, kt = 2/7 kn, mu = 0.5 (pairs and walls), symplectic Euler, dt = t_c/15.
# Per orifice D = q d (the 48-gon's equal-area diameter):
#   silo diameter  Ds = 2.5 D + 8 d (Beverloo's bound: no wall effect above 2.5 D; 4 d more
#                  on each side), the 48-gon of crates/geometry/examples/silo_stl.rs;
#   bed            HEX lattice at solids fraction 0.34 of the silo up to Hbox = max(40 d, 3 D),
#                  filled bottom-up (it settles to about 0.6 within 0.1 s: about 0.57 Hbox);
#   run            to 0.5 s (q <= 8), 0.4 s (q <= 11), else 0.25 s: the small orifices need
#                  the longer windows to discharge enough particles for a steady rate;
#   monitors       every 2 ms: `silo` = mass above the floor (y > 0); `bed` = mass in a box
#                  in the stagnant corner above the floor (radially from D/2 + 2 d to 2 d short
#                  of the wall, 1-7 d high, 6 d wide): the bulk density of the packed bed;
#   outlet         particles 3 d below the floor leave the run.
# Cost (the default series, one seed): about 3.5e9 particle-steps (1e4 to 1e5 particles); BENCHMARKS.md has the
# measured wall and CPU time. Runs at nice 10 (the machine is shared).
set -euo pipefail
ratios=${1:-"6 8 11 15 20"}
seed=${2:-1}
threads=${3:-2}
root=$(cd "$(dirname "$0")/.." && pwd)
out=${4:-$root/docs/validation}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$root/target}
# NO_BUILD=1 uses the binaries already built (e.g. by scripts/test.sh, with --features dem-run/mpi).
[ -n "${NO_BUILD:-}" ] || cargo build -q --release --locked --workspace --all-targets --manifest-path "$root/Cargo.toml"
bin="$CARGO_TARGET_DIR/release"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
csv="$out/beverloo_runs.csv"
tmp_csv="$work/beverloo_runs.csv"
echo "orifice_d_m,silo_d_m,particle_d_m,seed,time_s,silo_mass_kg,bed_box_kg,bed_box_m3" > "$tmp_csv"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'); load: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
for q in $ratios; do
  dir="$work/q$q"
  mkdir -p "$dir"
  # Geometry and scene numbers (metres), from q.
  read -r r_silo r_orif h_top h_box t_end bx0 bx1 bz0 bz1 by0 by1 y_out <<<"$(python3 - "$q" <<'PY'
import math, sys
q = float(sys.argv[1]); d = 3e-3; n = 48
# circumradius of a regular n-gon of equal area to a circle of diameter D
circ = lambda D: 0.5 * D / math.sqrt(n / (2 * math.pi) * math.sin(2 * math.pi / n))
D = q * d
Ds = 2.5 * D + 8 * d
h_box = max(40 * d, 3 * D)
t_end = 0.5 if q <= 8 else (0.4 if q <= 11 else 0.25)
R = circ(Ds)            # silo circumradius; the axis is at x = z = R
a = Ds / 2              # equal-area radius, used for the box's clearance from the wall
bx0, bx1 = R + D / 2 + 2 * d, R + a - 2 * d
print(R, circ(D), h_box + 2 * d, h_box, t_end, bx0, bx1, R - 3 * d, R + 3 * d, d, 7 * d, -3 * d)
PY
)"
  D_eq=$("$bin/examples/silo_stl" "$dir/silo.stl" "$r_silo" "$r_orif" "$h_top" 48)
  Ds_eq=$(python3 -c "import math; n=48; print(2*$r_silo*math.sqrt(n/(2*math.pi)*math.sin(2*math.pi/n)))")
  side=$(python3 -c "print(2*$r_silo)")
  cat > "$dir/scene.toml" <<EOF
title = "Beverloo series: flat-bottomed silo, orifice $q d"
gravity = [0.0, -9.81, 0.0]

[domain]
lo = [0.0, $(python3 -c "print(2*$y_out)"), 0.0]
hi = [$side, $h_top, $side]

[geometry]
stl = "silo.stl"
one_sided = false
contain = false

[[phase]]
id = 1
density = 2500.0
psd = "normal:mean=0.003,stdev=0.00015,min=0.0027,max=0.0033"

[contact]
normal = "hooke"
damping = "restitution"
tangential = "linear_history"
rolling = "none"

[contact.particles]
kn = 2000.0
kt_fac = 0.2857142857142857
restitution = 0.5
friction = 0.5

[[init]]
phase = 1
lattice = "hex"
spacing = 0.05
randomness = 0.3
solids_fraction = 0.34
box = [0.0, 0.0, 0.0, $side, $h_box, $side]
inside_geometry = true

[[outlet]]
name = "below"
shape = "plane"
point = [0.0, $y_out, 0.0]
normal = [0.0, 1.0, 0.0]

[[monitor]]
name = "silo"
kind = "sum"
box = [0.0, 0.0, 0.0, $side, $h_top, $side]
interval = 0.002
variables = ["pmass"]

[[monitor]]
name = "bed"
kind = "sum"
box = [$bx0, $by0, $bz0, $bx1, $by1, $bz1]
interval = 0.002
variables = ["pmass"]

[output]
frame_interval = 0.05
hist_bins = 20

[run]
end_time = $t_end
dt_factor = 15.0
integrator = "symplectic_euler"
threads = $threads
seed = $seed
EOF
  echo "q = $q: D = $D_eq m, silo $Ds_eq m, fill box $h_box m, to $t_end s" >&2
  TIMEFORMAT="q = $q: wall %R s, user %U s, sys %S s"
  time (cd "$dir" && nice -n 10 "$bin/dem-run" scene.toml --monitors "$dir" 2> "$dir/log.txt")
  grep -E "^dem-run: (dt |t = |[0-9]+ particles$|outlet 'below': [0-9])" "$dir/log.txt" >&2 || true
  python3 - "$dir" "$D_eq" "$Ds_eq" "$seed" "$bx0 $by0 $bz0 $bx1 $by1 $bz1" >> "$tmp_csv" <<'PY'
import csv, sys
d, D, Ds, seed, box = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], [float(x) for x in sys.argv[5].split()]
vol = (box[3] - box[0]) * (box[4] - box[1]) * (box[5] - box[2])
read = lambda f: [r for r in csv.reader(l for l in open(f) if not l.startswith("#"))][1:]
silo, bed = read(f"{d}/silo.csv"), read(f"{d}/bed.csv")
assert len(silo) == len(bed)
for a, b in zip(silo, bed):
    assert a[0] == b[0]
    print(f"{D},{Ds},0.003,{seed},{a[0]},{a[2]},{b[2]},{vol!r}")
PY
done
mkdir -p "$out"
cp "$tmp_csv" "$csv"
echo "wrote $csv" >&2
"$bin/examples/validation_charts" "$out" beverloo
