#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Log-log plot of `dlm bench scaling`: rk4 step time per constraint against the size.

usage: plot_scaling.py RESULTS.csv [MORE.csv ...] OUT.png
One panel per problem found in the CSV files (chain, chain3d, net, in that order), x = number of
constraints; one line per (backend, formulation). IDA-GGL rows (no per-step timing at fixed h)
are left out. A problem that appears in several files is taken from the last one.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from atomic_save import save_figure  # noqa: E402

ORDER = ["chain", "chain3d", "net"]
SIZE_NAME = {"chain": "N links", "chain3d": "N links", "net": "K x K net"}


def read(paths):
    """{problem: {(backend, formulation): [(constraints, seconds), ...]}}"""
    problems = {}
    for path in paths:
        in_file = {}
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                if row["formulation"] == "ida-ggl" or not row["step_seconds_per_constraint"]:
                    continue
                key = (row["backend"].split("(")[0], row["formulation"])
                in_file.setdefault(row["problem"], {}).setdefault(key, []).append(
                    (float(row["constraints"]), float(row["step_seconds_per_constraint"])))
        problems.update(in_file)
    return problems


def main(paths, out):
    problems = read(paths)
    names = [p for p in ORDER if p in problems] + sorted(set(problems) - set(ORDER))
    if not names:
        sys.exit("plot_scaling.py: no timed rows in " + ", ".join(paths))
    fig, axes = plt.subplots(1, len(names), figsize=(6.5 * len(names), 5), squeeze=False)
    for ax, name in zip(axes[0], names):
        for (backend, formulation), points in sorted(problems[name].items()):
            points.sort()
            ax.loglog([p[0] for p in points], [p[1] for p in points],
                      "-" if formulation == "discrete" else "--",
                      marker="o" if formulation == "discrete" else "s",
                      color="black" if backend == "tridiagonal-floor" else None,
                      label=f"{backend}, {formulation}")
        ax.set_xlabel(f"constraints ({SIZE_NAME.get(name, 'size')})")
        ax.set_ylabel("seconds per rk4 step per constraint")
        ax.set_title(f"dlm bench scaling: {name}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, out, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1:-1], sys.argv[-1])
