"""Plot of an `hcsl tradeoff` output directory (run by hcsl itself, or by hand:
/usr/bin/python3 tools/plot_tradeoff.py OUT). Reads tradeoff.csv, writes tradeoff.png: frame
error against wall time, log-log, one marker per setting (colour = knob), the Pareto front
drawn as a line. Errors of 0 (each knob's finest value) are drawn at 1e-9. The finest values
that share the reference run (every knob at its finest: the same wall time) are one star,
labelled once; a knob whose finest value is its own run (the Monte Carlo reference) keeps its
marker."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FLOOR = 1e-9


def main(out):
    with open(f"{out}/tradeoff.csv") as f:
        rows = list(csv.DictReader(f))
    knobs = sorted({r["knob"] for r in rows})
    cmap = plt.get_cmap("tab10")
    fig, ax = plt.subplots(figsize=(8, 5.5))
    # The rows of the shared reference run: finest, error 0, the most common wall time.
    finest = [r for r in rows if r["finest"] == "1" and float(r["frame_error"]) == 0.0]
    times = [r["seconds"] for r in finest]
    reference_time = max(set(times), key=times.count) if times else None
    shared = [r for r in finest if r["seconds"] == reference_time and times.count(reference_time) > 1]
    for i, knob in enumerate(knobs):
        pts = [r for r in rows if r["knob"] == knob and r not in shared]
        if not pts:
            continue
        xs = [float(r["seconds"]) for r in pts]
        ys = [max(float(r["frame_error"]), FLOOR) for r in pts]
        ax.scatter(xs, ys, color=cmap(i % 10), label=knob, s=36, zorder=3)
        for r, x, y in zip(pts, xs, ys):
            ax.annotate(r["value"], (x, y), textcoords="offset points", xytext=(4, 3), fontsize=7)
    if shared:
        x = float(reference_time)
        ax.scatter([x], [FLOOR], marker="*", color="black", s=120, zorder=4,
                   label="reference (every knob at its finest)")
        # Below the star: the finest values drawn at the floor sit beside it.
        ax.annotate("reference", (x, FLOOR), textcoords="offset points", xytext=(0, -13),
                    ha="center", fontsize=7)
    front = sorted((float(r["seconds"]), max(float(r["frame_error"]), FLOOR))
                   for r in rows if r["pareto"] == "1")
    if front:
        ax.plot([p[0] for p in front], [p[1] for p in front], "k--", lw=1, label="Pareto front",
                zorder=2)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(bottom=FLOOR / 10)
    ax.set_xlabel("simulation wall time (s)")
    ax.set_ylabel("relative L2 error of the frames vs the knob's finest value")
    ax.set_title(f"hcsl tradeoff: {rows[0]['scene'] if rows else ''}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(f"{out}/tradeoff.png", dpi=110)


if __name__ == "__main__":
    main(sys.argv[1])
