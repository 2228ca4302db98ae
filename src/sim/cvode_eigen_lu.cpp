// SPDX-License-Identifier: BSD-3-Clause
#include "cvode_eigen_lu.hpp"

#include <sundials/sundials_nvector.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Dense>
#include <cstring>
#include <memory>
#include <new>

namespace ehs::sim::detail {
namespace {

class Factors {
 public:
  virtual ~Factors() = default;
  /// Factors the column-major n x n matrix at a; false if a pivot is zero.
  virtual bool factor(const double* a) = 0;
  /// x = A^-1 b (x and b may be the same array).
  virtual void solve(const double* b, double* x) = 0;
};

template <int N>
class EigenFactors final : public Factors {
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;

 public:
  explicit EigenFactors(Eigen::Index n) : n_(n), lu_(n), b_(n) {}
  bool factor(const double* a) override {
    lu_.compute(Eigen::Map<const Matrix>(a, n_, n_));  // copied into the factors' own storage
    return (lu_.matrixLU().diagonal().array() != 0.0).all();
  }
  void solve(const double* b, double* x) override {
    b_ = Eigen::Map<const Vector>(b, n_);
    Eigen::Map<Vector>(x, n_) = lu_.solve(b_);
  }

 private:
  Eigen::Index n_;
  Eigen::PartialPivLU<Matrix> lu_;
  Vector b_;
};

struct Content {
  std::unique_ptr<Factors> factors;
  sunindextype last_flag = 0;
};

Content& content(SUNLinearSolver s) { return *static_cast<Content*>(s->content); }

SUNLinearSolver_Type get_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID get_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int initialize(SUNLinearSolver s) {
  content(s).last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}
int setup(SUNLinearSolver s, SUNMatrix a) {
  Content& c = content(s);
  c.last_flag = c.factors->factor(SUNDenseMatrix_Data(a)) ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
  return static_cast<int>(c.last_flag);
}
int solve(SUNLinearSolver s, SUNMatrix, N_Vector x, N_Vector b, realtype) {
  Content& c = content(s);
  c.factors->solve(N_VGetArrayPointer(b), N_VGetArrayPointer(x));
  c.last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}
sunindextype last_flag(SUNLinearSolver s) { return content(s).last_flag; }
int free_solver(SUNLinearSolver s) {
  if (!s) return SUNLS_SUCCESS;
  delete static_cast<Content*>(s->content);
  s->content = nullptr;
  SUNLinSolFreeEmpty(s);
  return SUNLS_SUCCESS;
}

// The dense matrix operations CVODE uses every step (cvLsSetup: A = savedJ; A = I - gamma A).
bool same_shape(SUNMatrix a, SUNMatrix b) {
  return SUNMatGetID(b) == SUNMATRIX_DENSE && SUNDenseMatrix_Rows(a) == SUNDenseMatrix_Rows(b) &&
         SUNDenseMatrix_Columns(a) == SUNDenseMatrix_Columns(b);
}
int copy_dense(SUNMatrix a, SUNMatrix b) {  // b = a
  if (!same_shape(a, b)) return 1;
  std::memcpy(SUNDenseMatrix_Data(b), SUNDenseMatrix_Data(a),
              static_cast<std::size_t>(SUNDenseMatrix_LData(a)) * sizeof(realtype));
  return 0;
}
int scale_add_identity_dense(realtype c, SUNMatrix a) {  // a = c a + I, as SUNMatScaleAddI_Dense
  realtype* d = SUNDenseMatrix_Data(a);
  const sunindextype rows = SUNDenseMatrix_Rows(a), cols = SUNDenseMatrix_Columns(a), n = rows * cols;
  for (sunindextype k = 0; k < n; ++k) d[k] *= c;
  for (sunindextype j = 0; j < cols && j < rows; ++j) d[j * rows + j] += 1.0;
  return 0;
}
int zero_dense(SUNMatrix a) {
  std::memset(SUNDenseMatrix_Data(a), 0, static_cast<std::size_t>(SUNDenseMatrix_LData(a)) * sizeof(realtype));
  return 0;
}
SUNMatrix clone_dense(SUNMatrix a) {
  SUNMatrix b = SUNMatClone_Dense(a);
  if (b) use_contiguous_dense_ops(b);
  return b;
}

}  // namespace

void use_contiguous_dense_ops(SUNMatrix m) noexcept {
  m->ops->copy = copy_dense;
  m->ops->scaleaddi = scale_add_identity_dense;
  m->ops->zero = zero_dense;
  m->ops->clone = clone_dense;
}

SUNLinearSolver make_eigen_lu_solver(long n, SUNContext context) {
  if (n < 1) return nullptr;
  auto c = std::make_unique<Content>();
  try {
    if (n == 7) {
      c->factors = std::make_unique<EigenFactors<7>>(n);
    } else if (n == 8) {  // the two-chamber plant's closed loop
      c->factors = std::make_unique<EigenFactors<8>>(n);
    } else {
      c->factors = std::make_unique<EigenFactors<Eigen::Dynamic>>(n);
    }
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
  SUNLinearSolver s = SUNLinSolNewEmpty(context);
  if (!s) return nullptr;
  s->content = c.release();
  s->ops->gettype = get_type;
  s->ops->getid = get_id;
  s->ops->initialize = initialize;
  s->ops->setup = setup;
  s->ops->solve = solve;
  s->ops->lastflag = last_flag;
  s->ops->free = free_solver;
  return s;
}

}  // namespace ehs::sim::detail
