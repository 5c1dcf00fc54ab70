"""ndtslam.register against `ndtslam register`, and its handling of numpy arrays."""
import json
import subprocess
import threading

import numpy as np
import pytest

import ndtslam
from common import CLI, SEQ, scan_path, cli


def test_register_equals_the_cli_bit_for_bit():
    printed = json.loads(cli("register", scan_path(21), scan_path(20)))
    got = ndtslam.register(ndtslam.read_scan(scan_path(21)), ndtslam.read_scan(scan_path(20)))
    assert np.array_equal(got.transform, np.array(printed["transform"]))
    assert got.reliable == printed["reliable"] and got.converged == printed["converged"]
    assert got.iterations == printed["iterations"]
    assert got.hessian.shape == (6, 6) and np.array_equal(got.hessian, np.array(printed["hessian"]))
    assert got.source_points == printed["source_points"]


def test_every_cli_option_is_an_argument_with_the_same_effect():
    args = ["--resolution", "4,2", "--coarse-stride", "2", "--neighbors", "direct7", "--epsilon", "0.02",
            "--step", "0.2", "--max-iterations", "20", "--min-points", "6", "--eigen-ratio", "0.02",
            "--outlier-ratio", "0.4", "--voxel", "0.3", "--no-verify"]
    printed = json.loads(cli("register", scan_path(22), scan_path(20), *args))
    got = ndtslam.register(ndtslam.read_scan(scan_path(22)), ndtslam.read_scan(scan_path(20)), resolutions=[4, 2],
                           coarse_stride=2, neighbors="direct7", epsilon=0.02, step=0.2, max_iterations=20,
                           min_points=6, eigen_ratio=0.02, outlier_ratio=0.4, voxel=0.3, verify=False)
    assert np.array_equal(got.transform, np.array(printed["transform"]))
    assert got.iterations == printed["iterations"] and got.source_points == printed["source_points"]
    # Without the options the same pair matches differently: the options were not ignored.
    plain = ndtslam.register(ndtslam.read_scan(scan_path(22)), ndtslam.read_scan(scan_path(20)))
    assert plain.iterations != got.iterations or not np.array_equal(plain.transform, got.transform)


@pytest.mark.parametrize("flag,argument,value", [
    ("--epsilon", "epsilon", 0), ("--step", "step", -1), ("--max-iterations", "max_iterations", 0),
    ("--min-points", "min_points", 2), ("--eigen-ratio", "eigen_ratio", 2), ("--outlier-ratio", "outlier_ratio", 1),
    ("--threads", "threads", 0), ("--coarse-stride", "coarse_stride", 0), ("--voxel", "voxel", -1)])
def test_a_bad_setting_has_the_clis_message(flag, argument, value):
    done = subprocess.run([CLI, "register", scan_path(21), scan_path(20), flag, str(value)],
                          capture_output=True, text=True)
    assert done.returncode == 2
    problem = done.stderr.strip().split(flag + ": ", 1)[1]
    with pytest.raises(ValueError) as raised:
        ndtslam.register(np.zeros((5, 3)), np.zeros((5, 3)), **{argument: value})
    assert str(raised.value) == argument + ": " + problem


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
