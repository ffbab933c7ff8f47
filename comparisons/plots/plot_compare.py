# SPDX-License-Identifier: BSD-3-Clause
"""Plot the work-precision comparison written by `dlm compare`.

Invoked as `/usr/bin/python3 comparisons/plots/plot_compare.py DIR/compare_PROBLEM.csv DIR`.
Writes DIR/PROBLEM_work_precision.png (the positions' error, max over the output grid, against
the median wall time, log-log, one line per solver/formulation/method) and DIR/PROBLEM_drift.png
(largest position and velocity violation over the run against the wall time), and prints one
line per file written. The speed ratios at matched error are computed by `dlm compare` itself
(DIR/compare_PROBLEM_ratios.csv). Columns are looked up by name; extra columns are ignored.
"""

import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from atomic_save import save_figure  # noqa: E402

DPI = 120
MARKERS = "os^vD<>phX*P"


def read_rows(path):
    if not os.path.isfile(path):
        sys.exit(f"plot_compare.py: missing input file {path}")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    need = ("problem", "solver", "formulation", "method", "knob", "knob_value",
            "error_positions", "max_abs_P", "max_abs_V", "wall_seconds", "status")
    if rows:
        missing = [c for c in need if c not in rows[0]]
        if missing:
            sys.exit(f"plot_compare.py: {path} lacks column(s) {', '.join(missing)}")
    return rows


def fnum(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return math.nan
    return v


def label_of(row):
    method = row["method"].replace("ARKODE_", "").lower()
    if row["solver"] == "dlm":
        mode = "fixed h" if row["knob"] == "h" else "adaptive"
        if row["method"] == "cvode-adams":
            mode = "rtol"
        return f"dlm {row['formulation']} {method} ({mode})"
    if row["solver"] == "cvode-projection":
        return f"cvode-projection {row['method']} ({row['knob']})"
    if row["solver"] == "erk-projection":
        return f"erk-projection {method} ({row['knob']})"
    return f"{row['solver']} ({row['knob']})"


def groups(rows):
    out = {}
    for r in rows:
        out.setdefault(label_of(r), []).append(r)
    return out


def style_of(label, index):
    cmap = plt.get_cmap("tab20")
    if label.startswith("dlm discrete"):
        ls = "-"
    elif label.startswith("dlm"):
        ls = ":"
    else:
        ls = "--"
    return dict(color=cmap(index % 20), marker=MARKERS[index % len(MARKERS)], linestyle=ls,
                markersize=4, linewidth=1.2)


def ok_points(rs, ykey, xkey="wall_seconds"):
    pts = []
    for r in rs:
        if r["status"] != "ok":
            continue
        x, y = fnum(r.get(xkey)), fnum(r[ykey])
        if x > 0 and y > 0 and math.isfinite(x) and math.isfinite(y):
            pts.append((x, y))
    return pts


def work_precision(rows, problem, directory):
    fig, ax = plt.subplots(figsize=(10, 6.5))
    for i, (label, rs) in enumerate(sorted(groups(rows).items())):
        pts = ok_points(rs, "error_positions")
        if not pts:
            continue
        ax.plot([p[0] for p in pts], [p[1] for p in pts], label=label, **style_of(label, i))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time [s] (median of repeats)")
    ax.set_ylabel("max error in positions over the output grid (relative max norm)")
    ax.set_title(f"{problem}: work-precision (solid: dlm discrete; dotted: classical/Baumgarte; "
                 "dashed: baselines)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    path = os.path.join(directory, f"{problem}_work_precision.png")
    save_figure(fig, path, dpi=DPI)
    plt.close(fig)
    print(f"wrote {path}")


def drift(rows, problem, directory):
    fig, axes = plt.subplots(1, 2, figsize=(13, 6), sharex=True)
    gs = sorted(groups(rows).items())
    for ax, key, name in ((axes[0], "max_abs_P", r"max $\|P\|_\infty$ over the run"),
                          (axes[1], "max_abs_V", r"max $\|V\|_\infty$ over the run")):
        for i, (label, rs) in enumerate(gs):
            pts = ok_points(rs, key)
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], label=label,
                        **style_of(label, i))
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel(name)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_title(f"{problem}: position-constraint violation", fontsize=10)
    axes[1].set_title(f"{problem}: velocity-constraint violation", fontsize=10)
    axes[1].legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    path = os.path.join(directory, f"{problem}_drift.png")
    save_figure(fig, path, dpi=DPI)
    plt.close(fig)
    print(f"wrote {path}")


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: plot_compare.py DIR/compare_PROBLEM.csv DIR")
    rows = read_rows(sys.argv[1])
    if not rows:
        sys.exit(f"plot_compare.py: {sys.argv[1]} has no runs")
    problem = rows[0]["problem"]
    directory = sys.argv[2]
    work_precision(rows, problem, directory)
    drift(rows, problem, directory)


if __name__ == "__main__":
    main()
