// CVODE (SUNDIALS 6.4) behind an API that exposes no SUNDIALS symbol.
//
// Simbody's libSimTKmath exports its own bundled copy of old SUNDIALS functions (N_V*, dense*),
// so SUNDIALS 6's shared libraries and Simbody clash in one process. This library links the
// static SUNDIALS archives with hidden visibility and exports only CvodeSolver.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#define COUNTERPOISE_CVODE_API __attribute__((visibility("default")))

namespace counterpoise {

/// Variable-order BDF with Newton iteration and a dense direct linear solver (Eigen's LU).
class COUNTERPOISE_CVODE_API CvodeSolver {
 public:
  /// dy/dt = f(t, y). Return false for an unrecoverable failure of the right-hand side.
  using Rhs = std::function<bool(double t, const double* y, double* ydot)>;
  /// Moves y in place onto the constraint manifold (e.g. Simbody's System::project).
  using Projection = std::function<bool(double t, double* y)>;

  struct Options {
    double relative_tolerance = 1e-4;
    double absolute_tolerance = 1e-6;
    /// Per component; when not empty it replaces absolute_tolerance and has `size` entries.
    std::vector<double> absolute_tolerances;
    double max_step = 0.0;  ///< 0: no limit
    long max_steps = 500;   ///< internal steps allowed per StepTo call
    int max_order = 5;
    /// Steps between Jacobian evaluations (CVODE's msbj) and between Newton-matrix setups
    /// (msbp); CVODE also refreshes both when Newton fails to converge. 0: CVODE's default.
    long jacobian_interval = 0;
    int setup_interval = 0;
    /// Relative change of gamma = h * beta that triggers a new Newton matrix; 0: CVODE's default (0.3).
    double setup_gamma_change = 0.0;
  };

  CvodeSolver(int size, double t0, const double* y0, Rhs rhs, const Options& options,
              Projection projection = {});
  ~CvodeSolver();
  CvodeSolver(const CvodeSolver&) = delete;
  CvodeSolver& operator=(const CvodeSolver&) = delete;

  /// Integrates to `t_out` (stopping exactly there) and writes the state into `y`.
  /// Returns false on a solver failure; error() then holds CVODE's own message.
  bool StepTo(double t_out, double* y);

  /// Restarts from (t0, y0), e.g. after a discontinuity.
  void Reinitialize(double t0, const double* y0);

  double time() const;
  long steps() const;
  /// Right-hand-side evaluations, those of finite-difference Jacobians included.
  long rhs_evaluations() const;
  long jacobian_evaluations() const;
  /// CVODE's counters (steps, evaluations, setups, failures) as one line, for diagnosis.
  std::string Statistics() const;
  const std::string& error() const;
  /// Whether the last failure was max_steps running out (rather than a convergence failure).
  bool ran_out_of_steps() const;

  /// The SUNDIALS version this library was built with.
  static std::string SundialsVersion();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace counterpoise
