"""Shared fixtures: a tiny experiment on the real humanoid, the command line, the source tree."""

import os
import subprocess
import sys

import pytest

BIN = os.environ.get("COUNTERPOISE_BIN", "counterpoise")
SOURCE_DIR = os.environ.get("COUNTERPOISE_SOURCE_DIR",
                            os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
HERE = os.path.dirname(os.path.abspath(__file__))


def tiny_experiment(estimator="none", duration=0.2, **estimator_keys):
    """Mahru holding its posture for a fraction of a second, 1 kg put into its hand at once."""
    section = {"type": estimator}
    if estimator_keys:
        section[estimator] = estimator_keys
    return {
        "seed": 1,
        "duration": duration,
        "control_rate": 200,
        "plant": {"type": "simbody_humanoid", "simbody_humanoid": {
            "model": "mahru",
            "payloads": [{"time": 0.05, "name": "box", "mass": 1.0, "action": "load", "duration": 0.0}]}},
        "estimator": section,
        "controller": {"type": "hold_posture"},
        "log": {"every": 1},
    }


def cli(*args, input=None, cwd=None):
    """The command line, its output as text."""
    return subprocess.run([BIN, *map(str, args)], capture_output=True, text=True, input=input, cwd=cwd)


@pytest.fixture
def plugin_dir():
    return os.path.join(HERE, "plugins")
