#!/usr/bin/python3
"""scripts/npz_to_csv.py turns a VideoPose3D-style npz into a CSV that posestream reads."""
import os
import subprocess
import sys
import tempfile

import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
converter = os.path.join(here, "..", "..", "scripts", "npz_to_csv.py")
cli, cal = sys.argv[1], sys.argv[2]

with tempfile.TemporaryDirectory() as tmp:
    rng = np.random.default_rng(1)
    chunk0 = rng.normal(0, 0.5, size=(5, 15, 3)) + [0, 0, 1.0]
    chunk0[2, 4, 0] = np.nan  # an invalid mocap frame is left out
    chunk1 = rng.normal(0, 0.5, size=(3, 15, 3)) + [0, 0, 1.0]
    npz = os.path.join(tmp, "he.npz")
    np.savez(npz, positions_3d={"Train/S1": {"Walking 1 chunk0": chunk0, "Walking 1 chunk1": chunk1}})
    ofs = os.path.join(tmp, "w.ofs")
    open(ofs, "w").write("6 10 1\n")
    out = os.path.join(tmp, "gt.csv")
    subprocess.run([converter, "--npz", npz, "--subject", "S1", "--action", "Walking 1", "--ofs", ofs,
                    "--chunk_starts", "6,30", "--out", out], check=True)
    rows = [line.split(",") for line in open(out).read().splitlines()]
    assert rows[0][:4] == ["frame", "pelvis_x", "pelvis_y", "pelvis_z"], rows[0][:4]
    frames = [int(r[0]) for r in rows[1:]]
    assert frames == [6, 7, 9, 10, 30, 31, 32], frames
    assert abs(float(rows[1][1]) - 1000 * chunk0[0, 0, 0]) < 1e-6  # metres -> mm
    assert abs(float(rows[5][3 * 14 + 3]) - 1000 * chunk1[0, 14, 2]) < 1e-6
    # posestream reads it.
    subprocess.run([cli, "project", "--calibration", cal, "--joints", out, "--out", os.path.join(tmp, "2d.csv")],
                   check=True)
    # A wrong action is refused with a message, not a traceback.
    r = subprocess.run([converter, "--npz", npz, "--subject", "S1", "--action", "Jog 1", "--out", out],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "not in the file" in r.stderr, r.stderr
    # HumanEva-I S3's fault, the head marker on the chest: reported by frame.
    stand = np.array([[0, 0, 1.0], [0, 0, 1.5], [-.2, 0, 1.45], [-.25, 0, 1.2], [-.27, 0, .95], [.2, 0, 1.45],
                      [.25, 0, 1.2], [.27, 0, .95], [-.1, 0, .95], [-.1, 0, .5], [-.1, 0, .08], [.1, 0, .95],
                      [.1, 0, .5], [.1, 0, .08], [0, 0, 1.72]])
    walk = np.array([stand + [0, 0.02 * f, 0] for f in range(10)])
    walk[3:6, 14] = walk[3:6, 1] - [0, 0, 0.1]
    np.savez(npz, positions_3d={"Validate/S3": {"Walking 1": walk}})
    r = subprocess.run([converter, "--npz", npz, "--subject", "S3", "--action", "Walking 1", "--out", out],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "frame 3: head is -100 mm above the thorax" in r.stderr, r.stderr
    assert "3 of 10 frames" in r.stderr and "frame 6:" not in r.stderr, r.stderr
print("npz_to_csv: 2 passed, 0 failed")
