#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Plot of `dlm ensemble`: the spread of outcomes over the members.

usage: plot_ensemble.py RESULTS.csv OUT.png
Left: histograms of log10 max |P| and max |V| over the members that succeeded. Right: the final
positions x0, x1 of those members (the first component against the member index when the state
has one component). The title counts the members that failed.
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def log10_or_floor(v):
    return math.log10(v) if v > 0 else -17.0


def main(path, out):
    ok, failed = [], 0
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        has_y = "y0" in reader.fieldnames
        for row in reader:
            if row["status"] == "ok":
                ok.append(row)
            else:
                failed += 1
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5))
    if ok:
        series = [("max |P|", [log10_or_floor(float(r["max_abs_P"])) for r in ok])]
        if has_y:
            series.append(("max |V|", [log10_or_floor(float(r["max_abs_V"])) for r in ok]))
        for label, values in series:
            left.hist(values, bins=30, alpha=0.6, label=label)
        left.legend()
        if "x1" in ok[0]:
            right.scatter([float(r["x0"]) for r in ok], [float(r["x1"]) for r in ok], s=8)
            right.set_xlabel("final x0")
            right.set_ylabel("final x1")
        else:
            right.scatter([int(r["member"]) for r in ok], [float(r["x0"]) for r in ok], s=8)
            right.set_xlabel("member")
            right.set_ylabel("final x0")
        right.set_aspect("equal" if "x1" in ok[0] else "auto", adjustable="datalim")
    left.set_xlabel("log10 of the largest violation over the run")
    left.set_ylabel("members")
    right.set_title("final states")
    fig.suptitle(f"dlm ensemble: {len(ok) + failed} members, {len(ok)} ok, {failed} failed")
    fig.tight_layout()
    fig.savefig(out, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
