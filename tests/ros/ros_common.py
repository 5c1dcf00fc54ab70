"""Helpers of the node tests: waiting on events (with a guard against hanging, not a timing
check), recording topics, poses."""
import threading
import time

import numpy as np

HANG_GUARD_S = 120.0  # a wait that takes this long has failed; no test asserts on time


def wait_for(condition, what, guard_s=HANG_GUARD_S):
    deadline = time.monotonic() + guard_s
    event = threading.Event()
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError("gave up waiting for " + what)
        event.wait(0.05)  # polling interval of the condition


class Recorder:
    """Every message of a topic, in arrival order."""

    def __init__(self, rospy, topic, msg_type):
        self.messages = []
        self.lock = threading.Condition()
        self.sub = rospy.Subscriber(topic, msg_type, self._on, queue_size=1000)

    def _on(self, msg):
        with self.lock:
            self.messages.append(msg)
            self.lock.notify_all()

    def wait_until(self, predicate, what, guard_s=HANG_GUARD_S):
        """Blocks until predicate(messages) holds, woken by each message."""
        with self.lock:
            if not self.lock.wait_for(lambda: predicate(self.messages), timeout=guard_s):
                raise AssertionError("gave up waiting for " + what)

    def last(self):
        with self.lock:
            return self.messages[-1] if self.messages else None

    def all(self):
        with self.lock:
            return list(self.messages)

    def close(self):
        self.sub.unregister()


def quaternion_matrix(x, y, z, w):
    n = np.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def rigid(q, t):
    """4x4 from a quaternion (x, y, z, w fields) and a translation (x, y, z fields)."""
    T = np.eye(4)
    T[:3, :3] = quaternion_matrix(q.x, q.y, q.z, q.w)
    T[:3, 3] = [t.x, t.y, t.z]
    return T


def pose_matrix(pose):
    """geometry_msgs/Pose as 4x4."""
    return rigid(pose.orientation, pose.position)


def transform_matrix(tf):
    """geometry_msgs/Transform as 4x4."""
    return rigid(tf.rotation, tf.translation)


def read_tum(path):
    """{stamp: 4x4} of a TUM file."""
    poses = {}
    for row in np.atleast_2d(np.loadtxt(path)):
        T = np.eye(4)
        T[:3, :3] = quaternion_matrix(*row[4:8])
        T[:3, 3] = row[1:4]
        poses[round(row[0], 6)] = T
    return poses
