#include "plants/humanoid/time_stepper.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "plants/cvode/cvode_solver.h"

namespace counterpoise {
namespace {

// A failed step is retried once from the solver's last good state with its history forgotten
// (order 1, a fresh Jacobian): that clears the failures a stale history causes right after a
// contact transition. A second failure at the same time is the solver's verdict.
constexpr int kRetriesAtOneTime = 1;

std::string AtTime(double t, const std::string& message) {
  std::ostringstream out;
  out.precision(10);
  out << "at t = " << t << " s: " << message;
  return out.str();
}

class SimbodyStepper final : public TimeStepper {
 public:
  SimbodyStepper(const SimTK::MultibodySystem& system, const SimTK::State& initial, const TimeStepperOptions& o)
      : integrator_(Make(o.integrator, system)) {
    integrator_->setAccuracy(o.accuracy);
    if (o.max_step > 0) integrator_->setMaximumStepSize(o.max_step);
    if (o.max_steps > 0) integrator_->setInternalStepLimit(o.max_steps);
    integrator_->setReturnEveryInternalStep(false);
    integrator_->initialize(initial);
  }

  const SimTK::State& state() const override { return integrator_->getState(); }
  SimTK::State& UpdState() override { return integrator_->updAdvancedState(); }

  void StepTo(double t) override {
    int retries = 0;
    while (integrator_->getTime() < t) {
      try {
        const double before = integrator_->getTime();
        const auto status = integrator_->stepTo(t);
        if (status == SimTK::Integrator::ReachedStepLimit) {
          throw IntegratorFailure(integrator_->getTime(),
                                  AtTime(integrator_->getTime(), "the integrator took its limit of internal "
                                                                 "steps (plant.max_steps) before reaching t = " +
                                                                     std::to_string(t) + " s"));
        }
        if (integrator_->getTime() > before) retries = 0;
      } catch (const IntegratorFailure&) {
        throw;
      } catch (const std::exception& e) {
        if (retries++ >= kRetriesAtOneTime) {
          throw IntegratorFailure(integrator_->getTime(), AtTime(integrator_->getTime(), e.what()));
        }
        ++recoveries_;
        ++restarts_;
        // A copy: initialize() takes the state it restarts from by reference to its own.
        const SimTK::State last_good = integrator_->getState();
        integrator_->initialize(last_good);
      }
    }
  }

  void Restart(SimTK::Stage changed) override {
    integrator_->reinitialize(changed, false);
    ++restarts_;
  }

  long steps() const override { return integrator_->getNumStepsTaken(); }
  long rhs_evaluations() const override { return integrator_->getNumRealizations(); }

 private:
  static std::unique_ptr<SimTK::Integrator> Make(const std::string& name, const SimTK::System& system) {
    if (name == "rk_merson") return std::make_unique<SimTK::RungeKuttaMersonIntegrator>(system);
    if (name == "rk3") return std::make_unique<SimTK::RungeKutta3Integrator>(system);
    if (name == "semi_explicit_euler2") return std::make_unique<SimTK::SemiExplicitEuler2Integrator>(system);
    if (name == "cpodes") return std::make_unique<SimTK::CPodesIntegrator>(system);
    throw std::invalid_argument("no Simbody integrator named '" + name + "'");
  }

  std::unique_ptr<SimTK::Integrator> integrator_;
};

// CVODE (BDF, Newton iteration, dense direct solver) on the state vector y = {q, u, z}: the
// right-hand side realizes the very state the stepper owns, so servo targets and locks set in
// it between steps are seen without copying.
class CvodeStepper final : public TimeStepper {
 public:
  CvodeStepper(const SimTK::MultibodySystem& system, const SimTK::State& initial, const TimeStepperOptions& o)
      : system_(system), state_(initial), accuracy_(o.accuracy) {
    system_.realize(state_, SimTK::Stage::Position);
    system_.project(state_, accuracy_ / 10);
    ChooseUnknowns(o.decoupled_bodies);
    Gather(state_.getY(), y_.data());
    CvodeSolver::Options options;
    options.relative_tolerance = o.accuracy;
    options.absolute_tolerances = AbsoluteTolerances(o.accuracy);
    options.max_step = o.max_step;
    if (o.max_steps > 0) options.max_steps = o.max_steps;
    // The Newton matrix I - gamma J changes with the posture and the contact set, slowly against a
    // step that a control tick bounds, and Newton's iterations only need it near: CVODE forms it
    // anew when an iteration fails to converge (with a fresh Jacobian if the one it has is old), at
    // a restart, and at these backstops. CVODE's defaults (a Jacobian every 51 steps, a matrix every
    // 20 steps or at a 30 % change of gamma) spent 57 % of Fig. 6's right-hand sides on
    // finite-difference Jacobians and refactored the matrix every 20-odd steps. A Jacobian older
    // than a second of 1 ms steps left the standing solution measurably further from the
    // steady state (docs/performance.md), so one second is the backstop.
    options.jacobian_interval = 1000;
    options.setup_interval = 1000;
    options.setup_gamma_change = 0.6;
    solver_ = std::make_unique<CvodeSolver>(
        static_cast<int>(unknowns_.size()), state_.getTime(), y_.data(),
        [this](double t, const double* y, double* ydot) { return Rhs(t, y, ydot); }, options,
        [this](double t, double* y) { return Project(t, y); });
  }

  const SimTK::State& state() const override { return state_; }
  SimTK::State& UpdState() override { return state_; }

  void StepTo(double t) override {
    int retries = 0;
    while (state_.getTime() < t) {
      const bool ok = solver_->StepTo(t, y_.data());
      const double reached = solver_->time();
      SetState(reached, y_.data());
      if (ok) break;
      if (solver_->ran_out_of_steps() || retries++ >= kRetriesAtOneTime) {
        const std::string hint = solver_->ran_out_of_steps() ? " (plant.max_steps)" : "";
        throw IntegratorFailure(reached, AtTime(reached, solver_->error() + hint));
      }
      ++recoveries_;
      Reinitialize(reached);
    }
    system_.realize(state_, SimTK::Stage::Position);
  }

  void Restart(SimTK::Stage) override {
    system_.realize(state_, SimTK::Stage::Position);
    system_.project(state_, accuracy_ / 10);
    Gather(state_.getY(), y_.data());
    Reinitialize(state_.getTime());
  }

  long steps() const override { return steps_before_ + solver_->steps(); }
  long rhs_evaluations() const override { return rhs_before_ + solver_->rhs_evaluations(); }
  long jacobian_evaluations() const override { return jacobians_before_ + solver_->jacobian_evaluations(); }

 private:
  // CVODE's counters restart with it; the stepper's count the whole run.
  void Reinitialize(double t) {
    jacobians_before_ += solver_->jacobian_evaluations();
    ++restarts_;
    steps_before_ += solver_->steps();
    rhs_before_ += solver_->rhs_evaluations();
    solver_->Reinitialize(t, y_.data());
  }

  // y holds the entries unknowns_ names, in that order; the rest of Y stays as it is.
  void ChooseUnknowns(const std::vector<SimTK::MobilizedBodyIndex>& decoupled) {
    const auto& matter = system_.getMatterSubsystem();
    std::vector<bool> frozen(state_.getNY(), false);
    const int nq = state_.getNQ();
    for (const SimTK::MobilizedBodyIndex b : decoupled) {
      const SimTK::MobilizedBody& body = matter.getMobilizedBody(b);
      const int q0 = body.getFirstQIndex(state_), u0 = nq + body.getFirstUIndex(state_);
      for (int i = 0; i < body.getNumQ(state_); ++i) frozen[q0 + i] = true;
      for (int i = 0; i < body.getNumU(state_); ++i) frozen[u0 + i] = true;
    }
    std::vector<int> position(state_.getNY(), -1);  // of each entry of Y in y
    for (int i = 0; i < state_.getNY(); ++i) {
      if (frozen[i]) continue;
      position[i] = static_cast<int>(unknowns_.size());
      unknowns_.push_back(i);
    }
    y_.resize(unknowns_.size());
    // A mobilizer that uses a quaternion has it in its first four q (Free, Ball, FreeLine,
    // LineOrientation).
    has_constraints_ = matter.getNumConstraints() > 0;
    for (SimTK::MobilizedBodyIndex b(1); b < matter.getNumBodies(); ++b) {
      if (!matter.isUsingQuaternion(state_, b)) continue;
      const int q0 = matter.getMobilizedBody(b).getFirstQIndex(state_);
      if (position[q0] >= 0) quaternions_.push_back(position[q0]);
    }
  }

  void Gather(const SimTK::Vector& Y, double* y) const {
    for (std::size_t k = 0; k < unknowns_.size(); ++k) y[k] = Y[unknowns_[k]];
  }

  void SetState(double t, const double* y) {
    state_.setTime(t);
    SimTK::Vector& Y = state_.updY();
    for (std::size_t k = 0; k < unknowns_.size(); ++k) Y[unknowns_[k]] = y[k];
  }

  bool Rhs(double t, const double* y, double* ydot) {
    SetState(t, y);
    try {
      system_.realize(state_, SimTK::Stage::Acceleration);
    } catch (const std::exception&) {
      return false;  // CVODE reports the failure with the time
    }
    Gather(state_.getYDot(), ydot);
    return true;
  }

  // Constraint and quaternion-norm projection, at the same accuracy as Simbody's integrators use.
  // Without constraints Simbody's projection only scales each quaternion to unit length: done
  // here on y directly, that costs no realization.
  bool Project(double t, double* y) {
    if (!has_constraints_) {
      for (const int k : quaternions_) {
        const double norm = std::sqrt(y[k] * y[k] + y[k + 1] * y[k + 1] + y[k + 2] * y[k + 2] + y[k + 3] * y[k + 3]);
        // A quaternion that has lost its length (or become NaN) has no rotation to scale back
        // to: a failed projection, which CVODE answers by retrying with a smaller step.
        if (!(norm > 1e-3)) return false;
        for (int i = 0; i < 4; ++i) y[k + i] /= norm;
      }
      return true;
    }
    SetState(t, y);
    try {
      system_.project(state_, accuracy_ / 10);
    } catch (const std::exception&) {
      return false;
    }
    Gather(state_.getY(), y);
    return true;
  }

  // Simbody measures errors in q and u with the state's unit weights (1 for the generalized
  // coordinates of a humanoid: metres and radians) and in z with its z weights; the same
  // scale as CVODE's absolute tolerance makes `accuracy` mean the same for every integrator.
  std::vector<double> AbsoluteTolerances(double accuracy) {
    system_.realize(state_, SimTK::Stage::Position);
    const SimTK::Vector& wu = state_.getUWeights();
    const SimTK::Vector& wz = state_.getZWeights();
    const int nq = state_.getNQ(), nu = state_.getNU();
    std::vector<double> atol;
    for (const int i : unknowns_) {
      const double w = i < nq ? 1.0 : i < nq + nu ? wu[i - nq] : wz[i - nq - nu];
      atol.push_back(w > 0 ? accuracy / w : accuracy);
    }
    return atol;
  }

  const SimTK::MultibodySystem& system_;
  SimTK::State state_;
  double accuracy_;
  std::vector<int> unknowns_;  // indices into Y that CVODE integrates
  std::vector<int> quaternions_;  // where in y each quaternion of the unknowns starts
  bool has_constraints_ = false;
  std::vector<double> y_;
  std::unique_ptr<CvodeSolver> solver_;
  long steps_before_ = 0, rhs_before_ = 0, jacobians_before_ = 0;
};

}  // namespace

const std::vector<std::string>& TimeStepperNames() {
  static const std::vector<std::string> names = {"cvode_bdf", "cpodes", "rk_merson", "rk3", "semi_explicit_euler2"};
  return names;
}

std::unique_ptr<TimeStepper> MakeTimeStepper(const SimTK::MultibodySystem& system, const SimTK::State& initial,
                                             const TimeStepperOptions& options) {
  if (options.integrator == "cvode_bdf") return std::make_unique<CvodeStepper>(system, initial, options);
  return std::make_unique<SimbodyStepper>(system, initial, options);
}

}  // namespace counterpoise
