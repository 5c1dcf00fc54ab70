#!/usr/bin/env python3
"""The cost of the Python layer: ndtslam.register on a KITTI pair against the C++ match's own
time (RegisterResult time_s + target_time_s + verify_time_s), in the same run.
  PYTHONPATH=build/python /usr/bin/python3 bench/python_register.py [SOURCE TARGET] [REPEATS]"""
import statistics
import sys
import time

import ndtslam

here = __file__.rsplit("/", 2)[0]
source = sys.argv[1] if len(sys.argv) > 2 else here + "/tests/data/kitti00/seq/velodyne/000021.bin"
target = sys.argv[2] if len(sys.argv) > 2 else here + "/tests/data/kitti00/seq/velodyne/000020.bin"
repeats = int(sys.argv[-1]) if len(sys.argv) in (2, 4) else 30
a, b = ndtslam.read_scan(source), ndtslam.read_scan(target)
call, inner = [], []
for _ in range(repeats):
    t0 = time.perf_counter()
    r = ndtslam.register(a, b)
    call.append(time.perf_counter() - t0)
    inner.append(r.time_s + r.target_time_s + r.verify_time_s)
c, m = statistics.median(call), statistics.median(inner)
print("register through Python: %.2f ms per call (median of %d), the C++ match %.2f ms, "
      "the rest (arrays, voxel grid) %.2f ms, ratio %.2fx" % (1e3 * c, repeats, 1e3 * m, 1e3 * (c - m), c / m))
