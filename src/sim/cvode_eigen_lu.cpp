#include "cvode_eigen_lu.hpp"

#include <sundials/sundials_nvector.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Dense>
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
  explicit EigenFactors(Eigen::Index n) : n_(n), a_(n, n), lu_(n), b_(n) {}
  bool factor(const double* a) override {
    a_ = Eigen::Map<const Matrix>(a, n_, n_);
    lu_.compute(a_);
    return (lu_.matrixLU().diagonal().array() != 0.0).all();
  }
  void solve(const double* b, double* x) override {
    b_ = Eigen::Map<const Vector>(b, n_);
    Eigen::Map<Vector>(x, n_) = lu_.solve(b_);
  }

 private:
  Eigen::Index n_;
  Matrix a_;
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

}  // namespace

SUNLinearSolver make_eigen_lu_solver(long n, SUNContext context) {
  if (n < 1) return nullptr;
  auto c = std::make_unique<Content>();
  try {
    if (n == 7) {
      c->factors = std::make_unique<EigenFactors<7>>(n);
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
