"""The Python module against the CLI on the same inputs, and its handling of numpy arrays."""
import json
import os
import subprocess
import threading

import numpy as np
import pytest

import ndtslam

CLI = os.environ["NDTSLAM_CLI"]
DATA = os.environ["NDTSLAM_TEST_DATA"]
SEQ = os.path.join(DATA, "kitti00", "seq")


def scan_path(i):
    return os.path.join(SEQ, "velodyne", "%06d.bin" % i)


def cli(*args):
    done = subprocess.run([CLI, *args], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_register_equals_the_cli_bit_for_bit():
    printed = json.loads(cli("register", scan_path(21), scan_path(20)))
    got = ndtslam.register(ndtslam.read_scan(scan_path(21)), ndtslam.read_scan(scan_path(20)))
    assert np.array_equal(got.transform, np.array(printed["transform"]))
    assert got.reliable == printed["reliable"] and got.converged == printed["converged"]
    assert got.iterations == printed["iterations"]
    assert got.hessian.shape == (6, 6) and np.array_equal(got.hessian, np.array(printed["hessian"]))
    assert got.source_points == printed["source_points"]


def test_point_arrays_of_any_layout_give_the_same_match():
    a, b = ndtslam.read_scan(scan_path(21)), ndtslam.read_scan(scan_path(20))
    plain = ndtslam.register(a, b).transform
    fortran = ndtslam.register(np.asfortranarray(a), b).transform
    as_float32 = ndtslam.register(a.astype(np.float32), b).transform
    with_intensity = ndtslam.register(np.hstack([a, np.ones((len(a), 1))]), b).transform
    strided = np.zeros((len(a), 6))
    strided[:, ::2] = a  # every other column: a non-contiguous view
    from_view = ndtslam.register(strided[:, ::2], b).transform
    with_nan = ndtslam.register(np.vstack([a, [[np.nan, 0.0, 0.0], [1.0, np.inf, 2.0]]]), b).transform
    for other in (fortran, as_float32, with_intensity, from_view, with_nan):
        assert np.array_equal(plain, other)


@pytest.mark.parametrize("bad", [np.zeros((10, 2)), np.zeros(30), "points", np.zeros((4, 5))])
def test_arrays_that_are_not_points_are_value_errors(bad):
    with pytest.raises(ValueError, match="N x 3 or N x 4"):
        ndtslam.register(bad, ndtslam.read_scan(scan_path(20)))


def test_bad_inputs_raise_with_the_clis_messages():
    b = ndtslam.read_scan(scan_path(20))
    with pytest.raises(ValueError, match="source: empty point cloud"):
        ndtslam.register(np.zeros((0, 3)), b)
    with pytest.raises(ValueError, match="guess: not a rigid transform"):
        ndtslam.register(b, b, guess=np.ones((4, 4)))
    with pytest.raises(ValueError, match="resolutions"):
        ndtslam.register(b, b, resolutions=[2.0, -1.0])
    with pytest.raises(OSError, match="nope.bin: no such file"):
        ndtslam.read_scan("/nope.bin")
    with pytest.raises(OSError):
        ndtslam.run("/no/such/folder")
    with pytest.raises(ValueError, match="config"):
        ndtslam.run(SEQ, config={"odometry": {"no_such_key": 1}})


def test_two_threads_register_at_once():
    a, b = ndtslam.read_scan(scan_path(21)), ndtslam.read_scan(scan_path(20))
    alone = ndtslam.register(a, b, voxel=0.0).transform
    results, spins = [None, None], [0]

    def work(k):
        results[k] = ndtslam.register(a, b, voxel=0.0).transform

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    # With the lock held through a match this loop could not run while the threads match.
    while any(t.is_alive() for t in threads):
        spins[0] += 1
    for t in threads:
        t.join()
    assert all(np.array_equal(r, alone) for r in results)
    assert spins[0] > 100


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


def test_default_config_is_the_clis_and_goes_back_in():
    config = ndtslam.default_config()
    printed = cli("run", "x", "--print-config")
    assert "voxel: %g\n" % config["odometry"]["voxel"] in printed
    assert config["mode"] == "default" and ndtslam.default_config("paper")["mode"] == "paper"
    config["odometry"]["keyframe_distance"] = 5.0
    fewer = ndtslam.run(SEQ, config=config)
    assert fewer.keyframes < ndtslam.run(SEQ).keyframes
    with pytest.raises(ValueError, match="mode"):
        ndtslam.default_config("fast")


def test_urbanization_equals_the_clis_skyplot(tmp_path):
    city = os.path.join(DATA, "buildings", "Rotterdam_3-20-DELFSHAVEN.cityjson_v0.2.json")
    route = np.array([[20.0, 20.0, 2.0], [60.0, -40.0, 2.0], [-30.0, 80.0, 2.0]])
    poses = np.tile(np.eye(4), (3, 1, 1))
    poses[:, :3, 3] = route
    ndtslam.write_trajectory(str(tmp_path / "route.tum"), np.arange(3.0), poses)
    cli("skyplot", "--buildings", city, "--trajectory", str(tmp_path / "route.tum"), "--out", str(tmp_path / "sky"))
    rows = [line.split(",") for line in open(tmp_path / "sky" / "urbanization.csv").read().split("\n")[1:] if line]
    got = ndtslam.urbanization(city, route)
    assert np.allclose(got["urbanization_deg"], [float(r[4]) for r in rows], rtol=0, atol=1e-8)
    assert got["classes"] == [r[5] for r in rows]
    summary = json.load(open(tmp_path / "sky" / "summary.json"))
    assert abs(got["mean_urbanization_deg"] - summary["urbanization_deg"]) < 1e-9 and got["mean_class"] == summary["class"]
    assert got["mean_mask_deg"].shape == (360,) and max(got["urbanization_deg"]) > 0.0
    # The same receivers as a strided view, and one receiver as a plain x, y, z.
    wide = np.zeros((3, 6))
    wide[:, ::2] = route
    assert np.array_equal(ndtslam.urbanization(city, wide[:, ::2])["urbanization_deg"], got["urbanization_deg"])
    assert ndtslam.urbanization(city, route[0])["urbanization_deg"][0] == got["urbanization_deg"][0]
    with pytest.raises(OSError):
        ndtslam.urbanization("/no/city.geojson", route)
    with pytest.raises(ValueError, match="positions"):
        ndtslam.urbanization(city, np.zeros((2, 2)))


def test_simulate_casts_the_clis_scans(tmp_path):
    cli("simulate", "--scenario", "exp5-suburban-normal", "--duration", "0.3", "--quiet", "--out", str(tmp_path / "sim"))
    drive = ndtslam.simulate("exp5-suburban-normal", duration=0.3)
    assert len(drive) == 3
    times, truth = ndtslam.read_trajectory(str(tmp_path / "sim" / "gt.tum"))
    for k, (t, points, pose) in enumerate(drive):
        written = ndtslam.read_scan(str(tmp_path / "sim" / "velodyne" / ("%06d.bin" % k)))
        assert np.array_equal(points, written)
        assert abs(t - times[k]) < 1e-9 and np.abs(pose - truth[k]).max() < 1e-8
    with pytest.raises(ValueError, match="scenario|unknown"):
        ndtslam.simulate("exp9-moon")
