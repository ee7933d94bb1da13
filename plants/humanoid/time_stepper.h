// Advances a Simbody system in time with one of several integrators behind one interface: Simbody's
// own (RK-Merson, RK3, semi-explicit Euler 2, CPodes), and two that drive the system's state vector
// directly: SUNDIALS' CVODE and the linearly implicit BDF2 and Euler.
#pragma once

#include <Simbody.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace counterpoise {

struct TimeStepperOptions {
  std::string integrator = "linearly_implicit_bdf2";
  double accuracy = 1e-4;  ///< relative tolerance (and absolute, in the state's unit weights)
  double max_step = 0.0;   ///< 0: no limit [s]
  int max_steps = 0;       ///< internal steps allowed to reach one target time; 0: the integrator's default
  /// Bodies whose mobilizers never pass a force to the rest of the system: each either locked or
  /// free and unloaded. An integrator that can choose its unknowns (cvode_bdf) leaves their q and
  /// u out, which changes nothing for the rest and keeps the Newton matrices small.
  std::vector<SimTK::MobilizedBodyIndex> decoupled_bodies;
};

/// The integrators `plant.integrator` can name.
const std::vector<std::string>& TimeStepperNames();

/// A solver error: the message is the solver's own, with the simulated time it stopped at.
class IntegratorFailure : public std::runtime_error {
 public:
  IntegratorFailure(double time, const std::string& message) : std::runtime_error(message), time_(time) {}
  double time() const { return time_; }

 private:
  double time_;
};

/// Owns the advancing state. Between StepTo calls the caller may change discrete variables
/// (servo targets, locks) through UpdState(): a change that keeps the right-hand side continuous
/// in time needs nothing more; a jump needs Restart().
class TimeStepper {
 public:
  virtual ~TimeStepper() = default;

  virtual const SimTK::State& state() const = 0;
  virtual SimTK::State& UpdState() = 0;

  /// Integrates to exactly `t` (>= time()). Throws IntegratorFailure. The state it leaves may
  /// already be realized to Stage::Acceleration (the linearly implicit ones' is); changes through UpdState()
  /// that keep the right-hand side at the current time what it was (a first-order hold's new
  /// ramp) need no Restart().
  virtual void StepTo(double t) = 0;

  /// Forgets the solver's history after a discontinuity at the current time: a jump in the
  /// right-hand side (at or above `changed`) or in q/u/z set by hand.
  virtual void Restart(SimTK::Stage changed) = 0;

  double time() const { return state().getTime(); }
  virtual long steps() const = 0;
  /// Right-hand-side evaluations (realizations to Stage::Acceleration by the solver).
  virtual long rhs_evaluations() const = 0;
  /// Jacobian evaluations (finite differences, each `unknowns` right-hand sides, counted in
  /// rhs_evaluations() too); 0 for the integrators that do not report them.
  virtual long jacobian_evaluations() const { return 0; }
  /// Times the solver failed a step and was restarted from its last good state.
  long recoveries() const { return recoveries_; }
  /// Restarts after a discontinuity (Restart() and recoveries).
  long restarts() const { return restarts_; }

 protected:
  long recoveries_ = 0;
  long restarts_ = 0;
};

/// Starts from `initial`, which must be realized to at least Stage::Model.
std::unique_ptr<TimeStepper> MakeTimeStepper(const SimTK::MultibodySystem& system, const SimTK::State& initial,
                                             const TimeStepperOptions& options);

}  // namespace counterpoise
