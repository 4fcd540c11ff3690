"""Plots of an `hcsl study` output directory (run by hcsl itself, or by hand:
/usr/bin/python3 tools/plot_study.py OUT). Reads manifest.json, results.csv and pareto.csv;
writes figure_vs_<key>.png (the ranking figure of merit against each changed key: every seed
as a dot, the mean over seeds as a line) and pareto.png (the ranking figure against the
simulated acquisition time, every point, the Pareto front joined)."""
import csv
import json
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def number(text):
    try:
        return float(text)
    except ValueError:
        return None


def main(out):
    with open(f"{out}/manifest.json") as f:
        manifest = json.load(f)
    with open(f"{out}/results.csv") as f:
        rows = list(csv.DictReader(f))
    rank_by = manifest["rank_by"]
    if not rows or rank_by not in rows[0]:
        return
    for key in manifest["keys"]:
        values = [r[key] for r in rows if r[key] != ""]
        numeric = all(number(v) is not None for v in values)
        levels = sorted(set(values), key=float) if numeric else sorted(set(values))
        x_of = (lambda v: float(v)) if numeric else (lambda v: levels.index(v))
        fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
        xs = [x_of(r[key]) for r in rows if r[key] != "" and r[rank_by] != ""]
        ys = [float(r[rank_by]) for r in rows if r[key] != "" and r[rank_by] != ""]
        ax.scatter(xs, ys, s=10, alpha=0.5, label="every point and seed")
        means = []
        for lv in levels:
            sel = [float(r[rank_by]) for r in rows if r[key] == lv and r[rank_by] != ""]
            if sel:
                means.append((x_of(lv), sum(sel) / len(sel)))
        if means:
            ax.plot([m[0] for m in means], [m[1] for m in means], "o-", color="C1",
                    label="mean over points and seeds")
        if not numeric:
            ax.set_xticks(range(len(levels)))
            ax.set_xticklabels(levels, rotation=30, ha="right", fontsize=7)
        ax.set_xlabel(key)
        ax.set_ylabel(rank_by)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        safe = re.sub(r"[^A-Za-z0-9_.-]", "_", key)
        fig.savefig(f"{out}/figure_vs_{safe}.png")
        plt.close(fig)
    if "acquisition_s" not in rows[0]:
        return
    with open(f"{out}/pareto.csv") as f:
        front = list(csv.DictReader(f))
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    ax.scatter([float(r["acquisition_s"]) for r in rows if r[rank_by] != ""],
               [float(r[rank_by]) for r in rows if r[rank_by] != ""], s=10, alpha=0.5,
               label="every point and seed")
    if front:
        ax.plot([float(r["acquisition_s"]) for r in front], [float(r[rank_by]) for r in front],
                "o-", color="C3", label="Pareto front (means over seeds)")
    ax.set_xlabel("simulated acquisition time, exposure x patterns (s)")
    ax.set_ylabel(rank_by)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(f"{out}/pareto.png")
    plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1])
