"""Summary of alternating benchmark pairs (used by scripts/bench_*_vs_liggghts.sh).

    python3 scripts/alternating_summary.py "LIGGGHTS_RATES" "POLYDEM_RATES"

Each argument is a space-separated list of particle-steps/s, one entry per pair (the same
position in both lists is one pair). Prints the median of the per-pair ratios polydem/LIGGGHTS
and the ratio of the best runs.
"""
import statistics
import sys

l, o = ([float(x) for x in a.split()] for a in sys.argv[1:3])
r = [b / a for a, b in zip(l, o)]
print(f"over {len(r)} alternating pairs: median ratio {statistics.median(r):.2f}x (range {min(r):.2f}-{max(r):.2f}); "
      f"best runs: polydem {max(o):.4e} vs LIGGGHTS {max(l):.4e} p-steps/s = {max(o)/max(l):.2f}x")
