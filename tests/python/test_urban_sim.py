"""ndtslam.urbanization and ndtslam.simulate against `ndtslam skyplot` and `ndtslam simulate`."""
import json
import os

import numpy as np
import pytest

import ndtslam
from common import DATA, cli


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
    with pytest.raises(ValueError, match=r"^duration: must be in \(0, 4000\] seconds$"):
        ndtslam.simulate("exp5-suburban-normal", duration=-1.0)


def test_point_times_deskew_a_simulated_drive():
    # 20 s at about 5.5 m/s: a sweep of 0.1 s moves the sensor 0.55 m while it scans.
    drive = list(ndtslam.simulate("exp5-suburban-normal", duration=20.0, point_times=True))
    t, points, pose, point_times = drive[0]
    assert point_times.shape == (len(points),)
    assert -0.05 <= point_times.min() < -0.049 and 0.049 < point_times.max() <= 0.05  # the 10 Hz sweep
    times, truth = np.array([d[0] for d in drive]), np.array([d[2] for d in drive])

    def error(scans):
        result = ndtslam.run(scans, sensor="none")
        return result, ndtslam.evaluate((result.times, result.poses), (times, truth))["error_3d"]["mean"]

    deskewed, with_times = error(drive)
    _, without = error([d[:3] for d in drive])
    assert with_times < 0.5 * without, (with_times, without)
    # A scan at a time with the same per-point times gives the same odometry.
    odometry = ndtslam.Odometry(sensor="none")
    for t, points, _, point_times in drive:
        odometry.register_frame(points, timestamp=t, timestamps=point_times)
    assert np.array_equal(odometry.poses, deskewed.odometry)
    with pytest.raises(ValueError, match="one time per point"):
        ndtslam.Odometry().register_frame(points, timestamps=point_times[:-1])
