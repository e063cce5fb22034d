#!/usr/bin/env python3
"""Heading and joint error per frame of two sets of `posestream track` runs.

  scripts/heading_picture.py --before 'DIR/g0_*_S1_s*' --after 'DIR/g0.5_*_S1_s*' \
      [--before ... --after ... (a second column)] --titles "varied walk" --out FILE.png

Each run directory holds the per_frame.csv that `track` writes. The picture shows every
run faintly and the median over runs boldly, before in red and after in blue; one
column per --before/--after pair.
"""
import argparse
import csv
import glob
import statistics

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def series(pattern):
    runs = sorted(glob.glob(pattern + "/per_frame.csv"))
    if not runs:
        raise SystemExit(f"heading_picture: no runs match {pattern}")
    return [[(float(r["rot_z_deg"]), float(r["joint_error_mm"])) for r in csv.DictReader(open(p))]
            for p in runs]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--before", action="append", required=True)
    ap.add_argument("--after", action="append", required=True)
    ap.add_argument("--titles", nargs="+", required=True)
    ap.add_argument("--labels", nargs=2, default=["before", "after"])
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    if not len(a.before) == len(a.after) == len(a.titles):
        raise SystemExit("heading_picture: give as many --before, --after and titles")
    cols = len(a.before)
    fig, axes = plt.subplots(2, cols, figsize=(5.5 * cols, 6.5), sharex="col", squeeze=False)
    for col in range(cols):
        for pattern, colour, label in [(a.before[col], "tab:red", a.labels[0]),
                                       (a.after[col], "tab:blue", a.labels[1])]:
            runs = series(pattern)
            n = min(len(s) for s in runs)
            for row in range(2):
                for s in runs:
                    axes[row][col].plot([x[row] for x in s[:n]], color=colour, alpha=0.08, lw=0.8)
                median = [statistics.median(s[i][row] for s in runs) for i in range(n)]
                axes[row][col].plot(median, color=colour, lw=2,
                                    label=f"{label}: median of {len(runs)} runs")
        axes[0][col].set_title(a.titles[col])
        axes[0][col].set_ylabel("heading error (deg)")
        axes[1][col].set_ylabel("joint error (mm)")
        axes[1][col].set_xlabel("frame")
    axes[0][0].legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(a.out, dpi=90)


if __name__ == "__main__":
    main()
