#!/usr/bin/env python3
"""Draws docs/images/e2e_throughput.png from the end-to-end table of
docs/PERFORMANCE.md (the current build against the previous session's binary,
one sitting; its last column holds the previous binary's figures)."""
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

doc = sys.argv[1] if len(sys.argv) > 1 else "docs/PERFORMANCE.md"
out = sys.argv[2] if len(sys.argv) > 2 else "docs/images/e2e_throughput.png"
text = open(doc).read()
section = text[text.index("## End to end"):text.index("## Memory")]
rows = {}
for line in section.splitlines():
    m = re.match(r"\| (\d+) \| (max|60) \| \d+ \| \d+ \| ([\d.]+) \| [\d.]+ / ([\d.]+) / [\d.]+ \| \d+ \| ([\d.]+), ([\d.]+) \|", line)
    if m:
        n, rate = int(m.group(1)), m.group(2)
        rows[(n, rate)] = tuple(float(m.group(k)) for k in (3, 4, 5, 6))
sessions = [1, 2, 4, 8]
fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
for ax, rate, k_new, k_old, label in (
        (axes[0], "max", 0, 2, "total frames/s, every session at max rate"),
        (axes[1], "60", 1, 3, "p99 latency (ms), every session at 60 frames/s")):
    x = range(len(sessions))
    ax.bar([i - 0.2 for i in x], [rows[(n, rate)][k_old] for n in sessions], 0.4,
           label="previous session's binary", color="#bbbbbb")
    ax.bar([i + 0.2 for i in x], [rows[(n, rate)][k_new] for n in sessions], 0.4,
           label="current build", color="#3572b0")
    ax.set_xticks(list(x), [f"{n} session{'s' if n > 1 else ''}" for n in sessions])
    ax.set_title(label, fontsize=10)
    ax.grid(axis="y", alpha=0.3)
axes[0].axhline(200, color="#c0392b", lw=1, ls="--", label="target for one session")
axes[1].axhline(25, color="#c0392b", lw=1, ls="--", label="target at 4 sessions")
axes[1].set_yscale("log")
axes[1].set_yticks([10, 25, 50, 100, 200], ["10", "25", "50", "100", "200"])
for ax in axes:
    ax.legend(fontsize=8)
fig.suptitle("posestream-server and load on one 2-core machine (bench/e2e_bench.sh, one sitting)",
             fontsize=10)
fig.tight_layout()
fig.savefig(out, dpi=110)
print("wrote", out)
