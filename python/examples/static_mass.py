"""A payload estimator in Python: the static mass of eq. 6, averaged over a window of samples.

The wrench a held object exerts on the wrist sensor at rest is its weight: m = -f·ĝ / |g|, less
the known tool beyond the sensor (hand and basket). Load it with `plugins: [static_mass.py]` in an
experiment, `counterpoise.load_plugin(...)`, or a folder of COUNTERPOISE_PLUGIN_PATH.
"""

import math

import numpy as np

import counterpoise


class StaticMass:
    def __init__(self, config):
        self.window = config["window"]
        self.masses = []

    def update(self, sample):
        g = sample.gravity
        weight = -float(np.dot(sample.force, g)) / float(np.dot(g, g))
        tool = 0.0 if math.isnan(sample.tool_mass) else sample.tool_mass
        self.masses.append(weight - tool)
        if len(self.masses) > self.window:
            self.masses.pop(0)
        return counterpoise.PayloadEstimate(mass=max(0.0, sum(self.masses) / len(self.masses)),
                                            valid=len(self.masses) == self.window)


counterpoise.register_estimator("static_mass", StaticMass, config={"window": 20},
                                description="the static mass of eq. 6 over a window of samples (Python)")
