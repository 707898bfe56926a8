#!/usr/bin/env bash
# What a checkpoint costs: its size and the seconds to capture, encode and write it
# atomically (fsync included), on the tutorial and on a 10^5 bed. dem-run's summary line
# "N checkpoints written … (B bytes each at the last, S s each on average)" gives both.
#
#   scripts/bench_checkpoint.sh        (after cargo build --release --workspace)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=target/release/dem-run
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'); load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "tutorial to 0.1 s, a checkpoint every 0.01 s:"
"$bin" data/scenes/hopper_mass_inflow.toml --end-time 0.1 --checkpoint "$tmp/t.ck" \
  --checkpoint-interval 0.01 2>&1 | grep -E "checkpoints|particles$|wall"
# A 10^5 bed: d uniform in 1-3 mm, HEXA lattice in a box on a floor, friction (tangential
# springs) on, 5 checkpoints over 300-odd steps. The lattice's particles do not touch yet; a
# 2.5 mm skin lists each one's lattice neighbours (7.4 per particle, as in a dense bed),
# so the pair list and its springs weigh in the checkpoint as they would in a settled bed.
cat > "$tmp/bed.toml" <<'TOML'
title = "10^5 bed for the checkpoint benchmark"
gravity = [0.0, 0.0, -9.81]
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.12, 0.12, 0.3]
[[geometry.plane]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[[phase]]
id = 1
density = 2500.0
psd = "uniform:min=0.001,max=0.003"
[contact]
normal = "hooke"
tangential = "linear_history"
[contact.particles]
kn = 1000.0
restitution = 0.5
friction = 0.5
[[init]]
phase = 1
lattice = "hex"
count = 100000
[output]
frame_interval = 1.0
[run]
end_time = 0.0006
threads = 2
skin = 0.0025
TOML
echo "10^5 bed, 300-odd steps, a checkpoint every 1e-4 s:"
"$bin" "$tmp/bed.toml" --checkpoint "$tmp/b.ck" --checkpoint-interval 1e-4 2>&1 \
  | grep -E "checkpoints|particles$|steps,|dt |pairs listed"
ls -l "$tmp"/*.ck
