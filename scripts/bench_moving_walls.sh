#!/usr/bin/env bash
# The cost of a moving wall: the drum of data/scenes/rotating_drum.toml with its shell turning
# (2 rad/s about y) vs the same drum static (its `motion` line removed), from the same
# particles, per particle-step (issue 23 asks rotating within 1.2x static).
#
#   scripts/bench_moving_walls.sh [REPEATS=3] [SECONDS=0.4] [SEED=1]
#
# 1. The drum scene seeds its two lattices with SEED and writes the particles at t = 0
#    (`--end-time 0 -o init.csv`): the start of every timed run, rotating or static.
#    (A settled state cannot be the start: --init refuses overlapping particles, and a
#    checkpoint restarts only its own scene.)
# 2. REPEATS alternating pairs (rotating, then static) of SECONDS simulated from init.csv,
#    one thread, `nice -n 10`: the charge falls (≈ 0.15 s), settles and, in the rotating drum,
#    is carried up the shell. Each run's particle-steps/s is the one dem-run's log reports
#    at its end (particles x steps over its wall time).
# 3. Per pair the ratio static rate / rotating rate (= rotating cost / static cost per
#    particle-step), printed with the median and the range, and the ratio of the best runs.
set -euo pipefail
repeats=${1:-3}
secs=${2:-0.4}
seed=${3:-1}
root=$(cd "$(dirname "$0")/.." && pwd)
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$root/target}
# NO_BUILD=1 uses the binaries already built (e.g. by scripts/test.sh, with --features dem-run/mpi).
[ -n "${NO_BUILD:-}" ] || cargo build -q --release --locked --workspace --all-targets --manifest-path "$root/Cargo.toml"
bin="$CARGO_TARGET_DIR/release/dem-run"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
scene="$root/data/scenes/rotating_drum.toml"
sed "s|\.\./geometry/drum.stl|$root/data/geometry/drum.stl|" "$scene" > "$work/rotating.toml"
grep -v '^motion = ' "$work/rotating.toml" > "$work/static.toml"
! grep -q 'motion' "$work/static.toml" || { echo "static scene still moves" >&2; exit 1; }
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'); load: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
"$bin" "$work/rotating.toml" --seed "$seed" --end-time 0 -q -o "$work/init.csv"
echo "init: $(($(wc -l < "$work/init.csv") - 1)) particles; $repeats pairs of $secs s, 1 thread" >&2
rate() { # dem-run's "… particle-steps/s" from its log
  nice -n 10 "$bin" "$1" --seed "$seed" --init "$work/init.csv" --end-time "$secs" --threads 1 -o /dev/null \
    > "$work/log.txt" 2>&1 || { cat "$work/log.txt" >&2; exit 1; }
  sed -n 's/^dem-run: t = .* \([0-9.e+-]*\) particle-steps\/s .*/\1/p' "$work/log.txt" | tail -1
}
rot_all=()
sta_all=()
for rep in $(seq 1 "$repeats"); do
  r=$(rate "$work/rotating.toml")
  s=$(rate "$work/static.toml")
  [ -n "$r" ] && [ -n "$s" ] || { echo "no rate in dem-run's log" >&2; exit 1; }
  echo "pair $rep: rotating $r p-steps/s, static $s p-steps/s (load $(cut -d' ' -f1 /proc/loadavg))" >&2
  rot_all+=("$r")
  sta_all+=("$s")
done
python3 - "${rot_all[*]}" "${sta_all[*]}" <<'PY'
import statistics, sys
rot, sta = ([float(x) for x in a.split()] for a in sys.argv[1:3])
r = [s / o for o, s in zip(rot, sta)]
print(f"rotating / static cost per particle-step over {len(r)} alternating pairs: median {statistics.median(r):.3f}x "
      f"(range {min(r):.3f}-{max(r):.3f}); best runs: rotating {max(rot):.4e} vs static {max(sta):.4e} p-steps/s = {max(sta)/max(rot):.3f}x")
PY
