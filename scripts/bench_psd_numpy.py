#!/usr/bin/env python3
"""numpy peer of psd-sample: the same truncated distributions with numpy's default
generator (PCG64), vectorised rejection for truncation (redraw the rejects, as MFiX), and
inverse-CDF (np.interp) for custom tables.

  bench_psd_numpy.py rate N [custom-file]     samples/s per case, no I/O (CSV lines)
  bench_psd_numpy.py csv KIND N > file        KIND normal|lognormal: write `d` CSV to stdout,
                                              shortest round-trip repr, like psd-sample
"""
import math
import sys
import time

import numpy as np


def trunc_normal(rng, n, mean, sd, lo, hi):
    out = rng.normal(mean, sd, n)
    bad = (out < lo) | (out > hi)
    while bad.any():
        out[bad] = rng.normal(mean, sd, bad.sum())
        bad = (out < lo) | (out > hi)
    return out


def trunc_lognormal(rng, n, m, s, lo, hi):
    mu = math.log(m * m / math.sqrt(m * m + s * s))
    sig = math.sqrt(math.log(1 + s * s / (m * m)))
    out = rng.lognormal(mu, sig, n)
    bad = (out < lo) | (out > hi)
    while bad.any():
        out[bad] = rng.lognormal(mu, sig, bad.sum())
        bad = (out < lo) | (out > hi)
    return out


def read_custom(path):
    lines = open(path).read().splitlines()
    n = int(lines[0].replace(",", " ").split()[0])
    rows = [l.replace(",", " ").split() for l in lines[3:3 + n]]
    x = np.array([float(r[0]) for r in rows])
    y = np.array([float(r[1]) for r in rows])
    if lines[1].strip().upper() == "PDF":
        y = np.cumsum(y) / y.sum()
    return x, y


def main():
    mode = sys.argv[1]
    rng = np.random.default_rng(1)
    if mode == "rate":
        n = int(sys.argv[2])
        x, c = read_custom(sys.argv[3] if len(sys.argv) > 3 else "data/psd/bimodal_cdf.txt")
        cases = [
            ("normal_untruncated_6sigma", lambda: trunc_normal(rng, n, 2e-3, 2e-4, 2e-3 - 6e-4, 2e-3 + 6e-4)),
            ("normal_tutorial_1_3mm", lambda: trunc_normal(rng, n, 2e-3, 2e-4, 1e-3, 3e-3)),
            ("lognormal_tutorial_2_8mm", lambda: trunc_lognormal(rng, n, 4.1e-3, 1e-3, 2e-3, 8e-3)),
            ("custom_table", lambda: np.interp(1.0 - rng.random(n), c, x)),
        ]
        print("case,samples,seconds,samples_per_s,checksum")
        for name, f in cases:
            t = time.perf_counter()
            a = f()
            dt = time.perf_counter() - t
            print(f"{name},{n},{dt:.4f},{n / dt:.4e},{a.sum():.6e}")
    elif mode == "csv":
        kind, n = sys.argv[2], int(sys.argv[3])
        if kind == "normal":
            a = trunc_normal(rng, n, 2e-3, 2e-4, 1e-3, 3e-3)
        else:
            a = trunc_lognormal(rng, n, 4.1e-3, 1e-3, 2e-3, 8e-3)
        out = sys.stdout
        out.write("d\n")
        chunk = 1 << 20
        for i in range(0, n, chunk):
            out.write("\n".join(map(repr, a[i:i + chunk].tolist())))
            out.write("\n")
    else:
        sys.exit("usage: bench_psd_numpy.py rate N | csv KIND N")


if __name__ == "__main__":
    main()
