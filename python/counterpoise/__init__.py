"""Counterpoise from Python: run and load experiments, replay logs, write estimators (docs/python.md).

Everything runs in-process on the framework's own libraries: ``run`` writes the same result folder
as ``counterpoise run``, bad input raises ``InputError`` (a ``ValueError``) with the command line's
message, and an estimator registered here works wherever a C++ one does.
"""

import json
import os
import sys
import time

import numpy as np

from . import _counterpoise
from ._counterpoise import InputError, PayloadEstimate, RunError, WristSample

__all__ = ["run", "load", "validate", "plugins", "model", "estimate", "register_estimator",
           "load_plugin", "Run", "Model", "PayloadEstimate", "WristSample", "InputError", "RunError"]


def _override_text(key, value):
    # The value as YAML: JSON is YAML, and a string stays the text the command line would pass.
    if isinstance(value, str):
        return f"{key}={value}"
    if isinstance(value, (np.floating, np.integer)):
        value = value.item()
    return f"{key}={json.dumps(value)}"


def _source(experiment, set):
    """(file as messages name it, YAML text or '' for a file, overrides as --set strings)."""
    overrides = [_override_text(k, v) for k, v in (set or {}).items()]
    if isinstance(experiment, dict):
        return "<experiment dict>", json.dumps(experiment), overrides
    if isinstance(experiment, (str, os.PathLike)):
        return os.fspath(experiment), "", overrides
    raise InputError(f"experiment: expected a path or a dict, found {type(experiment).__name__}")


def _default_out(file):
    stem = "experiment" if file.startswith("<") else os.path.splitext(os.path.basename(file))[0]
    return os.path.join("results", f"{stem}-{time.strftime('%Y%m%d-%H%M%S')}")


def run(experiment, set=None, out=None):
    """Runs an experiment (a path, or a dict in the same schema) and returns its ``Run``.

    ``set`` maps key paths to values as ``--set`` does; ``out`` is the result folder (default
    ``results/<name>-<time>``). A run that fails raises ``RunError`` with ``.outcome`` and
    ``.folder``; a fall is a result.
    """
    file, text, overrides = _source(experiment, set)
    out = os.fspath(out) if out is not None else _default_out(file)
    command = "python: counterpoise.run(" + repr(file) + (f", set={set!r}" if set else "") + ")"
    result = _counterpoise.run(file, text, overrides, out, command)
    if result["exit_code"] != 0:
        failed = result["status"] == "failed"
        error = RunError("run failed: " + (result["message"] if failed else f"{result['outcome']}: {result['message']}"))
        # RunError (a RuntimeError) carries the outcome: "failed" for a run that threw, else the
        # solver's or the plant's ("integrator_failed", "numerical_failure").
        error.outcome = "failed" if failed else result["outcome"]
        error.folder = result["folder"]
        raise error
    return load(result["folder"])


def validate(experiment, set=None):
    """Checks an experiment without running it; returns the command line's one-line summary."""
    file, text, overrides = _source(experiment, set)
    return _counterpoise.validate(file, text, overrides)


def plugins():
    """Every registered plant, estimator and controller: dicts of kind, name, description, origin, keys."""
    return _counterpoise.plugins()


def load_plugin(path):
    """Loads a plugin: a shared library or a ``.py`` file, as an experiment's ``plugins:`` does."""
    _counterpoise.load_plugin(os.fspath(path))


class Model:
    """A robot model at one posture: ``mass`` [kg], ``com`` (3,) [m], ``com_jacobian`` (3, n), ``joints``."""

    def __init__(self, fields):
        self.name = fields["model"]
        self.joints = list(fields["joints"])
        self.link_masses = dict(fields["link_masses"])
        self.mass = float(fields["mass"])
        self.com = np.asarray(fields["com"]).reshape(3)
        self.com_jacobian = np.asarray(fields["com_jacobian"])

    def __iter__(self):
        return iter((self.mass, self.com, self.com_jacobian))

    def __repr__(self):
        return f"Model({self.name!r}, mass={self.mass:.6g}, {len(self.joints)} joints)"


def model(name_or_urdf, q=None):
    """Loads a model (a built-in name, a description file or a URDF) at the joint angles ``q``.

    ``mass, com, com_jacobian = model("mahru")`` unpacks; ``.joints`` names the Jacobian's columns.
    """
    return Model(_counterpoise.model(os.fspath(name_or_urdf), {str(k): float(v) for k, v in (q or {}).items()}))


def estimate(estimator, log, set=None):
    """Runs an estimator over a wrist log (docs/logs.md) as ``counterpoise estimate`` does.

    ``set`` maps keys of the estimator's section to values (``{"static_wrench.window": 50}``). Returns a
    DataFrame ``t, mass, com_x, com_y, com_z, valid``; ``.attrs`` has the wall time per update [µs].
    """
    import pandas as pd

    overrides = [_override_text(k, v) for k, v in (set or {}).items()]
    result = _counterpoise.estimate(estimator, os.fspath(log), overrides)
    com = np.asarray(result["com"]).reshape(-1, 3)
    frame = pd.DataFrame({"t": np.asarray(result["t"]), "mass": np.asarray(result["mass"]),
                          "com_x": com[:, 0], "com_y": com[:, 1], "com_z": com[:, 2],
                          "valid": np.asarray(result["valid"], dtype=bool)})
    frame.attrs["mean_update_us"] = result["mean_update_us"]
    frame.attrs["max_update_us"] = result["max_update_us"]
    frame.attrs["dropouts"] = result["dropouts"]
    return frame


def register_estimator(name, cls, config=None, description="", needs_motion=False):
    """Registers a payload estimator written in Python under ``name``.

    ``cls(config)`` is built for each run and hand, ``config`` a dict of the section's keys, each
    read strictly with the type of its default in ``config`` here. ``update(sample)`` gets a
    ``WristSample`` on every wrist sample and returns a ``PayloadEstimate``. ``needs_motion``: the
    estimator uses ``accel``, ``omega`` and ``alpha`` (a log without them is refused).
    """
    _counterpoise.register_estimator(name, cls, dict(config or {}), description, bool(needs_motion))


class Run:
    """A result folder of ``counterpoise run``: ``config``, ``metrics``, ``manifest``, ``trace``."""

    def __init__(self, folder):
        self.folder = os.fspath(folder)
        manifest = os.path.join(self.folder, "manifest.json")
        if not os.path.isfile(manifest):
            raise InputError(f"{self.folder}: expected a result folder of `counterpoise run` (one with manifest.json), "
                             f"found {'a folder without it' if os.path.isdir(self.folder) else 'no such folder'}")
        with open(manifest) as f:
            self.manifest = json.load(f)
        status = self.manifest.get("status")
        if status != "complete":
            raise InputError(f"{manifest}: expected a complete run, found status '{status}'"
                             + (f": {self.manifest['error']}" if self.manifest.get("error") else ""))
        import yaml
        with open(os.path.join(self.folder, "config.resolved.yaml")) as f:
            self.config = yaml.safe_load(f)
        with open(os.path.join(self.folder, "metrics.json")) as f:
            self.metrics = json.load(f)
        self._trace = None

    @property
    def trace(self):
        """trace.csv as a pandas DataFrame, its columns in the file's order (``t`` first)."""
        if self._trace is None:
            import pandas as pd
            self._trace = pd.read_csv(os.path.join(self.folder, "trace.csv"))
        return self._trace

    def wrist(self, name=None):
        """A wrist sensor's samples (``<sensor>.csv``, docs/logs.md) as a DataFrame.

        ``name`` is the sensor (``"wrist_right"``); it may be left out when the run has one wrist log.
        """
        import pandas as pd
        logs = sorted(os.path.splitext(f)[0] for f in os.listdir(self.folder)
                      if f.endswith(".csv") and f != "trace.csv")
        if name is None:
            if len(logs) != 1:
                raise InputError(f"{self.folder}: expected a sensor name, as this run has "
                                 f"{'no wrist log' if not logs else 'the wrist logs ' + ', '.join(logs)}")
            name = logs[0]
        if name not in logs:
            raise InputError(f"{self.folder}: no wrist log {name}.csv; expected one of {', '.join(logs) or 'none'}")
        return pd.read_csv(os.path.join(self.folder, f"{name}.csv"), comment="#")

    def __repr__(self):
        return f"Run({self.folder!r}, outcome={self.manifest.get('outcome')!r})"


def load(folder):
    """Loads a result folder written by ``run`` or ``counterpoise run``."""
    return Run(folder)
