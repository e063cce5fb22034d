#!/usr/bin/env python3
"""p99 latency and the scored session's joint error against the number of 60 frames/s
sessions, with and without the frame budget, from bench/budget_bench.sh's table.
  budget_picture.py OUT.png bench_budget.csv [TITLE]"""
import collections
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

out, table = sys.argv[1], sys.argv[2]
title = sys.argv[3] if len(sys.argv) > 3 else ""
runs = collections.defaultdict(list)
for r in csv.DictReader(open(table)):
    runs[r["budget_ms"]].append(r)
fig, (lat, acc) = plt.subplots(1, 2, figsize=(11, 3.8))
for budget, rows in sorted(runs.items(), key=lambda kv: float(kv[0])):
    label = "no budget" if float(budget) == 0 else f"--frame_budget_ms {budget}"
    n = [int(r["sessions"]) for r in rows]
    lat.plot(n, [float(r["p99_ms"]) for r in rows], marker="o", label=label)
    acc.plot(n, [float(r["joint_error_mm"]) if r["joint_error_mm"] else float("nan") for r in rows],
             marker="o", label=label)
    for r in rows:
        if int(r["failed"]) > 0:
            lat.annotate(f"{r['failed']} failed", (int(r["sessions"]), float(r["p99_ms"])), fontsize=7)
lat.axhline(25, color="red", lw=1, ls="--", label="25 ms (8 x 60 bar)")
lat.axhline(30, color="orange", lw=1, ls=":", label="30 ms (12 x 60 bar, with budget)")
lat.set_yscale("log")
lat.set_xlabel("sessions at 60 frames/s")
lat.set_ylabel("p99 latency (ms, every answer)")
lat.legend(fontsize=7)
acc.set_xlabel("sessions at 60 frames/s")
acc.set_ylabel("joint error of the scored session (mm)")
acc.legend(fontsize=7)
fig.suptitle(title, fontsize=9)
fig.tight_layout()
fig.savefig(out, dpi=100)
print(f"wrote {out}")
