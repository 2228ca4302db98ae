// A SUNDIALS direct linear solver for CVODE's Newton systems that factors the dense Newton
// matrix with Eigen's partial-pivoting LU (sim.cvode.linear_solver = "eigen_lu",
// docs/continuous-simulation.md). Private to src/sim.
#pragma once

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

namespace ehs::sim::detail {

/// A matrix-based direct SUNLinearSolver for an n x n SUNDenseMatrix: setup() factors it (a zero
/// pivot is the recoverable SUNLS_LUFACT_FAIL, as SUNLinSol_Dense reports it), solve() solves
/// with the factors. n = 7 (the closed loop) uses Eigen's fixed-size LU, any other n the
/// dynamic-size one. nullptr if it cannot be made; SUNLinSolFree frees it.
[[nodiscard]] SUNLinearSolver make_eigen_lu_solver(long n, SUNContext context);

}  // namespace ehs::sim::detail
