#!/usr/bin/env python3
"""Log-log plot of `dlm bench scaling`: rk4 step time per constraint against the size.

usage: plot_scaling.py RESULTS.csv OUT.png
One line per (backend, formulation); IDA-GGL rows (no per-step timing at fixed h) are left out.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from atomic_save import save_figure  # noqa: E402


def main(path, out):
    series = {}
    problem = ""
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if row["formulation"] == "ida-ggl" or not row["step_seconds_per_constraint"]:
                continue
            problem = row["problem"]
            key = (row["backend"].split("(")[0], row["formulation"])
            series.setdefault(key, []).append(
                (float(row["size"]), float(row["step_seconds_per_constraint"])))
    fig, ax = plt.subplots(figsize=(7, 5))
    for (backend, formulation), points in sorted(series.items()):
        points.sort()
        ax.loglog([p[0] for p in points], [p[1] for p in points],
                  "-" if formulation == "discrete" else "--",
                  marker="o" if formulation == "discrete" else "s",
                  color="black" if backend == "tridiagonal-floor" else None,
                  label=f"{backend}, {formulation}")
    ax.set_xlabel("size (links)")
    ax.set_ylabel("seconds per rk4 step per constraint")
    ax.set_title(f"dlm bench scaling: {problem}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, out, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
