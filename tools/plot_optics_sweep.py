"""Plots of an `hcsl optics sweep` output directory (run by hcsl itself, or by hand:
/usr/bin/python3 tools/plot_optics_sweep.py OUT). Reads designs.csv and curves.csv, writes
dispersion.png (first-order position on the DMD vs wavelength), resolution.png and
throughput.png (vs wavelength), one curve per design, coloured by the first swept parameter."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(out):
    with open(f"{out}/designs.csv") as f:
        designs = list(csv.DictReader(f))
    with open(f"{out}/curves.csv") as f:
        rows = list(csv.DictReader(f))
    fixed = {"design", "goal_fits", "goal_span_mm", "dmd_axis_mm", "band_on_dmd_min_nm",
             "band_on_dmd_max_nm", "nm_per_column_pitch", "nm_per_row_pitch", "slit_limited_nm",
             "blur_limited_max_nm", "resolution_median_nm", "resolution_max_nm", "throughput_min",
             "throughput_mean", "spectral_channels", "stripes", "second_order_min_nm",
             "second_order_max_nm", "second_order_fraction", "power_w", "rank"}
    params = [k for k in designs[0].keys() if k not in fixed]
    first = params[0] if params else None
    levels = sorted({d[first] for d in designs}, key=float) if first else [""]
    cmap = plt.get_cmap("viridis", max(len(levels), 2))
    colour = {lv: cmap(i) for i, lv in enumerate(levels)}
    curves = {}
    for r in rows:
        curves.setdefault(r["design"], []).append(r)
    axis_mm = float(designs[0]["dmd_axis_mm"])
    for column, ylabel, name in (("position_mm", "first-order position on the DMD (mm)", "dispersion"),
                                 ("resolution_nm", "spectral resolution, FWHM (nm)", "resolution"),
                                 ("throughput", "throughput (first order, fill included)", "throughput")):
        fig, ax = plt.subplots(figsize=(8, 5), dpi=110)
        seen = set()
        for d in designs:
            pts = [(float(r["wavelength_nm"]), float(r[column])) for r in curves.get(d["design"], [])
                   if r[column] != ""]
            if not pts:
                continue
            lv = d[first] if first else ""
            label = f"{first} = {lv}" if first and lv not in seen else None
            seen.add(lv)
            ax.plot([p[0] for p in pts], [p[1] for p in pts], color=colour[lv], lw=1, alpha=0.8, label=label)
        if column == "position_mm":
            for y in (-axis_mm / 2, axis_mm / 2):
                ax.axhline(y, color="k", ls="--", lw=0.8)
            ax.set_ylim(-1.5 * axis_mm, 1.5 * axis_mm)
            ax.text(0.01, 0.02, f"dashed: DMD edges (+/- {axis_mm / 2:.2f} mm)", transform=ax.transAxes)
        if column == "resolution_nm":
            ax.set_yscale("log")
        ax.set_xlabel("wavelength (nm)")
        ax.set_ylabel(ylabel)
        ax.set_title(f"{len(designs)} designs")
        ax.grid(alpha=0.3)
        if seen and first:
            ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(f"{out}/{name}.png")
        plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1])
