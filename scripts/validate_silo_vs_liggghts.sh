#!/usr/bin/env bash
# The silo of data/scenes/silo_discharge.toml in polydem and in LIGGGHTS 3.8, from the same
# initial particles, with the same equations (docs/validation.md, "The silo beside LIGGGHTS"):
#
#   scripts/validate_silo_vs_liggghts.sh [SEEDS="1 2 3 4 5"] [OUT=docs/validation]
#
# Per seed:
#  1. polydem seeds data/scenes/silo_discharge_peer.toml (its [[init]] HEX lattice, the PSD
#     sampled with that seed) and writes the particles at t = 0 (`--end-time 0 -o init.csv`);
#     the same particles become a LIGGGHTS data file (id, type, diameter, density, x y z), as
#     scripts/bench_bed_vs_liggghts.sh does.
#  2. polydem runs silo_discharge_peer.toml from init.csv (MFiX damping from the 3 mm reference
#     sphere, velocity Verlet, dt = t_c/15 as polydem's log reports it); LIGGGHTS runs
#     scripts/liggghts_silo.in from the data file with that dt and polydem's skin; and polydem
#     runs data/scenes/silo_discharge.toml (its own per-pair damping, symplectic Euler) from the
#     same init.csv, to show what the damping and integrator change.
#  3. Each run's mass above the outlet plane (y > -30 mm) every 2 ms becomes rows
#     `code,seed,time_s,discharged_kg` of docs/validation/silo_peer.csv.
# Then `validation_charts OUT peer` prints the steady rates (slope over 0.15-0.45 s) with
# their spread and draws silo_peer.png. Every run is timed (wall and user CPU, on stderr).
set -euo pipefail
seeds=${1:-"1 2 3 4 5"}
root=$(cd "$(dirname "$0")/.." && pwd)
out=${2:-$root/docs/validation}
if ! command -v liggghts >/dev/null; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends liggghts >/dev/null
fi
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$root/target}
# NO_BUILD=1 uses the binaries already built (e.g. by scripts/test.sh, with --features dem-run/mpi).
[ -n "${NO_BUILD:-}" ] || cargo build -q --release --locked --workspace --all-targets --manifest-path "$root/Cargo.toml"
bin="$CARGO_TARGET_DIR/release"
peer="$root/data/scenes/silo_discharge_peer.toml"
base="$root/data/scenes/silo_discharge.toml"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
tmp_csv="$work/silo_peer.csv"
echo "code,seed,time_s,discharged_kg" > "$tmp_csv"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'); load: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
# polydem's inventory.csv (comment line, then time,step,pmass,pcount) -> rows.
from_monitor() {
  python3 - "$1" "$2" "$3" <<'PY'
import csv, sys
path, code, seed = sys.argv[1:4]
rows = [r for r in csv.reader(l for l in open(path) if not l.startswith("#"))]
assert rows[0][:3] == ["time", "step", "pmass"], rows[0]
m0 = float(rows[1][2])
for r in rows[1:]:
    print(f"{code},{seed},{r[0]},{m0 - float(r[2])!r}")
PY
}
for seed in $seeds; do
  dir="$work/seed$seed"
  mkdir -p "$dir/peer" "$dir/base"
  "$bin/dem-run" "$peer" --seed "$seed" --end-time 0 -q -o "$dir/init.csv" --monitors "$dir" 2>/dev/null
  "$bin/dem-run" "$peer" --seed "$seed" --end-time 0 -o /dev/null --monitors "$dir" 2> "$dir/log0.txt"
  dt=$(sed -n 's/^dem-run: dt \([^ ]*\) s = .*/\1/p' "$dir/log0.txt")
  skin=$(sed -n 's/.*; skin \([^ ]*\) m$/\1/p' "$dir/log0.txt")
  [ -n "$dt" ] && [ -n "$skin" ] || { echo "no dt/skin in polydem's log" >&2; exit 1; }
  python3 - "$dir/init.csv" "$dir/bed.data" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert all(float(r[k]) == 0.0 for r in rows for k in ("vx", "vy", "vz")), "particles at rest"
with open(sys.argv[2], "w") as f:
    f.write(f"polydem silo initial state, {len(rows)} spheres\n\n{len(rows)} atoms\n2 atom types\n\n")
    f.write("-0.001 0.051 xlo xhi\n-0.03 0.1 ylo yhi\n-0.001 0.051 zlo zhi\n\nAtoms\n\n")
    for k, r in enumerate(rows):
        f.write(f"{k + 1} 1 {r['d']} 2500 {r['x']} {r['y']} {r['z']}\n")
PY
  cp "$root/data/geometry/silo.stl" "$dir/silo.stl"
  echo "seed $seed: $(($(wc -l < "$dir/init.csv") - 1)) particles, dt $dt s, skin $skin m" >&2
  TIMEFORMAT="seed $seed polydem (peer scene): wall %R s, user %U s"
  time nice -n 10 "$bin/dem-run" "$peer" --seed "$seed" --init "$dir/init.csv" -q --monitors "$dir/peer" -o /dev/null
  from_monitor "$dir/peer/inventory.csv" polydem "$seed" >> "$tmp_csv"
  TIMEFORMAT="seed $seed LIGGGHTS: wall %R s, user %U s"
  time (cd "$dir" && nice -n 10 liggghts -in "$root/scripts/liggghts_silo.in" -var data bed.data \
    -var stl silo.stl -var dt "$dt" -var skin "$skin" -var tend 0.45 -var thermodt 0.002 \
    -log log.liggghts > screen.txt 2>&1)
  # Thermo rows: step time atoms nabove mabove cpu; discharged = first mabove - mabove.
  awk -v seed="$seed" '$1=="Step"{h=1;next} /^Loop time/{h=0} h&&NF>=6&&$1~/^[0-9]+$/{ if(!m0) m0=$5; printf "liggghts,%s,%s,%.17g\n", seed, $2, m0-$5 }' \
    "$dir/log.liggghts" >> "$tmp_csv"
  TIMEFORMAT="seed $seed polydem (silo_discharge.toml): wall %R s, user %U s"
  # The base scene has no inventory monitor: its `bed` monitor is elsewhere, so a copy with
  # the peer scene's inventory monitor appended (and the STL path made absolute).
  sed "s|\.\./geometry/silo.stl|$root/data/geometry/silo.stl|" "$base" > "$dir/base.toml"
  cat >> "$dir/base.toml" <<'EOF'

[[monitor]]
name = "inventory"
kind = "sum"
box = [0.0, -0.03, 0.0, 0.05, 0.09, 0.05]
interval = 0.002
variables = ["pmass", "pcount"]
EOF
  time nice -n 10 "$bin/dem-run" "$dir/base.toml" --seed "$seed" --init "$dir/init.csv" -q --monitors "$dir/base" -o /dev/null
  from_monitor "$dir/base/inventory.csv" polydem_restitution "$seed" >> "$tmp_csv"
done
mkdir -p "$out"
cp "$tmp_csv" "$out/silo_peer.csv"
echo "wrote $out/silo_peer.csv" >&2
"$bin/examples/validation_charts" "$out" peer
