#!/usr/bin/python3
"""Writes the ROS1 bags of the test suite (run by ctest; needs Debian's python3-rosbag,
python3-sensor-msgs and python3-nav-msgs). Every cloud follows one formula, so the C++ test can
check every decoded value without reading anything back from here:

  scan s, point k:  x = 1 + 0.5 k + s,  y = -2 + 0.25 k,  z = 0.125 k - 1
                    intensity = k % 200,  time = k * 1e-4 s from the stamp
  stamp of scan s:  1600000000 + 0.1 s  (bag receive time 0.05 s later)
  in layouts marked 'nan', points with k % 5 == 3 are NaN (organized padding)

Usage: make_bags.py OUTDIR
"""
import math
import os
import struct
import sys

import genpy
import rosbag
from nav_msgs.msg import Odometry
from sensor_msgs.msg import NavSatFix, NavSatStatus, PointCloud2, PointField
from std_msgs.msg import String

N = 40       # points a scan
SCANS = 3
T0 = 1600000000.0

F = PointField
FMT = {F.INT8: 'b', F.UINT8: 'B', F.INT16: 'h', F.UINT16: 'H', F.INT32: 'i', F.UINT32: 'I',
       F.FLOAT32: 'f', F.FLOAT64: 'd'}


def value(name, s, k, stamp):
    if name == 'x':
        return 1 + 0.5 * k + s
    if name == 'y':
        return -2 + 0.25 * k
    if name == 'z':
        return 0.125 * k - 1
    if name in ('intensity', 'i', 'reflectivity'):
        return k % 200
    if name == 'ring':
        return k % 32
    return 0


def cloud(s, fields, point_step, big=False, height=1, row_pad=0, nan=False, time_field=None):
    """fields: list of (name, offset, datatype)."""
    stamp = T0 + 0.1 * s
    width = N // height
    row_step = width * point_step + row_pad
    end = '>' if big else '<'
    data = bytearray(height * row_step)
    for r in range(height):
        for c in range(width):
            k = r * width + c
            base = r * row_step + c * point_step
            for name, off, dt in fields:
                if name == time_field[0] if time_field else False:
                    kind = time_field[1]
                    if kind == 'sec':
                        v = k * 1e-4
                    elif kind == 'ns':
                        v = k * 100000
                    else:  # absolute seconds
                        v = stamp + k * 1e-4
                else:
                    v = value(name, s, k, stamp)
                    if nan and k % 5 == 3 and name in ('x', 'y', 'z'):
                        v = float('nan')
                struct.pack_into(end + FMT[dt], data, base + off, v)
    m = PointCloud2()
    m.header.stamp = genpy.Time.from_sec(stamp)
    m.header.frame_id = 'velodyne'
    m.height = height
    m.width = width
    m.fields = [PointField(n, o, dt, 1) for n, o, dt in fields]
    m.is_bigendian = big
    m.point_step = point_step
    m.row_step = row_step
    m.data = bytes(data)
    m.is_dense = not nan
    return m


def write(path, compression, topics):
    """topics: {topic: [msgs]}; written interleaved in stamp order."""
    with rosbag.Bag(path, 'w', compression=compression) as b:
        items = []
        for topic, msgs in topics.items():
            for m in msgs:
                items.append((m.header.stamp.to_sec() if hasattr(m, 'header') else T0, topic, m))
        items.sort(key=lambda x: x[0])
        for t, topic, m in items:
            b.write(topic, m, genpy.Time.from_sec(t + 0.05))


def main(out):
    os.makedirs(out, exist_ok=True)
    # Velodyne driver layout: float32 x y z intensity, uint16 ring, float32 time; uncompressed.
    velo = [('x', 0, F.FLOAT32), ('y', 4, F.FLOAT32), ('z', 8, F.FLOAT32), ('intensity', 16, F.FLOAT32),
            ('ring', 20, F.UINT16), ('time', 24, F.FLOAT32)]
    write(f'{out}/velodyne.bag', 'none',
          {'/velodyne_points': [cloud(s, velo, 32, time_field=('time', 'sec')) for s in range(SCANS)]})
    # float64 coordinates, big endian, gaps in the point and padding at the end of each row,
    # uint8 intensity, no time; bz2 chunks.
    f64 = [('intensity', 1, F.UINT8), ('z', 24, F.FLOAT64), ('x', 8, F.FLOAT64), ('y', 16, F.FLOAT64)]
    write(f'{out}/float64_be.bag', 'bz2',
          {'/points': [cloud(s, f64, 40, big=True, height=4, row_pad=12) for s in range(SCANS)]})
    # Ouster-like organized cloud with NaN padding: float32 x y z, float32 intensity, uint32
    # t in ns, uint16 reflectivity, uint8 ring; lz4 chunks.
    ouster = [('x', 0, F.FLOAT32), ('y', 4, F.FLOAT32), ('z', 8, F.FLOAT32), ('intensity', 16, F.FLOAT32),
              ('t', 20, F.UINT32), ('reflectivity', 24, F.UINT16), ('ring', 26, F.UINT8)]
    write(f'{out}/ouster_nan.bag', 'lz4',
          {'/os_cloud_node/points': [cloud(s, ouster, 48, height=8, nan=True, time_field=('t', 'ns'))
                                     for s in range(SCANS)]})
    # Hesai-like absolute float64 timestamps, int16 coordinates in metres are not a thing:
    # float32 xyz, uint16 intensity, float64 timestamp (absolute seconds).
    hesai = [('x', 0, F.FLOAT32), ('y', 4, F.FLOAT32), ('z', 8, F.FLOAT32), ('intensity', 12, F.UINT16),
             ('timestamp', 16, F.FLOAT64)]
    write(f'{out}/hesai.bag', 'lz4',
          {'/hesai/pandar': [cloud(s, hesai, 24, time_field=('timestamp', 'abs')) for s in range(SCANS)]})

    # Two cloud topics, GNSS and odometry: topic selection and ground truth.
    fixes, odoms = [], []
    for k in range(5):
        f = NavSatFix()
        f.header.stamp = genpy.Time.from_sec(T0 + k)
        f.status.status = NavSatStatus.STATUS_FIX if k != 2 else NavSatStatus.STATUS_NO_FIX
        f.latitude = 22.3 + 1e-5 * k
        f.longitude = 114.17 + 2e-5 * k
        f.altitude = 10.0 + 0.1 * k
        f.position_covariance = [0.04, 0, 0, 0, 0.09, 0, 0, 0, 0.25]
        f.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
        fixes.append(f)
        o = Odometry()
        o.header.stamp = genpy.Time.from_sec(T0 + 0.5 * k)
        o.header.frame_id = 'map'
        o.pose.pose.position.x = 2.0 * k
        o.pose.pose.position.y = -1.0 * k
        o.pose.pose.position.z = 0.5
        yaw = 0.1 * k
        o.pose.pose.orientation.z = math.sin(yaw / 2)
        o.pose.pose.orientation.w = math.cos(yaw / 2)
        odoms.append(o)
    write(f'{out}/multi.bag', 'lz4',
          {'/velodyne_points': [cloud(s, velo, 32, time_field=('time', 'sec')) for s in range(SCANS)],
           '/other_points': [cloud(s, velo, 32) for s in range(SCANS)],
           '/fix': fixes, '/odom': odoms})
    # A topic of the wrong type.
    with rosbag.Bag(f'{out}/string.bag', 'w') as b:
        b.write('/velodyne_points', String(data='not a cloud'), genpy.Time.from_sec(T0))
    # A layout that does not fit its data: point_step smaller than the z field's end.
    bad = cloud(0, velo, 32)
    bad.point_step = 8
    bad.row_step = 8 * bad.width
    write(f'{out}/bad_layout.bag', 'none', {'/velodyne_points': [bad]})


if __name__ == '__main__':
    main(sys.argv[1])
