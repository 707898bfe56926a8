#!/usr/bin/env bash
# polydem-solver throughput: dense settled polydisperse beds (d uniform in 1-3 mm) of 1e4 and
# 1e5 spheres, LSD and Hertz-Mindlin, 1 and 2 threads; then the kernel microbenchmarks
# (neighbour rebuild and force evaluation at 1e3, 1e4, 1e5).
#
#   scripts/bench_solver.sh [STEPS=1000]
#
# The beds are poured once and cached in /tmp/polydem_bed_N.csv (the 1e5 pour takes minutes).
# Each line also gives the process CPU time (user+sys) next to the wall time, because on a
# shared machine the wall-clock rate mostly measures the other jobs: "cpu_share" = cpu/wall.
set -euo pipefail
steps=${1:-1000}
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-/tmp/target-solver}
cargo build -q --release -p polydem-solver --example bench_bed
bin="$CARGO_TARGET_DIR/release/examples/bench_bed"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'); load: $(cut -d' ' -f1-3 /proc/loadavg)"
TIMEFORMAT='%R %U %S'
for n in 10000 100000; do
  "$bin" bed "$n" lsd 2 1 > /dev/null # pour and cache the bed
  for model in lsd hertz; do
    for threads in 1 2; do
      line=$({ time "$bin" bed "$n" "$model" "$threads" "$steps" ; } 2> /tmp/polydem_bench_time.txt)
      read -r wall user sys < /tmp/polydem_bench_time.txt
      echo "$line process_wall_s $wall cpu_s $(python3 -c "print(f'{$user+$sys:.2f}')") cpu_share $(python3 -c "print(f'{($user+$sys)/$wall:.2f}')") load $(cut -d' ' -f1 /proc/loadavg)"
    done
  done
done
for threads in 1 2; do "$bin" kernels "$threads"; done
