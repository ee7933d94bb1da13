#include "plants/humanoid/time_stepper.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Core>
#include <Eigen/LU>
#include <limits>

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

// The unknowns an integrator that owns its state vector works on: the entries of Y = {q, u, z}
// that move the robot (a decoupled body's q and u left out), their right-hand side on the very
// state the stepper owns (so servo targets and locks set in it between steps are seen without
// copying), the projection, and the absolute tolerances. Nothing here knows the state's layout
// beyond what Simbody reports, so states added by force elements are unknowns like any other.
class SystemVector {
 public:
  SystemVector(const SimTK::MultibodySystem& system, const SimTK::State& initial, const TimeStepperOptions& o)
      : system_(system), state_(initial), accuracy_(o.accuracy) {
    system_.realize(state_, SimTK::Stage::Position);
    system_.project(state_, accuracy_ / 10);
    ChooseUnknowns(o.decoupled_bodies);
  }

  int size() const { return static_cast<int>(unknowns_.size()); }
  const SimTK::MultibodySystem& system() const { return system_; }
  const SimTK::State& state() const { return state_; }
  SimTK::State& UpdState() { return state_; }

  void Gather(const SimTK::Vector& Y, double* y) const {
    for (std::size_t k = 0; k < unknowns_.size(); ++k) y[k] = Y[unknowns_[k]];
  }
  void GatherY(double* y) const { Gather(state_.getY(), y); }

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
      return false;  // the solver reports the failure with the time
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
        // to: a failed projection, which the solver answers by retrying with a smaller step.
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

  // Projects the state as it is (after a change by hand) and realizes it to Stage::Position.
  void ProjectState() {
    system_.realize(state_, SimTK::Stage::Position);
    system_.project(state_, accuracy_ / 10);
  }

  // Simbody measures errors in q and u with the state's unit weights (1 for the generalized
  // coordinates of a humanoid: metres and radians) and in z with its z weights; the same
  // scale as the solver's absolute tolerance makes `accuracy` mean the same for every integrator.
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

 private:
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
    // A mobilizer that uses a quaternion has it in its first four q (Free, Ball, FreeLine,
    // LineOrientation).
    has_constraints_ = matter.getNumConstraints() > 0;
    for (SimTK::MobilizedBodyIndex b(1); b < matter.getNumBodies(); ++b) {
      if (!matter.isUsingQuaternion(state_, b)) continue;
      const int q0 = matter.getMobilizedBody(b).getFirstQIndex(state_);
      if (position[q0] >= 0) quaternions_.push_back(position[q0]);
    }
  }

  const SimTK::MultibodySystem& system_;
  SimTK::State state_;
  double accuracy_;
  std::vector<int> unknowns_;     // indices into Y that the solver integrates
  std::vector<int> quaternions_;  // where in y each quaternion of the unknowns starts
  bool has_constraints_ = false;
};

// CVODE (BDF, Newton iteration, dense direct solver) on the SystemVector's unknowns.
class CvodeStepper final : public TimeStepper {
 public:
  CvodeStepper(const SimTK::MultibodySystem& system, const SimTK::State& initial, const TimeStepperOptions& o)
      : vector_(system, initial, o), y_(vector_.size()) {
    vector_.GatherY(y_.data());
    CvodeSolver::Options options;
    options.relative_tolerance = o.accuracy;
    options.absolute_tolerances = vector_.AbsoluteTolerances(o.accuracy);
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
        vector_.size(), vector_.state().getTime(), y_.data(),
        [this](double t, const double* y, double* ydot) { return vector_.Rhs(t, y, ydot); }, options,
        [this](double t, double* y) { return vector_.Project(t, y); });
  }

  const SimTK::State& state() const override { return vector_.state(); }
  SimTK::State& UpdState() override { return vector_.UpdState(); }

  void StepTo(double t) override {
    int retries = 0;
    while (vector_.state().getTime() < t) {
      const bool ok = solver_->StepTo(t, y_.data());
      const double reached = solver_->time();
      vector_.SetState(reached, y_.data());
      if (ok) break;
      if (solver_->ran_out_of_steps() || retries++ >= kRetriesAtOneTime) {
        const std::string hint = solver_->ran_out_of_steps() ? " (plant.max_steps)" : "";
        throw IntegratorFailure(reached, AtTime(reached, solver_->error() + hint));
      }
      ++recoveries_;
      Reinitialize(reached);
    }
    vector_.system().realize(vector_.state(), SimTK::Stage::Position);
  }

  void Restart(SimTK::Stage) override {
    vector_.ProjectState();
    vector_.GatherY(y_.data());
    Reinitialize(vector_.state().getTime());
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

  SystemVector vector_;
  std::vector<double> y_;
  std::unique_ptr<CvodeSolver> solver_;
  long steps_before_ = 0, rhs_before_ = 0, jacobians_before_ = 0;
};

// One-step-a-tick implicit integrators on the SystemVector's unknowns, whose Newton iteration
// starts with the linearly implicit step: Euler (`rosenbrock_euler`),
//   (I − h·J)·Δ = h·f(t_n, y_n),   y_{n+1} = y_n + Δ, projected,
// and the variable-step BDF2 linearized the same way (`linearly_implicit_bdf2`, the default; below
// in StepTo), whose first step after a start or a restart is that Euler step. Both are L-stable,
// so the stiff contact and servo modes are damped rather than resolved, and where the linear
// model holds both need one right-hand side a step: f(t_{n+1}, y_{n+1}) serves the Newton check,
// the error estimate and the next step, and, evaluated on the state the plant hands out, it is
// the realization the sensors read at the tick (nothing is realized twice). Euler damps a
// resolved oscillation too, by about (h·ω)²/2 a step: the robot's settling on its soles (about
// 50 Hz) lost a fifth of its first swing; BDF2's damping is about (h·ω)⁴/4 a step
// (docs/integrators.md).
// - The Newton check. The linear step is Newton's first iterate on the implicit formula; its
//   residual at the new state costs nothing, and where the correction it asks for is over
//   CVODE's convergence bound the iteration goes on (one right-hand side a correction). So the
//   result is the implicit formula's whatever the Jacobian's age or the servo ramps' ∂f/∂t:
//   without it, under fast commanded motion the wrist's acceleration was off by 1 m/s².
// - What the linear model missed. The first iterate's linear model of f over the step is
//   f_n + J·Δ plus what that model missed over the step before, per second (the residual of a
//   stale Jacobian and of the servo ramps changes slowly from one step to the next): with it the
//   first iterate passes the check at nearly every step, also under fast motion.
// - The step is checked against `accuracy` with the method's local error, filtered through
//   (I − b·h·J)⁻¹ (ErrorNorm), in the solver's weighted RMS norm; a failed check forms a fresh
//   Jacobian if the one in use has passed a step as long (or its iteration stalled), otherwise
//   it shortens the step.
// J is a finite-difference Jacobian over every unknown (whatever force elements add to the
// state), formed at the start, after a restart, after a failed check and at most a second of
// 1 ms steps apart, as cvode_bdf's backstop.
class LinearlyImplicitStepper final : public TimeStepper {
 public:
  LinearlyImplicitStepper(const SimTK::MultibodySystem& system, const SimTK::State& initial,
                          const TimeStepperOptions& o, bool second_order)
      : vector_(system, initial, o),
        second_order_(second_order),
        n_(vector_.size()),
        rtol_(o.accuracy),
        atol_(vector_.AbsoluteTolerances(o.accuracy)),
        max_step_(o.max_step),
        max_steps_(o.max_steps > 0 ? o.max_steps : 500),
        y_(n_),
        y_new_(n_),
        f_(n_),
        f_new_(n_),
        column_(n_),
        jacobian_(n_, n_),
        newton_(n_, n_),
        lu_(n_),
        delta_(n_),
        missed_(n_),
        residuals_(n_) {
    f_previous_.setZero(n_);
    delta_previous_.setZero(n_);
    vector_.GatherY(y_.data());
    time_ = vector_.state().getTime();
  }

  const SimTK::State& state() const override { return vector_.state(); }
  SimTK::State& UpdState() override { return vector_.UpdState(); }

  void StepTo(double t) override {
    int taken = 0;
    const double shortest = kMinimumStep * std::max(1.0, std::abs(t));
    while (time_ < t) {
      // A target a rounding error away (the tick times of two callers computed differently, or a
      // shortened step ending just short of it) is reached by moving the clock: no step is that short.
      if (t - time_ < shortest) {
        time_ = t;
        vector_.SetState(time_, y_.data());
        break;
      }
      if (!have_f_) {
        ++rhs_;
        if (!vector_.Rhs(time_, y_.data(), f_.data())) Fail("the right-hand side failed at the last good state");
        have_f_ = true;
      }
      if (!have_jacobian_ || jacobian_age_ >= kJacobianInterval) FormJacobian();
      double h = std::min(h_ > 0 ? h_ : t - time_, t - time_);
      if (max_step_ > 0) h = std::min(h, max_step_);
      if (t - (time_ + h) < shortest) h = t - time_;
      if (h < shortest) Fail("the step fell below its minimum");
      if (++taken > max_steps_) {
        Fail("took its limit of " + std::to_string(max_steps_) + " steps before reaching t = " + std::to_string(t) +
             " s (plant.max_steps)");
      }
      // Variable-step BDF2 written for the increment Δ = y_{n+1} − y_n,
      //   Δ − a·Δ_{n−1} = b·h·f(t_{n+1}, y_{n+1}),   ω = h/h_{n−1}, a = ω²/(1+2ω), b = (1+ω)/(1+2ω),
      // with f(y_{n+1}) linearized about y_n: (I − b·h·J)·Δ = b·h·(f_n + h·m) + a·Δ_{n−1}, m what
      // the linear model missed a second over the step before (none after a start, a restart, a
      // failed check or a new Jacobian). Without a previous step (start, restart; and always for
      // rosenbrock_euler) a = 0, b = 1: Euler.
      const bool bdf2 = second_order_ && have_history_;
      const double omega = bdf2 ? h / h_previous_ : 0.0;
      const double a = bdf2 ? omega * omega / (1 + 2 * omega) : 0.0;
      const double b = bdf2 ? (1 + omega) / (1 + 2 * omega) : 1.0;
      // Ticks one period apart differ in the last bits of t − t_n: the same step, the same matrix.
      if (std::abs(b * h - h_factored_) > kSameStep * b * h) Factor(b * h);
      // A step that reaches the target ends exactly on it: t_n + (t − t_n) need not round to t.
      const double t_new = h == t - time_ ? t : time_ + h;
      column_ = (b * h) * f_;
      if (bdf2) column_ += a * delta_previous_;
      if (have_missed_) column_ += (b * h * h) * missed_;
      delta_.noalias() = lu_.solve(column_);
      y_new_ = y_ + delta_;
      residuals_.setZero();
      ++rhs_;
      bool ok = vector_.Project(t_new, y_new_.data()) && vector_.Rhs(t_new, y_new_.data(), f_new_.data());
      // The linearly implicit step is Newton's first iterate on the implicit formula
      //   G(y) = (y − y_n) − a·Δ_{n−1} − b·h·f(t_{n+1}, y) = 0
      // from y_n, with the Jacobian in use. Its residual at the new state costs no evaluation (f
      // there is the one just taken), and the correction it asks for, (I − b·h·J)⁻¹·G, says how
      // far the iterate is from the formula's solution: what a stale Jacobian or the servo ramps'
      // ∂f/∂t leave out shows there. Where the correction is within CVODE's bound on its own
      // iteration (kNewtonCoefficient), the iterate stands, and a step costs one evaluation;
      // otherwise Newton's iteration goes on, one evaluation a correction, each judged on the
      // residual at the state it produced.
      bool converged = false;
      double last_correction = 0;
      const double newton_tolerance = kNewtonCoefficient / std::abs(ErrorConstant(bdf2, omega));
      for (int k = 0; ok; ++k) {
        column_ = (y_new_ - y_) - (b * h) * f_new_;
        if (bdf2) column_ -= a * delta_previous_;
        residuals_ += column_;
        delta_.noalias() = lu_.solve(column_);
        const double correction = WeightedNorm(delta_);
        if (correction <= newton_tolerance) {
          converged = true;
          break;
        }
        // Diverging, or not there within CVODE's three corrections: the Jacobian is suspect (below).
        if (k == kMaxCorrections || (k > 0 && correction > kDivergence * last_correction)) break;
        last_correction = correction;
        y_new_ -= delta_;
        ++rhs_;
        ok = vector_.Project(t_new, y_new_.data()) && vector_.Rhs(t_new, y_new_.data(), f_new_.data());
      }
      const double error = ok && converged ? ErrorNorm(bdf2, h, omega) : std::numeric_limits<double>::infinity();
      const double exponent = bdf2 ? 1.0 / 3.0 : 0.5;
      if (ok && error <= 1.0) {
        // Accepted: the state the plant hands out is y_{n+1}, realized to Stage::Acceleration.
        // What the linear model f_n + J·Δ missed of f_{n+1} over this step, per second of it:
        // b·h·(f_{n+1} − f_n − J·Δ) = b·h·ρ − ΣG over the iterates, with ρ what it was told.
        if (!have_missed_) missed_.setZero();
        missed_ -= residuals_ / (b * h * h);
        have_missed_ = true;
        delta_previous_ = y_new_ - y_;
        h_previous_ = h;
        have_history_ = true;
        f_previous_.swap(f_);
        y_.swap(y_new_);
        f_.swap(f_new_);
        time_ = t_new;
        ++steps_;
        ++jacobian_age_;
        longest_passed_ = std::max(longest_passed_, h);
        // The step grows back toward the tick after a shortened one, and never shrinks when it passed.
        h_ = h * std::min(2.0, std::max(1.0, kSafety * std::pow(error, -exponent)));
        continue;
      }
      // A failed check means the step met what the history does not describe (a kink of the
      // friction law, a contact change): the retry starts afresh with an Euler step, as after a
      // restart. Kept, the history of a failed step once carried a run of Fig. 6 under
      // ceres_inertial into steps that unloaded the soles (docs/integrators.md).
      have_history_ = false;
      have_missed_ = false;
      // The Jacobian is suspect only if it has passed a step this long since it was formed: then
      // the system has moved away from it. A longer step than any it has passed (the step growing
      // back toward a tick longer than the stiff modes allow) is the step's fault, not its.
      // An iteration that did not converge says so of the Jacobian whatever the step.
      const bool stalled = ok && !converged;
      if (jacobian_age_ > 0 && (stalled || h <= longest_passed_ * (1 + kSameStep))) {
        have_jacobian_ = false;
        h_ = h;
      } else {
        h_ = h * (std::isfinite(error) ? std::clamp(kSafety * std::pow(error, -exponent), 0.2, 0.9) : 0.25);
      }
      vector_.SetState(time_, y_.data());
    }
  }

  void Restart(SimTK::Stage) override {
    vector_.ProjectState();
    vector_.GatherY(y_.data());
    time_ = vector_.state().getTime();
    have_f_ = false;
    have_jacobian_ = false;
    have_history_ = false;
    have_missed_ = false;
    h_ = 0;
    ++restarts_;
  }

  long steps() const override { return steps_; }
  long rhs_evaluations() const override { return rhs_; }
  long jacobian_evaluations() const override { return jacobians_; }

 private:
  // One second of 1 ms steps, as cvode_bdf's backstop (docs/performance.md).
  static constexpr long kJacobianInterval = 1000;
  static constexpr double kSafety = 0.9;
  static constexpr double kMinimumStep = 1e-12;
  static constexpr double kSameStep = 1e-9;  // relative
  // Newton's iteration as CVODE runs it (its defaults): the iterate stands when what is left of
  // its correction, times the method's error constant (what turns the step's correction into its
  // local error: 2/9 for BDF2 at equal steps, 1/2 for Euler), is under a tenth of the tolerated
  // local error; at most three corrections a try; an iteration whose correction doubles diverges.
  static constexpr double kNewtonCoefficient = 0.1;
  static constexpr int kMaxCorrections = 3;
  static constexpr double kDivergence = 2.0;

  [[noreturn]] void Fail(const std::string& why) {
    vector_.SetState(time_, y_.data());
    throw IntegratorFailure(time_, AtTime(time_, why));
  }

  // Forward differences about (t_n, y_n), with the increment CVODE uses for its dense
  // Jacobians: sqrt(ε) relative, or its share of the absolute tolerance near zero.
  void FormJacobian() {
    const double root_eps = std::sqrt(std::numeric_limits<double>::epsilon());
    for (int j = 0; j < n_; ++j) {
      const double yj = y_[j];
      const double increment = root_eps * std::max(std::abs(yj), atol_[j] / rtol_);
      y_[j] = yj + increment;
      ++rhs_;
      const bool ok = vector_.Rhs(time_, y_.data(), column_.data());
      y_[j] = yj;
      if (!ok) Fail("the right-hand side failed while forming the Jacobian");
      jacobian_.col(j) = (column_ - f_) / increment;
    }
    vector_.SetState(time_, y_.data());
    ++jacobians_;
    have_missed_ = false;
    jacobian_age_ = 0;
    longest_passed_ = 0;
    have_jacobian_ = true;
    h_factored_ = 0;
  }

  void Factor(double h) {
    newton_ = -h * jacobian_;
    newton_.diagonal().array() += 1.0;
    lu_.compute(newton_);
    if (!(lu_.matrixLU().diagonal().cwiseAbs().minCoeff() > 0)) Fail("the Newton matrix is singular");
    h_factored_ = h;
  }

  // The local error of the step just taken, filtered through (I − b·h·J)⁻¹ as Shampine does for
  // stiff solvers (the estimate of RADAU5 and MATLAB's ode23s): unfiltered, it is dominated by
  // the stiff modes' accelerations, which the method damps rather than follows; filtered, those
  // modes count with their damped share and the smooth motion with its own. CVODE's weighted RMS
  // norm. Euler's is (h/2)(f_{n+1} − f_n). BDF2's is the residual its formula leaves for the
  // exact solution, C(ω)·h³·y''' (C(1) = −2/9), with y''' the second divided difference of f
  // over t_{n−1}, t_n, t_{n+1}.
  double ErrorNorm(bool bdf2, double h, double omega) {
    if (bdf2) {
      const double hp = h_previous_;
      const double c = ErrorConstant(true, omega);
      column_ = (2 * c * h * h * h / (h + hp)) * ((f_new_ - f_) / h - (f_ - f_previous_) / hp);
    } else {
      column_ = (0.5 * h) * (f_new_ - f_);
    }
    delta_.noalias() = lu_.solve(column_);
    return WeightedNorm(delta_);
  }

  // The local error of one step over h^(p+1)·y^(p+1): variable-step BDF2's C(ω) (C(1) = −2/9), Euler's 1/2.
  static double ErrorConstant(bool bdf2, double omega) {
    if (!bdf2) return 0.5;
    return 1.0 / 6 - 1.0 / (6 * omega * (1 + 2 * omega)) - (1 + omega) / (2 * (1 + 2 * omega));
  }

  // CVODE's weighted RMS norm, with the weights of the step from y_n to y_{n+1}.
  double WeightedNorm(const Eigen::VectorXd& v) const {
    double sum = 0;
    for (int i = 0; i < n_; ++i) {
      const double weight = rtol_ * std::max(std::abs(y_[i]), std::abs(y_new_[i])) + atol_[i];
      const double e = v[i] / weight;
      sum += e * e;
    }
    return std::sqrt(sum / n_);
  }

  SystemVector vector_;
  const bool second_order_;
  const int n_;
  const double rtol_;
  const std::vector<double> atol_;
  const double max_step_;
  const int max_steps_;
  Eigen::VectorXd y_, y_new_, f_, f_new_, column_, f_previous_, delta_previous_;
  double h_previous_ = 0;
  bool have_history_ = false;
  Eigen::MatrixXd jacobian_, newton_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  Eigen::VectorXd delta_;
  Eigen::VectorXd missed_, residuals_;
  bool have_missed_ = false;
  double time_ = 0;
  double h_ = 0;  // the next step; 0: up to the target
  double h_factored_ = 0;
  bool have_f_ = false, have_jacobian_ = false;
  long jacobian_age_ = 0;
  double longest_passed_ = 0;  // the longest step accepted with the Jacobian in use
  long steps_ = 0, rhs_ = 0, jacobians_ = 0;
};

}  // namespace

const std::vector<std::string>& TimeStepperNames() {
  static const std::vector<std::string> names = {"cvode_bdf", "linearly_implicit_bdf2", "rosenbrock_euler", "cpodes", "rk_merson", "rk3", "semi_explicit_euler2"};
  return names;
}

std::unique_ptr<TimeStepper> MakeTimeStepper(const SimTK::MultibodySystem& system, const SimTK::State& initial,
                                             const TimeStepperOptions& options) {
  if (options.integrator == "cvode_bdf") return std::make_unique<CvodeStepper>(system, initial, options);
  if (options.integrator == "linearly_implicit_bdf2" || options.integrator == "rosenbrock_euler") {
    return std::make_unique<LinearlyImplicitStepper>(system, initial, options,
                                                     options.integrator == "linearly_implicit_bdf2");
  }
  return std::make_unique<SimbodyStepper>(system, initial, options);
}

}  // namespace counterpoise
