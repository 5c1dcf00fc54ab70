"""What the Python tests share: the CLI they compare with and the test data."""
import os
import subprocess

CLI = os.environ["NDTSLAM_CLI"]
DATA = os.environ["NDTSLAM_TEST_DATA"]
SEQ = os.path.join(DATA, "kitti00", "seq")


def scan_path(i):
    return os.path.join(SEQ, "velodyne", "%06d.bin" % i)


def cli(*args):
    done = subprocess.run([CLI, *args], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout
