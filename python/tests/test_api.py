"""The Python API in-process: run, load, validate, plugins, model, estimate, Python estimators."""

import json
import os

import numpy as np
import pandas as pd
import pytest
import yaml

import counterpoise
from conftest import cli, tiny_experiment, SOURCE_DIR


class Constant:
    def __init__(self, config):
        self.mass = config["mass"]
        self.samples = 0

    def update(self, sample):
        assert sample.force.shape == (3,) and sample.gravity.shape == (3,)
        self.samples += 1
        return counterpoise.PayloadEstimate(mass=self.mass, com=np.array([0.0, 0.0, -0.05]))


counterpoise.register_estimator("test_constant", Constant, config={"mass": 0.75, "label": "x"})


def test_import_lists_the_built_ins_and_the_python_estimator():
    names = {(p["kind"], p["name"]): p for p in counterpoise.plugins()}
    assert ("estimator", "static_wrench") in names
    assert names[("estimator", "static_wrench")]["origin"] == "built-in"
    mine = names[("estimator", "test_constant")]
    assert mine["origin"] == "python"
    assert [(k["key"], k["type"], k["default"]) for k in mine["keys"]] == [("mass", "number", "0.75"),
                                                                            ("label", "string", "x")]


def test_a_python_estimator_inside_run_shows_as_est_mass_and_load_gives_the_same_trace(tmp_path):
    run = counterpoise.run(tiny_experiment("test_constant", mass=1.5), out=tmp_path / "run")
    trace = run.trace
    assert list(trace.columns[:1]) == ["t"]
    assert len(trace) > 10
    # Every tick after the first sample carries the estimator's value.
    assert (trace["est_mass"] == 1.5).all(), trace["est_mass"].unique()
    assert run.manifest["status"] == "complete"
    assert run.config["estimator"]["test_constant"] == {"mass": 1.5, "label": "x"}
    again = counterpoise.load(run.folder)
    pd.testing.assert_frame_equal(again.trace, trace)
    assert again.metrics == run.metrics
    wrist = again.wrist()
    assert {"t", "fx", "fy", "fz"} <= set(wrist.columns)
    assert len(again.wrist("wrist_right")) == len(wrist)
    with pytest.raises(counterpoise.InputError, match="no wrist log wrist_left.csv; expected one of wrist_right"):
        again.wrist("wrist_left")


def test_set_overrides_keys_as_the_command_line_does(tmp_path):
    run = counterpoise.run(tiny_experiment("test_constant"), set={"estimator.test_constant.mass": 2.0,
                                                                  "duration": 0.1},
                           out=tmp_path / "run")
    assert (run.trace["est_mass"] == 2.0).all()
    assert run.trace["t"].iloc[-1] <= 0.1 + 1e-12


def test_run_from_a_file_writes_the_command_lines_folder(tmp_path):
    experiment = tmp_path / "tiny.yaml"
    experiment.write_text(yaml.safe_dump(tiny_experiment("static_wrench")))
    run = counterpoise.run(experiment, out=tmp_path / "py")
    assert cli("run", experiment, "--out", tmp_path / "cli").returncode == 0
    with open(tmp_path / "cli" / "trace.csv") as a, open(tmp_path / "py" / "trace.csv") as b:
        assert a.read() == b.read()
    assert counterpoise.load(tmp_path / "cli").metrics == run.metrics


def test_bad_input_raises_input_error_with_the_command_lines_message(tmp_path):
    experiment = tmp_path / "bad.yaml"
    bad = tiny_experiment("test_constant")
    bad["estimator"]["test_constant"] = {"mass": "heavy"}
    experiment.write_text(yaml.safe_dump(bad))
    with pytest.raises(counterpoise.InputError) as error:
        counterpoise.validate(experiment)
    assert isinstance(error.value, ValueError)
    assert "estimator.test_constant.mass" in str(error.value)
    with pytest.raises(counterpoise.InputError) as error:
        counterpoise.run(experiment, out=tmp_path / "never")
    assert not (tmp_path / "never").exists()
    # The command line knows no test_constant: compare a message it gives too.
    bad["estimator"] = {"type": "static_wrench", "static_wrench": {"windoww": 3}}
    experiment.write_text(yaml.safe_dump(bad))
    with pytest.raises(counterpoise.InputError) as error:
        counterpoise.validate(experiment)
    answer = cli("validate", experiment)
    assert answer.returncode == 2
    assert answer.stderr.strip() == "counterpoise: error: " + str(error.value)


def test_validate_accepts_a_dict():
    assert "valid (plant simbody_humanoid, estimator test_constant" in counterpoise.validate(
        tiny_experiment("test_constant"))


def test_an_exception_in_update_fails_the_run_naming_file_and_line(tmp_path):
    class Raising:
        def __init__(self, config):
            pass

        def update(self, sample):
            raise KeyError("no such payload")  # the line the message names

    counterpoise.register_estimator("test_raising", Raising)
    with pytest.raises(counterpoise.RunError) as error:
        counterpoise.run(tiny_experiment("test_raising"), out=tmp_path / "run")
    line = Raising.update.__code__.co_firstlineno + 1
    assert f"{__file__}:{line}: KeyError: 'no such payload'" in str(error.value)
    assert error.value.outcome == "failed"
    manifest = json.loads((tmp_path / "run" / "manifest.json").read_text())
    assert manifest["status"] == "failed"
    assert (tmp_path / "run" / "config.resolved.yaml").is_file()
    # Nothing written before the failure is lost: the trace so far is kept under its partial name.
    assert "trace.partial.csv" in manifest["partial_files"]
    assert (tmp_path / "run" / "trace.partial.csv").read_text().startswith("t,")
    with pytest.raises(counterpoise.InputError, match="expected a complete run, found status 'failed'"):
        counterpoise.load(tmp_path / "run")
    # Replaying a log through it fails the same way.
    log = counterpoise.run(tiny_experiment("none", duration=0.05), out=tmp_path / "log").folder + "/wrist_right.csv"
    with pytest.raises(counterpoise.RunError, match=f"{__file__}:{line}: KeyError"):
        counterpoise.estimate("test_raising", log)


def test_register_refuses_a_taken_name_and_a_default_of_no_config_type():
    with pytest.raises(counterpoise.InputError, match="static_wrench"):
        counterpoise.register_estimator("static_wrench", Constant)
    with pytest.raises(counterpoise.InputError, match=r"config\['window'\]"):
        counterpoise.register_estimator("test_bad_default", Constant, config={"window": {"a": 1}})


def test_model_gives_mass_com_and_jacobian_with_joint_names():
    m = counterpoise.model("mahru")
    mass, com, jacobian = m
    assert mass == pytest.approx(sum(m.link_masses.values()), rel=1e-12)
    assert com.shape == (3,) and jacobian.shape == (3, len(m.joints))
    with pytest.raises(counterpoise.InputError, match="no joint 'elbow_of_nobody'"):
        counterpoise.model("mahru", q={"elbow_of_nobody": 0.1})


def test_model_moves_the_com_as_its_jacobian_says():
    base = counterpoise.model("mahru")
    joint = base.joints[len(base.joints) // 2]
    j = base.joints.index(joint)
    step = 1e-6
    moved = counterpoise.model("mahru", q={joint: step})
    difference = (moved.com - base.com) / step - base.com_jacobian[:, j]
    assert np.abs(difference).max() < 1e-5, difference


def test_estimate_replays_a_wrist_log_through_built_in_and_python_estimators(tmp_path):
    run = counterpoise.run(tiny_experiment("none"), out=tmp_path / "run")
    log = os.path.join(run.folder, "wrist_right.csv")
    ours = counterpoise.estimate("test_constant", log, set={"test_constant.mass": 3.0})
    assert list(ours.columns) == ["t", "mass", "com_x", "com_y", "com_z", "valid"]
    assert (ours["mass"] == 3.0).all() and ours["valid"].all()
    built_in = counterpoise.estimate("static_wrench", log)
    assert len(built_in) == len(ours) == len(run.wrist())
    answer = cli("estimate", "--estimator", "static_wrench", "--log", log, "--out", tmp_path / "out.csv")
    assert answer.returncode == 0, answer.stderr
    from_cli = pd.read_csv(tmp_path / "out.csv", float_precision="round_trip")
    np.testing.assert_array_equal(from_cli["mass"].to_numpy(), built_in["mass"].to_numpy())
    with pytest.raises(counterpoise.InputError, match="windoww"):
        counterpoise.estimate("static_wrench", log, set={"static_wrench.windoww": 3})


def test_load_refuses_a_folder_that_is_no_run(tmp_path):
    with pytest.raises(counterpoise.InputError, match="manifest.json"):
        counterpoise.load(tmp_path)
