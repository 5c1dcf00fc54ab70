"""`ndtslam view` in headless Chromium (Debian's chromium, software WebGL): the page loads
without a JavaScript error, draws the map and the trajectory, and puts a known point where a
pinhole camera computed here says it lands."""
import base64
import json
import math
import os
import shutil
import subprocess

import numpy as np
import pytest

CLI = os.environ["NDTSLAM_CLI"]
SEQ = os.path.join(os.environ["NDTSLAM_TEST_DATA"], "kitti00", "seq")
CHROMIUM = shutil.which("chromium")
if not CHROMIUM:
    pytest.skip("chromium is not installed (scripts/setup installs it)", allow_module_level=True)
from matplotlib import image  # noqa: E402

from devtools import DevTools  # noqa: E402

W, H, FOV_DEG = 800, 600, 50.0  # the page's camera: 50 deg vertical field of view


def chromium(page, *args):
    flags = [CHROMIUM, "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
             "--window-size=%d,%d" % (W, H), "--virtual-time-budget=20000", *args, "file://" + page]
    return subprocess.run(flags, capture_output=True, text=True, timeout=300)


def page_state(html, fragment=""):
    """The page's title and status line after it loaded (the page reports into both)."""
    dom = chromium(str(html) + fragment, "--dump-dom").stdout
    title = dom.split("<title>")[1].split("</title>")[0]
    status = dom.split('<div id="status">')[1].split("</div>")[0]
    return title, status


def screenshot(html, fragment, path):
    chromium(str(html) + fragment, "--screenshot=" + str(path))
    return (image.imread(str(path))[:, :, :3] * 255).round().astype(int)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp("view")
    subprocess.run([CLI, "run", SEQ, "--quiet", "--out", str(d / "run")], check=True)
    subprocess.run([CLI, "eval", "--estimate", str(d / "run" / "trajectory.tum"), "--gt", os.path.join(SEQ, "poses.txt"),
                    "--reliability", str(d / "run" / "reliability.csv"), "--quiet", "--out", str(d / "eval")], check=True)
    return d


def view(run, name, *args):
    out = run / name
    done = subprocess.run([CLI, "view", str(run / "run"), "--out", str(out), *args], capture_output=True, text=True)
    if "three.js is not there" in done.stderr:
        pytest.skip("the build could not fetch three.js (CMake said why)")
    assert done.returncode == 0, done.stderr
    return out


def project(point, eye, target):
    """Pixel of `point` for a camera at `eye` looking at `target`, z up (three.js lookAt)."""
    eye, target, point = map(np.asarray, (eye, target, point))
    back = (eye - target) / np.linalg.norm(eye - target)
    right = np.cross([0, 0, 1], back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    d = point - eye
    xc, yc, zc = d @ right, d @ up, d @ back
    f = 1.0 / math.tan(math.radians(FOV_DEG) / 2)
    xn, yn = f * xc / (-zc) / (W / H), f * yc / (-zc)
    return (xn + 1) / 2 * W, (1 - yn) / 2 * H


def test_the_view_of_a_run_with_its_eval_loads_and_draws_the_map_and_trajectory(run, tmp_path):
    html = view(run, "view.html", "--eval", str(run / "eval"))
    title, status = page_state(html)
    assert title == "ndtslam view: ready", status
    empty = (np.abs(screenshot(html, "#view=top", tmp_path / "top.png") - [16, 20, 24]).sum(axis=2) > 30).mean()
    assert empty > 0.2  # map points cover a fifth of an empty canvas at least

    # Without an eval, reliable poses are drawn in pure #00ff66: the trajectory is on screen.
    plain = view(run, "plain.html")
    title, status = page_state(plain)
    assert title == "ndtslam view: ready" and "no eval folder" in status
    pixels = screenshot(plain, "#view=top", tmp_path / "plain.png")
    track = (np.abs(pixels - [0, 255, 102]).sum(axis=2) < 40).sum()
    assert track > 100, track
    # NDTSLAM_VIEW_SHOT=PATH: the README's screenshot, the view as it opens.
    if os.environ.get("NDTSLAM_VIEW_SHOT"):
        screenshot(html, "", tmp_path / "shot.png")
        shutil.copy(tmp_path / "shot.png", os.environ["NDTSLAM_VIEW_SHOT"])


def test_a_known_camera_puts_the_start_where_a_pinhole_camera_says(run, tmp_path):
    html = view(run, "view.html", "--eval", str(run / "eval"))
    eye, target = (-40.0, -30.0, 50.0), (10.0, 5.0, 0.0)
    pixels = screenshot(html, "#camera=%g,%g,%g,%g,%g,%g" % (*eye, *target), tmp_path / "camera.png")
    magenta = np.argwhere((pixels[:, :, 0] > 200) & (pixels[:, :, 1] < 80) & (pixels[:, :, 2] > 200))
    assert len(magenta) > 20
    v, u = magenta.mean(axis=0)
    eu, ev = project((0.0, 0.0, 0.0), eye, target)  # the run's frame is the first scan's: the start is 0
    assert abs(u - eu) < 4 and abs(v - ev) < 4, ((u, v), (eu, ev))


def test_a_click_on_the_start_shows_its_time_error_radius_and_verdict(run):
    html = view(run, "view.html", "--eval", str(run / "eval"))
    eye, target = (-40.0, -30.0, 50.0), (10.0, 5.0, 0.0)
    tools = DevTools()
    try:
        session = tools.open("file://%s#camera=%g,%g,%g,%g,%g,%g" % (html, *eye, *target), W, H)
        assert tools.wait_until_ready(session) == "ndtslam view: ready"
        u, v = project((0.0, 0.0, 0.0), eye, target)
        tools.click(session, u, v)
        info = tools.evaluate(session, "document.getElementById('info').textContent")
        # The first pose: time 0, no error (the eval's alignment is there), the first scan's radius,
        # and a keyframe (the graph's first node).
        assert info.startswith("t 0.00 s, 3D error 0.000 m, radius95 ") and info.endswith("reliable, keyframe"), info
        tools.click(session, 5, H - 5)  # far from the trajectory: the info stays
        assert tools.evaluate(session, "document.getElementById('info').textContent") == info
    finally:
        tools.close()


def page_data(html):
    return json.loads(open(html).read().split('<script type="application/json" id="data">')[1].split("</script>")[0])


def pcd_xyz(path):
    """x y z of a binary PCD of three float32 fields (as run writes map.pcd)."""
    raw = open(path, "rb").read()
    head, body = raw.split(b"DATA binary\n", 1)
    assert b"FIELDS x y z\n" in head
    return np.frombuffer(body, dtype="<f4").reshape(-1, 3).astype(float)


def test_the_maps_tiles_give_back_its_points_within_4_mm(run):
    data = page_data(view(run, "small.html", "--max-points", "1000"))
    expected = pcd_xyz(run / "run" / "map.pcd")
    expected = expected[::-(-len(expected) // 1000)]  # every k-th, k the fewest that keeps 1000
    q = np.frombuffer(base64.b64decode(data["map_b64"]), dtype="<u2").reshape(-1, 3).astype(float)
    decoded, first = [], 0
    for tile in data["map_tiles"]:
        part = q[first:first + tile["points"]]
        first += tile["points"]
        decoded.append(np.array(data["origin"]) + np.array(tile["offset"]) + part / 65535.0 * np.array(tile["scale"]))
    decoded = np.vstack(decoded)
    assert first == len(q) == len(expected) == data["map_points"]
    nearest = np.sqrt(((decoded[:, None, :] - expected[None, :, :]) ** 2).sum(axis=2)).min(axis=1)
    assert nearest.max() < 0.004, nearest.max()


def keyframe_times(run_dir):
    rows = np.genfromtxt(run_dir / "reliability.csv", delimiter=",", names=True)
    return rows["t"][rows["keyframe"] == 1]


def test_keyframes_are_the_runs_and_drawn_as_white_rings(run, tmp_path):
    html = view(run, "view.html")
    data = page_data(html)
    shown = [p[0] for p in data["poses"] if p[8]]
    expected = keyframe_times(run / "run")
    assert 2 <= len(expected) < len(data["poses"])  # 31 frames over about 25 m, a keyframe every 3 m
    assert np.allclose(shown, expected)
    # Loops name keyframes: each accepted loop's ends are keyframes.
    loops = np.genfromtxt(run / "run" / "loops.csv", delimiter=",", names=True, ndmin=1)
    for row in loops[loops["accepted"] == 1] if loops.size else []:
        assert np.isclose(expected, row["from_t"]).any() and np.isclose(expected, row["to_t"]).any()
    pixels = screenshot(html, "#view=top", tmp_path / "kf.png")
    white = ((pixels >= 250).all(axis=2)).sum()
    assert white >= 10 * len(expected), (white, len(expected))  # a ring of 9 px around a 6 px dot each


def test_follow_the_car_keeps_the_camera_behind_and_above_the_pose_it_follows(run):
    html = view(run, "view.html")
    track = np.loadtxt(run / "run" / "trajectory.tum")[:, 1:4]
    track -= track[0]  # the page's frame: relative to the start
    tools = DevTools()
    try:
        session = tools.open("file://%s" % html, W, H)
        assert tools.wait_until_ready(session) == "ndtslam view: ready"
        tools.evaluate(session, "document.getElementById('view-follow').click()")
        frames = "new Promise((done) => { let n = 0; const f = () => ++n < 10 ? requestAnimationFrame(f) : done(1); f(); })"
        seen = []
        for _ in range(3):
            tools.evaluate(session, frames, await_promise=True)
            state = tools.evaluate(session, "JSON.stringify({i: window.ndtslamView.following(), "
                                            "eye: window.ndtslamView.camera.position.toArray(), "
                                            "target: window.ndtslamView.target.toArray()})")
            seen.append(json.loads(state))
        for s in seen:
            assert s["i"] >= 0, seen  # half a pose a frame: still following
            i = int(math.floor(s["i"] - 0.5))  # the pose the last frame drew (it then stepped half a pose)
            eye, target = np.array(s["eye"]), np.array(s["target"])
            car = track[i]
            way = (track[min(i + 10, len(track) - 1)] - car)[:2]
            way /= np.linalg.norm(way)  # the test drive never stands still
            ahead, behind = (target - car)[:2], (car - eye)[:2]
            # The camera is behind the car and above it, looking ahead along the way it drives.
            assert np.dot(ahead, way) > 0.99 * np.linalg.norm(ahead), s
            assert np.dot(behind, way) > 0.99 * np.linalg.norm(behind), s
            assert 20 < np.linalg.norm(behind) < 30 and eye[2] - car[2] > 10, s
        assert seen[0]["i"] < seen[1]["i"] < seen[2]["i"]
    finally:
        tools.close()


def test_a_map_of_ten_million_points_is_thinned_to_the_budget_and_loads(run, tmp_path):
    big = tmp_path / "big"
    shutil.copytree(run / "run", big)
    n = 10_000_000
    rng = np.random.default_rng(1)
    xyz = rng.uniform([-50, -50, -2], [150, 50, 10], size=(n, 3)).astype("<f4")
    with open(big / "map.pcd", "wb") as f:
        f.write(("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH %d\nHEIGHT 1\n"
                 "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA binary\n" % (n, n)).encode())
        f.write(xyz.tobytes())
    out = tmp_path / "big.html"
    done = subprocess.run([CLI, "view", str(big), "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    data = page_data(out)
    assert data["map_points"] == 2_000_000  # every 5th of 10 million: the default budget
    title, status = page_state(out)
    assert title == "ndtslam view: ready" and "every 5th of 10000000 points" in status, status


def test_hostile_runs_give_a_message_in_the_page_or_one_line(run, tmp_path):
    # A map over the budget is decimated, and the page says so.
    small = view(run, "small.html", "--max-points", "1000")
    title, status = page_state(small)
    header = open(run / "run" / "map.pcd", "rb").read(400).decode(errors="replace")
    points = int(header.split("POINTS ")[1].split()[0])
    stride = -(-points // 1000)  # the fewest every-k-th that keeps at most 1000
    assert title == "ndtslam view: ready" and "every %d" % stride in status and "--max-points" in status, status
    # An empty map (no finite point): the trajectory alone, said in the page.
    empty = tmp_path / "empty"
    shutil.copytree(run / "run", empty)
    with open(empty / "map.pcd", "w") as f:
        f.write("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\nnan nan nan\nnan nan nan\n")
    out = tmp_path / "empty.html"
    assert subprocess.run([CLI, "view", str(empty), "--out", str(out)]).returncode == 0
    title, status = page_state(out)
    assert title == "ndtslam view: ready" and "no finite points" in status
    # NaN in the trajectory, a missing folder, no --out: one line, exit 2, nothing written.
    broken = tmp_path / "broken"
    shutil.copytree(run / "run", broken)
    lines = open(broken / "trajectory.tum").read().splitlines()
    lines[3] = " ".join(["nan" if i == 1 else w for i, w in enumerate(lines[3].split())])
    open(broken / "trajectory.tum", "w").write("\n".join(lines) + "\n")
    for args, needle in [([str(broken)], "trajectory.tum"), ([str(tmp_path / "nothing")], "nothing"),
                         ([str(run / "run"), "--eval", str(tmp_path / "nothing")], "errors.csv")]:
        target = tmp_path / "x.html"
        done = subprocess.run([CLI, "view", *args, "--out", str(target)], capture_output=True, text=True)
        assert done.returncode == 2 and needle in done.stderr and len(done.stderr.splitlines()) == 1, done.stderr
        assert not target.exists()
    done = subprocess.run([CLI, "view", str(run / "run")], capture_output=True, text=True)
    assert done.returncode == 2 and "--out" in done.stderr
