"""ndtslam.evaluate against `ndtslam eval`, and the notebook example."""
import json
import os
import subprocess

import pytest

import ndtslam
from common import DATA, SEQ, cli


@pytest.mark.parametrize("align", ["initial", "se3"])
def test_evaluate_equals_the_clis_summary(tmp_path, align):
    cli("run", SEQ, "--quiet", "--out", str(tmp_path / "run"))
    cli("eval", "--estimate", str(tmp_path / "run" / "trajectory.tum"), "--gt", os.path.join(SEQ, "poses.txt"),
        "--align", align, "--quiet", "--out", str(tmp_path / "eval"))
    printed = json.load(open(tmp_path / "eval" / "summary.json"))
    estimate = ndtslam.read_trajectory(str(tmp_path / "run" / "trajectory.tum"))
    truth = ndtslam.read_trajectory(os.path.join(SEQ, "poses.txt"), "kitti", calib=os.path.join(SEQ, "calib.txt"),
                                    times=os.path.join(SEQ, "times.txt"))
    got = ndtslam.evaluate(estimate, truth, align=align)
    for key in ("lateral", "longitudinal", "altitude", "horizontal", "error_3d", "paper_3d"):
        for stat in ("mean", "std", "rmse", "max"):
            assert got[key][stat] == printed[key][stat], (key, stat)
    for key in ("epochs", "ate_rmse_m", "rpe_trans_rmse_m", "gradient_3d", "paper_gradient_3d"):
        assert got[key] == printed[key], key
    assert got["errors"].shape == (printed["epochs"], 7)
    with pytest.raises(ValueError, match="align"):
        ndtslam.evaluate(estimate, truth, align="sideways")
    with pytest.raises(ValueError, match="ground_truth"):
        ndtslam.evaluate(estimate, truth[1])


def test_the_notebook_example_runs_and_plots(tmp_path):
    example = os.path.join(DATA, "..", "..", "examples", "python", "kitti_notebook.py")
    png = tmp_path / "trajectory.png"
    done = subprocess.run(["/usr/bin/python3", example, SEQ, str(png)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "reliable: True" in done.stdout and "31 scans, 0 unreliable" in done.stdout
    ate = float(done.stdout.split("ATE ")[1].split(" m")[0])
    assert ate < 0.5  # SE3-aligned against KITTI's ground truth
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10000
