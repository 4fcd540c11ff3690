#!/usr/bin/env python3
"""Plots the CSV of bench/recon_noise_study (relative L2 error against SNR, one line per solver).

Usage: tools/plot_noise_study.py NOISE.csv OUT.png
Needs Debian's python3-matplotlib (run with /usr/bin/python3).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path, out):
    rows = list(csv.DictReader(open(path)))
    solvers = []
    for r in rows:
        if r["solver"] not in solvers:
            solvers.append(r["solver"])
    labels = {"ls": "least squares", "nnls": "NNLS", "l1": "non-negative L1 (eq. 11)",
              "tv3d": "3-D TV", "tv": "TV per row"}
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for s in solvers:
        pts = sorted((float(r["snr_db"]), float(r["relative_l2"])) for r in rows if r["solver"] == s)
        ax.semilogy([p[0] for p in pts], [p[1] for p in pts], "o-", label=labels.get(s, s))
    ax.set_xlabel("measurement SNR (dB), EMVA 1288 camera")
    ax.set_ylabel("relative L2 error of the volume")
    ax.set_title("Thesis 32^3 target, M = 24: error against SNR")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
