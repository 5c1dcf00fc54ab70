#!/usr/bin/env python3
"""A notebook's worth of ndtslam from Python: one match, odometry over a KITTI folder a scan at
a time, the errors against KITTI's ground truth, and the trajectory plotted to a PNG.
  PYTHONPATH=build/python /usr/bin/python3 examples/python/kitti_notebook.py [SEQ] [OUT.png]"""
import os
import sys

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt
import numpy as np

import ndtslam

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
seq = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "tests", "data", "kitti00", "seq")
png = sys.argv[2] if len(sys.argv) > 2 else "kitti_trajectory.png"
scans = sorted(os.path.join(seq, "velodyne", f) for f in os.listdir(os.path.join(seq, "velodyne")))
times = np.loadtxt(os.path.join(seq, "times.txt"))[: len(scans)]

# One match: scan 1 into scan 0, with its verdict.
match = ndtslam.register(ndtslam.read_scan(scans[1]), ndtslam.read_scan(scans[0]))
print(f"scan 1 -> 0: {match.transform[:3, 3].round(3)} m, reliable: {match.reliable}")

# Odometry a scan at a time (KITTI's sensor named: Odometry does not see the folder).
odometry = ndtslam.Odometry(sensor="kitti")
for t, path in zip(times, scans):
    odometry.register_frame(ndtslam.read_scan(path), timestamp=t)
result = odometry.finish()
print(f"{len(result.poses)} scans, {result.unreliable_matches} unreliable matches")

# Errors against the ground truth (KITTI poses into the LiDAR frame with calib.txt).
truth = ndtslam.read_trajectory(os.path.join(seq, "poses.txt"), "kitti", calib=os.path.join(seq, "calib.txt"),
                                times=os.path.join(seq, "times.txt"))
errors = ndtslam.evaluate((result.times, result.poses), truth, align="se3", reliability=result.reliability)
print(f"ATE {errors['ate_rmse_m']:.3f} m, mean 3D error {errors['error_3d']['mean']:.3f} m, "
      f"95 % radius covers {100 * errors['coverage_95']:.0f} % of the epochs")

fig, ax = plt.subplots(figsize=(6, 4))
ax.plot(truth[1][: len(scans), 0, 3], truth[1][: len(scans), 1, 3], "k--", label="KITTI ground truth")
ax.plot(result.poses[:, 0, 3], result.poses[:, 1, 3], label="ndtslam")
ax.set_xlabel("x (m)")
ax.set_ylabel("y (m)")
ax.axis("equal")
ax.legend()
fig.savefig(png, dpi=100)
print(f"-> {png}")
