#!/usr/bin/python3
"""Writes the seed corpora of the fuzz targets (fuzz/corpus/TARGET/gen-*): at least 20 valid,
varied inputs each, from fixed seeds, so that the corpora can be regenerated and reviewed.
Hand-made seeds (files not named gen-*) are kept.

usage: fuzz/make_corpus.py NDTSLAM_BINARY   (the CLI writes the scenario.json seeds, the build's\n       fuzz/shapefile_seeds the Shapefiles)
Needs python3-rosbag for the bag seeds (skipped with a message without it)."""
import json
import math
import os
import random
import struct
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
rng = random.Random(20261222)


def write(target, name, data):
    folder = os.path.join(HERE, "corpus", target)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "gen-" + name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def points(n):
    return [(rng.uniform(-60, 60), rng.uniform(-60, 60), rng.uniform(-3, 10), rng.uniform(0, 1)) for _ in range(n)]


def pcd(n, fields, encoding, kind="F", size=4, height=1):
    pts = points(n * height)
    head = ("# .PCD v0.7\nVERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\nWIDTH %d\nHEIGHT %d\n"
            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA %s\n") % (
        " ".join(fields), " ".join([str(size)] * len(fields)), " ".join([kind] * len(fields)),
        " ".join(["1"] * len(fields)), n, height, n * height, encoding)
    if encoding == "ascii":
        return (head + "".join(" ".join("%.4f" % v for v in p[:len(fields)]) + "\n" for p in pts)).encode()
    fmt = "<" + ("f" if size == 4 else "d") * len(fields)
    return head.encode() + b"".join(struct.pack(fmt, *p[:len(fields)]) for p in pts)


def ply(n, binary, with_intensity, kind="float"):
    names = ["x", "y", "z"] + (["intensity"] if with_intensity else [])
    head = "ply\nformat %s 1.0\nelement vertex %d\n%send_header\n" % (
        "binary_little_endian" if binary else "ascii", n, "".join("property %s %s\n" % (kind, k) for k in names))
    pts = points(n)
    if not binary:
        return (head + "".join(" ".join("%.4f" % v for v in p[:len(names)]) + "\n" for p in pts)).encode()
    fmt = "<" + ("f" if kind == "float" else "d") * len(names)
    return head.encode() + b"".join(struct.pack(fmt, *p[:len(names)]) for p in pts)


def pointcloud():
    for i, (n, fields, enc, kind, size, h) in enumerate([
            (5, "xyz", "ascii", "F", 4, 1), (12, "xyz", "binary", "F", 4, 1), (7, "xyzi", "ascii", "F", 4, 1),
            (30, "xyzi", "binary", "F", 4, 1), (9, "xyz", "binary", "F", 8, 1), (4, "xyz", "ascii", "F", 8, 2),
            (16, "xyzi", "binary", "F", 4, 4), (1, "xyz", "ascii", "F", 4, 1)]):
        names = {"xyz": ["x", "y", "z"], "xyzi": ["x", "y", "z", "intensity"]}[fields]
        write("pointcloud", "pcd%d" % i, b"\x00" + pcd(n, names, enc, kind, size, h))
    for i, (n, binary, inten, kind) in enumerate([(3, False, False, "float"), (10, True, False, "float"),
                                                   (6, False, True, "float"), (25, True, True, "float"),
                                                   (8, True, False, "double"), (2, False, True, "double")]):
        write("pointcloud", "ply%d" % i, b"\x01" + ply(n, binary, inten, kind))
    for i, n in enumerate([1, 2, 7, 40, 100, 3]):
        stride = 16 if i % 3 else 12
        data = b"".join(struct.pack("<ffff", *p)[:stride] for p in points(n))
        write("pointcloud", "bin%d" % i, b"\x02" + data)


def pose_rows(n):
    rows, x, y, yaw = [], 0.0, 0.0, rng.uniform(-3, 3)
    for k in range(n):
        yaw += rng.uniform(-0.05, 0.05)
        x, y = x + 0.8 * math.cos(yaw), y + 0.8 * math.sin(yaw)
        rows.append((0.1 * k, x, y, rng.uniform(-0.1, 0.1), yaw))
    return rows


def trajectory():
    for i in range(6):
        lines = ["# t x y z qx qy qz qw"] if i % 2 else []
        for t, x, y, z, yaw in pose_rows(3 + 4 * i):
            lines.append("%.3f %.4f %.4f %.4f 0 0 %.6f %.6f" % (t, x, y, z, math.sin(yaw / 2), math.cos(yaw / 2)))
        write("trajectory", "tum%d" % i, "\x00" + "\n".join(lines) + "\n")
    for i in range(6):
        lines = []
        for t, x, y, z, yaw in pose_rows(2 + 3 * i):
            c, s = math.cos(yaw), math.sin(yaw)
            lines.append(" ".join("%.6e" % v for v in (c, 0, s, x, 0, 1, 0, z, -s, 0, c, y)))
        write("trajectory", "kitti%d" % i, "\x01" + "\n".join(lines) + "\n")
    for i in range(6):
        lines = ["time,lat,lon,h,roll,pitch,heading"] if i % 2 else []
        lat, lon = 22.30 + 0.01 * i, 114.17 + 0.01 * i
        for k in range(4 + 3 * i):
            lines.append("%.2f,%.8f,%.8f,%.3f,%.2f,%.2f,%.2f" % (k * 0.5, lat + 1e-5 * k, lon + 2e-5 * k, 5 + 0.1 * k,
                                                                 0.1, -0.2, 30 + k))
        write("trajectory", "gnss%d" % i, "\x02" + "\n".join(lines) + "\n")
    for i in range(6):
        lines = []
        for k in range(3 + 2 * i):
            lines.append("%.1f %d %d %.3f %d %d %.3f %.2f" % (k * 1.0, 22, 18, 10 + 0.01 * k, 114, 10, 5 + 0.02 * k, 3.0))
        write("trajectory", "dms%d" % i, "\x03" + "\n".join(lines) + "\n")


def config_keys(cli):
    rows = subprocess.run([cli, "run", "x", "--print-config-keys"], capture_output=True, text=True, check=True).stdout
    return [line.split("\t") for line in rows.splitlines()]


def nested_yaml(pairs):
    tree = {}
    for key, value in pairs:
        node = tree
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = value

    def emit(node, indent):
        out = ""
        for k, v in node.items():
            out += " " * indent + k + ":" + ("\n" + emit(v, indent + 2) if isinstance(v, dict) else " " + v + "\n")
        return out
    return emit(tree, 0)


def config(cli):
    keys = [k for k in config_keys(cli) if k[0] != "mode"]
    for i in range(22):
        chosen = rng.sample(keys, 1 + i % 12)
        pairs = [(k[0], k[1 + (i + j) % 2]) for j, k in enumerate(chosen)]
        head = "mode: %s\n" % ("paper" if i % 3 == 0 else "default") if i % 2 else ""
        write("config", "keys%d.yaml" % i, head + nested_yaml(pairs))


def ring(cx, cy, w, h):
    return [[cx, cy], [cx + w, cy], [cx + w, cy + h], [cx, cy + h], [cx, cy]]


def buildings():
    for i in range(22):
        feats = []
        for k in range(1 + i % 4):
            cx, cy = 114.17 + 0.0005 * k + 0.001 * i, 22.30 + 0.0004 * k
            outer = ring(cx, cy, 0.0002, 0.00015)
            props = [{"height": 10 + 3 * k}, {"building:levels": 2 + k}, {"height": "25.5"}, {}][(i + k) % 4]
            if i % 5 == 4:
                geom = {"type": "MultiPolygon", "coordinates": [[outer], [ring(cx + 0.0003, cy, 0.0001, 0.0001)]]}
            elif i % 5 == 3:
                geom = {"type": "Polygon", "coordinates": [outer, ring(cx + 0.00005, cy + 0.00005, 0.00005, 0.00005)]}
            elif i % 5 == 2:
                geom = {"type": "LineString", "coordinates": outer}
            else:
                geom = {"type": "Polygon", "coordinates": [outer]}
            feats.append({"type": "Feature", "properties": props, "geometry": geom})
        write("buildings", "fc%d.geojson" % i, json.dumps({"type": "FeatureCollection", "features": feats}))


def shapefiles(cli):
    """The buildings seeds as Shapefiles, written by GDAL (the build's fuzz/shapefile_seeds), half
    of them reprojected to UTM 50N so that the .prj varies."""
    tool = os.path.join(os.path.dirname(os.path.abspath(cli)), "fuzz", "shapefile_seeds")
    folder = os.path.join(HERE, "corpus", "buildings")
    sources = sorted(f for f in os.listdir(folder) if f.endswith(".geojson"))
    os.makedirs(os.path.join(HERE, "corpus", "shapefile"), exist_ok=True)
    for i, name in enumerate(sources):
        out = os.path.join(HERE, "corpus", "shapefile", "gen-" + name.replace(".geojson", ".shpz"))
        cmd = [tool, os.path.join(folder, name), out] + (["32650"] if i % 2 else [])
        subprocess.run(cmd, check=True)


def cityjson():
    for i in range(22):
        verts, objects = [], {}
        for k in range(1 + i % 3):
            base = len(verts)
            x0, y0, h = 1000 * k + 10 * i, 500 * k, 8 + 4 * k
            for z in (0, h):
                verts += [[x0, y0, z], [x0 + 20, y0, z], [x0 + 20, y0 + 15, z], [x0, y0 + 15, z]]
            bottom, top = [base + 3, base + 2, base + 1, base], [base + 4, base + 5, base + 6, base + 7]
            sides = [[base + a, base + (a + 1) % 4, base + 4 + (a + 1) % 4, base + 4 + a] for a in range(4)]
            surfaces = [[bottom], [top]] + [[s] for s in sides]
            lod = ["1", 1, "2.2", 2][(i + k) % 4]
            geom = ({"type": "Solid", "lod": lod, "boundaries": [surfaces]} if (i + k) % 2
                    else {"type": "MultiSurface", "lod": lod, "boundaries": surfaces})
            objects["b%d" % k] = {"type": "Building" if i % 4 else "BuildingPart", "geometry": [geom]}
        model = {"type": "CityJSON", "version": ["1.0", "1.1", "0.9"][i % 3], "CityObjects": objects}
        if i % 2:
            scale = 0.001
            model["transform"] = {"scale": [scale] * 3, "translate": [85000.0, 446000.0, 0.0]}
            model["vertices"] = [[int(v / scale) for v in p] for p in verts]
        else:
            model["vertices"] = [[p[0] + 85000.0, p[1] + 446000.0, p[2]] for p in verts]
        crs = "https://www.opengis.net/def/crs/EPSG/0/7415" if i % 3 else None
        model["metadata"] = {"referenceSystem": crs} if crs else {"crs": {"epsg": 28992}}
        write("cityjson", "city%d.json" % i, json.dumps(model))


def kml():
    for i in range(22):
        marks = []
        for k in range(1 + i % 3):
            cx, cy = 114.17 + 0.001 * i + 0.0004 * k, 22.30 + 0.0003 * k
            z = 12 + 5 * k
            coords = " ".join("%.6f,%.6f,%g" % (x, y, z) for x, y in ring(cx, cy, 0.0002, 0.0002))
            poly = ("<Polygon><extrude>1</extrude><altitudeMode>relativeToGround</altitudeMode><outerBoundaryIs>"
                    "<LinearRing><coordinates>%s</coordinates></LinearRing></outerBoundaryIs></Polygon>" % coords)
            geom = "<MultiGeometry>%s%s</MultiGeometry>" % (poly, poly) if (i + k) % 3 == 2 else poly
            data = ('<ExtendedData><Data name="height"><value>%g</value></Data></ExtendedData>' % z
                    if (i + k) % 2 else "")
            marks.append("<Placemark><name>b%d</name>%s%s</Placemark>" % (k, data, geom))
        write("kml", "doc%d.kml" % i, '<?xml version="1.0" encoding="UTF-8"?>\n<kml xmlns="http://www.opengis.net/kml/2.2">'
              "<Document>%s</Document></kml>\n" % "".join(marks))


def pointcloud2():
    """The target's layout: h, w, point_step, row_step (uint16), big-endian flag, field count - 1,
    then per field a byte (name = b % 8, datatype = 1 + (b // 8) % 8) and an offset byte, from
    byte 10; the data from byte 32. Names: x y z intensity time t timestamp ring."""
    layouts = [[(0, 7, 0), (1, 7, 4), (2, 7, 8)], [(0, 7, 0), (1, 7, 4), (2, 7, 8), (3, 7, 12)],
               [(0, 8, 0), (1, 8, 8), (2, 8, 16)], [(0, 7, 0), (1, 7, 4), (2, 7, 8), (4, 7, 12)],
               [(0, 7, 0), (1, 7, 4), (2, 7, 8), (5, 6, 12), (7, 4, 16)],
               [(0, 7, 0), (1, 7, 4), (2, 7, 8), (6, 8, 16)], [(0, 7, 0), (1, 7, 4), (2, 7, 8), (3, 2, 12), (7, 4, 14)]]
    fmt = {2: "B", 4: "H", 6: "I", 7: "f", 8: "d"}
    size = {2: 1, 4: 2, 6: 4, 7: 4, 8: 8}
    for i in range(21):
        fields = layouts[i % len(layouts)]
        big = i % 5 == 4
        step = max(off + size[dt] for _, dt, off in fields)
        width, height = 3 + i, 1 + i % 3
        head = struct.pack("<HHHH", height, width, step, step * width) + bytes([1 if big else 0, len(fields) - 1])
        for name, dt, off in fields:
            head += bytes([name + 8 * (dt - 1), off])
        head = head.ljust(32, b"\0")
        data = bytearray(step * width * height)
        for k in range(width * height):
            p = points(1)[0]
            for name, dt, off in fields:
                v = {0: p[0], 1: p[1], 2: p[2], 3: 100 * p[3]}.get(name, 0.0005 * k if name in (4, 5, 6) else k % 32)
                if name == 5:
                    v = int(5e4 * k)  # Ouster's t: ns
                v = int(v) if fmt[dt] in "BHI" else v
                struct.pack_into((">" if big else "<") + fmt[dt], data, off + k * step, v)
        write("pointcloud2", "layout%d.bin" % i, head + bytes(data))


def kitti():
    for i in range(21):
        n = 1 + i % 7
        poses = []
        for t, x, y, z, yaw in pose_rows(n):
            c, s = math.cos(yaw), math.sin(yaw)
            poses.append(" ".join("%.6e" % v for v in (c, 0, s, y, 0, 1, 0, z, -s, 0, c, x)))
        tr = "Tr: 4.276802e-04 -9.999672e-01 -8.084491e-03 -1.198459e-02 -7.210626e-03 8.081198e-03 " \
             "-9.999413e-01 -5.403984e-02 9.999738e-01 4.859485e-04 -7.206933e-03 -2.921968e-01"
        cameras = "".join("P%d: 7.188560e+02 0 6.071928e+02 %g 0 7.188560e+02 1.852157e+02 0 0 0 1 0\n" % (c, -386.1 * c)
                          for c in range(1 + i % 4))
        calib = (cameras + tr + "\n") if i % 2 else (tr + "\n" + cameras)
        times = "".join("%s\n" % ("%.6e" % (0.1036 * k) if i % 3 else "%.6f" % (0.1 * k)) for k in range(n))
        write("kitti", "folder%d" % i, "\n".join(poses) + "\n\0" + calib + "\0" + times)


def tables():
    columns = ["t", "U_t", "U_N", "U", "reliability_m", "radius95_m", "iterations", "converged", "matched_fraction",
               "degenerate", "distance_m", "moving_objects", "reliable", "inlier_fraction", "median_residual_m"]
    for i in range(11):
        n = 2 + 3 * i
        if i % 3 == 2:
            body = "t,radius_m\n" + "".join("%.2f,%.3f\n" % (0.1 * k, 0.05 * k) for k in range(n))
        else:
            cols = columns if i % 3 == 0 else columns[:6]
            body = ",".join(cols) + "\n" + "".join(",".join("%.4g" % (0.1 * k if c == "t" else rng.uniform(0, 2))
                                                            for c in cols) + "\n" for k in range(n))
        write("tables", "reliability%d.csv" % i, "\x00" + body)
    errors = "t,lateral_m,longitudinal_m,altitude_m,horizontal_m,error_3d_m,heading_deg,rpe_trans_m,rpe_rot_deg"
    for i in range(11):
        cols = errors.split(",") if i % 2 else ["t", "error_3d_m"]
        body = ",".join(cols) + "\n" + "".join(",".join("%.5g" % (0.1 * k if c == "t" else rng.uniform(-1, 3))
                                                        for c in cols) + "\n" for k in range(1 + 2 * i))
        write("tables", "errors%d.csv" % i, "\x01" + body)


def manifest():
    for i in range(21):
        entries = []
        for k in range(1 + i % 3):
            e = {"name": "drive-%d_%d" % (i, k), "input": "."}
            if i % 2:
                e["mode"] = "paper" if k % 2 else "default"
            if i % 3 == 1:
                e.update({"gt": ".", "gt_format": ["tum", "kitti", "gnss-csv"][k % 3], "align": "se3"})
            if i % 4 == 2:
                e["config"] = {"odometry": {"voxel": 0.3 + 0.1 * k}, "loop": {"enabled": bool(k % 2)}}
            if i % 5 == 3:
                e.update({"start": k, "count": 5 + k})
            entries.append(e)
        text = ""
        for e in entries:
            lines = json.dumps(e, indent=None)[1:-1]
            text += "- {" + lines + "}\n"
        write("manifest", "drives%d.yaml" % i, text)


def scenario(cli):
    presets = ["exp1-sparse-normal", "exp2-sparse-dense", "exp3-dense-normal", "exp4-dense-dense",
               "exp5-suburban-normal", "exp6-suburban-dense", "kitti-residential"]
    lidars = ["", "hdl64e", "vlp16", "os1-64"]
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(21):
            out = os.path.join(tmp, "s%d" % i)
            args = [cli, "simulate", "--scenario", presets[i % 7], "--seed", str(1 + i), "--duration", "0.2",
                    "--no-scans", "--quiet", "--out", out]
            if lidars[i % 4]:
                args += ["--lidar", lidars[i % 4]]
            subprocess.run(args, check=True, capture_output=True)
            with open(os.path.join(out, "scenario.json")) as f:
                write("scenario", "scenario%d.json" % i, f.read())


def results(cli):
    """summary.json of eval folders and run.json of runs, as the CLI writes them."""
    seq = os.path.join(HERE, "..", "tests", "data", "kitti00", "seq")
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(11):
            run, ev = os.path.join(tmp, "run%d" % i), os.path.join(tmp, "eval%d" % i)
            mode = ["--mode", "paper"] if i % 2 else []
            subprocess.run([cli, "run", seq, "--start", str(i), "--count", str(4 + i % 4), "--quiet", "--out", run]
                           + mode, check=True, capture_output=True)
            subprocess.run([cli, "eval", "--estimate", run + "/trajectory.tum", "--gt", seq + "/poses.txt",
                            "--align", ["initial", "se3", "none"][i % 3], "--reliability", run + "/reliability.csv",
                            "--quiet", "--out", ev], check=True, capture_output=True)
            with open(ev + "/summary.json") as f:
                write("results", "summary%d.json" % i, "\x00" + f.read())
            with open(run + "/run.json") as f:
                write("results", "run%d.json" % i, "\x01" + f.read())


def rosbags():
    try:
        import rosbag  # noqa: F401
    except ImportError:
        print("make_corpus: no python3-rosbag: the rosbag seeds are not written", file=sys.stderr)
        return
    sys.path.insert(0, os.path.join(HERE, "..", "tests", "data", "bags"))
    import make_bags
    F = make_bags.F
    layouts = [[("x", 0, F.FLOAT32), ("y", 4, F.FLOAT32), ("z", 8, F.FLOAT32)],
               [("x", 0, F.FLOAT32), ("y", 4, F.FLOAT32), ("z", 8, F.FLOAT32), ("intensity", 12, F.FLOAT32)],
               [("x", 0, F.FLOAT32), ("y", 4, F.FLOAT32), ("z", 8, F.FLOAT32), ("intensity", 16, F.FLOAT32),
                ("ring", 20, F.UINT16), ("time", 24, F.FLOAT32)],
               [("x", 0, F.FLOAT64), ("y", 8, F.FLOAT64), ("z", 16, F.FLOAT64), ("t", 24, F.UINT32)]]
    steps = [12, 16, 32, 32]
    times = [None, None, ("time", "sec"), ("t", "ns")]
    with tempfile.TemporaryDirectory() as tmp:
        make_bags.main(tmp)  # the test suite's bags: every layout the reader knows
        for name in sorted(os.listdir(tmp)):
            with open(os.path.join(tmp, name), "rb") as f:
                write("rosbag", name, f.read())
        for i in range(14):
            k = i % 4
            make_bags.N = 4 + 4 * (i % 3)  # points a scan (a multiple of the height below)
            scans = [make_bags.cloud(s, layouts[k], steps[k], big=i % 5 == 4, height=1 + (i % 2),
                                     time_field=times[k]) for s in range(1 + i % 3)]
            path = os.path.join(tmp, "var%d.bag" % i)
            make_bags.write(path, ["none", "bz2", "lz4"][i % 3], {["/velodyne_points", "/points"][i % 2]: scans})
            with open(path, "rb") as f:
                write("rosbag", "var%d.bag" % i, f.read())


def main(cli):
    pointcloud()
    trajectory()
    config(cli)
    buildings()
    shapefiles(cli)
    cityjson()
    kml()
    pointcloud2()
    kitti()
    tables()
    manifest()
    scenario(cli)
    results(cli)
    rosbags()


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
