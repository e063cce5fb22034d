#!/usr/bin/python3
"""Writes docs/RESULTS.md and its plots from the runs of scripts/experiment."""
import argparse
import csv
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

CAMERAS = ["C1", "C2", "C3"]
ALGORITHMS = [("icpf", "ICPF (ours)"), ("condensation", "CONDENSATION"), ("apsopf", "APSOPF")]
JOINTS = ["thorax", "lshoulder", "lelbow", "lwrist", "rshoulder", "relbow", "rwrist", "lhip", "lknee",
          "lankle", "rhip", "rknee", "rankle", "head"]


def load(runs, name):
    with open(os.path.join(runs, name, "metrics.json")) as f:
        return json.load(f)


def per_frame(runs, name, column):
    with open(os.path.join(runs, name, "per_frame.csv")) as f:
        rows = list(csv.DictReader(f))
    return [int(r["frame"]) for r in rows if r[column]], [float(r[column]) for r in rows if r[column]]


def ms(m, key):
    return f"{m[key]['mean']:.1f} ({m[key]['std']:.1f})"


def plot_over_frames(a, column, ylabel, title, filename, bar=None, top=None):
    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    for ax, c in zip(axes, CAMERAS):
        for alg, label in ALGORITHMS:
            x, y = per_frame(a.runs, f"{c}_{alg}", column)
            ax.plot(x, y, label=label, lw=1)
        ax.set_ylabel(f"{c}: {ylabel}")
        if bar is not None:
            ax.axhline(bar, color="grey", ls=":", lw=1)
        if top is not None:
            ax.set_ylim(0, top)
    axes[0].legend(loc="upper right")
    axes[-1].set_xlabel("frame")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(os.path.join(a.images, filename), dpi=90)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--runs", required=True)
    p.add_argument("--seed", required=True)
    p.add_argument("--doc", required=True)
    p.add_argument("--images", required=True)
    a = p.parse_args()
    os.makedirs(a.images, exist_ok=True)
    m = {(c, alg): load(a.runs, f"{c}_{alg}") for c in CAMERAS for alg, _ in ALGORITHMS}
    ablation = {c: load(a.runs, "C1_icpf" if c == "both" else f"C1_icpf_{c}") for c in ["none", "limb", "joint", "both"]}
    auto = load(a.runs, "C1_icpf_auto")
    rerun = open(os.path.join(a.runs, "rerun.txt")).read().strip()
    train_log = open(os.path.join(a.runs, "train.log")).read().strip()

    # Plots: joint and position error over frames, per-joint means.
    plot_over_frames(a, "joint_error_mm", "joint error (mm)",
                     f"Joint error per frame, Walking_1, held-out seed {a.seed}, 500 particles",
                     "results_joint_error.png", bar=45, top=300)
    plot_over_frames(a, "position_error_mm", "position error (mm)",
                     f"Pelvis position error per frame, held-out seed {a.seed}", "results_position_error.png")

    fig, ax = plt.subplots(figsize=(11, 4))
    width = 0.27
    for k, (alg, label) in enumerate(ALGORITHMS):
        means = [sum(m[(c, alg)]["per_joint_error_mm"][j] for c in CAMERAS) / 3 for j in JOINTS]
        ax.bar([i + (k - 1) * width for i in range(len(JOINTS))], means, width, label=label)
    ax.set_xticks(range(len(JOINTS)))
    ax.set_xticklabels(JOINTS, rotation=45, ha="right")
    ax.set_ylabel("mean error over C1-C3 (mm)")
    ax.set_title("Per-joint mean error (pelvis-relative)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(a.images, "results_per_joint.png"), dpi=90)
    plt.close(fig)

    L = []
    L.append("# Results: the paper's experiment on the generated dataset\n")
    L.append(f"Made by `scripts/experiment {a.seed}` (dataset seed {a.seed}; tracker seed 1; 500 particles; "
             "ground-truth initialisation on frame 0; 600 frames of `Walking_1` per camera; model trained on "
             "`Walking_3` with its training videos). Seed 1 is the seed the defaults were tuned on and is not "
             "reported here. Errors are in mm, angles in degrees, mean (standard deviation) over frames.\n")
    L.append("Training: " + train_log.replace("\n", " ") + "\n")
    L.append("## Table 1: joint error (mean over the 14 non-root joints, pelvis-relative)\n")
    L.append("The floor is the error of the best pose the model can express (the truth projected onto its pose "
             "space, with the true root and orientation); the tracker's own share is the rest.\n")
    L.append("| camera | " + " | ".join(l for _, l in ALGORITHMS) + " | representation floor |")
    L.append("|---|---|---|---|---|")
    for c in CAMERAS:
        L.append(f"| {c} | " + " | ".join(ms(m[(c, alg)], "joint_error_mm") for alg, _ in ALGORITHMS)
                 + f" | {m[(c, 'icpf')]['representation_floor']['joint_error_mm']['mean']:.1f} |")
    L.append("\n## Table 2: per-frame maximum joint error\n")
    L.append("| camera | " + " | ".join(l for _, l in ALGORITHMS) + " |")
    L.append("|---|---|---|---|")
    for c in CAMERAS:
        L.append(f"| {c} | " + " | ".join(ms(m[(c, alg)], "max_joint_error_mm") for alg, _ in ALGORITHMS) + " |")
    L.append("\n## Position, rotation, cost\n")
    L.append("| camera | algorithm | position | rot x | rot y | rot z | MPJPE | longest run > 150 mm | "
             "evaluated/frame | pruned/frame | frames/s |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for c in CAMERAS:
        for alg, label in ALGORITHMS:
            r = m[(c, alg)]
            rot = r["rotation_error_deg"]
            L.append(f"| {c} | {label} | {ms(r, 'position_error_mm')} | {rot['x']['mean']:.1f} | "
                     f"{rot['y']['mean']:.1f} | {rot['z']['mean']:.1f} | {ms(r, 'mpjpe_mm')} | "
                     f"{r['longest_run_above_150mm']} | {r['particles_evaluated_per_frame']:.0f} | "
                     f"{r['particles_pruned_per_frame']:.0f} | {r['frames_per_second']:.1f} |")
    L.append("\n## The criteria never reject the truth\n")
    L.append("Share of frames in which the ground-truth pose passes criterion I, II and both:\n")
    L.append("| video | limb (I) | joint (II) | both |")
    L.append("|---|---|---|---|")
    for c in CAMERAS:
        t = m[(c, "icpf")]["truth_passes"]
        L.append(f"| Walking_1 ({c}) | {100 * t['limb']:.1f} % | {100 * t['joint']:.1f} % | {100 * t['both']:.1f} % |")
    L.append("\n## Constraint ablation on C1 (ICPF)\n")
    L.append("| constraints | joint error | max joint error | position | heading (rot z) | pruned/frame |")
    L.append("|---|---|---|---|---|---|")
    for c in ["none", "limb", "joint", "both"]:
        r = ablation[c]
        L.append(f"| {c} | {ms(r, 'joint_error_mm')} | {ms(r, 'max_joint_error_mm')} | {ms(r, 'position_error_mm')} | "
                 f"{r['rotation_error_deg']['z']['mean']:.1f} | {r['particles_pruned_per_frame']:.0f} |")
    # Tracker seeds 1-3 for ICPF and CONDENSATION (seed 1 is the main run above).
    seeds = {(c, alg, k): (m[(c, alg)] if k == 1 else load(a.runs, f"{c}_{alg}_s{k}"))
             for c in CAMERAS for alg in ("icpf", "condensation") for k in (1, 2, 3)}
    mean = lambda c, alg, key: sum(seeds[(c, alg, k)][key]["mean"] for k in (1, 2, 3)) / 3
    L.append("\n## Across tracker seeds 1-3 (ICPF and CONDENSATION)\n")
    L.append("A single run is noisy: whether a CONDENSATION cloud drifts away in depth varies from run to run. "
             "Joint error / max joint error / position error, mm:\n")
    L.append("| camera | seed | ICPF | CONDENSATION | position lower by |")
    L.append("|---|---|---|---|---|")
    for c in CAMERAS:
        for k in (1, 2, 3):
            i, d = seeds[(c, "icpf", k)], seeds[(c, "condensation", k)]
            cell = lambda r: (f"{r['joint_error_mm']['mean']:.1f} / {r['max_joint_error_mm']['mean']:.1f} / "
                              f"{r['position_error_mm']['mean']:.1f}")
            gain = 1 - i["position_error_mm"]["mean"] / d["position_error_mm"]["mean"]
            L.append(f"| {c} | {k} | {cell(i)} | {cell(d)} | {100 * gain:.0f} % |")
        L.append(f"| {c} | mean | {mean(c, 'icpf', 'joint_error_mm'):.1f} / {mean(c, 'icpf', 'max_joint_error_mm'):.1f} / "
                 f"{mean(c, 'icpf', 'position_error_mm'):.1f} | {mean(c, 'condensation', 'joint_error_mm'):.1f} / "
                 f"{mean(c, 'condensation', 'max_joint_error_mm'):.1f} / {mean(c, 'condensation', 'position_error_mm'):.1f} | "
                 f"{100 * (1 - mean(c, 'icpf', 'position_error_mm') / mean(c, 'condensation', 'position_error_mm')):.0f} % |")
    L.append("\n## Against the bars (means over tracker seeds 1-3; the worst single ICPF run in brackets)\n")
    L.append("| camera | ICPF joint <= 45 | ICPF max <= 130 | position >= 30 % below CONDENSATION | "
             "joint not above CONDENSATION | no run > 30 frames above 150 mm |")
    L.append("|---|---|---|---|---|---|")
    yes = lambda b: "yes" if b else "**no**"
    for c in CAMERAS:
        runs_i = [seeds[(c, "icpf", k)] for k in (1, 2, 3)]
        j, mx = mean(c, "icpf", "joint_error_mm"), mean(c, "icpf", "max_joint_error_mm")
        worst_j = max(r["joint_error_mm"]["mean"] for r in runs_i)
        worst_mx = max(r["max_joint_error_mm"]["mean"] for r in runs_i)
        gain = 1 - mean(c, "icpf", "position_error_mm") / mean(c, "condensation", "position_error_mm")
        worst_gain = min(1 - seeds[(c, "icpf", k)]["position_error_mm"]["mean"] /
                         seeds[(c, "condensation", k)]["position_error_mm"]["mean"] for k in (1, 2, 3))
        jgain = 1 - j / mean(c, "condensation", "joint_error_mm")
        longest = max(r["longest_run_above_150mm"] for r in runs_i)
        L.append(f"| {c} | {yes(j <= 45)} ({j:.1f}; {worst_j:.1f}) | {yes(mx <= 130)} ({mx:.1f}; {worst_mx:.1f}) | "
                 f"{yes(gain >= 0.3)} ({100 * gain:.0f} % lower; {100 * worst_gain:.0f} %) | "
                 f"{yes(jgain >= 0)} ({100 * jgain:.0f} % lower) | {yes(longest <= 30)} ({longest}) |")
    L.append("\nThe paper reports 33-52 % lower joint error than CONDENSATION; the joint-error column above is "
             "the figure to compare.\n")
    L.append("## Auto-initialisation (C1, no pose given)\n")
    L.append(f"Joint error {ms(auto, 'joint_error_mm')}, position {ms(auto, 'position_error_mm')}, "
             f"MPJPE {ms(auto, 'mpjpe_mm')}, longest run above 150 mm: {auto['longest_run_above_150mm']} frames. "
             "(The first frame's MPJPE is in `out/experiment_seed*/C1_icpf_auto/per_frame.csv`, row 0.)\n")
    L.append(f"## Determinism\n\nA second run of C1 ICPF with the same seed gave {rerun} `poses.csv` bytes.\n")
    L.append("## Plots\n")
    L.append("![joint error per frame](images/results_joint_error.png)\n")
    L.append("![position error per frame](images/results_position_error.png)\n")
    L.append("![per-joint error](images/results_per_joint.png)\n")
    with open(a.doc, "w") as f:
        f.write("\n".join(L) + "\n")


if __name__ == "__main__":
    main()
