"""Python estimators from a `.py` plugin file: the command line, a parallel sweep, broken plugins."""

import json
import os

import pandas as pd
import yaml

from conftest import cli, tiny_experiment


def write_experiment(path, estimator, plugin, **keys):
    experiment = tiny_experiment(estimator, **keys)
    experiment["plugins"] = [plugin]
    path.write_text(yaml.safe_dump(experiment))
    return path


def test_the_command_line_runs_a_python_estimator_from_a_py_plugin(tmp_path, plugin_dir):
    experiment = write_experiment(tmp_path / "e.yaml", "py_constant", os.path.join(plugin_dir, "constant_estimator.py"))
    answer = cli("run", experiment, "--out", tmp_path / "run")
    assert answer.returncode == 0, answer.stderr
    trace = pd.read_csv(tmp_path / "run" / "trace.csv")
    assert (trace["est_mass"] == 1.25).all()
    manifest = json.loads((tmp_path / "run" / "manifest.json").read_text())
    assert manifest["plugins"] == [os.path.join(plugin_dir, "constant_estimator.py")]
    listed = cli("plugins", input=None)
    assert "py_constant" not in listed.stdout  # only when the plugin is named


def test_the_plugin_path_variable_loads_py_files_too(tmp_path, plugin_dir):
    # COUNTERPOISE_PLUGIN_PATH lists folders of *.so: a .py plugin is named in the experiment.
    experiment = write_experiment(tmp_path / "e.yaml", "py_constant", os.path.join(plugin_dir, "constant_estimator.py"))
    answer = cli("validate", experiment)
    assert answer.returncode == 0, answer.stderr
    assert "estimator py_constant" in answer.stdout


def test_an_exception_in_update_ends_the_run_as_failed_naming_file_line_and_message(tmp_path, plugin_dir):
    plugin = os.path.join(plugin_dir, "failing_estimator.py")
    experiment = write_experiment(tmp_path / "e.yaml", "py_failing", plugin)
    answer = cli("run", experiment, "--out", tmp_path / "run")
    assert answer.returncode == 1, answer.stderr
    raise_line = next(i for i, text in enumerate(open(plugin), 1) if "raise ZeroDivisionError" in text)
    assert f"{plugin}:{raise_line}: ZeroDivisionError: the estimator gave up" in answer.stderr
    manifest = json.loads((tmp_path / "run" / "manifest.json").read_text())
    assert manifest["status"] == "failed"
    assert f"{plugin}:{raise_line}" in manifest["error"]
    assert (tmp_path / "run" / "config.resolved.yaml").is_file()


def test_a_broken_py_plugin_is_refused_with_exit_2_naming_where(tmp_path, plugin_dir):
    plugin = os.path.join(plugin_dir, "broken_plugin.py")
    experiment = write_experiment(tmp_path / "e.yaml", "none", plugin)
    answer = cli("run", experiment, "--out", tmp_path / "run")
    assert answer.returncode == 2
    assert f"plugin {plugin} refused: {plugin}:3: ImportError: this plugin is broken on purpose" in answer.stderr
    assert not (tmp_path / "run").exists()
    missing = write_experiment(tmp_path / "m.yaml", "none", str(tmp_path / "nothing.py"))
    answer = cli("validate", missing)
    assert answer.returncode == 2 and "nothing.py refused: no such file" in answer.stderr


def test_a_sweep_over_a_python_estimator_gives_the_same_summary_with_two_jobs_as_with_one(tmp_path, plugin_dir):
    write_experiment(tmp_path / "base.yaml", "py_constant", os.path.join(plugin_dir, "constant_estimator.py"))
    (tmp_path / "sweep.yaml").write_text(yaml.safe_dump({
        "base": "base.yaml",
        "grid": {"estimator.py_constant.mass": [0.5, 2.0]},
    }))
    summaries = []
    for jobs in (1, 2):
        out = tmp_path / f"jobs{jobs}"
        answer = cli("sweep", tmp_path / "sweep.yaml", "--jobs", jobs, "--out", out)
        assert answer.returncode == 0, answer.stderr
        summaries.append((out / "summary.csv").read_text())
    assert summaries[0] == summaries[1]
    summary = pd.read_csv(tmp_path / "jobs1" / "summary.csv")
    assert list(summary["status"]) == ["complete", "complete"]
    # The sweep's runs in one replay page, each of them there to open.
    answer = cli("view", "--sweep", tmp_path / "jobs2", "--out", tmp_path / "sweep.html")
    assert answer.returncode == 0, answer.stderr
    page = (tmp_path / "sweep.html").read_text()
    for run_id in summary["run_id"]:
        assert f'"run_id":"{run_id}"' in page
