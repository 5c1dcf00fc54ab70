"""ndtslam.evaluate against `ndtslam eval`, and the notebook example."""
import json
import os
import subprocess

import numpy as np
import pytest

import ndtslam
from common import DATA, SEQ, cli


@pytest.mark.parametrize("align", ["initial", "se3"])
def test_evaluate_equals_the_clis_summary(tmp_path, align):
    cli("run", SEQ, "--quiet", "--out", str(tmp_path / "run"))
    cli("eval", "--estimate", str(tmp_path / "run" / "trajectory.tum"), "--gt", os.path.join(SEQ, "poses.txt"),
        "--align", align, "--reliability", str(tmp_path / "run" / "reliability.csv"), "--quiet",
        "--out", str(tmp_path / "eval"))
    printed = json.load(open(tmp_path / "eval" / "summary.json"))
    estimate = ndtslam.read_trajectory(str(tmp_path / "run" / "trajectory.tum"))
    truth = ndtslam.read_trajectory(os.path.join(SEQ, "poses.txt"), "kitti", calib=os.path.join(SEQ, "calib.txt"),
                                    times=os.path.join(SEQ, "times.txt"))
    table = np.genfromtxt(tmp_path / "run" / "reliability.csv", delimiter=",", names=True)
    got = ndtslam.evaluate(estimate, truth, align=align, reliability={n: table[n] for n in table.dtype.names})
    # Every number the dict has is summary.json's (which adds the files' names).
    numbers = set(got) - {"errors"}
    assert {"lateral", "paper_3d", "gradient_3d_std", "ate_rmse_m", "kitti_t_err_pct", "coverage",
            "radius95", "coverage_95", "radius95_mean_over_m"} <= numbers
    for key in numbers:
        assert got[key] == printed[key], key
    assert got["errors"].shape == (printed["epochs"], 7)
    with pytest.raises(ValueError, match="align"):
        ndtslam.evaluate(estimate, truth, align="sideways")
    with pytest.raises(ValueError, match="ground_truth"):
        ndtslam.evaluate(estimate, truth[1])


def heading_track(heading_deg, seconds=100.0, step=0.1):
    """1 m/s along a heading in the xy plane: (times, poses), each pose facing the heading."""
    h = np.radians(heading_deg)
    times = np.arange(0.0, seconds + step / 2, step)
    poses = np.tile(np.eye(4), (len(times), 1, 1))
    poses[:, :3, :3] = [[np.cos(h), -np.sin(h), 0], [np.sin(h), np.cos(h), 0], [0, 0, 1]]
    poses[:, 0, 3], poses[:, 1, 3] = times * np.cos(h), times * np.sin(h)
    return times, poses


def test_evaluate_gives_the_hand_derived_components_of_a_shifted_estimate(tmp_path):
    # Heading 30 deg; the estimate 1 m left of, 2 m ahead of and 0.5 m above the truth.
    times, truth = heading_track(30.0)
    h = np.radians(30.0)
    shifted = truth.copy()
    shifted[:, :3, 3] += 2.0 * np.array([np.cos(h), np.sin(h), 0]) + np.array([-np.sin(h), np.cos(h), 0.5])
    got = ndtslam.evaluate((times, shifted), (times, truth), align="none")
    expected = {"lateral": 1.0, "longitudinal": 2.0, "altitude": 0.5, "horizontal": 5 ** 0.5,
                "error_3d": 5.25 ** 0.5, "paper_2d": 3.0, "paper_3d": 3.5}
    for key, value in expected.items():
        assert abs(got[key]["mean"] - value) < 1e-9, key
    assert abs(got["ate_rmse_m"] - 5.25 ** 0.5) < 1e-9 and abs(got["rpe_trans_rmse_m"]) < 1e-9
    assert abs(got["gradient_3d"] - 5.25 ** 0.5 / 100.0) < 1e-12
    # The CLI on the same two files says the same.
    ndtslam.write_trajectory(str(tmp_path / "est.tum"), times, shifted)
    ndtslam.write_trajectory(str(tmp_path / "gt.tum"), times, truth)
    cli("eval", "--estimate", str(tmp_path / "est.tum"), "--gt", str(tmp_path / "gt.tum"), "--align", "none",
        "--quiet", "--out", str(tmp_path / "eval"))
    printed = json.load(open(tmp_path / "eval" / "summary.json"))
    for key in expected:
        assert abs(got[key]["mean"] - printed[key]["mean"]) < 1e-9, key
    # Bounds against that constant 3D error e = sqrt(5.25): C_p sqrt(U) of 3 m for t < 50 s (500
    # of the 1001 epochs covered, 3 - e over) and 1 m after (e - 1 under); a 95 % radius of 2.5 m.
    e = 5.25 ** 0.5
    bounds = {"t": times, "reliability_m": np.where(times < 49.95, 3.0, 1.0), "radius95_m": np.full_like(times, 2.5)}
    got = ndtslam.evaluate((times, shifted), (times, truth), align="none", reliability=bounds)
    assert got["reliability_epochs"] == 1001
    assert abs(got["coverage"] - 500 / 1001) < 1e-12
    assert abs(got["reliability_mean_over_m"] - (3.0 - e)) < 1e-9
    assert abs(got["reliability_mean_under_m"] - (e - 1.0)) < 1e-9
    assert abs(got["reliability"]["mean"] - (500 * 3.0 + 501 * 1.0) / 1001) < 1e-9
    assert got["coverage_95"] == 1.0 and abs(got["radius95_mean_over_m"] - (2.5 - e)) < 1e-9
    assert ndtslam.evaluate((times, shifted), (times, truth), align="none")["coverage"] is None
    for bad, message in [({"t": times}, "reliability_m"), ({"t": times, "reliability_m": times[:5]}, "one value"),
                         ({"t": times[::-1], "reliability_m": times}, "sorted"), ([1, 2], "dict")]:
        with pytest.raises(ValueError, match=message):
            ndtslam.evaluate((times, shifted), (times, truth), reliability=bad)


def test_the_notebook_example_runs_and_plots(tmp_path):
    example = os.path.join(DATA, "..", "..", "examples", "python", "kitti_notebook.py")
    png = tmp_path / "trajectory.png"
    done = subprocess.run(["/usr/bin/python3", example, SEQ, str(png)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "reliable: True" in done.stdout and "31 scans, 0 unreliable" in done.stdout
    ate = float(done.stdout.split("ATE ")[1].split(" m")[0])
    assert ate < 0.5  # SE3-aligned against KITTI's ground truth
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10000
