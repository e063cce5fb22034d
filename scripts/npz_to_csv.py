#!/usr/bin/python3
"""Converts VideoPose3D's data_3d_humaneva15.npz to posestream's ground-truth CSVs.

VideoPose3D stores HumanEva-I ground truth as positions_3d[subject][action]: arrays of
(frames, 15, 3) world positions in metres, in the HumanEva-15 joint order that
posestream uses, with subjects named "Train/S1" or "Validate/S1" and actions such as
"Walking 1 chunk0". Chunks are the valid stretches of one trial, in order.

Frame numbers: row i of the first chunk is video frame FIRST + i, where FIRST is the
first synchronised image frame (HumanEva's .ofs `im_st`, given with --ofs or
--first_frame). Later chunks follow the previous one directly unless --chunk_starts
gives each chunk's first video frame (HumanEva-I's Validate/Train split points).

Example:
  scripts/npz_to_csv.py --npz data_3d_humaneva15.npz --subject S1 --action "Walking 1" \
      --ofs ROOT/S1/Sync_Data/Walking_1_\(C1\).ofs --out "ROOT/S1/Mocap_Data/Walking_1_(C1).csv"
"""
import argparse
import re
import sys

import numpy as np

JOINTS = ["pelvis", "thorax", "lshoulder", "lelbow", "lwrist", "rshoulder", "relbow",
          "rwrist", "lhip", "lknee", "lankle", "rhip", "rknee", "rankle", "head"]


def fail(message):
    print(f"npz_to_csv: {message}", file=sys.stderr)
    sys.exit(2)


def read_first_frame(args):
    if args.ofs:
        try:
            numbers = open(args.ofs).read().split()
            return int(round(float(numbers[0])))
        except (OSError, ValueError, IndexError) as e:
            fail(f"{args.ofs}: cannot read the image start ({e})")
    return args.first_frame


def find_chunks(positions, subject, action):
    keys = [k for k in positions.keys() if k == subject or k.endswith("/" + subject)]
    if not keys:
        fail(f"subject {subject} not in the file (has {sorted(positions.keys())})")
    chunks = []
    pattern = re.compile(re.escape(action) + r"(?: chunk(\d+))?$")
    for key in keys:
        for name, array in positions[key].items():
            m = pattern.match(name)
            if m:
                chunks.append((key, int(m.group(1) or 0), np.asarray(array, dtype=np.float64)))
    if not chunks:
        fail(f"action '{action}' of {subject} not in the file")
    # Train chunks come before Validate chunks of the same trial in HumanEva-I.
    chunks.sort(key=lambda c: (0 if c[0].startswith("Train") else 1, c[1]))
    return chunks


PARENTS = [-1, 0, 1, 2, 3, 1, 5, 6, 0, 8, 9, 0, 11, 12, 1]


def audit(rows, head_above_thorax=50.0, bone_tolerance=0.25, max_step=250.0):
    """The checks of posestream train (core/formats/pose_audit.h): bones against their median,
    the head above the thorax, joints that jump. Returns [(frame, message)]."""
    if not rows:
        return []
    poses = np.array([pose for _, pose in rows])
    frames = [f for f, _ in rows]
    rise = poses[:, 14, 2] - poses[:, 1, 2]
    medians = {}
    for j in range(1, 15):
        lengths = np.linalg.norm(poses[:, j] - poses[:, PARENTS[j]], axis=1)
        if j == 14:
            lengths = lengths[rise >= head_above_thorax]
        medians[j] = np.median(lengths) if len(lengths) else 0.0
    faults, last = [], [None] * 15
    for i, pose in enumerate(poses):
        blamed = set()
        if rise[i] < head_above_thorax:
            blamed.add(14)
            faults.append((frames[i], f"head is {rise[i]:.0f} mm above the thorax"))
        for j in range(1, 15):
            length = np.linalg.norm(pose[j] - pose[PARENTS[j]])
            if j not in blamed and medians[j] > 0 and abs(length - medians[j]) > bone_tolerance * medians[j]:
                blamed.add(j)
                faults.append((frames[i], f"bone {JOINTS[PARENTS[j]]}-{JOINTS[j]} is {length:.0f} mm, "
                                          f"the median {medians[j]:.0f} mm"))
        for j in range(15):
            if j in blamed or last[j] is None:
                continue
            k = last[j]
            step = np.linalg.norm(pose[j] - poses[k][j])
            if step > max_step * (frames[i] - frames[k]):
                blamed.add(j)
                faults.append((frames[i], f"{JOINTS[j]} moved {step:.0f} mm in {frames[i] - frames[k]} frame(s)"))
        for j in range(15):
            if j not in blamed:
                last[j] = i
    return faults


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--npz", required=True)
    parser.add_argument("--subject", required=True, help="S1, S2 or S3")
    parser.add_argument("--action", required=True, help='e.g. "Walking 1"')
    parser.add_argument("--out", required=True, help="the CSV to write")
    parser.add_argument("--ofs", help="HumanEva .ofs file whose first number is the first synchronised image frame")
    parser.add_argument("--first_frame", type=int, default=0, help="first video frame of the first chunk")
    parser.add_argument("--chunk_starts", help="comma-separated first video frame of every chunk")
    args = parser.parse_args()

    try:
        data = np.load(args.npz, allow_pickle=True)
        positions = data["positions_3d"].item()
    except (OSError, KeyError, ValueError) as e:
        fail(f"{args.npz}: not a VideoPose3D 3D-pose file ({e})")
    chunks = find_chunks(positions, args.subject, args.action)
    starts = None
    if args.chunk_starts:
        starts = [int(x) for x in args.chunk_starts.split(",")]
        if len(starts) != len(chunks):
            fail(f"--chunk_starts has {len(starts)} values for {len(chunks)} chunks")
    frame = read_first_frame(args)
    rows = []
    for i, (_, _, array) in enumerate(chunks):
        if array.ndim != 3 or array.shape[1:] != (15, 3):
            fail(f"chunk {i} has shape {array.shape}, expected (frames, 15, 3)")
        millimetres = array * 1000.0 if np.nanmax(np.abs(array)) < 50 else array
        if starts is not None:
            if starts[i] < frame:
                fail(f"chunk {i} would start at frame {starts[i]}, before frame {frame}")
            frame = starts[i]
        for pose in millimetres:
            if np.all(np.isfinite(pose)):
                rows.append((frame, pose))
            frame += 1
    header = "frame," + ",".join(f"{j}_{c}" for j in JOINTS for c in "xyz")
    with open(args.out, "w") as out:
        out.write(header + "\n")
        for f, pose in rows:
            out.write(str(f) + "," + ",".join(repr(float(v)) for v in pose.reshape(-1)) + "\n")
    print(f"wrote {len(rows)} frames from {len(chunks)} chunk(s) to {args.out}")
    faults = audit(rows)
    for f, what in faults[:10]:
        print(f"npz_to_csv: {args.out} frame {f}: {what}", file=sys.stderr)
    if faults:
        failing = len({f for f, _ in faults})
        print(f"npz_to_csv: {args.out}: {failing} of {len(rows)} frames hold poses no person can take "
              f"({len(faults)} faults); posestream train refuses more than 1 % unless --repair", file=sys.stderr)


if __name__ == "__main__":
    main()
