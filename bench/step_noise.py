#!/usr/bin/env python3
"""How much of a real sequence's per-step error belongs to its reference: the paper's
scan-to-scan NDT (paper mode's odometry) and KISS-ICP, two independent matchers, each against
the ground truth, step by step. The covariance of their errors is the part they share (the
reference's timing and pose errors, and what the scans do to any matcher); the rest is each
matcher's own. A simulated drive (gt.tum beside its scans) is measured the same way, where the
reference is exact.

  PYTHONPATH=build/python /usr/bin/python3 bench/step_noise.py KISS_RUN KITTI_FOLDER [SIM_FOLDER]

KISS_RUN is the runner ../shared/baselines/kiss-icp/build.sh builds; KITTI_FOLDER is in the
KITTI layout (velodyne/, poses.txt, calib.txt, times.txt)."""
import os
import subprocess
import sys
import tempfile

import numpy as np

import ndtslam


def step_errors(poses, truth):
    """Per step, the translation of (true step)^-1 (estimated step), in the sensor frame."""
    n = min(len(poses), len(truth)) - 1
    out = np.empty((n, 3))
    for k in range(n):
        est = np.linalg.inv(poses[k]) @ poses[k + 1]
        ref = np.linalg.inv(truth[k]) @ truth[k + 1]
        out[k] = (np.linalg.inv(ref) @ est)[:3, 3]
    return out


def paper_odometry(folder):
    return ndtslam.run(folder, mode="paper").odometry


def kiss_odometry(kiss_run, folder, work):
    out = os.path.join(work, os.path.basename(os.path.normpath(folder)) + ".kiss.tum")
    subprocess.run([kiss_run, folder, out], check=True, capture_output=True)
    return ndtslam.read_trajectory(out)[1]


def report(name, paper, kiss):
    n = min(len(paper), len(kiss))
    a, b = paper[:n], kiss[:n]
    shared = np.array([max(np.cov(a[:, i], b[:, i])[0, 1], 0.0) for i in range(3)])
    own = np.sqrt(np.maximum(a.var(axis=0, ddof=1) - shared, 0.0))
    print("%s, %d steps (x forward, y left, z up; m)" % (name, n))
    print("  |step error| median, p90: paper NDT %.4f, %.4f; KISS-ICP %.4f, %.4f" % (
        np.median(np.linalg.norm(a, axis=1)), np.percentile(np.linalg.norm(a, axis=1), 90),
        np.median(np.linalg.norm(b, axis=1)), np.percentile(np.linalg.norm(b, axis=1), 90)))
    print("  error std x y z: paper NDT %s, KISS-ICP %s" % (np.round(a.std(axis=0, ddof=1), 4),
                                                           np.round(b.std(axis=0, ddof=1), 4)))
    print("  shared std x y z %s; correlation x y z %s" % (
        np.round(np.sqrt(shared), 4), np.round([np.corrcoef(a[:, i], b[:, i])[0, 1] for i in range(3)], 2)))
    print("  paper NDT's own std x y z %s, |own| %.4f" % (np.round(own, 4), np.linalg.norm(own)))
    print("  steps whose reference both matchers contradict: %s" % (contradicted(a, b) or "none"))


def contradicted(a, b, beyond=0.03):
    """Steps (0: scan 0 to 1) where the two matchers agree with each other to a third of how far
    both are from the reference, and that is more than `beyond` m: evidence against the
    reference there, not against either matcher."""
    shared = np.linalg.norm((a + b) / 2, axis=1)
    apart = np.linalg.norm(a - b, axis=1)
    return [int(k) for k in np.where((shared > beyond) & (3 * apart < shared))[0]]


def main(kiss_run, real, sim=None):
    with tempfile.TemporaryDirectory() as work:
        truth = ndtslam.read_trajectory(os.path.join(real, "poses.txt"), "kitti",
                                        calib=os.path.join(real, "calib.txt"),
                                        times=os.path.join(real, "times.txt"))[1]
        report(real, step_errors(paper_odometry(real), truth),
               step_errors(kiss_odometry(kiss_run, real, work), truth))
        if sim:
            truth = ndtslam.read_trajectory(os.path.join(sim, "gt.tum"))[1]
            report(sim, step_errors(paper_odometry(sim), truth),
                   step_errors(kiss_odometry(kiss_run, sim, work), truth))


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    main(*sys.argv[1:])
