#!/usr/bin/env python3
"""Plots of `hcsl classify sweep` results (sweep.csv): accuracy vs measurement fraction M/N
(clean test, one line per hidden size, smashed filter dashed) and accuracy vs test SNR (one line
per method and hidden size, at each fraction). Mean over seeds, error bars = min..max.
Usage: /usr/bin/python3 tools/classify_plot.py OUT/sweep.csv [-o OUT/sweep.png]
"""
import argparse
import csv
import math
import os
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("-o", "--output", help="PNG (default: beside the CSV, sweep.png)")
    args = ap.parse_args()
    acc = defaultdict(list)  # (method, hidden, fraction, snr) -> accuracies
    with open(args.csv) as f:
        for r in csv.DictReader(f):
            snr = math.inf if r["snr_db"] == "inf" else float(r["snr_db"])
            acc[(r["method"], int(r["hidden"]), float(r["fraction"]), snr)].append(100 * float(r["accuracy"]))
    curves = sorted({(m, h) for m, h, _, _ in acc})
    fractions = sorted({f for _, _, f, _ in acc})
    snrs = sorted({s for _, _, _, s in acc})
    noisy = [s for s in snrs if math.isfinite(s)]
    ncols = 1 + (1 if noisy else 0)
    fig, axes = plt.subplots(1, ncols, figsize=(6 * ncols, 4.2), squeeze=False)
    ax = axes[0][0]
    for m, h in curves:
        xs = [f for f in fractions if (m, h, f, math.inf) in acc]
        vals = [acc[(m, h, f, math.inf)] for f in xs]
        mean = [sum(v) / len(v) for v in vals]
        err = [[mu - min(v) for mu, v in zip(mean, vals)], [max(v) - mu for mu, v in zip(mean, vals)]]
        label = "smashed filter" if m == "smashed_filter" else f"network, {h} hidden"
        ax.errorbar(xs, mean, yerr=err, marker="o", capsize=3, ls="--" if m == "smashed_filter" else "-",
                    label=label)
    ax.set_xscale("log")
    ax.set_xticks(fractions)
    ax.set_xticklabels([f"{f:g}" for f in fractions])
    ax.minorticks_off()
    ax.set_xlabel("measurement fraction M/N")
    ax.set_ylabel("test accuracy (%)")
    ax.set_title("clean test data")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if noisy:
        ax = axes[0][1]
        xs_label = noisy + [max(noisy) + 10]
        colours = {c: f"C{i}" for i, c in enumerate(curves)}
        markers = "osd^v<>p*h"
        for fi, f in enumerate(fractions):
            for m, h in curves:
                vals = [acc.get((m, h, f, s)) for s in noisy + [math.inf]]
                if any(v is None for v in vals):
                    continue
                label = ("smashed filter" if m == "smashed_filter" else f"net {h}") + f", M/N {f:g}"
                ax.plot(xs_label, [sum(v) / len(v) for v in vals], marker=markers[fi % len(markers)],
                        color=colours[(m, h)], ls="--" if m == "smashed_filter" else "-", label=label)
        ax.set_xticks(xs_label)
        ax.set_xticklabels([f"{s:g}" for s in noisy] + ["clean"])
        ax.set_xlabel("test SNR (dB), trained on clean data")
        ax.set_ylabel("test accuracy (%)")
        ax.set_title("noisy test data")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    out = args.output or os.path.join(os.path.dirname(os.path.abspath(args.csv)), "sweep.png")
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=120)
    os.replace(tmp, out)
    print(out)


if __name__ == "__main__":
    main()
