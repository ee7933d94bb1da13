"""A Python estimator plugin whose update() raises once the run is under way."""

import counterpoise


class Failing:
    def __init__(self, config):
        self.after = config["after"]

    def update(self, sample):
        if sample.t >= self.after:
            raise ZeroDivisionError("the estimator gave up")
        return counterpoise.PayloadEstimate(mass=0.0)


counterpoise.register_estimator("py_failing", Failing, config={"after": 0.1})
