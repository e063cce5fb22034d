#!/usr/bin/python3
"""Measures the hard suite's runs against the re-acquisition bars and draws them.

For each run (a `posestream track` output directory) of a hard-suite trial, with the
trial's visibility sidecar (`S*/Mocap_Data/<trial>_(Cn).visibility.csv`):
- recovery: for every cut, exit and occluder, the frames from the first frame at
  which the person is fully visible again (visible == 1) to the first frame under
  150 mm MPJPE (bar: at most 30);
- the longest stretch above 150 mm MPJPE while the person is fully visible (bar: 30);
- the state against the truth: the share of frames above 300 mm MPJPE answered LOST
  or REACQUIRING (bar: 90 %), of frames under 100 mm answered TRACKING (bar: 95 %).
Writes a Markdown section (stdout or --doc) and per-frame plots with the loss and the
re-acquisition shaded.

  hard_suite_report.py --dataset DIR --runs DIR --images DIR [--doc FILE]
run directories are named <subject>_<action>_<camera>_<algorithm>_<init>_s<seed>.
"""
import argparse
import csv
import json
import os
import statistics

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

RECOVER_BAR_MM = 150
RECOVER_FRAMES = 30
LOST_ABOVE_MM = 300
GOOD_BELOW_MM = 100


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def sidecar(dataset, subject, action, camera):
    path = os.path.join(dataset, subject, "Mocap_Data", f"{action}_1_({camera}).visibility.csv")
    return {int(r["frame"]): r for r in read_csv(path)}


def events_of(vis):
    """Frames at which a cut, an exit or the occluder ends: the first fully visible frame
    after each such stretch (None when the person never is fully visible again)."""
    frames = sorted(vis)
    out = []
    i = 0
    while i < len(frames):
        f = frames[i]
        ev = vis[f]["event"]
        hidden = float(vis[f]["visible"]) < 1
        if ev == "cut" or (hidden and ev in ("exit", "occluder")):
            kind = ev
            j = i
            while j < len(frames) and (float(vis[frames[j]]["visible"]) < 1 or j == i):
                j += 1
            out.append((kind, f, frames[j] if j < len(frames) else None))
            i = max(j, i + 1)
        else:
            i += 1
    return out


def measure(run_dir, vis):
    rows = read_csv(os.path.join(run_dir, "per_frame.csv"))
    mpjpe = {int(r["frame"]): float(r["mpjpe_mm"]) for r in rows if r["mpjpe_mm"]}
    state = {int(r["frame"]): r["track_state"] for r in rows}
    recoveries = []
    for kind, start, visible_again in events_of(vis):
        if visible_again is None:  # the video ends before the person is back
            recoveries.append((kind, start, "ends hidden"))
            continue
        back = next((f for f in sorted(mpjpe) if f >= visible_again and mpjpe[f] < RECOVER_BAR_MM), None)
        recoveries.append((kind, start, None if back is None else back - visible_again))
    longest = run = 0
    for f in sorted(mpjpe):
        if float(vis.get(f, {"visible": 0})["visible"]) >= 1 and mpjpe[f] > RECOVER_BAR_MM:
            run += 1
            longest = max(longest, run)
        else:
            run = 0
    above = [f for f in mpjpe if mpjpe[f] > LOST_ABOVE_MM]
    below = [f for f in mpjpe if mpjpe[f] < GOOD_BELOW_MM]
    flagged = sum(state[f] != "tracking" for f in above) / len(above) if above else 1.0
    trusted = sum(state[f] == "tracking" for f in below) / len(below) if below else 1.0
    return {
        "mpjpe": statistics.mean(mpjpe.values()),
        "recoveries": recoveries,
        "longest_visible_above": longest,
        "above": len(above), "flagged": flagged,
        "below": len(below), "trusted": trusted,
        "series": (sorted(mpjpe), [mpjpe[f] for f in sorted(mpjpe)]),
        "state": state,
    }


def plot(name, m, vis, path):
    fig, ax = plt.subplots(figsize=(10, 3))
    x, y = m["series"]
    ax.plot(x, y, lw=1, color="black", label="MPJPE (mm)")
    for f, s in m["state"].items():
        if s == "lost":
            ax.axvspan(f - 0.5, f + 0.5, color="tab:red", alpha=0.25, lw=0)
        elif s == "reacquiring":
            ax.axvspan(f - 0.5, f + 0.5, color="tab:orange", alpha=0.25, lw=0)
    vx = sorted(vis)
    ax2 = ax.twinx()
    ax2.plot(vx, [float(vis[f]["visible"]) for f in vx], color="tab:blue", lw=1, alpha=0.6)
    ax2.set_ylim(0, 1.05)
    ax2.set_ylabel("visible", color="tab:blue")
    for f in vx:
        if vis[f]["event"] == "cut":
            ax.axvline(f, color="tab:purple", ls="--", lw=1)
    ax.axhline(RECOVER_BAR_MM, color="grey", ls=":", lw=1)
    ax.set_ylim(0, min(1500, max(400, max(y) * 1.05)))
    ax.set_xlabel("frame")
    ax.set_ylabel("MPJPE (mm)")
    ax.set_title(f"{name}: red = LOST, orange = REACQUIRING, dashed = cut, blue = visible share")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--dataset", required=True)
    p.add_argument("--runs", required=True)
    p.add_argument("--images", required=True)
    p.add_argument("--doc")
    p.add_argument("--plot_seed", default="1", help="tracker seed whose runs are drawn")
    a = p.parse_args()
    os.makedirs(a.images, exist_ok=True)
    lines = ["| run | joint error (mm) | floor (mm) | MPJPE (mm) | recovery after each event (frames to < 150 mm once fully visible) "
             "| longest visible stretch > 150 mm | LOST/REACQ when > 300 mm | TRACKING when < 100 mm |",
             "|---|---|---|---|---|---|---|---|"]
    joint_error = {"ground_truth": [], "auto": []}
    worst_recovery, worst_stretch, flagged, trusted = 0, 0, [], []
    for name in sorted(os.listdir(a.runs)):
        run = os.path.join(a.runs, name)
        if not os.path.isfile(os.path.join(run, "per_frame.csv")):
            continue
        subject, action, camera = name.split("_")[:3]
        vis = sidecar(a.dataset, subject, action, camera)
        m = measure(run, vis)
        with open(os.path.join(run, "metrics.json")) as f:
            metrics = json.load(f)
        je = metrics["joint_error_mm"]["mean"]
        floor = metrics["representation_floor"]["joint_error_mm"]["mean"]
        for init in joint_error:
            if f"_{init}_" in name:
                joint_error[init].append(je)
        rec = []
        for kind, start, frames in m["recoveries"]:
            rec.append(f"{kind}@{start}: {'never' if frames is None else frames}")
            if frames != "ends hidden":
                worst_recovery = max(worst_recovery, 10**6 if frames is None else frames)
        worst_stretch = max(worst_stretch, m["longest_visible_above"])
        flagged.append(m["flagged"])
        trusted.append(m["trusted"])
        lines.append(f"| {name} | {je:.1f} | {floor:.1f} | {m['mpjpe']:.1f} | {', '.join(rec) or '-'} | {m['longest_visible_above']} "
                     f"| {100 * m['flagged']:.0f} % of {m['above']} | {100 * m['trusted']:.0f} % of {m['below']} |")
        if name.endswith(f"_s{a.plot_seed}"):
            plot(name, m, vis, os.path.join(a.images, f"hard_{name}.png"))
    lines.append("")
    lines.append(f"Worst recovery: {worst_recovery if worst_recovery < 10**6 else 'never'} frames (bar 30); "
                 f"longest visible stretch above 150 mm: {worst_stretch} frames (bar 30); "
                 f"frames above 300 mm flagged: worst run {100 * min(flagged):.0f} % (bar 90 %); "
                 f"frames under 100 mm TRACKING: worst run {100 * min(trusted):.0f} % (bar 95 %).")
    if joint_error["ground_truth"] and joint_error["auto"]:
        gt, auto = statistics.mean(joint_error["ground_truth"]), statistics.mean(joint_error["auto"])
        lines.append("")
        lines.append(f"Mean joint error over these runs: ground-truth start {gt:.1f} mm, auto-initialised "
                     f"{auto:.1f} mm ({100 * (auto / gt - 1):+.0f} %; bar: within 10 %).")
    text = "\n".join(lines) + "\n"
    if a.doc:
        with open(a.doc, "w") as f:
            f.write(text)
    print(text)


if __name__ == "__main__":
    main()
