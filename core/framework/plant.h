// The plant: the simulated (or real) robot and its world.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/framework/component_state.h"
#include "core/framework/random.h"
#include "core/framework/types.h"

namespace counterpoise {

struct RobotModel;

/// How a run ended. Numerical outcomes are results, not exceptions.
enum class Outcome { kCompleted, kFell, kIntegratorFailed, kNumericalFailure };

/// "completed", "fell", "integrator_failed", "numerical_failure".
std::string ToString(Outcome outcome);

struct PlantStatus {
  Outcome outcome = Outcome::kCompleted;
  double t = 0.0;       ///< simulated time of the event
  std::string message;  ///< what happened, in the plant's or the solver's own words
  bool ok() const { return outcome == Outcome::kCompleted; }
};

/// One run of a plant: its per-run state (integrator, simulation state, sensor noise streams), the
/// ComponentState that Plant::AllocateState() returns.
///
/// The runner calls, once per control tick at t_k = k / control_rate:
///   AdvanceTo(t_k); Sense(); ...host sensing, estimator and controller...; Command(cmd);
/// How the plant gets to t_k is its own business: it may stop there, or integrate past it and
/// sample its sensors from dense output; a command may take effect at once or one tick late, as on
/// a real robot. Sense() and Truth() describe the plant at time().
class PlantSimulation : public ComponentState {
 public:

  virtual double time() const = 0;

  /// Advances to simulated time t >= time(). A fall or a solver failure comes back as a status
  /// that is not ok(); the runner then ends the run with that outcome.
  virtual PlantStatus AdvanceTo(double t) = 0;

  /// Raw sensor readings at time(), noise included: t, joints, imu and force_torque (every F/T
  /// sensor in its own frame, with its time stamp). A plant leaves base, zmp and wrists alone: the
  /// host computes them from these readings and the robot model (core/sensing/host_sensing.h).
  virtual SensorSnapshot Sense() = 0;

  /// New servo targets, from time() on (or as the plant's actuation model says).
  virtual void Command(const JointCommand& command) = 0;

  /// Ground truth at time(), for logging, metrics and oracle plugins only.
  virtual GroundTruth Truth() = 0;

  /// Appends one value per Plant::TraceColumns() entry for the current time.
  virtual void AppendTrace(std::vector<double>* row) = 0;
};

/// A plant is built once from its config and is then immutable; AllocateState() makes a run.
class Plant {
 public:
  virtual ~Plant() = default;

  virtual const PlantInfo& info() const = 0;

  /// The robot description the plant was built from, for controllers that build their own
  /// kinematic model from it (never a second parse of the URDF); null for plants without one.
  virtual const RobotModel* robot_model() const { return nullptr; }

  /// Names of the plant's own trace columns (ground truth is prefixed `true_`).
  virtual std::vector<std::string> TraceColumns() const = 0;

  /// A new run from the initial state; sensor noise draws on substreams of `*run.random`.
  virtual std::unique_ptr<PlantSimulation> AllocateState(const RunContext& run) const = 0;
};

}  // namespace counterpoise
