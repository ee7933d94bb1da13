// An external force on one point of a body for a window of time: a push on a pelvis or a pole,
// a bump on a hand. Optionally it grows smoothly over a ramp, so that it is no step for the
// integrator.
#pragma once

#include <Simbody.h>

#include <algorithm>

namespace counterpoise {

struct TimedForceSpec {
  double start = 0.0;
  double duration = 0.0;
  double ramp = 0.0;           ///< time to full strength (smoothstep); 0: a step
  SimTK::Vec3 force{0};        ///< ground axes [N]
  SimTK::Vec3 station{0};      ///< point of application, body frame [m]
};

class TimedForce : public SimTK::Force::Custom::Implementation {
 public:
  TimedForce(const SimTK::MobilizedBody& body, const TimedForceSpec& spec) : body_(body), spec_(spec) {}

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector&) const override {
    const double t = state.getTime();
    if (t < spec_.start || t >= spec_.start + spec_.duration) return;
    double scale = 1.0;
    if (spec_.ramp > 0) {
      const double s = std::clamp((t - spec_.start) / spec_.ramp, 0.0, 1.0);
      scale = s * s * (3.0 - 2.0 * s);
    }
    body_.applyForceToBodyPoint(state, spec_.station, scale * spec_.force, body_forces);
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }
  bool dependsOnlyOnPositions() const override { return false; }

 private:
  SimTK::MobilizedBody body_;
  TimedForceSpec spec_;
};

}  // namespace counterpoise
