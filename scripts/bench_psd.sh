#!/usr/bin/env bash
# psd-sample against numpy's default generator, side by side in one run.
#   scripts/bench_psd.sh [N_RATE] [N_END_TO_END]
# 1. sampling rate, one thread, no I/O (samples/s), for normal, truncated log-normal, custom;
# 2. end to end: `psd-sample … --count N > /dev/null` vs numpy writing the same CSV.
# numpy runs with OPENBLAS_CORETYPE/OPENBLAS_L2_SIZE unset (they only slow a current numpy).
set -euo pipefail
cd "$(dirname "$0")/.."
nr=${1:-10000000}; ne=${2:-10000000}
cargo build --release --locked --workspace --all-targets >&2
echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'), load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# numpy $(python3 -c 'import numpy; print(numpy.__version__)'), rustc $(rustc --version | cut -d' ' -f2)"
echo "## sampling rate (one thread, no I/O), N = $nr"
echo "# polydem"
./target/release/examples/bench_sampling "$nr"
echo "# numpy"
env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE python3 scripts/bench_psd_numpy.py rate "$nr"
echo "## end to end, N = $ne diameters as CSV to /dev/null (best of 3 wall seconds)"
TIMEFORMAT=%R
best() { local b=1e9 s; for _ in 1 2 3; do s=$( { time "$@" > /dev/null 2>/dev/null; } 2>&1 ); b=$(python3 -c "print(min($b,$s))"); done; echo "$b"; }
for kind in normal lognormal; do
  if [ "$kind" = normal ]; then flags=(normal --mean 2e-3 --stdev 2e-4 --min 1e-3 --max 3e-3)
  else flags=(lognormal --mean 4.1e-3 --stdev 1e-3 --min 2e-3 --max 8e-3); fi
  r=$(best ./target/release/psd-sample "${flags[@]}" --count "$ne" --seed 1)
  p=$(best env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE python3 scripts/bench_psd_numpy.py csv "$kind" "$ne")
  echo "$kind: psd-sample ${r} s, numpy ${p} s, ratio numpy/psd-sample $(python3 -c "print(round($p/$r,2))")"
done
