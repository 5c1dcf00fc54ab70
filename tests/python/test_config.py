"""The configuration classes and dicts against `ndtslam run --print-config`."""
import ast
import dataclasses
import json
import os

import numpy as np
import pytest

import ndtslam
from common import SEQ, cli


def cli_keys():
    """run --print-config-keys: key, default mode's value, paper mode's value, meaning."""
    rows = [line.split("\t") for line in cli("run", "x", "--print-config-keys").splitlines()]
    return {r[0]: r[1:] for r in rows}


def flat(config, prefix=""):
    """A Config as {dotted key: value}, walking the dataclasses themselves."""
    out = {}
    for f in dataclasses.fields(config):
        v = getattr(config, f.name)
        if dataclasses.is_dataclass(v):
            out.update(flat(v, prefix + f.name + "."))
        else:
            out[prefix + f.name] = v
    return out


def as_cli_text(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list):
        return "[" + ", ".join(as_cli_text(x) for x in v) + "]"
    return "%g" % v if isinstance(v, float) else str(v)


def test_default_config_is_the_clis_and_goes_back_in():
    config = ndtslam.default_config()
    printed = cli("run", "x", "--print-config")
    assert "voxel: %g\n" % config["odometry"]["voxel"] in printed
    assert config["mode"] == "default" and ndtslam.default_config("paper")["mode"] == "paper"
    config["odometry"]["keyframe_distance"] = 5.0
    fewer = ndtslam.run(SEQ, config=config)
    assert fewer.keyframes < ndtslam.run(SEQ).keyframes
    with pytest.raises(ValueError, match="mode"):
        ndtslam.default_config("fast")


@pytest.mark.parametrize("mode,column", [("default", 0), ("paper", 1)])
def test_the_classes_have_every_cli_key_at_its_value(mode, column):
    keys = cli_keys()
    config = ndtslam.Config() if mode == "default" else ndtslam.Config.preset(mode)
    values = flat(config)
    assert set(values) == set(keys)
    # The key reference gives the struct's thread count; a run uses every core unless the
    # configuration names a number, and says so in run --print-config.
    threads = "odometry.ndt.num_threads"
    assert "    num_threads: %d\n" % values.pop(threads) in cli("run", "x", "--mode", mode, "--print-config")
    for key, v in values.items():
        assert as_cli_text(v) == keys[key][column], key
    assert config.to_dict() == ndtslam.default_config(mode)


def test_the_class_docs_say_what_the_cli_reference_says():
    keys = cli_keys()
    for key, (default, paper, meaning) in keys.items():
        path = key.split(".")
        section = ndtslam.Config
        for part in path[:-1]:
            section = next(f.type for f in dataclasses.fields(section) if f.name == part)
        assert f"{path[-1]} " in section.__doc__ and meaning in section.__doc__, key
    assert "mode (str) = default (paper: paper)" in ndtslam.Config.__doc__
    assert type(ndtslam.Config().odometry.ndt).__name__ == "NdtConfig"


def test_from_dict_reads_as_run_config_reads_yaml(tmp_path):
    partial = {"mode": "paper", "odometry": {"voxel": 0.3, "ndt": {"step_size": 0.2}}}
    config = ndtslam.Config.from_dict(partial)
    assert config.mode == "paper" and config.odometry.voxel == 0.3 and config.odometry.ndt.step_size == 0.2
    # Every other key keeps the paper preset, as a YAML with these keys gives.
    yaml = tmp_path / "run.yaml"
    yaml.write_text("mode: paper\nodometry:\n  voxel: 0.3\n  ndt:\n    step_size: 0.2\n")
    # The whole object, written out as JSON (which YAML reads), is that configuration to the CLI.
    whole = tmp_path / "whole.yaml"
    whole.write_text(json.dumps(config.to_dict()))
    assert cli("run", "x", "--config", str(whole), "--print-config") == cli(
        "run", "x", "--config", str(yaml), "--print-config")
    # A section from a dict of its own keys.
    assert ndtslam.LoopConfig.from_dict({"max_distance": 9}).max_distance == 9.0
    assert ndtslam.LoopConfig.from_dict({}, mode="paper").enabled is False
    with pytest.raises(ValueError, match="unknown key 'odometry.vox'"):
        ndtslam.Config.from_dict({"odometry": {"vox": 1}})
    with pytest.raises(ValueError, match="step_size"):
        ndtslam.NdtConfig.from_dict({"step_size": "fast"})
    with pytest.raises(AttributeError):
        ndtslam.Config().odometry.vox = 1  # a typo is an error, not a silent new attribute


def test_a_config_object_runs_as_its_dict_and_as_the_mode():
    paper = ndtslam.Config.preset("paper")
    by_object = ndtslam.run(SEQ, config=paper)
    by_mode = ndtslam.run(SEQ, mode="paper")
    assert np.array_equal(by_object.poses, by_mode.poses)
    changed = ndtslam.Config()
    changed.odometry.keyframe_distance = 5.0
    assert ndtslam.run(SEQ, config=changed).keyframes == ndtslam.run(SEQ, config=changed.to_dict()).keyframes
    odometry = ndtslam.Odometry(config=changed, sensor="kitti")
    odometry.register_frame(ndtslam.read_scan(os.path.join(SEQ, "velodyne", "000000.bin")))
    with pytest.raises(ValueError, match="config: expected"):
        ndtslam.run(SEQ, config=3)
    with pytest.raises(ValueError, match="keyframe_distance"):
        bad = ndtslam.Config()
        bad.odometry.keyframe_distance = -1.0
        ndtslam.run(SEQ, config=bad)


def test_the_stubs_declare_every_class_and_field():
    stubs = ast.parse(open(os.path.join(os.path.dirname(ndtslam.__file__), "ndtslam.pyi")).read())
    declared = {c.name: {s.target.id for s in c.body if isinstance(s, ast.AnnAssign)}
                for c in stubs.body if isinstance(c, ast.ClassDef)}
    classes = [v for v in vars(ndtslam).values() if isinstance(v, type) and dataclasses.is_dataclass(v)]
    assert len(classes) == 9
    for cls in classes:
        assert declared[cls.__name__] == {f.name for f in dataclasses.fields(cls)}, cls.__name__
