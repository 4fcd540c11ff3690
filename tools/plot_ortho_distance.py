#!/usr/bin/env python3
"""Plots the orthographic-assumption study (docs/results.md): relative L2 error of the
perspective two-plane capture reconstructed with the aligned (orthographic) operator and with the
light-transport operator, against the camera distance.

Input CSV columns: distance_mm,light_transport_error,orthographic_error
(one row per bench/recon_perspective_bench --distance D run).
Usage: tools/plot_ortho_distance.py STUDY.csv OUT.png
Needs Debian's python3-matplotlib (run with /usr/bin/python3).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path, out):
    rows = sorted((float(r["distance_mm"]), float(r["light_transport_error"]),
                   float(r["orthographic_error"])) for r in csv.DictReader(open(path)))
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.loglog([r[0] for r in rows], [r[2] for r in rows], "o-",
              label="orthographic (aligned) operator, per-row nonneg L1")
    ax.loglog([r[0] for r in rows], [r[1] for r in rows], "s-",
              label="light-transport operator, whole-volume nonneg L1")
    ax.set_xlabel("camera distance from the volume centre (mm), same field of view")
    ax.set_ylabel("relative L2 error of the density")
    ax.set_title("Perspective two-plane 32^3 capture: the orthographic assumption")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
