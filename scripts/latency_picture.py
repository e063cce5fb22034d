#!/usr/bin/env python3
"""Latency of every answer against the time its frame was sent, from files
written by `posestream load --latency_csv`: one panel per group of files, so
that two builds' runs can be put side by side.
  latency_picture.py OUT.png "LABEL=a.csv,b.csv" ["LABEL=c.csv,d.csv" ...]"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

out, groups = sys.argv[1], sys.argv[2:]
fig, axes = plt.subplots(1, len(groups), figsize=(5.5 * len(groups), 3.8),
                         sharey=True, squeeze=False)
for ax, group in zip(axes[0], groups):
    label, files = group.split("=", 1)
    latencies = []
    for n, path in enumerate(files.split(",")):
        rows = list(csv.DictReader(open(path)))
        x = [float(r["sent_s"]) for r in rows]
        y = [float(r["latency_ms"]) for r in rows]
        latencies += y
        ax.scatter(x, y, s=3, alpha=0.5, label=f"run {n + 1}")
    latencies.sort()
    p99 = latencies[int(0.99 * (len(latencies) - 1))]
    ax.axhline(25, color="red", lw=1, ls="--", label="25 ms target")
    ax.set_title(f"{label}: p99 {p99:.1f} ms, max {latencies[-1]:.1f} ms "
                 f"({len(latencies)} answers)", fontsize=9)
    ax.set_xlabel("frame sent at (s from the start of the load)")
    ax.grid(alpha=0.3)
axes[0][0].set_ylabel("latency (ms)")
axes[0][-1].legend(fontsize=7, markerscale=3)
fig.tight_layout()
fig.savefig(out, dpi=110)
