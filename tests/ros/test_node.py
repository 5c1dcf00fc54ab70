"""ndtslam_node against a real ROS master: a simulated 20 s bag played by `rosbag play`.

Starts its own rosmaster on a free port (ROS_MASTER_URI set for this process only) and stops
everything it started by process id. Skips, saying why, where the ROS1 packages are missing."""
import json
import os
import shutil
import signal
import socket
import subprocess

import numpy as np
import pytest

NODE = os.environ.get("NDTSLAM_NODE", "")
CLI = os.environ.get("NDTSLAM_CLI", "")
if not (NODE and os.path.exists(NODE)):
    pytest.skip("ndtslam_node is not built (the ROS1 packages are missing; scripts/setup installs them)",
                allow_module_level=True)
for tool in ("rosmaster", "rosbag"):
    if not shutil.which(tool):
        pytest.skip(tool + " is not installed (scripts/setup installs it)", allow_module_level=True)

import rosbag  # noqa: E402  (after the skips: these need the ROS packages)
import rospy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from nav_msgs.msg import Odometry, Path  # noqa: E402
from tf2_msgs.msg import TFMessage  # noqa: E402

from ros_common import HANG_GUARD_S, Recorder, pose_matrix, read_tum, transform_matrix, wait_for  # noqa: E402


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    """A 20 s sub-urban drive as a bag, and `ndtslam run` on it: the reference."""
    d = tmp_path_factory.mktemp("drive")
    subprocess.run([CLI, "simulate", "--scenario", "exp5-suburban-normal", "--duration", "20", "--out", str(d / "sim"),
                    "--bag", str(d / "sim.bag"), "--quiet"], check=True)
    subprocess.run([CLI, "run", str(d / "sim.bag"), "--quiet", "--out", str(d / "run")], check=True)
    subprocess.run([CLI, "run", str(d / "sim.bag"), "--gnss-topic", "/gnss/fix", "--quiet", "--out", str(d / "run-gnss")],
                   check=True)
    return d


@pytest.fixture(scope="module")
def master(tmp_path_factory):
    port = free_port()
    os.environ["ROS_MASTER_URI"] = "http://127.0.0.1:%d" % port
    os.environ["ROS_HOME"] = str(tmp_path_factory.mktemp("roshome"))
    os.environ["ROS_HOSTNAME"] = "127.0.0.1"  # the machine's name may not resolve (a chroot, a container)
    log_path = tmp_path_factory.mktemp("master") / "rosmaster.log"
    log = open(log_path, "w")
    proc = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], stdout=log, stderr=subprocess.STDOUT)
    try:
        wait_for(lambda: subprocess.run(["rostopic", "list"], capture_output=True).returncode == 0,
                 "the ROS master to start")
        rospy.init_node("ndtslam_test", anonymous=True, disable_signals=True)
        yield port
    finally:
        rospy.signal_shutdown("tests done")
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=HANG_GUARD_S)
        log.close()
        if proc.returncode not in (0, -signal.SIGINT):
            print("rosmaster exited with %s; its log:\n%s" % (proc.returncode, tail(log_path)))


def tail(path, lines=40):
    with open(path, errors="replace") as f:
        return "".join(f.readlines()[-lines:])


class NodeProcess:
    """ndtslam_node under a name of its own, with parameters; stopped by SIGINT (as roslaunch
    does) and waited for."""

    def __init__(self, name, log, **params):
        self.name = name
        if params.pop("extrinsic_from_tf", False) is False:
            params.setdefault("base_to_sensor", "0,0,0,0,0,0")  # the bag has no TF: the sensor is the base
        args = [NODE, "__name:=" + name] + ["_%s:=%s" % (k, v) for k, v in params.items()]
        self.log = open(log, "w")
        self.proc = subprocess.Popen(args, stdout=self.log, stderr=subprocess.STDOUT)
        wait_for(lambda: self.proc.poll() is not None or "/%s/odometry" % name in published_topics(),
                 "the node to advertise")
        assert self.proc.poll() is None, open(log).read()

    def peak_rss_mb(self):
        with open("/proc/%d/status" % self.proc.pid) as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
        return float("nan")

    def stop(self):
        self.proc.send_signal(signal.SIGINT)
        code = self.proc.wait(timeout=HANG_GUARD_S)
        self.log.close()
        return code

    def __enter__(self):
        return self

    def __exit__(self, kind, value, trace):
        if self.proc.poll() is None:  # a failed test: the node must not outlive it
            self.proc.kill()
            self.proc.wait()
        self.log.close()
        if kind is not None:  # pytest shows this with the failure: why the node did what it did
            print("ndtslam_node %s exited with %s; the last lines of its log:\n%s"
                  % (self.name, self.proc.returncode, tail(self.log.name)))


def published_topics():
    return {name for name, _ in rospy.get_published_topics()}


def play(bag, rate=1.0, topics=("/velodyne_points",)):
    done = subprocess.run(["rosbag", "play", "-q", "-r", str(rate), "--topics", *topics, "--", str(bag)],
                          capture_output=True, text=True)
    assert done.returncode == 0, "rosbag play exited with %d:\n%s%s" % (done.returncode, done.stdout[-4000:],
                                                                          done.stderr[-4000:])


def diagnostics_value(msg, key):
    for status in msg.status:
        for kv in status.values:
            if kv.key == key:
                return kv.value
    return None


def ground_truth(bag):
    """The bag's /ground_truth/odometry as {stamp: 4x4 pose}, relative to the first."""
    poses = {}
    with rosbag.Bag(str(bag)) as b:
        for _, m, _ in b.read_messages(topics=["/ground_truth/odometry"]):
            poses[round(m.header.stamp.to_sec(), 6)] = pose_matrix(m.pose.pose)
    first = poses[min(poses)]
    return {t: np.linalg.inv(first) @ T for t, T in poses.items()}


def node_status(name):
    """Predicate on /diagnostics messages: the named node's status, as a dict, or None."""
    def status(messages):
        for m in reversed(messages):
            for s in m.status:
                if s.name == "/%s: odometry" % name:
                    return dict({kv.key: kv.value for kv in s.values}, message=s.message, level=s.level)
        return None
    return status


def translation_mm(A, B):
    return 1000.0 * np.linalg.norm(A[:3, 3] - B[:3, 3])


def test_a_played_bag_gives_runs_trajectory_and_ground_truth(drive, master, tmp_path):
    diagnostics = Recorder(rospy, "/diagnostics", DiagnosticArray)
    odometry = Recorder(rospy, "/live/odometry", Odometry)
    path = Recorder(rospy, "/live/path", Path)
    tf = Recorder(rospy, "/tf", TFMessage)
    frames = dict(map_frame="map", odom_frame="odom", base_frame="base_link", points_topic="/velodyne_points")
    frames["gnss_topic"] = "/gnss/fix"  # priors for the final solve, as run --gnss-topic
    with NodeProcess("live", tmp_path / "node.log", output_dir=tmp_path / "out", **frames) as node:
        status = node_status("live")
        diagnostics.wait_until(status, "the node's first diagnostics")
        play(drive / "sim.bag", topics=("/velodyne_points", "/gnss/fix"))  # at the bag's rate: none dropped
        diagnostics.wait_until(lambda m: status(m) and status(m)["scans_processed"] == "200", "200 scans processed")
        final = status(diagnostics.all())
        assert final["scans_dropped"] == "0" and final["scans_rejected"] == "0", final
        assert final["level"] == 0 and final["match_verdict"] == "reliable", final
        assert float(final["radius95_m"]) > 0.0 and float(final["real_time_factor"]) > 0.0, final

        # Every scan's odometry is `run`'s (odometry.tum: the same library on the same scans), and
        # within 2 % of the distance driven of the bag's ground truth.
        run_odometry = read_tum(drive / "run" / "odometry.tum")
        truth = ground_truth(drive / "sim.bag")
        msgs = odometry.all()
        assert len(msgs) == 200
        driven = 0.0
        previous = None
        for k, m in enumerate(msgs):
            t = round(m.header.stamp.to_sec(), 6)
            T = pose_matrix(m.pose.pose)
            assert translation_mm(T, run_odometry[t]) < 1.0, t
            if previous is not None:
                driven += np.linalg.norm(truth[t][:3, 3] - truth[previous][:3, 3])
            previous = t
            assert m.header.frame_id == "odom" and m.child_frame_id == "base_link"
            cov = np.array(m.pose.covariance).reshape(6, 6)
            assert np.allclose(cov, cov.T) and (k == 0 or cov[0, 0] > 0)
        assert driven > 50.0  # a real drive, not a standstill
        assert translation_mm(pose_matrix(msgs[-1].pose.pose), truth[previous]) < 0.02 * driven * 1000.0

        # TF: odom -> base_link at the last scan is the last odometry; map -> odom with it is the
        # last pose of `run`'s optimised trajectory.
        last = {}
        for m in tf.all():
            for t in m.transforms:
                last[(t.header.frame_id, t.child_frame_id)] = t
        odom_base = transform_matrix(last[("odom", "base_link")].transform)
        map_odom = transform_matrix(last[("map", "odom")].transform)
        assert translation_mm(odom_base, pose_matrix(msgs[-1].pose.pose)) < 1e-3
        run_trajectory = read_tum(drive / "run" / "trajectory.tum")
        assert translation_mm(map_odom @ odom_base, run_trajectory[previous]) < 1.0

        # The path: the keyframes (run.json's count), at `run`'s optimised poses.
        run_json = json.load(open(drive / "run" / "run.json"))
        keyframes = path.last().poses
        assert len(keyframes) == run_json["keyframes"]
        for p in keyframes:
            t = round(p.header.stamp.to_sec(), 6)
            assert translation_mm(pose_matrix(p.pose), run_trajectory[t]) < 1.0, t

        # The services: the map at `run`'s voxel has map.pcd's points; the trajectory is run's.
        from ndtslam_ros.srv import SaveMap, SaveTrajectory
        rospy.wait_for_service("/live/save_map", timeout=HANG_GUARD_S)
        saved = rospy.ServiceProxy("/live/save_map", SaveMap)(str(tmp_path / "map.pcd"), 0.2)
        assert saved.success, saved.message
        # (The live map is at the poses before the final solve, which moves keyframes by less
        # than a millimetre: a point may cross a voxel boundary.)
        assert pcd_points(drive / "run" / "map.pcd") == run_json["map_points"]
        assert abs(pcd_points(tmp_path / "map.pcd") - run_json["map_points"]) <= 1e-3 * run_json["map_points"]
        failed = rospy.ServiceProxy("/live/save_map", SaveMap)(str(tmp_path / "no" / "such" / "dir" / "map.pcd"), 0.0)
        assert not failed.success and "no/such/dir" in failed.message
        for fmt in ("tum", "kitti"):
            saved = rospy.ServiceProxy("/live/save_trajectory", SaveTrajectory)(str(tmp_path / ("t." + fmt)), fmt)
            assert saved.success, saved.message
        saved_tum = read_tum(tmp_path / "t.tum")
        assert sorted(saved_tum) == sorted(run_trajectory)
        assert max(translation_mm(saved_tum[t], run_trajectory[t]) for t in saved_tum) < 1.0
        kitti = np.loadtxt(tmp_path / "t.kitti")
        assert kitti.shape == (200, 12) and abs(kitti[-1, 3] - saved_tum[previous][0, 3]) < 1e-6
        assert not rospy.ServiceProxy("/live/save_trajectory", SaveTrajectory)(str(tmp_path / "t.x"), "csv").success

        # At shutdown: `run --gnss-topic`'s outputs, the same trajectory in local ENU.
        assert node.stop() == 0
        for name in ("trajectory.tum", "odometry.tum", "reliability.csv", "run.json", "map.pcd", "loops.csv"):
            assert (tmp_path / "out" / name).exists(), name
        node_trajectory = read_tum(tmp_path / "out" / "trajectory.tum")
        gnss_trajectory = read_tum(drive / "run-gnss" / "trajectory.tum")
        assert sorted(node_trajectory) == sorted(gnss_trajectory)
        assert max(translation_mm(node_trajectory[t], gnss_trajectory[t]) for t in gnss_trajectory) < 1.0
        assert max(translation_mm(node_trajectory[t], run_trajectory[t]) for t in run_trajectory) > 100.0  # ENU
        node_run, gnss_run = (json.load(open(d / "run.json")) for d in (tmp_path / "out", drive / "run-gnss"))
        assert node_run["gnss"]["fixes"] == gnss_run["gnss"]["fixes"] == 20
        assert node_run["world_frame"] == gnss_run["world_frame"]
        for r in (diagnostics, odometry, path, tf):
            r.close()


def pcd_points(path):
    with open(path, "rb") as f:
        for line in f:
            if line.startswith(b"POINTS"):
                return int(line.split()[1])
    return -1


def test_five_times_real_time_drops_scans_says_so_and_stays_bounded(drive, master, tmp_path):
    diagnostics = Recorder(rospy, "/diagnostics", DiagnosticArray)
    with NodeProcess("fast", tmp_path / "node.log", queue_size=2) as node:
        status = node_status("fast")
        diagnostics.wait_until(status, "the node's first diagnostics")
        play(drive / "sim.bag", rate=5.0)
        done = lambda m: status(m) and status(m)["queue"].startswith("0/") and int(status(m)["scans_processed"]) + \
            int(status(m)["scans_dropped"]) + int(status(m)["scans_rejected"]) == int(status(m)["scans_received"])
        diagnostics.wait_until(done, "the queue to empty")
        final = status(diagnostics.all())
        # rosbag play's publisher and the subscriber's own queue of 2 may lose scans before the
        # node sees them; what the node received it matched or dropped, and said so.
        assert int(final["scans_dropped"]) > 0, final
        assert final["level"] == 1 and "dropped" in final["message"], final
        assert int(final["scans_received"]) <= 200
        assert node.peak_rss_mb() < 1024.0
        assert node.stop() == 0
        diagnostics.close()


def test_bad_clouds_get_one_line_each_and_the_node_goes_on(drive, master, tmp_path):
    import copy

    from sensor_msgs.msg import PointCloud2, PointField
    with rosbag.Bag(str(drive / "sim.bag")) as b:
        good = [m for _, m, _ in b.read_messages(topics=["/velodyne_points"])][:2]
    no_z = copy.deepcopy(good[1])
    no_z.header.stamp = rospy.Time.from_sec(good[1].header.stamp.to_sec() + 0.1)
    no_z.fields = [f for f in no_z.fields if f.name != "z"]
    nans = copy.deepcopy(no_z)
    nans.fields = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1) for i, n in enumerate("xyz")]
    nans.point_step, nans.height, nans.width = 12, 1, 100
    nans.row_step = 1200
    nans.data = np.full(300, np.nan, dtype=np.float32).tobytes()
    empty = copy.deepcopy(nans)
    empty.width, empty.row_step, empty.data = 0, 0, b""
    cases = [(good[0], None), (good[1], None), (good[0], "is not after the previous scan"),
             (no_z, "without x, y and z fields"), (nans, "has no finite points"), (empty, "has no finite points")]

    diagnostics = Recorder(rospy, "/diagnostics", DiagnosticArray)
    # The run configuration: a YAML file (~config) and parameters of the same keys, which win.
    (tmp_path / "paper.yaml").write_text("mode: paper\nodometry:\n  keyframe_distance: 4.0\n")
    config = {"config": tmp_path / "paper.yaml", "odometry/keyframe_distance": 5.0, "output_dir": tmp_path / "out"}
    # The extrinsic from TF: the sensor 1.8 m above the base, turned 90 deg (a static transform).
    import tf2_ros
    from geometry_msgs.msg import TransformStamped
    mount = TransformStamped()
    mount.header.stamp = rospy.Time.now()
    mount.header.frame_id, mount.child_frame_id = "base_link", good[0].header.frame_id
    mount.transform.translation.z = 1.8
    mount.transform.rotation.z = mount.transform.rotation.w = 0.5 ** 0.5
    E = transform_matrix(mount.transform)
    static_tf = tf2_ros.StaticTransformBroadcaster()
    static_tf.sendTransform(mount)
    odometry = Recorder(rospy, "/bad/odometry", Odometry)
    with NodeProcess("bad", tmp_path / "node.log", extrinsic_from_tf=True, **config) as node:
        status = node_status("bad")
        diagnostics.wait_until(status, "the node's first diagnostics")
        publisher = rospy.Publisher("/velodyne_points", PointCloud2, queue_size=10)
        wait_for(lambda: publisher.get_num_connections() > 0, "the node to subscribe")
        for n, (msg, _) in enumerate(cases, start=1):
            publisher.publish(msg)
            seen = lambda m, n=n: status(m) and int(status(m)["scans_processed"]) + int(status(m)["scans_rejected"]) == n
            diagnostics.wait_until(seen, "scan %d handled" % n)
        final = status(diagnostics.all())
        assert (final["scans_processed"], final["scans_rejected"], final["scans_dropped"]) == ("2", "4", "0"), final
        assert node.proc.poll() is None  # still running
        assert node.stop() == 0
        # Published: the base's pose, E (sensor's pose) E^-1 with the sensor's from odometry.tum.
        sensor = read_tum(tmp_path / "out" / "odometry.tum")
        for m in odometry.all():
            expected = E @ sensor[round(m.header.stamp.to_sec(), 6)] @ np.linalg.inv(E)
            assert np.abs(pose_matrix(m.pose.pose) - expected).max() < 1e-5
        assert len(odometry.all()) == 2
        second = odometry.all()[1]  # the car moved (3 cm): turned by the mount, x becomes -y
        moved = sensor[round(second.header.stamp.to_sec(), 6)][:3, 3]
        assert np.linalg.norm(moved) > 0.01 and np.linalg.norm(pose_matrix(second.pose.pose)[:3, 3] - moved) > 0.01
        odometry.close()
        written = json.load(open(tmp_path / "out" / "run.json"))
        assert written["scans"] == 2
        assert written["config"]["mode"] == "paper" and written["config"]["odometry"]["voxel"] == 0.2
        assert written["config"]["odometry"]["keyframe_distance"] == 5.0
        lines = [l for l in open(tmp_path / "node.log") if "scan skipped" in l]
        assert len(lines) == 4, lines
        for line, (_, needle) in zip(lines, [c for c in cases if c[1]]):
            assert needle in line, line
        diagnostics.close()


def test_a_bad_parameter_ends_the_node_with_one_line_naming_it(master, tmp_path):
    cases = [({"odometry/no_such_key": 1}, "odometry.no_such_key"), ({"queue_size": 0}, "~queue_size"),
             ({"config": tmp_path / "missing.yaml"}, "missing.yaml")]
    for n, (params, needle) in enumerate(cases):
        # A name each: private parameters stay on the master after the node ends.
        args = [NODE, "__name:=badparam%d" % n] + ["_%s:=%s" % kv for kv in params.items()]
        done = subprocess.run(args, capture_output=True, text=True, timeout=HANG_GUARD_S)
        assert done.returncode == 2, done.stderr
        lines = [l for l in done.stderr.splitlines() if l.startswith("ndtslam_node:")]
        assert len(lines) == 1 and needle in lines[0], done.stderr


def test_the_launch_file_starts_the_built_node_and_the_player():
    if not shutil.which("roslaunch"):
        pytest.skip("roslaunch is not installed (scripts/setup installs it)")
    package = os.path.join(os.path.dirname(os.path.realpath(NODE)), "ros")
    env = dict(os.environ, ROS_PACKAGE_PATH=package)

    def command(node, *args):
        done = subprocess.run(["roslaunch", "--args", node, "ndtslam", "ndtslam.launch", *args], env=env,
                              capture_output=True, text=True, timeout=HANG_GUARD_S)
        assert done.returncode == 0, done.stderr
        return done.stdout

    executables = [w for w in command("/ndtslam").split() if w.endswith("ndtslam_node")]
    assert [os.path.realpath(w) for w in executables] == [os.path.realpath(NODE)]
    assert "/usr/lib/rosbag/play --clock drive.bag" in command("/player", "bag:=drive.bag", "rviz:=false")
    assert os.path.exists(os.path.join(package, "rviz", "ndtslam.rviz"))
