// SPDX-License-Identifier: BSD-3-Clause
// A SUNDIALS direct linear solver for CVODE's Newton systems that factors the dense Newton
// matrix with Eigen's partial-pivoting LU (sim.cvode.linear_solver = "eigen_lu",
// docs/continuous-simulation.md). Private to src/sim.
#pragma once

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

namespace ehs::sim::detail {

/// A matrix-based direct SUNLinearSolver for an n x n SUNDenseMatrix: setup() factors it (a zero
/// pivot is the recoverable SUNLS_LUFACT_FAIL, as SUNLinSol_Dense reports it), solve() solves
/// with the factors. n = 7 and 8 (the closed loops) use Eigen's fixed-size LU, any other n the
/// dynamic-size one. nullptr if it cannot be made; SUNLinSolFree frees it.
[[nodiscard]] SUNLinearSolver make_eigen_lu_solver(long n, SUNContext context);

/// Replaces the copy, scale-add-identity, zero and clone operations of the SUNDenseMatrix `m`
/// (and of its clones, e.g. CVODE's saved Jacobian) with loops over its contiguous column-major
/// data: the same values, bit for bit (each element gets the same multiplication and addition),
/// without SUNDIALS' per-element column-pointer indexing. CVODE runs them every step.
void use_contiguous_dense_ops(SUNMatrix m) noexcept;

}  // namespace ehs::sim::detail
