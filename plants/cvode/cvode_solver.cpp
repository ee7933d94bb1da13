#include "plants/cvode/cvode_solver.h"

#include <cvode/cvode.h>
#include <cvode/cvode_proj.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_version.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/LU>

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace counterpoise {
namespace {

// The Newton matrix's dense LU (partial pivoting, as SUNDIALS' dense solver) by Eigen, whose
// blocked, vectorised kernels factor and back-substitute the matrices of a humanoid (80-odd
// unknowns) several times faster than SUNDIALS' plain loops (docs/performance.md).
struct EigenLu {
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
};

SUNLinearSolver_Type LuType(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID LuId(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int LuInitialize(SUNLinearSolver) { return SUNLS_SUCCESS; }

int LuSetup(SUNLinearSolver solver, SUNMatrix a) {
  auto* content = static_cast<EigenLu*>(solver->content);
  const sunindextype n = SUNDenseMatrix_Rows(a);
  content->lu.compute(Eigen::Map<const Eigen::MatrixXd>(SUNDenseMatrix_Data(a), n, n));
  // A zero pivot, as SUNDIALS' dense solver reports it: recoverable, CVODE retries with a
  // smaller step.
  if (!(content->lu.matrixLU().diagonal().cwiseAbs().minCoeff() > 0)) return SUNLS_LUFACT_FAIL;
  return SUNLS_SUCCESS;
}

int LuSolve(SUNLinearSolver solver, SUNMatrix, N_Vector x, N_Vector b, realtype) {
  auto* content = static_cast<EigenLu*>(solver->content);
  const sunindextype n = N_VGetLength(b);
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(x), n) =
      content->lu.solve(Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(b), n));
  return SUNLS_SUCCESS;
}

int LuFree(SUNLinearSolver solver) {
  if (solver == nullptr) return SUNLS_SUCCESS;
  delete static_cast<EigenLu*>(solver->content);
  solver->content = nullptr;
  SUNLinSolFreeEmpty(solver);
  return SUNLS_SUCCESS;
}

SUNLinearSolver NewEigenLu(int size, SUNContext context) {
  SUNLinearSolver solver = SUNLinSolNewEmpty(context);
  if (solver == nullptr) return nullptr;
  solver->ops->gettype = LuType;
  solver->ops->getid = LuId;
  solver->ops->initialize = LuInitialize;
  solver->ops->setup = LuSetup;
  solver->ops->solve = LuSolve;
  solver->ops->free = LuFree;
  solver->content = new EigenLu{Eigen::PartialPivLU<Eigen::MatrixXd>(size)};
  return solver;
}

}  // namespace

struct CvodeSolver::Impl {
  int size = 0;
  CvodeSolver::Rhs rhs;
  CvodeSolver::Projection projection;
  Options options;
  SUNContext context = nullptr;
  N_Vector y = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  void* memory = nullptr;
  double t = 0.0;
  std::string error;
  int flag = 0;
  std::vector<double> scratch;

  static int EvalRhs(realtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<Impl*>(user);
    return self->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)) ? 0 : -1;
  }

  // CVODE asks for the correction that takes ycur onto the manifold.
  static int Project(realtype t, N_Vector ycur, N_Vector corr, realtype, N_Vector, void* user) {
    auto* self = static_cast<Impl*>(user);
    const double* y = N_VGetArrayPointer(ycur);
    double* c = N_VGetArrayPointer(corr);
    std::copy(y, y + self->size, self->scratch.begin());
    if (!self->projection(t, self->scratch.data())) return -1;
    for (int i = 0; i < self->size; ++i) c[i] = self->scratch[i] - y[i];
    return 0;
  }

  static void ErrorHandler(int code, const char* module, const char* function, char* message,
                           void* user) {
    auto* self = static_cast<Impl*>(user);
    self->error = std::string(module) + " " + function + " (" + std::to_string(code) + "): " + message;
  }

  void Check(int flag, const char* what) {
    if (flag < 0) throw std::runtime_error(std::string("CVODE setup failed in ") + what + ": " + error);
  }
};

CvodeSolver::CvodeSolver(int size, double t0, const double* y0, Rhs rhs, const Options& options,
                         Projection projection)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.size = size;
  m.rhs = std::move(rhs);
  m.projection = std::move(projection);
  m.options = options;
  m.t = t0;
  m.scratch.resize(size);
  if (SUNContext_Create(nullptr, &m.context) != 0) throw std::runtime_error("SUNContext_Create failed");
  m.y = N_VNew_Serial(size, m.context);
  std::copy(y0, y0 + size, N_VGetArrayPointer(m.y));
  m.memory = CVodeCreate(CV_BDF, m.context);
  if (m.memory == nullptr) throw std::runtime_error("CVodeCreate failed");
  m.Check(CVodeSetErrHandlerFn(m.memory, &Impl::ErrorHandler, &m), "CVodeSetErrHandlerFn");
  m.Check(CVodeInit(m.memory, &Impl::EvalRhs, t0, m.y), "CVodeInit");
  m.Check(CVodeSetUserData(m.memory, &m), "CVodeSetUserData");
  if (options.absolute_tolerances.empty()) {
    m.Check(CVodeSStolerances(m.memory, options.relative_tolerance, options.absolute_tolerance),
            "CVodeSStolerances");
  } else {
    if (static_cast<int>(options.absolute_tolerances.size()) != size) {
      throw std::invalid_argument("CvodeSolver: absolute_tolerances must have one entry per component");
    }
    N_Vector atol = N_VNew_Serial(size, m.context);
    std::copy(options.absolute_tolerances.begin(), options.absolute_tolerances.end(), N_VGetArrayPointer(atol));
    const int flag = CVodeSVtolerances(m.memory, options.relative_tolerance, atol);
    N_VDestroy(atol);  // CVODE keeps its own copy
    m.Check(flag, "CVodeSVtolerances");
  }
  m.matrix = SUNDenseMatrix(size, size, m.context);
  m.linear_solver = NewEigenLu(size, m.context);
  if (m.matrix == nullptr || m.linear_solver == nullptr) {
    throw std::runtime_error("CVODE dense linear solver could not be created");
  }
  m.Check(CVodeSetLinearSolver(m.memory, m.linear_solver, m.matrix), "CVodeSetLinearSolver");
  m.Check(CVodeSetMaxNumSteps(m.memory, options.max_steps), "CVodeSetMaxNumSteps");
  m.Check(CVodeSetMaxOrd(m.memory, options.max_order), "CVodeSetMaxOrd");
  if (options.max_step > 0) m.Check(CVodeSetMaxStep(m.memory, options.max_step), "CVodeSetMaxStep");
  if (options.jacobian_interval > 0) {
    m.Check(CVodeSetJacEvalFrequency(m.memory, options.jacobian_interval), "CVodeSetJacEvalFrequency");
  }
  if (options.setup_interval > 0) {
    m.Check(CVodeSetLSetupFrequency(m.memory, options.setup_interval), "CVodeSetLSetupFrequency");
  }
  if (options.setup_gamma_change > 0) {
    m.Check(CVodeSetDeltaGammaMaxLSetup(m.memory, options.setup_gamma_change), "CVodeSetDeltaGammaMaxLSetup");
  }
  if (m.projection) m.Check(CVodeSetProjFn(m.memory, &Impl::Project), "CVodeSetProjFn");
}

CvodeSolver::~CvodeSolver() {
  Impl& m = *impl_;
  if (m.memory) CVodeFree(&m.memory);
  if (m.linear_solver) SUNLinSolFree(m.linear_solver);
  if (m.matrix) SUNMatDestroy(m.matrix);
  if (m.y) N_VDestroy(m.y);
  if (m.context) SUNContext_Free(&m.context);
}

bool CvodeSolver::StepTo(double t_out, double* y) {
  Impl& m = *impl_;
  m.error.clear();
  CVodeSetStopTime(m.memory, t_out);
  realtype t_reached = m.t;
  const int flag = CVode(m.memory, t_out, m.y, &t_reached, CV_NORMAL);
  m.flag = flag;
  m.t = t_reached;
  const double* data = N_VGetArrayPointer(m.y);
  std::copy(data, data + m.size, y);
  if (flag < 0) {
    if (m.error.empty()) m.error = "CVode returned " + std::to_string(flag);
    return false;
  }
  return true;
}

void CvodeSolver::Reinitialize(double t0, const double* y0) {
  Impl& m = *impl_;
  std::copy(y0, y0 + m.size, N_VGetArrayPointer(m.y));
  m.t = t0;
  m.Check(CVodeReInit(m.memory, t0, m.y), "CVodeReInit");
}

double CvodeSolver::time() const { return impl_->t; }

long CvodeSolver::steps() const {
  long n = 0;
  CVodeGetNumSteps(impl_->memory, &n);
  return n;
}

long CvodeSolver::rhs_evaluations() const {
  long rhs = 0, jacobian_rhs = 0;
  CVodeGetNumRhsEvals(impl_->memory, &rhs);
  CVodeGetNumLinRhsEvals(impl_->memory, &jacobian_rhs);
  return rhs + jacobian_rhs;
}

long CvodeSolver::jacobian_evaluations() const {
  long n = 0;
  CVodeGetNumJacEvals(impl_->memory, &n);
  return n;
}

std::string CvodeSolver::Statistics() const {
  long steps = 0, rhs = 0, setups = 0, error_fails = 0, newton = 0, newton_fails = 0, jac = 0, jac_rhs = 0;
  int q_last = 0, q_current = 0;
  double h0 = 0, h_last = 0, h_current = 0, t_current = 0;
  CVodeGetIntegratorStats(impl_->memory, &steps, &rhs, &setups, &error_fails, &q_last, &q_current, &h0, &h_last,
                          &h_current, &t_current);
  CVodeGetNonlinSolvStats(impl_->memory, &newton, &newton_fails);
  CVodeGetNumJacEvals(impl_->memory, &jac);
  CVodeGetNumLinRhsEvals(impl_->memory, &jac_rhs);
  return "steps " + std::to_string(steps) + ", rhs " + std::to_string(rhs) + ", linear setups " +
         std::to_string(setups) + ", error test failures " + std::to_string(error_fails) + ", newton iterations " +
         std::to_string(newton) + ", newton failures " + std::to_string(newton_fails) + ", jacobians " +
         std::to_string(jac) + " (" + std::to_string(jac_rhs) + " rhs)";
}

const std::string& CvodeSolver::error() const { return impl_->error; }

bool CvodeSolver::ran_out_of_steps() const { return impl_->flag == CV_TOO_MUCH_WORK; }

std::string CvodeSolver::SundialsVersion() {
  char version[32] = {};
  SUNDIALSGetVersion(version, sizeof(version));
  return version;
}

}  // namespace counterpoise
