#!/usr/bin/env python3
"""Plots the CSV of lvst_bench_speed_error: fit seconds against whole-image PSNR, one row of
panels per preset (interpolated and 76-80 degree views), storage (stored values per window
texel) as point labels, the baselines (kNN over the raw BTF, PCA at the default fit's storage,
one layer) on the same axes. Needs matplotlib (Debian: python3-matplotlib).

    python3 bench/plot_speed_error.py speed_error.csv speed_error.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {
    "lvst": dict(marker="o", color="tab:blue", label="LVST fits"),
    "knn": dict(marker="s", color="tab:red", label="kNN over the raw BTF"),
    "pca": dict(marker="^", color="tab:green", label="PCA (default fit's storage)"),
    "one_layer": dict(marker="D", color="tab:gray", label="one layer"),
}
SETS = ("interpolated", "grazing")
TITLES = {"interpolated": "held-out interpolated directions", "grazing": "76-80 degree views"}


def main(csv_path, png_path):
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    presets = list(dict.fromkeys(r["preset"] for r in rows))
    fig, axes = plt.subplots(len(presets), 2, figsize=(12, 3.6 * len(presets)), squeeze=False)
    for i, preset in enumerate(presets):
        for j, set_name in enumerate(SETS):
            ax = axes[i][j]
            mine = [r for r in rows if r["preset"] == preset and r["set"] == set_name]
            seen = set()
            for r in mine:
                kind = r["kind"]
                style = dict(STYLE.get(kind, STYLE["lvst"]))
                label = style.pop("label")
                # kNN builds in milliseconds: clip to the axis' floor so it stays visible.
                x = max(float(r["fit_seconds"]), 0.05)
                y = float(r["psnr_srgb"])
                ax.scatter([x], [y], label=label if kind not in seen else None, zorder=3, **style)
                seen.add(kind)
                text = "%s, %.0f/texel" % (r["model"], float(r["floats_per_texel"]))
                ax.annotate(text, (x, y), textcoords="offset points", xytext=(4, 3), fontsize=6.5)
            ax.set_xscale("log")
            ax.set_xlabel("fit (build) seconds, 2 threads")
            ax.set_ylabel("whole-image PSNR, 8-bit sRGB (dB)")
            ax.set_title("%s: %s" % (preset, TITLES[set_name]), fontsize=10)
            ax.grid(True, which="both", alpha=0.3)
            if i == 0 and j == 0:
                ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(png_path, dpi=80)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: plot_speed_error.py SPEED_ERROR.csv OUT.png")
    main(sys.argv[1], sys.argv[2])
