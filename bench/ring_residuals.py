#!/usr/bin/env python3
"""How far each laser of a full-resolution HDL-64E scan points off the elevation its points are
reported at, read from the road. A laser whose ray is delta above its reported elevation puts
its ring on a flat road range x delta too low, so each ring's median height above a smooth fit
of the road ahead (and behind), divided by its median range, is that laser's residual plus
what the road itself does there. The same laser seen ahead and behind gives two readings: they
agree where the residual dominates.

  /usr/bin/python3 bench/ring_residuals.py order|elevation SCAN.bin...

order: the points are stored ring by ring, each a sweep (KITTI's velodyne files, the sensor
1.73 m above the road); elevation: rings from the lasers' elevations in the scenario.json beside
velodyne/ (ndtslam simulate's files, sensor at the origin)."""
import json
import os
import sys

import numpy as np

KITTI_MOUNT_HEIGHT = 1.73  # m


def rings_by_order(p):
    azimuth = np.arctan2(p[:, 1], p[:, 0])
    starts = np.where(np.diff(azimuth) < -np.pi)[0] + 1
    return [r for r in np.split(np.arange(len(p)), starts) if len(r) > 300]


def simulated_lidar(scan_file):
    """The reported laser elevations (deg) and the mount height of a simulated scan's sensor."""
    folder = os.path.dirname(os.path.dirname(os.path.abspath(scan_file)))
    with open(os.path.join(folder, "scenario.json")) as f:
        lidar = json.load(f)["lidar"]
    bias = lidar["elevation_bias_deg"]
    return [e + bias for e in lidar["elevations_deg"]], lidar["mount_height_m"]


def rings_by_elevation(p, elevations_deg):
    e = np.degrees(np.arctan2(p[:, 2], np.hypot(p[:, 0], p[:, 1])))
    nearest = np.argmin(np.abs(e[:, None] - np.array(elevations_deg)[None, :]), axis=1)
    return [np.where(nearest == i)[0] for i in range(len(elevations_deg))]


def road_terms(q):
    return np.stack([np.ones(len(q)), q[:, 0], q[:, 0] ** 2, q[:, 1], q[:, 1] ** 2], 1)


def residuals_deg(p, rings, side, mount_height):
    """Per ring: its residual (deg) on the road 5-30 m to one side, |y| < 3 m."""
    x = p[:, 0] * side
    road = (np.abs(p[:, 1]) < 3.0) & (x > 5) & (x < 30) & (np.abs(p[:, 2] + mount_height) < 0.4)
    used = np.where(road)[0]
    for _ in range(3):  # the fit, then again without what is not road (kerbs, cars)
        c = np.linalg.lstsq(road_terms(p[used]), p[used, 2], rcond=None)[0]
        off = p[road, 2] - road_terms(p[road]) @ c
        used = np.where(road)[0][np.abs(off) < 0.05]
    height = p[:, 2] - road_terms(p) @ c
    keep = np.zeros(len(p), bool)
    keep[used] = True
    out = {}
    for i, ring in enumerate(rings):
        ring = ring[keep[ring]]
        if len(ring) >= 30:
            ranges = np.linalg.norm(p[ring], axis=1)
            out[i] = np.degrees(-np.median(height[ring]) / np.median(ranges))
    return out


def main(how, files):
    for f in files:
        p = np.fromfile(f, dtype=np.float32).reshape(-1, 4)[:, :3].astype(float)
        if how == "order":
            rings, height = rings_by_order(p), KITTI_MOUNT_HEIGHT
        else:
            elevations, height = simulated_lidar(f)
            rings = rings_by_elevation(p, elevations)
        ahead, behind = residuals_deg(p, rings, 1, height), residuals_deg(p, rings, -1, height)
        both = sorted(set(ahead) & set(behind))
        a, b = np.array([ahead[i] for i in both]), np.array([behind[i] for i in both])
        print("%s: %d rings on the road both ways; residual sd %.3f deg (ahead %.3f, behind %.3f), "
              "ahead/behind correlation %.2f"
              % (f, len(both), ((a + b) / 2).std(), a.std(), b.std(), np.corrcoef(a, b)[0, 1]))


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[1] not in ("order", "elevation"):
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2:])
