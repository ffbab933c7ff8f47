# SPDX-License-Identifier: BSD-3-Clause
"""Plot the pendulum experiments of ten Dam (1991) from the CSVs written by `dlm paper`.

Invoked as `/usr/bin/python3 comparisons/plots/plot_paper.py DIR`, where DIR holds the
CSV files written by `dlm paper` (a_*.csv, b_*.csv, c_*.csv, d_order.csv, e_*.csv).
The figures a_violations.png, b_trajectory.png, b_violations.png, c_trajectory.png,
d_order.png and e_long_run.png are written into the same DIR, and one line is printed per PNG
written. docs/paper.md maps them to the paper's figures.
Columns are looked up by name from each CSV header, so extra columns are ignored.
The script exits non-zero, naming the file, if an input CSV is missing.
"""

import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from atomic_save import save_figure  # noqa: E402

DPI = 120
METHODS = (("classical", "classical multipliers", "tab:red", "-"),
           ("discrete", "discrete multipliers", "tab:blue", "-"))
VIOLATIONS = (("P0", r"$|P| = |x_0^2 + x_1^2 - 1|$", "position-constraint violation"),
              ("V0", r"$|V| = |2(x_0 y_0 + x_1 y_1)|$", "velocity-constraint violation"))


def read_csv(directory, name, required):
    """Read DIR/name into a dict of float numpy arrays keyed by header column name."""
    path = os.path.join(directory, name)
    if not os.path.isfile(path):
        sys.exit(f"plot_paper.py: missing input file {path}")
    with open(path, newline="") as f:
        rows = [row for row in csv.reader(f) if row]
    if not rows:
        sys.exit(f"plot_paper.py: empty input file {path}")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in required if c not in header]
    if missing:
        sys.exit(f"plot_paper.py: {path} lacks column(s) {', '.join(missing)}")
    data = np.array([[float(v) for v in row] for row in rows[1:]], dtype=float)
    data = data.reshape(-1, len(header))
    return {h: data[:, i] for i, h in enumerate(header)}


def log_safe_abs(values):
    """|values| for a log axis: exact zeros are masked (NaN); also returns how many."""
    a = np.abs(np.asarray(values, dtype=float))
    zeros = int(np.count_nonzero(a == 0))
    return np.where(a > 0, a, np.nan), zeros


def plot_log_abs(ax, t, values, label, **style):
    """Plot |values| against t on a log axis, noting masked exact zeros in the label."""
    a, zeros = log_safe_abs(values)
    if zeros:
        label += f" ({zeros} exact zero{'s' if zeros > 1 else ''} not shown)"
    ax.plot(t, a, label=label, **style)


def read_pair(directory, experiment):
    """Read the classical and discrete run CSVs of one experiment letter."""
    cols = ("t", "x0", "x1", "y0", "y1", "P0", "V0")
    return {m: read_csv(directory, f"{experiment}_{m}.csv", cols) for m, *_ in METHODS}


def save(fig, directory, name):
    path = os.path.join(directory, name)
    save_figure(fig, path, dpi=DPI)
    plt.close(fig)
    print(f"wrote {path}")


def violation_axes(fig_title, figsize=(11, 4.5)):
    """A figure with one log-y panel per violation (|P| left, |V| right)."""
    fig, axes = plt.subplots(1, 2, figsize=figsize, constrained_layout=True)
    fig.suptitle(fig_title)
    for ax, (_, ylabel, meaning) in zip(axes, VIOLATIONS):
        ax.set_yscale("log")
        ax.set_xlabel("time t")
        ax.set_ylabel(ylabel)
        ax.set_title(meaning)
        ax.grid(True, which="major", alpha=0.3)
    return fig, axes


def plot_violations_pair(runs, directory, name, fig_title):
    """|P| and |V| against t, classical vs discrete multipliers."""
    fig, axes = violation_axes(fig_title)
    for ax, (col, _, _) in zip(axes, VIOLATIONS):
        for method, label, color, style in METHODS:
            run = runs[method]
            plot_log_abs(ax, run["t"], run[col], label, ls=style, color=color, lw=1.2)
        ax.legend()
    save(fig, directory, name)


def plot_violations_one(run, label, color, directory, name, fig_title):
    """|P| and |V| against t of one run (one formulation)."""
    fig, axes = violation_axes(fig_title)
    for ax, (col, _, _) in zip(axes, VIOLATIONS):
        plot_log_abs(ax, run["t"], run[col], label, color=color, lw=1.2)
        ax.legend()
    save(fig, directory, name)


def plot_trajectory(runs, directory, name, fig_title):
    """Path in the (x0, x1) plane with the unit circle, and the radius against t."""
    fig, (ax_path, ax_rad) = plt.subplots(1, 2, figsize=(11, 5), constrained_layout=True)
    fig.suptitle(fig_title)
    phi = np.linspace(0.0, 2.0 * np.pi, 400)
    ax_path.plot(np.cos(phi), np.sin(phi), "--", color="black", lw=1.0, zorder=3,
                 label="unit circle")
    ax_rad.axhline(1.0, ls="--", color="black", lw=1.0, zorder=3, label="unit radius")
    for method, label, color, style in METHODS:
        run = runs[method]
        ax_path.plot(run["x0"], run["x1"], style, color=color, label=label, lw=1.2)
        ax_path.plot(run["x0"][0], run["x1"][0], "o", color=color, ms=5)
        ax_rad.plot(run["t"], np.hypot(run["x0"], run["x1"]), style, color=color,
                    label=label, lw=1.2)
    ax_path.set_aspect("equal", adjustable="datalim")
    ax_path.set_xlabel("position $x_0$")
    ax_path.set_ylabel("position $x_1$")
    ax_path.set_title("path in the $(x_0, x_1)$ plane (dots: start)")
    ax_rad.set_xlabel("time t")
    ax_rad.set_ylabel(r"radius $\sqrt{x_0^2 + x_1^2}$")
    ax_rad.set_title("distance from the pivot")
    for ax in (ax_path, ax_rad):
        ax.grid(True, alpha=0.3)
        ax.legend()
    save(fig, directory, name)


def mean_quotients(table, steps, col):
    """Mean of |value(h)| / |value(h/2)| over successive step sizes and their common t."""
    quotients = []
    for coarse, fine in zip(steps[:-1], steps[1:]):
        a, b = table[coarse], table[fine]
        _, ia, ib = np.intersect1d(np.round(a["t"], 9), np.round(b["t"], 9),
                                        return_indices=True)
        qa, qb = np.abs(a[col][ia]), np.abs(b[col][ib])
        ok = qb > 0
        quotients.extend(qa[ok] / qb[ok])
    return float(np.mean(quotients)) if quotients else float("nan")


def plot_order(d, directory, name):
    """|P| and |V| against t for each step size, with the mean successive quotient."""
    steps = sorted(set(d["h"].tolist()), reverse=True)
    table = {}
    for h in steps:
        sel = d["h"] == h
        order = np.argsort(d["t"][sel])
        table[h] = {c: d[c][sel][order] for c in ("t", "P", "V")}
    q = {col: mean_quotients(table, steps, col) for col in ("P", "V")}
    qtext = ", ".join(f"mean |{c}(h)|/|{c}(h/2)| = {v:.3g} (order ≈ {np.log2(v):.2f})"
                      for c, v in q.items())
    fig, axes = violation_axes("Experiment d: order of the constraint violation "
                               "(discrete multipliers)\n" + qtext, figsize=(11, 5))
    colors = plt.cm.viridis(np.linspace(0.0, 0.8, len(steps)))
    for ax, col in zip(axes, ("P", "V")):
        for h, color in zip(steps, colors):
            run = table[h]
            label = f"h = 1/{1.0 / h:.0f}" if abs(1.0 / h - round(1.0 / h)) < 1e-9 else f"h = {h:g}"
            plot_log_abs(ax, run["t"], run[col], label, marker="o", color=color, ms=4)
        ax.legend()
    save(fig, directory, name)


def main(argv):
    if len(argv) != 2:
        sys.exit("usage: /usr/bin/python3 comparisons/plots/plot_paper.py DIR")
    directory = argv[1]
    if not os.path.isdir(directory):
        sys.exit(f"plot_paper.py: {directory} is not a directory")
    # Read every input first, so a missing file is reported before any PNG is written.
    runs = {e: read_pair(directory, e) for e in "abce"}
    order = read_csv(directory, "d_order.csv", ("h", "t", "P", "V"))

    plot_violations_pair(runs["a"], directory, "a_violations.png",
                         "Experiment a: consistent start x=(1,0), y=(0,0), h=1/100 — "
                         "constraint violations")
    plot_trajectory(runs["b"], directory, "b_trajectory.png",
                    "Experiment b: inconsistent start x=(2,0) — classical stays on radius 2, "
                    "discrete returns to the unit circle")
    _, discrete_label, discrete_color, _ = METHODS[1]
    plot_violations_one(runs["b"]["discrete"], discrete_label, discrete_color, directory,
                        "b_violations.png",
                        "Experiment b: inconsistent start x=(2,0), y=(0,0), h=1/100 — "
                        "constraint violations of the discrete multipliers")
    plot_trajectory(runs["c"], directory, "c_trajectory.png",
                    "Experiment c: start x=(1,0.01), y=(1,0.1) — classical drifts, "
                    "discrete follows the circle")
    plot_order(order, directory, "d_order.png")
    plot_violations_pair(runs["e"], directory, "e_long_run.png",
                         "Experiment e: long run to t=240 (about 100 periods) — "
                         "constraint violations")


if __name__ == "__main__":
    main(sys.argv)
