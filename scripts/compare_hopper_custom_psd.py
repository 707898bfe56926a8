#!/usr/bin/env python3
"""Compare polydem's and MFiX's runs of MFiX 21.3.2's `hopper_custom_psd` tutorial frame by
frame: the particles left in the hopper (count and mass) and their size distribution (the
two-sample Kolmogorov–Smirnov statistic D and its p-value) at each common time.

    compare_hopper_custom_psd.py POLYDEM_SNAPSHOTS_DIR MFIX_RUN_DIR [--density 2000] [--every 0.02]

POLYDEM_SNAPSHOTS_DIR is `dem-run --snapshots`'s folder (frames.csv and one particles CSV per
frame, column `d`); MFIX_RUN_DIR holds MFiX's `PARTICLES.pvd` (the frames' times) and its
`PARTICLES_NNNN.vtp` (appended raw big-endian Float32, a `Diameter` array). Frames are
matched by their time rounded to 0.01 s (both codes write every 0.01 s, MFiX a step after). Prints a Markdown
table on stdout. Only numpy is needed.

The p-value is the asymptotic Kolmogorov distribution at λ = (√n_e + 0.12 + 0.11/√n_e)·D,
n_e = n m / (n + m) (Stephens' correction; Numerical Recipes' `kstwo`), Q(λ) = 2 Σ_{j≥1}
(−1)^{j−1} exp(−2 j² λ²).
"""

import argparse
import csv
import math
import os
import re
import sys

import numpy as np


def ks_two_sample(a, b):
    a = np.sort(np.asarray(a, dtype=float))
    b = np.sort(np.asarray(b, dtype=float))
    both = np.concatenate([a, b])
    fa = np.searchsorted(a, both, side="right") / len(a)
    fb = np.searchsorted(b, both, side="right") / len(b)
    d = float(np.max(np.abs(fa - fb)))
    ne = len(a) * len(b) / (len(a) + len(b))
    lam = (math.sqrt(ne) + 0.12 + 0.11 / math.sqrt(ne)) * d
    if lam < 1e-3:
        return d, 1.0
    q = 0.0
    for j in range(1, 200):
        term = 2.0 * (-1) ** (j - 1) * math.exp(-2.0 * j * j * lam * lam)
        q += term
        if abs(term) < 1e-12:
            break
    return d, min(max(q, 0.0), 1.0)


def polydem_frames(folder):
    out = {}
    with open(os.path.join(folder, "frames.csv")) as f:
        for row in csv.DictReader(f):
            t = round(float(row["time_s"]), 2)
            with open(os.path.join(folder, row["file"])) as g:
                r = csv.DictReader(g)
                out[t] = np.array([float(x["d"]) for x in r])
    return out


def vtp_array(raw, name):
    """A Float32 array of an MFiX particle .vtp (appended raw binary, big-endian, UInt32
    byte-count headers), and the point count."""
    head_end = raw.index(b"<AppendedData")
    head = raw[:head_end].decode("latin-1")
    n = int(re.search(r'NumberOfPoints="\s*(\d+)', head).group(1))
    m = re.search(r'Name="' + name + r'"[^>]*offset="\s*(\d+)', head)
    if n == 0 or not m:
        return np.array([]), n
    base = raw.index(b"_", head_end) + 1
    at = base + int(m.group(1))
    nbytes = int.from_bytes(raw[at : at + 4], "big")
    return np.frombuffer(raw[at + 4 : at + 4 + nbytes], dtype=">f4").astype(float), n


def mfix_frames(folder):
    pvd = os.path.join(folder, "PARTICLES.pvd")
    times = {}
    for m in re.finditer(r'timestep="([^"]+)"[^>]*file="([^"]+)"', open(pvd).read()):
        times[os.path.basename(m.group(2))] = float(m.group(1))
    out = {}
    for name, t in times.items():
        path = os.path.join(folder, name)
        if not os.path.exists(path):
            continue
        d, n = vtp_array(open(path, "rb").read(), "Diameter")
        if len(d) != n:
            continue  # a frame still being written
        out[round(t, 2)] = d
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("polydem")
    ap.add_argument("mfix")
    ap.add_argument("--density", type=float, default=2000.0)
    ap.add_argument("--every", type=float, default=0.02, help="table row spacing, s")
    a = ap.parse_args()
    p, x = polydem_frames(a.polydem), mfix_frames(a.mfix)
    mass = lambda d: a.density * math.pi / 6.0 * float(np.sum(d**3))
    print("| t (s) | polydem count | MFiX count | count ratio | discharged polydem / MFiX | polydem mass (g) | MFiX mass (g) | mean d polydem / MFiX (mm) | KS D | KS p |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    step = max(1, round(a.every / 0.01))
    common = sorted(set(p) & set(x))
    n0p, n0x = (len(p[common[0]]), len(x[common[0]])) if common else (0, 0)
    for k, t in enumerate(common):
        if k % step and t != common[-1]:
            continue
        dp, dx = p[t], x[t]
        if len(dp) and len(dx):
            d, pv = ks_two_sample(dp, dx)
            ks = f"{d:.4f} | {pv:.3f}"
            means = f"{1e3 * dp.mean():.4f} / {1e3 * dx.mean():.4f}"
        else:
            ks, means = "– | –", "– / –"
        ratio = f"{len(dp) / len(dx):.4f}" if len(dx) else "–"
        print(
            f"| {t:.2f} | {len(dp)} | {len(dx)} | {ratio} | {n0p - len(dp)} / {n0x - len(dx)} | {1e3 * mass(dp):.2f} | {1e3 * mass(dx):.2f} | {means} | {ks} |"
        )
    if not common:
        sys.exit("no common frame times")


if __name__ == "__main__":
    main()
