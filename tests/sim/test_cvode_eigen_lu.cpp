// SPDX-License-Identifier: BSD-3-Clause
// The Eigen LU linear solver CVODE uses by default (src/sim/cvode_eigen_lu.hpp) against
// SUNDIALS' own dense solver: same solutions to rounding, the same recoverable failure on a
// singular Newton matrix, x and b may be one vector.
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <random>
#include <vector>

#include "../../src/sim/cvode_eigen_lu.hpp"

namespace {

struct Sundials {
  SUNContext context = nullptr;
  Sundials() { SUNContext_Create(nullptr, &context); }
  ~Sundials() { SUNContext_Free(&context); }
};

// Solves A x = b with `ls` (setup then solve); returns setup's flag, x in `x`.
int solve_with(SUNLinearSolver ls, SUNMatrix A, N_Vector x, N_Vector b) {
  EXPECT_EQ(SUNLinSolInitialize(ls), SUNLS_SUCCESS);
  const int flag = SUNLinSolSetup(ls, A);
  if (flag != SUNLS_SUCCESS) return flag;
  EXPECT_EQ(SUNLinSolSolve(ls, A, x, b, 0.0), SUNLS_SUCCESS);
  return flag;
}

void fill(SUNMatrix A, N_Vector b, long n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double* a = SUNDenseMatrix_Data(A);
  for (long i = 0; i < n * n; ++i) a[i] = u(rng);
  for (long i = 0; i < n; ++i) a[i * n + i] += 3.0;  // well conditioned, pivoting still used
  for (long i = 0; i < n; ++i) NV_Ith_S(b, i) = u(rng);
}

TEST(CvodeEigenLu, SolvesAsSundialsDenseDoesForTheLoopsSizeAndOthers) {
  Sundials s;
  for (long n : {7L, 3L, 1L, 12L}) {
    for (unsigned seed = 1; seed <= 20; ++seed) {
      SUNMatrix A = SUNDenseMatrix(n, n, s.context);
      N_Vector b = N_VNew_Serial(n, s.context), xe = N_VNew_Serial(n, s.context), xs = N_VNew_Serial(n, s.context);
      fill(A, b, n, seed);
      SUNLinearSolver eigen = ehs::sim::detail::make_eigen_lu_solver(n, s.context);
      SUNLinearSolver dense = SUNLinSol_Dense(b, A, s.context);
      ASSERT_NE(eigen, nullptr);
      // Eigen first (the dense solver factors A in place).
      ASSERT_EQ(solve_with(eigen, A, xe, b), SUNLS_SUCCESS);
      ASSERT_EQ(solve_with(dense, A, xs, b), SUNLS_SUCCESS);
      for (long i = 0; i < n; ++i) {
        EXPECT_NEAR(NV_Ith_S(xe, i), NV_Ith_S(xs, i), 1e-13 * (1.0 + std::abs(NV_Ith_S(xs, i)))) << n << " " << i;
      }
      SUNLinSolFree(eigen);
      SUNLinSolFree(dense);
      N_VDestroy(b);
      N_VDestroy(xe);
      N_VDestroy(xs);
      SUNMatDestroy(A);
    }
  }
}

TEST(CvodeEigenLu, SingularMatrixIsTheRecoverableFailureSundialsDenseReports) {
  Sundials s;
  for (long n : {7L, 4L}) {
    SUNMatrix A = SUNDenseMatrix(n, n, s.context);
    N_Vector b = N_VNew_Serial(n, s.context), x = N_VNew_Serial(n, s.context);
    fill(A, b, n, 5);
    double* a = SUNDenseMatrix_Data(A);
    for (long i = 0; i < n; ++i) a[2 * n + i] = 0.0;  // column 2 is zero
    SUNLinearSolver eigen = ehs::sim::detail::make_eigen_lu_solver(n, s.context);
    SUNLinearSolver dense = SUNLinSol_Dense(b, A, s.context);
    const int fe = solve_with(eigen, A, x, b);
    EXPECT_EQ(fe, SUNLS_LUFACT_FAIL);
    EXPECT_GT(fe, 0);  // positive: CVODE retries with a smaller step
    EXPECT_EQ(SUNLinSolLastFlag(eigen), SUNLS_LUFACT_FAIL);
    EXPECT_EQ(solve_with(dense, A, x, b), SUNLS_LUFACT_FAIL);
    SUNLinSolFree(eigen);
    SUNLinSolFree(dense);
    N_VDestroy(b);
    N_VDestroy(x);
    SUNMatDestroy(A);
  }
}

TEST(CvodeEigenLu, SolutionMayOverwriteTheRightHandSide) {
  Sundials s;
  const long n = 7;
  SUNMatrix A = SUNDenseMatrix(n, n, s.context);
  N_Vector b = N_VNew_Serial(n, s.context), x = N_VNew_Serial(n, s.context);
  fill(A, b, n, 9);
  SUNLinearSolver eigen = ehs::sim::detail::make_eigen_lu_solver(n, s.context);
  ASSERT_EQ(solve_with(eigen, A, x, b), SUNLS_SUCCESS);
  ASSERT_EQ(SUNLinSolSolve(eigen, A, b, b, 0.0), SUNLS_SUCCESS);  // in place
  for (long i = 0; i < n; ++i) EXPECT_EQ(NV_Ith_S(b, i), NV_Ith_S(x, i));
  SUNLinSolFree(eigen);
  N_VDestroy(b);
  N_VDestroy(x);
  SUNMatDestroy(A);
}

TEST(CvodeEigenLu, RefusesAnEmptySystem) {
  Sundials s;
  EXPECT_EQ(ehs::sim::detail::make_eigen_lu_solver(0, s.context), nullptr);
}

}  // namespace
