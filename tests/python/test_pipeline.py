"""ndtslam.run and ndtslam.Odometry against `ndtslam run` on the same scans."""
import os
import subprocess

import numpy as np
import pytest

import ndtslam
from common import DATA, SEQ, scan_path, cli


def test_run_equals_the_cli_and_writes_the_same_files(tmp_path):
    cli("run", SEQ, "--quiet", "--out", str(tmp_path / "cli"))
    got = ndtslam.run(SEQ, out=str(tmp_path / "py"))
    for name in ("trajectory.tum", "odometry.tum", "reliability.csv", "trajectory.kitti"):
        assert (tmp_path / "cli" / name).read_text() == (tmp_path / "py" / name).read_text(), name
    times, poses = ndtslam.read_trajectory(str(tmp_path / "cli" / "trajectory.tum"))
    assert np.array_equal(times, got.times)
    assert np.abs(poses - got.poses).max() < 1e-8
    assert got.sensor == "kitti" and got.poses.shape == (31, 4, 4)
    assert np.all(got.reliability["reliable"] == 1.0)
    ndtslam.write_trajectory(str(tmp_path / "again.tum"), times, poses)
    assert (tmp_path / "again.tum").read_text() == (tmp_path / "cli" / "trajectory.tum").read_text()


def test_run_on_arrays_equals_run_on_the_folder_and_its_map_is_map_pcd(tmp_path):
    times = [float(line) for line in open(os.path.join(SEQ, "times.txt"))][:31]
    scans = [(t, ndtslam.read_scan(scan_path(i))) for i, t in enumerate(times)]
    folder = ndtslam.run(SEQ, sensor="kitti", out=str(tmp_path / "run"))
    arrays = ndtslam.run(scans, sensor="kitti")
    assert np.array_equal(arrays.poses, folder.poses) and np.array_equal(arrays.times, folder.times)
    written = ndtslam.read_scan(str(tmp_path / "run" / "map.pcd"))
    assert folder.map.shape == written.shape and np.array_equal(folder.map.astype(np.float32), written)
    # Arrays alone are 0.1 s apart, as a folder without times is.
    untimed = ndtslam.run([points for _, points in scans[:5]], sensor="kitti")
    assert np.allclose(untimed.times, np.arange(5) * 0.1)
    with pytest.raises(ValueError, match="no scans"):
        ndtslam.run([])
    with pytest.raises(ValueError, match="scan 1"):
        ndtslam.run([scans[0][1], np.zeros((3, 2))])
    with pytest.raises(ValueError, match="time does not increase"):
        ndtslam.run([scans[1], scans[0]])


def test_odometry_a_scan_at_a_time_equals_run():
    times = [float(line) for line in open(os.path.join(SEQ, "times.txt"))][:31]
    odometry = ndtslam.Odometry(sensor="kitti")
    for i, t in enumerate(times):
        pose = odometry.register_frame(ndtslam.read_scan(scan_path(i)), timestamp=t)
        assert pose.shape == (4, 4)
    whole = ndtslam.run(SEQ, sensor="kitti")
    assert np.array_equal(odometry.poses, whole.odometry)
    # The local map lies around the last pose: the last keyframes' centroids, 0.4 m apart.
    local = odometry.local_map
    assert local.shape[1] == 3 and len(local) > 1000
    assert np.median(np.linalg.norm(local[:, :2] - odometry.poses[-1][:2, 3], axis=1)) < 40.0
    assert odometry.last_reliable
    finished = odometry.finish()
    assert np.array_equal(finished.poses, whole.poses)
    with pytest.raises(ValueError, match="finish"):
        odometry.register_frame(ndtslam.read_scan(scan_path(0)))


def test_odometry_rejects_time_going_back():
    odometry = ndtslam.Odometry()
    scan = ndtslam.read_scan(scan_path(0))
    odometry.register_frame(scan, timestamp=1.0)
    with pytest.raises(ValueError, match="does not follow"):
        odometry.register_frame(scan, timestamp=1.0)


def test_the_readmes_example_runs_as_written():
    readme = open(os.path.join(DATA, "..", "..", "README.md")).read()
    block = readme.split("```python\n", 1)[1].split("```", 1)[0]
    root = os.path.abspath(os.path.join(DATA, "..", ".."))
    done = subprocess.run(["/usr/bin/python3", "-c", block], cwd=root, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("True [")
