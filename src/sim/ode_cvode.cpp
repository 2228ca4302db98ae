// SPDX-License-Identifier: BSD-3-Clause
#include "ode_cvode.hpp"

#include "cvode_eigen_lu.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <stdexcept>

namespace ehs::sim::detail {
namespace {

// RAII for the SUNDIALS objects; each deleter is the library's own destructor.
struct ContextDeleter {
  void operator()(SUNContext c) const noexcept { SUNContext_Free(&c); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const noexcept { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const noexcept { SUNMatDestroy(m); }
};
struct SolverDeleter {
  void operator()(SUNLinearSolver s) const noexcept { SUNLinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* m) const noexcept { CVodeFree(&m); }
};
using Context = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using Vector = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using Matrix = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using Solver = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SolverDeleter>;
using Memory = std::unique_ptr<void, CvodeDeleter>;

int rhs_adapter(sunrealtype t, N_Vector x, N_Vector dxdt, void* user_data) {
  const auto& p = *static_cast<const CvodeProblem*>(user_data);
  double* d = N_VGetArrayPointer(dxdt);
  p.rhs(p.context, t, N_VGetArrayPointer(x), d);
  // A non-finite derivative is a recoverable error: CVODE retries with a smaller step and, if
  // that keeps failing, returns CV_REPTD_RHSFUNC_ERR (or CV_FIRST_RHSFUNC_ERR) instead of
  // carrying NaN through its Newton iteration.
  for (std::size_t i = 0; i < p.n; ++i) {
    if (!std::isfinite(d[i])) return 1;
  }
  return 0;
}

// CVODE reports its errors here instead of printing them; the last one goes into the stats.
void error_handler(int, const char*, const char*, char* msg, void* user_data) {
  auto& stats = *static_cast<CvodeStats*>(user_data);
  try {
    stats.solver_message = msg ? msg : "";
  } catch (...) {  // a message we cannot store is not worth a crash in C code
  }
}

std::string flag_name(long flag) {
  char* name = CVodeGetReturnFlagName(flag);  // malloc'd by CVODE
  std::string s = name ? name : "unknown CVODE flag";
  std::free(name);
  return s;
}

void check_setup(int flag, const char* call) {
  if (flag < 0) throw std::runtime_error(std::string("CVODE setup: ") + call + " returned " + flag_name(flag));
}

std::size_t count(void* mem, int (*get)(void*, long*)) {
  long v = 0;
  return get(mem, &v) == CV_SUCCESS && v > 0 ? static_cast<std::size_t>(v) : 0;
}

/// CvodeSettings (docs/continuous-simulation.md) on the solver `m`.
void apply_settings(void* m, const CvodeSettings& settings) {
  check_setup(CVodeSetMaxOrd(m, static_cast<int>(settings.max_order)), "CVodeSetMaxOrd");
  check_setup(CVodeSetStabLimDet(m, settings.stability_limit_detection ? SUNTRUE : SUNFALSE), "CVodeSetStabLimDet");
  check_setup(CVodeSetMaxNonlinIters(m, static_cast<int>(settings.max_nonlinear_iterations)), "CVodeSetMaxNonlinIters");
  check_setup(CVodeSetJacEvalFrequency(m, static_cast<long>(settings.jacobian_every_steps)), "CVodeSetJacEvalFrequency");
  check_setup(CVodeSetLSetupFrequency(m, static_cast<long>(settings.setup_every_steps)), "CVodeSetLSetupFrequency");
  if (settings.max_step_s > 0.0) check_setup(CVodeSetMaxStep(m, settings.max_step_s), "CVodeSetMaxStep");
  if (settings.initial_step_s > 0.0) check_setup(CVodeSetInitStep(m, settings.initial_step_s), "CVodeSetInitStep");
}

/// CVODE's counters after the run.
void read_stats(void* m, CvodeStats& stats) {
  stats.steps = count(m, CVodeGetNumSteps);
  stats.rhs_evaluations = count(m, CVodeGetNumRhsEvals) + count(m, CVodeGetNumLinRhsEvals);
  stats.jacobian_evaluations = count(m, CVodeGetNumJacEvals);
  stats.newton_iterations = count(m, CVodeGetNumNonlinSolvIters);
  stats.error_test_failures = count(m, CVodeGetNumErrTestFails);
  stats.convergence_failures = count(m, CVodeGetNumNonlinSolvConvFails);
  int q = 0;
  if (CVodeGetLastOrder(m, &q) == CV_SUCCESS) stats.last_order = q;
}

}  // namespace

CvodeStats integrate_dense_cvode(const CvodeProblem& problem, const double* x0, double duration_s,
                                 double output_interval_s, const OdeTolerances& tol, const CvodeSettings& settings,
                                 double* x_failed) {
  const auto n = static_cast<sunindextype>(problem.n);
  CvodeStats stats;
  SUNContext raw_context = nullptr;
  if (SUNContext_Create(nullptr, &raw_context) != 0 || !raw_context) throw std::runtime_error("CVODE setup: no context");
  const Context context(raw_context);
  const Vector x(N_VNew_Serial(n, raw_context));
  const Vector xo(N_VNew_Serial(n, raw_context));
  if (!x || !xo) throw std::runtime_error("CVODE setup: N_VNew_Serial failed");
  double* xs = N_VGetArrayPointer(x.get());
  double* xos = N_VGetArrayPointer(xo.get());
  for (sunindextype i = 0; i < n; ++i) xs[i] = x0[i];
  // Fused vector operations (one pass instead of a chain of N_VLinearSum): the same arithmetic
  // in the same order, fewer calls; the vectors CVODE clones from x inherit them.
  if (N_VEnableFusedOps_Serial(x.get(), SUNTRUE) != 0) throw std::runtime_error("CVODE setup: N_VEnableFusedOps_Serial failed");

  const Memory mem(CVodeCreate(CV_BDF, raw_context));
  if (!mem) throw std::runtime_error("CVODE setup: CVodeCreate failed");
  void* m = mem.get();
  check_setup(CVodeSetErrHandlerFn(m, error_handler, &stats), "CVodeSetErrHandlerFn");
  check_setup(CVodeInit(m, rhs_adapter, 0.0, x.get()), "CVodeInit");
  check_setup(CVodeSetUserData(m, const_cast<CvodeProblem*>(&problem)), "CVodeSetUserData");
  check_setup(CVodeSStolerances(m, tol.rel, tol.abs), "CVodeSStolerances");
  const Matrix J(SUNDenseMatrix(n, n, raw_context));
  if (!J) throw std::runtime_error("CVODE setup: SUNDenseMatrix failed");
  use_contiguous_dense_ops(J.get());  // the same values as SUNDIALS' own loops, faster
  const bool eigen = settings.linear_solver == CvodeLinearSolver::EigenLu;
  const Solver ls(eigen ? make_eigen_lu_solver(static_cast<long>(n), raw_context)
                        : SUNLinSol_Dense(x.get(), J.get(), raw_context));
  if (!ls) throw std::runtime_error(eigen ? "CVODE setup: the Eigen LU solver failed" : "CVODE setup: SUNLinSol_Dense failed");
  check_setup(CVodeSetLinearSolver(m, ls.get(), J.get()), "CVodeSetLinearSolver");  // DQ Jacobian
  apply_settings(m, settings);

  const auto n_out = static_cast<std::size_t>(std::floor(duration_s / output_interval_s + 1e-9)) + 1;
  const double t_last = static_cast<double>(n_out - 1) * output_interval_s;
  // Stop exactly at the last output time: CVODE never steps past it, so every output is reached.
  if (n_out > 1) check_setup(CVodeSetStopTime(m, t_last), "CVodeSetStopTime");

  auto fail = [&](int flag, double t) {
    stats.flag = flag;
    stats.flag_name = flag_name(flag);
    stats.t_failed = t;
    for (sunindextype i = 0; i < n; ++i) x_failed[i] = xs[i];
  };
  problem.output(problem.context, 0.0, xs);
  std::size_t k = 1;
  while (k < n_out) {
    double tc = 0.0;
    const int flag = CVode(m, t_last, x.get(), &tc, CV_ONE_STEP);
    if (flag < 0) {
      fail(flag, tc);
      break;
    }
    int dky = CV_SUCCESS;
    for (; k < n_out; ++k) {
      const double to = static_cast<double>(k) * output_interval_s;
      if (to > tc) break;
      dky = CVodeGetDky(m, to, 0, xo.get());  // t within the last step: cannot fail
      if (dky != CV_SUCCESS) break;
      problem.output(problem.context, to, xos);
    }
    if (dky != CV_SUCCESS) {
      fail(dky, tc);
      break;
    }
    if (problem.stop(problem.context, tc, xs)) break;
  }
  read_stats(m, stats);
  return stats;
}

}  // namespace ehs::sim::detail
