#!/usr/bin/env bash
# The rotating drum of data/scenes/rotating_drum.toml in polydem and in LIGGGHTS 3.8, from the
# same initial particles, with the same equations (docs/validation/drum.md):
#
#   scripts/validate_drum_vs_liggghts.sh [SEEDS="1"] [TEND=3.0] [OUT=docs/validation]
#
# Per seed:
#  1. polydem seeds data/scenes/rotating_drum_peer.toml (its two HEX lattices, the PSDs
#     sampled with that seed) and writes the particles at t = 0 (`--end-time 0 -o init.csv`);
#     the same particles become a LIGGGHTS data file (id, type = phase, diameter, density,
#     x y z), as scripts/validate_silo_vs_liggghts.sh does.
#  2. polydem runs rotating_drum_peer.toml from init.csv (MFiX damping from the nominal
#     spheres, velocity Verlet, dt = t_c/15 as polydem's log reports it) with a particle
#     snapshot every 0.05 s; LIGGGHTS runs scripts/liggghts_drum.in from the data file with
#     that dt and polydem's skin, a dump every 0.05 s (converted to polydem's snapshot CSV);
#     and polydem runs data/scenes/rotating_drum.toml (its own per-pair damping, symplectic
#     Euler) from the same init.csv, to show what the damping and integrator change.
#  3. `validation_charts OUT drum DIR` reads the three snapshot series of every seed
#     (DIR/seedN/{polydem,liggghts,polydem_restitution}/frames.csv), measures per frame the
#     dynamic angle of repose (crates/study/src/validation/drum.rs) and the radial segregation
#     index, writes docs/validation/drum.csv, prints the steady-state angles with their
#     spread, and draws drum_angle.png and drum_segregation.png.
# Every run is timed (wall and user CPU, on stderr). KEEP=DIR keeps the snapshots there;
# NO_BASE=1 leaves out the third run (rotating_drum.toml).
set -euo pipefail
seeds=${1:-"1"}
tend=${2:-3.0}
root=$(cd "$(dirname "$0")/.." && pwd)
out=${3:-$root/docs/validation}
if ! command -v liggghts >/dev/null; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends liggghts >/dev/null
fi
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$root/target}
# NO_BUILD=1 uses the binaries already built (e.g. by scripts/test.sh, with --features dem-run/mpi).
[ -n "${NO_BUILD:-}" ] || cargo build -q --release --locked --workspace --all-targets --manifest-path "$root/Cargo.toml"
bin="$CARGO_TARGET_DIR/release"
peer="$root/data/scenes/rotating_drum_peer.toml"
base="$root/data/scenes/rotating_drum.toml"
if [ -n "${KEEP:-}" ]; then
  work=$KEEP
  mkdir -p "$work"
else
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'); load: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
for seed in $seeds; do
  dir="$work/seed$seed"
  rm -rf "$dir"
  mkdir -p "$dir/lig"
  "$bin/dem-run" "$peer" --seed "$seed" --end-time 0 -o "$dir/init.csv" 2> "$dir/log0.txt"
  dt=$(sed -n 's/^dem-run: dt \([^ ]*\) s = .*/\1/p' "$dir/log0.txt")
  skin=$(sed -n 's/.*; skin \([^ ]*\) m; .*/\1/p' "$dir/log0.txt")
  [ -n "$dt" ] && [ -n "$skin" ] || { echo "no dt/skin in polydem's log" >&2; exit 1; }
  python3 - "$dir/init.csv" "$dir/lig/bed.data" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert all(float(r[k]) == 0.0 for r in rows for k in ("vx", "vy", "vz")), "particles at rest"
with open(sys.argv[2], "w") as f:
    f.write(f"polydem drum initial state, {len(rows)} spheres\n\n{len(rows)} atoms\n3 atom types\n\n")
    f.write("-0.052 0.052 xlo xhi\n-0.017 0.017 ylo yhi\n-0.052 0.052 zlo zhi\n\nAtoms\n\n")
    for r in rows:
        f.write(f"{int(r['id']) + 1} {r['phase']} {r['d']} 2500 {r['x']} {r['y']} {r['z']}\n")
PY
  cp "$root/data/geometry/drum.stl" "$dir/lig/drum.stl"
  echo "seed $seed: $(($(wc -l < "$dir/init.csv") - 1)) particles, dt $dt s, skin $skin m, to t = $tend s" >&2
  TIMEFORMAT="seed $seed polydem (peer scene): wall %R s, user %U s"
  time nice -n 10 "$bin/dem-run" "$peer" --seed "$seed" --init "$dir/init.csv" --end-time "$tend" -q \
    --snapshots "$dir/polydem" -o /dev/null
  TIMEFORMAT="seed $seed LIGGGHTS: wall %R s, user %U s"
  time (cd "$dir/lig" && nice -n 10 liggghts -in "$root/scripts/liggghts_drum.in" -var data bed.data \
    -var stl drum.stl -var dt "$dt" -var skin "$skin" -var tend "$tend" -var framedt 0.05 \
    -log log.liggghts > screen.txt 2>&1)
  # LIGGGHTS dumps -> polydem's snapshot layout (frames.csv + frame_NNNNN.csv: id, phase, d, x, y, z).
  python3 - "$dir/lig" "$dir/liggghts" "$dt" <<'PY'
import glob, os, re, sys
src, dst, dt = sys.argv[1], sys.argv[2], float(sys.argv[3])
os.makedirs(dst, exist_ok=True)
dumps = sorted(glob.glob(os.path.join(src, "drum.*.dump")), key=lambda p: int(re.findall(r"\.(\d+)\.dump$", p)[0]))
with open(os.path.join(dst, "frames.csv"), "w") as idx:
    idx.write("frame,time_s,step,particles,file\n")
    for k, path in enumerate(dumps):
        lines = open(path).read().split("\n")
        step = int(lines[1])
        head = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS")))
        assert lines[head].split()[2:] == ["id", "type", "radius", "x", "y", "z"], lines[head]
        rows = [l.split() for l in lines[head + 1:] if l.strip()]
        name = f"frame_{k:05}.csv"
        with open(os.path.join(dst, name), "w") as f:
            f.write("id,phase,d,x,y,z\n")
            for r in rows:
                f.write(f"{int(r[0]) - 1},{r[1]},{2.0 * float(r[2])!r},{r[3]},{r[4]},{r[5]}\n")
        idx.write(f"{k},{step * dt!r},{step},{len(rows)},{name}\n")
PY
  rm -f "$dir"/lig/drum.*.dump
  [ -z "${NO_BASE:-}" ] || continue
  TIMEFORMAT="seed $seed polydem (rotating_drum.toml): wall %R s, user %U s"
  sed "s|\.\./geometry/drum.stl|$root/data/geometry/drum.stl|" "$base" > "$dir/base.toml"
  time nice -n 10 "$bin/dem-run" "$dir/base.toml" --seed "$seed" --init "$dir/init.csv" --end-time "$tend" -q \
    --snapshots "$dir/polydem_restitution" -o /dev/null
done
mkdir -p "$out"
"$bin/examples/validation_charts" "$out" drum "$work"
