#!/usr/bin/env python3
"""One frame of a `posestream track` run seen from above, beside the camera's view.

  scripts/top_view_picture.py --truth TRUTH.csv --poses RUN/poses.csv \
      --calibration C1.cal --overlay FRAME.png --frame F --out FILE.png

The left panel is an overlay PNG of that frame (`posestream overlay`, truth green,
estimate red); the right one draws both skeletons on the floor (world x, y in mm) with
the camera's ray through the truth's pelvis, so that an answer that fits the picture
but stands at the wrong depth or faces the wrong way shows as such.
"""
import argparse
import csv

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg
import matplotlib.pyplot as plt
import numpy as np

# HumanEva-15 bones as (parent, child) column pairs.
BONES = [(0, 1), (1, 2), (2, 3), (3, 4), (1, 5), (5, 6), (6, 7), (0, 8), (8, 9),
         (9, 10), (0, 11), (11, 12), (12, 13), (1, 14)]
LEFT = {2, 3, 4, 8, 9, 10}  # joints of the left side, drawn dashed


def pose(path, frame):
    for row in csv.reader(open(path)):
        if row[0] == str(frame) and row[1] != "":
            return np.array([float(x) for x in row[1:46]]).reshape(15, 3)
    raise SystemExit(f"top_view_picture: no frame {frame} in {path}")


def camera_centre(path):
    # A HumanEva .cal: fx fy cx cy skew, five distortion terms, R (row-major), T.
    v = [float(x) for x in open(path).read().split()]
    rotation, translation = np.array(v[10:19]).reshape(3, 3), np.array(v[19:22])
    return -rotation.T @ translation


def facing(joints):
    # The body's forward axis on the floor: up (pelvis to thorax) x right (hips).
    up = joints[1] - joints[0]
    right = joints[11] - joints[8]
    forward = np.cross(up, right)[:2]
    return forward / np.linalg.norm(forward)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--truth", required=True)
    ap.add_argument("--poses", required=True)
    ap.add_argument("--calibration", required=True)
    ap.add_argument("--overlay", required=True)
    ap.add_argument("--frame", type=int, required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    truth, answer = pose(a.truth, a.frame), pose(a.poses, a.frame)
    camera = camera_centre(a.calibration)[:2]

    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 5.2))
    left.imshow(mpimg.imread(a.overlay))
    left.set_axis_off()
    left.set_title(f"frame {a.frame}: the camera's view (truth green, answer red)")
    ray = truth[0][:2] - camera
    ray /= np.linalg.norm(ray)
    span = np.array([-900, 900])
    right.plot(truth[0][0] + span * ray[0], truth[0][1] + span * ray[1], color="0.6",
               lw=1, label="camera ray through the true pelvis")
    towards = truth[0][:2] - 700 * ray
    right.annotate("to the camera", xy=towards, xytext=truth[0][:2] - 420 * ray,
                   arrowprops=dict(arrowstyle="->", color="0.4"), color="0.3",
                   fontsize=8, ha="left")
    for joints, colour, name in ((truth, "tab:green", "truth"), (answer, "tab:red", "answer")):
        for p, c in BONES:
            style = "--" if c in LEFT else "-"
            right.plot(joints[[p, c], 0], joints[[p, c], 1], style, color=colour, lw=2)
        f = facing(joints)
        right.annotate("", xy=joints[0][:2] + 400 * f, xytext=joints[0][:2],
                       arrowprops=dict(arrowstyle="->", color=colour, lw=2))
        right.plot([], [], color=colour, lw=2, label=f"{name} (arrow: facing; dashed: left)")
    both = np.vstack([truth[:, :2], answer[:, :2]])
    centre, half = both.mean(axis=0), 0.5 * np.ptp(both, axis=0).max() + 400
    right.set_xlim(centre[0] - half, centre[0] + half)
    right.set_ylim(centre[1] - half, centre[1] + half)
    right.set_aspect("equal")
    right.set_xlabel("world x (mm)")
    right.set_ylabel("world y (mm)")
    right.set_title("from above")
    right.legend(loc="lower center", bbox_to_anchor=(0.5, -0.38), fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=90)


if __name__ == "__main__":
    main()
