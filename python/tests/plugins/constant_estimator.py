"""A Python estimator plugin: the same mass whatever the hand holds (its config's `mass`)."""

import counterpoise


class Constant:
    def __init__(self, config):
        self.mass = config["mass"]

    def update(self, sample):
        return counterpoise.PayloadEstimate(mass=self.mass, com=[0.0, 0.0, -0.05])


counterpoise.register_estimator("py_constant", Constant, config={"mass": 1.25},
                                description="a constant mass, from Python")
