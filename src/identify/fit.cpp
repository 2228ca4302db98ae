// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/identify/fit.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <glog/logging.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numeric>

namespace ehs::identify {

// ---- Model6: groups <-> physical parameters

std::array<double, Model6::kGroups> Model6::groups_of(const model::PlantParams& p, double load_N) {
  const model::Coefficients c = model::derive_coefficients(p);
  return {c.a1, c.a2, c.a3, c.h2, c.h3, c.bu, load_N};
}

model::PlantParams Model6::plant_of(const std::array<double, kGroups>& g, const model::PlantParams& base) {
  model::PlantParams p = base;
  p.m_kg = base.Ap_m2 / g[A3];
  p.k_N_per_m = g[A1] * p.m_kg;
  p.b_Ns_per_m = g[A2] * p.m_kg;
  p.beta_e_Pa = g[H2] * base.Vt_m3 / (4.0 * base.Ap_m2);  // h2 = 4 beta_e A_p / V_t
  const double ctl = g[H3] * base.Ap_m2 / g[H2];          // h3 / h2 = C_tl / A_p
  const double ctl_base = base.Cil_m5_per_Ns + 0.5 * base.Cel_m5_per_Ns;
  if (ctl_base > 0.0) {
    p.Cil_m5_per_Ns = base.Cil_m5_per_Ns * ctl / ctl_base;
    p.Cel_m5_per_Ns = base.Cel_m5_per_Ns * ctl / ctl_base;
  } else {
    p.Cil_m5_per_Ns = ctl;
    p.Cel_m5_per_Ns = 0.0;
  }
  // b_u = 4 beta_e C_d w k_v / (V_t sqrt(rho)), times sqrt(2 / (1 + alpha^3)) for a single rod
  // (model::derive_coefficients, docs/fidelity.md "Single rod").
  const double a = base.area_ratio;
  const double rod = a == 1.0 ? 1.0 : std::sqrt(2.0 / (1.0 + a * a * a));
  p.kv_m_per_mA =
      g[BU] * base.Vt_m3 * std::sqrt(base.rho_kg_per_m3) / (4.0 * p.beta_e_Pa * base.Cd * base.w_m * rod);
  return p;
}

std::string FitOptions::validate() const { return param::check(*this, "identify."); }

// ---- Savitzky-Golay

std::array<std::vector<double>, 3> savitzky_golay(const std::vector<double>& y, double dt_s, int half_width) {
  const std::size_t n = y.size();
  const int M = half_width;
  const int W = 2 * M + 1;
  std::array<std::vector<double>, 3> d{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0),
                                       std::vector<double>(n, 0.0)};
  if (n < static_cast<std::size_t>(W)) {
    d[0] = y;
    return d;
  }
  Eigen::MatrixXd V(W, 4);
  for (int i = 0; i < W; ++i) {
    const double tau = i - M;
    V(i, 0) = 1;
    V(i, 1) = tau;
    V(i, 2) = tau * tau;
    V(i, 3) = tau * tau * tau;
  }
  const Eigen::MatrixXd P = (V.transpose() * V).ldlt().solve(V.transpose());  // 4 x W
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t w0 = std::min(i >= static_cast<std::size_t>(M) ? i - M : 0, n - W);
    const double tau = static_cast<double>(i) - static_cast<double>(w0 + M);
    Eigen::Vector4d c = P * Eigen::Map<const Eigen::VectorXd>(y.data() + w0, W);
    d[0][i] = c[0] + tau * (c[1] + tau * (c[2] + tau * c[3]));
    d[1][i] = (c[1] + tau * (2 * c[2] + 3 * tau * c[3])) / dt_s;
    d[2][i] = (2 * c[2] + 6 * tau * c[3]) / (dt_s * dt_s);
  }
  return d;
}

namespace {

double mean_dt(const AxisLog& log) {
  return (log.t_s.back() - log.t_s.front()) / static_cast<double>(log.size() - 1);
}

double friction_N(const sim::FrictionParams& f, double v) { return sim::friction_force_N(f, v); }

bool plausible(double v, double nominal) {
  return std::isfinite(v) && v > nominal / 4.0 && v < nominal * 4.0;
}

}  // namespace

bool equation_error_start(const AxisLog& log, const Model6::Known& known,
                          const std::array<double, Model6::kGroups>& nominal, int half_width,
                          std::array<double, Model6::kGroups>& out, std::string& why) {
  using M6 = Model6;
  if (!log.has_pressure()) {
    why = "no load-pressure column: the equation error needs P_L";
    return false;
  }
  const double dt = mean_dt(log);
  const auto x = savitzky_golay(log.position_m, dt, half_width);
  const auto p = savitzky_golay(log.load_pressure_Pa, dt, half_width);
  const std::size_t n = log.size();
  // Force balance (5): A_p P_L - F_F(v) = m a + k x + b v + F_L.
  Eigen::MatrixXd A(n, 4);
  Eigen::VectorXd rhs(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double v = x[1][i], a = x[2][i], pl = p[0][i];
    A.row(static_cast<Eigen::Index>(i)) << a, x[0][i], v, 1.0;
    rhs[static_cast<Eigen::Index>(i)] = known.Ap_m2 * pl - friction_N(known.friction, v);
  }
  // Continuity (6), dP_L/dt = -h2 v - h3 P_L + b_u sqrt(P_s - sgn(u) P_L) u, integrated from the
  // first sample: P_L - P_L,0 = -h2 (x - x_0) - h3 C_p + b_u C_u with the running integrals C_p of
  // P_L and C_u of sqrt(P_s - sgn(u) P_L) u (no derivative of the quantised position). Every term
  // then goes through the same Savitzky-Golay smoothing (linear: the equation still holds), which
  // takes out the quantisation error of x that h2 multiplies, and the equation is differenced over
  // windows of W samples so that no error accumulates over the whole log.
  std::vector<double> cp(n, 0.0), cu(n, 0.0);
  for (std::size_t k = 1; k < n; ++k) {
    const double dt_k = log.t_s[k] - log.t_s[k - 1];
    const double u = log.current_mA[k - 1], pl = log.load_pressure_Pa[k - 1];
    const double sg = u > 0 ? 1.0 : (u < 0 ? -1.0 : 0.0);
    cp[k] = cp[k - 1] + 0.5 * (log.load_pressure_Pa[k - 1] + log.load_pressure_Pa[k]) * dt_k;
    cu[k] = cu[k - 1] + std::sqrt(std::max(Model6::valve_drop(known, sg, pl), 0.0)) * u * dt_k;
  }
  const std::vector<double> xs = x[0], ps = p[0], cps = savitzky_golay(cp, dt, half_width)[0],
                            cus = savitzky_golay(cu, dt, half_width)[0];
  const std::size_t W = 50;
  Eigen::MatrixXd B(n, 3);
  Eigen::VectorXd rhs2(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t j = k - k % W;
    B.row(static_cast<Eigen::Index>(k)) << -(xs[k] - xs[j]), -(cps[k] - cps[j]), cus[k] - cus[j];
    rhs2[static_cast<Eigen::Index>(k)] = ps[k] - ps[j];
  }
  const Eigen::Vector4d mech = A.colPivHouseholderQr().solve(rhs);
  const Eigen::Vector3d hyd = B.colPivHouseholderQr().solve(rhs2);
  const double m = mech[0];
  std::array<double, M6::kGroups> g{};
  g[M6::A1] = mech[1] / m;
  g[M6::A2] = mech[2] / m;
  g[M6::A3] = known.Ap_m2 / m;
  g[M6::H2] = hyd[0];
  g[M6::H3] = hyd[1];
  g[M6::BU] = hyd[2];
  g[M6::FL] = mech[3];
  out = nominal;
  std::string refused;
  for (std::size_t k = 0; k < M6::kGroups; ++k) {
    if (!M6::kInfo[k].log_parameter) {
      if (std::isfinite(g[k]) && std::abs(g[k]) < known.Ap_m2 * known.Ps_Pa) out[k] = g[k];
      continue;
    }
    if (plausible(g[k], nominal[k])) {
      out[k] = g[k];
    } else {
      refused += fmt::format("{}{} = {:.4g}", refused.empty() ? "" : ", ", M6::kInfo[k].name, g[k]);
    }
  }
  why = refused.empty() ? "" : "implausible equation-error values kept at nominal: " + refused;
  return true;
}

namespace {

// Everything a segment's cost needs, shared by all segments of one fit.
template <class Model>
struct Shared {
  const AxisLog* log = nullptr;
  typename Model::Known known;
  std::array<double, Model::kGroups> start{};
  std::array<double, Model::kGroups> scale{};  ///< non-log groups: value = scale * parameter
  std::vector<int> substeps;                   ///< per interval k -> k+1
  double sigma_y = 1e-6, sigma_p = 1e4;
  double delta = 3.0;
  std::array<double, Model::kStates> cont_sigma{};
  bool pressure = false;
};

struct Segment {
  std::size_t begin = 0, end = 0;  ///< residual samples [begin, end); next segment starts at `end`
  bool has_next = false;
};

template <class T>
T huber(const T& e, double d) {
  using std::abs;
  using std::sqrt;
  const T a = abs(e);
  if (a <= T(d)) return e;
  return e / a * sqrt(2.0 * d * a - d * d);
}

template <class Model, class T>
void groups_from(const Shared<Model>& s, const T* q, T* g) {
  using std::exp;
  for (std::size_t k = 0; k < Model::kGroups; ++k) {
    g[k] = Model::kInfo[k].log_parameter ? s.start[k] * exp(q[k]) : s.scale[k] * q[k];
  }
}

// Integrates segment `seg` from state x0 with fixed-step RK4 under the held current, calling
// at_sample(k, x) at every residual sample and leaving the state at sample seg.end (if has_next)
// in xe.
template <class Model, class T, class F>
void simulate(const Shared<Model>& s, const Segment& seg, const T* g, const T* x0, T* xe, F&& at_sample) {
  constexpr std::size_t N = Model::kStates;
  const AxisLog& log = *s.log;
  std::array<T, N> x, k1, k2, k3, k4, tmp;
  for (std::size_t i = 0; i < N; ++i) x[i] = x0[i] * Model::kStateScale[i];  // x0: scaled state
  const std::size_t last = seg.has_next ? seg.end : seg.end - 1;
  for (std::size_t k = seg.begin;; ++k) {
    if (k < seg.end) at_sample(k, x.data());
    if (k == last) break;
    const double u = log.current_mA[k];
    const int ns = s.substeps[k];
    const double h = (log.t_s[k + 1] - log.t_s[k]) / ns;
    for (int j = 0; j < ns; ++j) {
      Model::rhs(s.known, g, x.data(), u, k1.data());
      for (std::size_t i = 0; i < N; ++i) tmp[i] = x[i] + (0.5 * h) * k1[i];
      Model::rhs(s.known, g, tmp.data(), u, k2.data());
      for (std::size_t i = 0; i < N; ++i) tmp[i] = x[i] + (0.5 * h) * k2[i];
      Model::rhs(s.known, g, tmp.data(), u, k3.data());
      for (std::size_t i = 0; i < N; ++i) tmp[i] = x[i] + h * k3[i];
      Model::rhs(s.known, g, tmp.data(), u, k4.data());
      for (std::size_t i = 0; i < N; ++i) x[i] += (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
  }
  for (std::size_t i = 0; i < N; ++i) xe[i] = x[i];
}

template <class Model, class T>
void segment_residuals(const Shared<Model>& s, const Segment& seg, const T* q, const T* x0, const T* x1,
                       T* r) {
  T g[Model::kGroups];
  groups_from(s, q, g);
  T xe[Model::kStates];
  std::size_t i = 0;
  const AxisLog& log = *s.log;
  simulate(s, seg, g, x0, xe, [&](std::size_t k, const T* x) {
    r[i++] = huber((x[0] - log.position_m[k]) / s.sigma_y, s.delta);
    if (s.pressure) r[i++] = huber((x[2] - log.load_pressure_Pa[k]) / s.sigma_p, s.delta);
  });
  if (x1 != nullptr) {
    for (std::size_t j = 0; j < Model::kStates; ++j)
      r[i++] = (xe[j] - x1[j] * Model::kStateScale[j]) / s.cont_sigma[j];
  }
}

template <class Model>
struct SegmentCost {
  const Shared<Model>* s;
  Segment seg;
  template <class T>
  bool operator()(const T* q, const T* x0, const T* x1, T* r) const {
    segment_residuals(*s, seg, q, x0, x1, r);
    return true;
  }
};
template <class Model>
struct LastSegmentCost {
  const Shared<Model>* s;
  Segment seg;
  template <class T>
  bool operator()(const T* q, const T* x0, T* r) const {
    segment_residuals(*s, seg, q, x0, static_cast<const T*>(nullptr), r);
    return true;
  }
};

double rms_of(const std::vector<double>& e) {
  if (e.empty()) return 0.0;
  double s = 0;
  for (double v : e) s += v * v;
  return std::sqrt(s / static_cast<double>(e.size()));
}

// Noise level of a signal: the RMS of its difference from a short Savitzky-Golay fit, corrected
// for the share of the noise the fit follows.
double noise_level(const std::vector<double>& y, double dt) {
  constexpr int M = 3;
  const auto sm = savitzky_golay(y, dt, M);
  std::vector<double> e(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) e[i] = y[i] - sm[0][i];
  // Centre weight of the cubic 7-point filter: 7/21 = 1/3; residual variance (1 - 1/3) sigma^2.
  return rms_of(e) / std::sqrt(1.0 - 1.0 / 3.0);
}

// The Fisher information of the groups with the segment states eliminated (Schur complement), from
// the Jacobian at the current point; used to name the group a log does not determine.
Eigen::MatrixXd group_information(ceres::Problem& problem, double* q, std::size_t n_groups) {
  ceres::CRSMatrix J;
  ceres::Problem::EvaluateOptions eo;
  problem.Evaluate(eo, nullptr, nullptr, nullptr, &J);
  // Parameter blocks are ordered as added: q first.
  (void)q;
  const int n = J.num_cols;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int r = 0; r < J.num_rows; ++r) {
    for (int a = J.rows[r]; a < J.rows[r + 1]; ++a) {
      for (int b = J.rows[r]; b < J.rows[r + 1]; ++b) H(J.cols[a], J.cols[b]) += J.values[a] * J.values[b];
    }
  }
  const auto g = static_cast<Eigen::Index>(n_groups);
  const Eigen::Index rest = n - g;
  const Eigen::MatrixXd Hss = H.bottomRightCorner(rest, rest) + 1e-12 * Eigen::MatrixXd::Identity(rest, rest);
  return H.topLeftCorner(g, g) - H.topRightCorner(g, rest) * Hss.ldlt().solve(H.bottomLeftCorner(rest, g));
}

template <class Model>
FitResult fit_impl(const AxisLog& log, const typename Model::Known& known,
                   const std::vector<std::array<double, Model::kGroups>>& starts, const FitOptions& o,
                   std::size_t& chosen) {
  constexpr std::size_t G = Model::kGroups, NS = Model::kStates;
  const auto t_begin = std::chrono::steady_clock::now();
  const std::size_t n = log.size();
  const double dt = mean_dt(log);
  auto sh = std::make_unique<Shared<Model>>();
  sh->log = &log;
  sh->known = known;
  sh->pressure = log.has_pressure();
  sh->delta = o.huber_delta;
  sh->sigma_y = std::max(noise_level(log.position_m, dt), 1e-7);
  if (sh->pressure) sh->sigma_p = std::max(noise_level(log.load_pressure_Pa, dt), 100.0);
  std::size_t max_sub = 1;
  std::array<double, G> start{};
  // A log group whose start is 0 (the scenario's k = 0: no spring) stays 0 whatever its
  // parameter: it is given, not fitted (held constant, so that the information is not singular).
  std::vector<int> fixed;
  auto adopt = [&](const std::array<double, G>& st) {
    start = st;
    sh->start = st;
    fixed.clear();
    for (std::size_t k = 0; k < G; ++k) {
      if (Model::kInfo[k].log_parameter && st[k] == 0.0) fixed.push_back(static_cast<int>(k));
    }
    for (std::size_t k = 0; k < G; ++k)
      sh->scale[k] = std::max(std::abs(st[k]), 0.01 * known.Ap_m2 * known.Ps_Pa);
    const double h_max = o.max_step_omega / Model::natural_frequency_rad_s(st);
    sh->substeps.assign(n - 1, 1);
    max_sub = 1;
    for (std::size_t k = 0; k + 1 < n; ++k) {
      sh->substeps[k] =
          std::max(1, static_cast<int>(std::ceil((log.t_s[k + 1] - log.t_s[k]) / h_max - 1e-9)));
      max_sub = std::max<std::size_t>(max_sub, static_cast<std::size_t>(sh->substeps[k]));
    }
  };

  // Segments of about segment_s; a short remainder joins the last one.
  const std::size_t L = std::max<std::size_t>(10, static_cast<std::size_t>(std::llround(o.segment_s / dt)));
  std::vector<Segment> segs;
  for (std::size_t b = 0; b < n; b += L) {
    std::size_t e = std::min(n, b + L);
    if (n - e < L / 2) e = n;
    segs.push_back({b, e, e < n});
    if (e == n) break;
  }

  // Starting states from the smoothed log.
  const auto xs = savitzky_golay(log.position_m, dt, std::max(3, o.savgol_half_width));
  std::vector<double> ps;
  if (sh->pressure) ps = savitzky_golay(log.load_pressure_Pa, dt, std::max(3, o.savgol_half_width))[0];
  std::vector<std::array<double, NS>> states(segs.size());
  auto initial_states = [&] {
    for (std::size_t j = 0; j < segs.size(); ++j) {
      const std::size_t k = segs[j].begin;
      const double x = xs[0][k], v = xs[1][k], a = xs[2][k];
      double pl;
      if (sh->pressure) {
        pl = ps[k];
      } else {
        const double ff = sim::friction_force_N(known.friction, v);
        pl = (a + start[Model::A1] * x + start[Model::A2] * v) / start[Model::A3] +
             (start[Model::FL] + ff) / known.Ap_m2;
      }
      states[j] = {x, v, std::clamp(pl, -0.95 * known.Ps_Pa, 0.95 * known.Ps_Pa)};
      for (std::size_t i = 0; i < NS; ++i)
        states[j][i] /= Model::kStateScale[i];  // the parameters are scaled states
    }
  };
  std::array<double, G> q{};
  auto initial_q = [&] {
    for (std::size_t k = 0; k < G; ++k) q[k] = Model::kInfo[k].log_parameter ? 0.0 : start[k] / sh->scale[k];
  };

  FitResult res;
  res.segments = segs.size();
  ceres::Solver::Summary summary;
  std::unique_ptr<ceres::Problem> problem;
  // One pass of the fit from (q, states); pass 0 ends by re-estimating the noise levels from its
  // output-error residuals, for pass 1.
  auto run_pass = [&](int pass) {
    sh->cont_sigma = {0.1 * sh->sigma_y, 0.1 * sh->sigma_y / dt, 0.1 * (sh->pressure ? sh->sigma_p : 1e4)};
    ceres::Problem::Options po;
    problem = std::make_unique<ceres::Problem>(po);
    problem->AddParameterBlock(q.data(), static_cast<int>(G));
    for (auto& st : states) problem->AddParameterBlock(st.data(), static_cast<int>(NS));
    for (std::size_t j = 0; j < segs.size(); ++j) {
      const Segment& sg = segs[j];
      const int nres =
          static_cast<int>((sg.end - sg.begin) * (sh->pressure ? 2 : 1) + (sg.has_next ? NS : 0));
      if (sg.has_next) {
        auto* cf = new ceres::AutoDiffCostFunction<SegmentCost<Model>, ceres::DYNAMIC, G, NS, NS>(
            new SegmentCost<Model>{sh.get(), sg}, nres);
        problem->AddResidualBlock(cf, nullptr, q.data(), states[j].data(), states[j + 1].data());
      } else {
        auto* cf = new ceres::AutoDiffCostFunction<LastSegmentCost<Model>, ceres::DYNAMIC, G, NS>(
            new LastSegmentCost<Model>{sh.get(), sg}, nres);
        problem->AddResidualBlock(cf, nullptr, q.data(), states[j].data());
      }
    }
    if (!fixed.empty()) problem->SetManifold(q.data(), new ceres::SubsetManifold(static_cast<int>(G), fixed));
    for (std::size_t k = 0; k < G; ++k) {
      const int ik = static_cast<int>(k);
      if (std::find(fixed.begin(), fixed.end(), ik) != fixed.end()) continue;
      if (Model::kInfo[k].log_parameter) {
        problem->SetParameterLowerBound(q.data(), ik, -std::log(o.bound_factor));
        problem->SetParameterUpperBound(q.data(), ik, std::log(o.bound_factor));
      } else {
        const double lim = known.Ap_m2 * known.Ps_Pa / sh->scale[k];
        problem->SetParameterLowerBound(q.data(), ik, -lim);
        problem->SetParameterUpperBound(q.data(), ik, lim);
      }
    }
    for (auto& st : states) {
      problem->SetParameterLowerBound(st.data(), 2, -0.98 * known.Ps_Pa / Model::kStateScale[2]);
      problem->SetParameterUpperBound(st.data(), 2, 0.98 * known.Ps_Pa / Model::kStateScale[2]);
    }
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    if (!ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) &&
        !ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)) {
      so.linear_solver_type = ceres::DENSE_QR;
    }
    so.max_num_iterations = o.max_iterations;
    so.function_tolerance = 1e-10;
    so.parameter_tolerance = 1e-10;
    so.gradient_tolerance = 1e-12;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    ceres::Solve(so, problem.get(), &summary);
    if (std::getenv("EHS_IDENTIFY_TRACE") != nullptr) {
      std::fprintf(stderr, "identify pass %d: %s\n", pass, summary.BriefReport().c_str());
      std::array<double, G> gg;
      groups_from(*sh, q.data(), gg.data());
      for (std::size_t k = 0; k < G; ++k)
        std::fprintf(stderr, "  %s = %.6g (start %.6g)\n", Model::kInfo[k].name.data(), gg[k], start[k]);
    }
    res.iterations += summary.iterations.size();
    if (!std::isfinite(summary.final_cost))
      throw IdentifyError("identify: the fit diverged (non-finite cost)");

    // Residuals at the estimate, in physical units.
    std::array<double, G> g;
    groups_from(*sh, q.data(), g.data());
    std::vector<double> ey, ep;
    for (std::size_t j = 0; j < segs.size(); ++j) {
      double xe[NS];
      simulate(*sh, segs[j], g.data(), states[j].data(), xe, [&](std::size_t k, const double* x) {
        ey.push_back(x[0] - log.position_m[k]);
        if (sh->pressure) ep.push_back(x[2] - log.load_pressure_Pa[k]);
      });
    }
    res.position = {ey.size(), rms_of(ey), 0.0, sh->sigma_y};
    for (double e : ey) res.position.max_abs = std::max(res.position.max_abs, std::abs(e));
    if (sh->pressure) {
      res.pressure = {ep.size(), rms_of(ep), 0.0, sh->sigma_p};
      for (double e : ep) res.pressure.max_abs = std::max(res.pressure.max_abs, std::abs(e));
    }
    if (pass == 0) {
      sh->sigma_y = std::max(res.position.rms, 1e-8);
      if (sh->pressure) sh->sigma_p = std::max(res.pressure.rms, 1.0);
    }
  };

  // Pass 0 from every candidate start (equation error, nominal, ...), with the same noise levels,
  // so that the final costs compare: a start in another basin of the output error (the equation
  // error's h2 and b_u from a quantised position can be off by a factor of 3) converges to a wrong
  // minimum with a confident covariance. The lowest cost goes on to pass 1.
  const double sigma_y0 = sh->sigma_y, sigma_p0 = sh->sigma_p;
  double best = INFINITY;
  chosen = 0;
  std::array<double, G> best_q{};
  std::vector<std::array<double, NS>> best_states;
  double best_sy = sigma_y0, best_sp = sigma_p0, best_initial = 0.0;
  for (std::size_t c = 0; c < starts.size(); ++c) {
    if (std::find(starts.begin(), starts.begin() + static_cast<std::ptrdiff_t>(c), starts[c]) !=
        starts.begin() + static_cast<std::ptrdiff_t>(c)) {
      continue;  // the same start as an earlier candidate
    }
    adopt(starts[c]);
    initial_states();
    initial_q();
    sh->sigma_y = sigma_y0;
    sh->sigma_p = sigma_p0;
    run_pass(0);
    if (summary.final_cost < best) {
      best = summary.final_cost;
      chosen = c;
      best_q = q;
      best_states = states;
      best_sy = sh->sigma_y;
      best_sp = sh->sigma_p;
      best_initial = summary.initial_cost;
    }
  }
  if (!std::isfinite(best)) throw IdentifyError("identify: the fit diverged (non-finite cost)");
  adopt(starts[chosen]);
  q = best_q;
  states = best_states;
  sh->sigma_y = best_sy;
  sh->sigma_p = best_sp;
  run_pass(1);
  res.initial_cost = best_initial;
  res.rk4_substeps = max_sub;
  res.final_cost = summary.final_cost;
  for (std::size_t j = 0; j < segs.size(); ++j) {
    std::array<double, 3> x{};
    for (std::size_t i = 0; i < NS && i < 3; ++i) x[i] = states[j][i] * Model::kStateScale[i];
    res.segment_states.push_back(x);
    res.segment_begin.push_back(segs[j].begin);
  }
  res.termination = summary.message;
  const double dof = static_cast<double>(summary.num_residuals - summary.num_effective_parameters);
  res.variance_factor = dof > 0 ? 2.0 * summary.final_cost / dof : 1.0;

  // Covariance of the group parameters (segment states marginalised).
  std::array<double, G * G> C{};
  ceres::Covariance::Options co;
  co.num_threads = 1;
  ceres::Covariance cov(co);
  const std::vector<std::pair<const double*, const double*>> blocks{{q.data(), q.data()}};
  bool have_cov = cov.Compute(blocks, problem.get()) && cov.GetCovarianceBlock(q.data(), q.data(), C.data());
  if (!have_cov) {
    // Singular information: name the group the weakest direction points at.
    // The Jacobian's columns are the tangent space: the free groups, in order.
    std::vector<std::size_t> free_groups;
    for (std::size_t k = 0; k < G; ++k) {
      if (std::find(fixed.begin(), fixed.end(), static_cast<int>(k)) == fixed.end()) free_groups.push_back(k);
    }
    const Eigen::MatrixXd I = group_information(*problem, q.data(), free_groups.size());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(I);
    const Eigen::VectorXd w = es.eigenvectors().col(0).cwiseAbs();
    Eigen::Index worst = 0;
    w.maxCoeff(&worst);
    const auto& gi = Model::kInfo[free_groups[static_cast<std::size_t>(worst)]];
    throw IdentifyError(
        fmt::format("identify: group {} ({}) is not identifiable from this log: the information matrix is "
                    "singular in its "
                    "direction; {}",
                    gi.name, gi.meaning, gi.needs));
  }
  std::array<double, G> g;
  groups_from(*sh, q.data(), g.data());
  res.covariance.assign(G, std::vector<double>(G, 0.0));
  res.correlation.assign(G, std::vector<double>(G, 0.0));
  for (std::size_t a = 0; a < G; ++a) {
    for (std::size_t b = 0; b < G; ++b) res.covariance[a][b] = C[a * G + b] * res.variance_factor;
  }
  for (std::size_t a = 0; a < G; ++a) {
    for (std::size_t b = 0; b < G; ++b) {
      const double d = std::sqrt(res.covariance[a][a] * res.covariance[b][b]);
      res.correlation[a][b] = d > 0 ? res.covariance[a][b] / d : (a == b ? 1.0 : 0.0);
    }
  }
  std::string poorly;
  for (std::size_t k = 0; k < G; ++k) {
    GroupEstimate e;
    const auto& gi = Model::kInfo[k];
    e.name = gi.name;
    e.unit = gi.unit;
    e.meaning = gi.meaning;
    e.start = start[k];
    e.value = g[k];
    e.param_std = std::sqrt(std::max(res.covariance[k][k], 0.0));
    e.fixed = std::find(fixed.begin(), fixed.end(), static_cast<int>(k)) != fixed.end();
    if (gi.log_parameter) {
      e.std_error = e.value * e.param_std;
      e.ci95_lo = e.value * std::exp(-1.96 * e.param_std);
      e.ci95_hi = e.value * std::exp(1.96 * e.param_std);
      e.rel_std_error = e.param_std;
    } else {
      e.std_error = sh->scale[k] * e.param_std;
      e.ci95_lo = e.value - 1.96 * e.std_error;
      e.ci95_hi = e.value + 1.96 * e.std_error;
      // A load is judged against the force scale of the axis, not its own value (which may be 0).
      e.rel_std_error = e.std_error / std::max(std::abs(e.value), 0.01 * known.Ap_m2 * known.Ps_Pa);
    }
    if (!e.fixed && !(e.rel_std_error <= o.max_relative_std_error)) {
      poorly += fmt::format("{}{} ({}): relative standard error {:.3g} % > {:.3g} %; {}",
                            poorly.empty() ? "" : "; ", gi.name, gi.meaning, 100.0 * e.rel_std_error,
                            100.0 * o.max_relative_std_error, gi.needs);
    }
    res.groups.push_back(std::move(e));
  }
  if (!poorly.empty()) throw IdentifyError("identify: the log is too poorly excited to identify " + poorly);
  res.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  return res;
}

// The held-out rows [first, n) of the log, in windows of segment_s (a short remainder joins the
// last), each run free from the state read off the smoothed log (docs/identification.md).
void free_run_errors(const AxisLog& log, std::size_t first, const Model6::Known& known,
                     const std::array<double, Model6::kGroups>& g, const FitOptions& o, std::vector<double>& ey,
                     std::vector<double>& ep, std::size_t& windows) {
  using M6 = Model6;
  const std::size_t n = log.size();
  const double dt = mean_dt(log);
  Shared<M6> sh;
  sh.log = &log;
  sh.known = known;
  const double h_max = o.max_step_omega / M6::natural_frequency_rad_s(g);
  sh.substeps.assign(n - 1, 1);
  for (std::size_t k = 0; k + 1 < n; ++k)
    sh.substeps[k] = std::max(1, static_cast<int>(std::ceil((log.t_s[k + 1] - log.t_s[k]) / h_max - 1e-9)));
  // The smoothing of the held-out rows only: no fitted row enters the validation.
  AxisLog part;
  part.t_s.assign(log.t_s.begin() + static_cast<std::ptrdiff_t>(first), log.t_s.end());
  part.position_m.assign(log.position_m.begin() + static_cast<std::ptrdiff_t>(first), log.position_m.end());
  const int hw = std::max(3, o.savgol_half_width);
  const auto xs = savitzky_golay(part.position_m, dt, hw);
  std::vector<double> ps;
  if (log.has_pressure()) {
    ps = savitzky_golay(std::vector<double>(log.load_pressure_Pa.begin() + static_cast<std::ptrdiff_t>(first),
                                            log.load_pressure_Pa.end()),
                        dt, hw)[0];
  }
  const std::size_t L = std::max<std::size_t>(10, static_cast<std::size_t>(std::llround(o.segment_s / dt)));
  ey.assign(n - first, 0.0);
  ep.assign(log.has_pressure() ? n - first : 0, 0.0);
  windows = 0;
  for (std::size_t b = first; b < n;) {
    std::size_t e = std::min(n, b + L);
    if (n - e < L / 2) e = n;
    const std::size_t i = b - first;
    const double x = xs[0][i], v = xs[1][i], a = xs[2][i];
    double pl;
    if (log.has_pressure()) {
      pl = ps[i];
    } else {  // the force balance (5) with the groups
      pl = (a + g[M6::A1] * x + g[M6::A2] * v) / g[M6::A3] +
           (g[M6::FL] + sim::friction_force_N(known.friction, v)) / known.Ap_m2;
    }
    const std::array<double, 3> x0{x / M6::kStateScale[0], v / M6::kStateScale[1],
                                   std::clamp(pl, -0.95 * known.Ps_Pa, 0.95 * known.Ps_Pa) / M6::kStateScale[2]};
    double xe[3];
    simulate(sh, Segment{b, e, false}, g.data(), x0.data(), xe, [&](std::size_t k, const double* xk) {
      ey[k - first] = xk[0] - log.position_m[k];
      if (log.has_pressure()) ep[k - first] = xk[2] - log.load_pressure_Pa[k];
    });
    ++windows;
    b = e;
  }
}

double max_abs_of(const std::vector<double>& e) {
  double m = 0.0;
  for (double v : e) m = std::max(m, std::abs(v));
  return m;
}

Validation validate_model6(const AxisLog& log, std::size_t first, const Model6::Known& known,
                           const std::array<double, Model6::kGroups>& g,
                           const std::array<double, Model6::kGroups>& nominal, const FitOptions& o) {
  Validation v;
  v.first_row = first;
  v.rows = log.size() - first;
  v.t_begin_s = log.t_s[first];
  v.t_end_s = log.t_s.back();
  v.horizon_s = o.segment_s;
  std::vector<double> ey, ep;
  free_run_errors(log, first, known, g, o, ey, ep, v.windows);
  v.position_rms_m = rms_of(ey);
  v.position_max_abs_m = max_abs_of(ey);
  v.pressure_rms_Pa = rms_of(ep);
  v.pressure_max_abs_Pa = max_abs_of(ep);
  v.simulated_position_m.resize(ey.size());
  for (std::size_t i = 0; i < ey.size(); ++i) v.simulated_position_m[i] = ey[i] + log.position_m[first + i];
  v.simulated_pressure_Pa.resize(ep.size());
  for (std::size_t i = 0; i < ep.size(); ++i) v.simulated_pressure_Pa[i] = ep[i] + log.load_pressure_Pa[first + i];
  std::size_t w = 0;
  free_run_errors(log, first, known, nominal, o, ey, ep, w);
  v.nominal_position_rms_m = rms_of(ey);
  v.nominal_position_max_abs_m = max_abs_of(ey);
  return v;
}

}  // namespace

FitResult fit_model6(const AxisLog& full, const Model6::Known& known,
                     const std::array<double, Model6::kGroups>& nominal, const FitOptions& o) {
  if (auto e = o.validate(); !e.empty()) throw IdentifyError(e);
  if (full.size() < 2) {
    throw IdentifyError(fmt::format("identify: the log is too short to identify the groups: {} rows", full.size()));
  }
  // The held-out part: the last validation_fraction of the rows, never seen by the fit.
  const std::size_t n_val =
      static_cast<std::size_t>(std::llround(o.validation_fraction * static_cast<double>(full.size())));
  const std::size_t n_fit = full.size() - n_val;
  if (n_val > 0) {
    const double held = full.t_s.back() - full.t_s[n_fit];
    if (!(held >= o.segment_s - 0.5 * mean_dt(full))) {
      throw IdentifyError(fmt::format(
          "identify.validation_fraction: must leave a held-out part at least identify.segment_s = {:.4g} s long "
          "(got {:.4g} of the log's {:.4g} s: {:.4g} s)",
          o.segment_s, o.validation_fraction, full.t_s.back() - full.t_s.front(), held));
    }
  }
  AxisLog fit_part;
  const AxisLog* fit_log = &full;
  if (n_val > 0) {
    auto head = [&](const std::vector<double>& v) {
      return v.empty() ? v : std::vector<double>(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n_fit));
    };
    fit_part.t_s = head(full.t_s);
    fit_part.current_mA = head(full.current_mA);
    fit_part.position_m = head(full.position_m);
    fit_part.load_pressure_Pa = head(full.load_pressure_Pa);
    fit_log = &fit_part;
  }
  const AxisLog& log = *fit_log;
  // Ceres reports a rank-deficient covariance as a glog warning; the fit names the group itself.
  // Only when the host has not set glog up (then its settings are its own).
  if (!google::IsGoogleLoggingInitialized()) FLAGS_minloglevel = google::GLOG_ERROR;
  const double duration = log.t_s.back() - log.t_s.front();
  const double need = 2.0 * o.segment_s;
  if (log.size() < 50 || duration < need) {
    throw IdentifyError(
        fmt::format("identify: the log is too short to identify the groups: {} rows over {:.4g} s{}; at "
                    "least 50 rows and 2 segments of identify.segment_s = {:.4g} s are needed",
                    log.size(), duration,
                    n_val > 0 ? fmt::format(" (the fitted part, before the {} held-out rows)", n_val) : "",
                    o.segment_s));
  }
  // The current must change: it is the only input.
  const auto [umin, umax] = std::minmax_element(log.current_mA.begin(), log.current_mA.end());
  if (*umax - *umin <= 0.0) {
    throw IdentifyError(
        fmt::format("identify: group b_u (valve gain) and every other group are not excited: the column "
                    "current_mA is constant ({} mA) over the whole log",
                    *umin));
  }
  const auto [xmin, xmax] = std::minmax_element(log.position_m.begin(), log.position_m.end());
  if (*xmax - *xmin <= 0.0) {
    throw IdentifyError(
        "identify: group a1 (k/m) and the mechanical groups are not excited: the column position_m is "
        "constant over the whole log (the piston did not move)");
  }
  std::array<double, Model6::kGroups> start = nominal;
  std::string why;
  const bool ee =
      o.equation_error_start && equation_error_start(log, known, nominal, o.savgol_half_width, start, why);
  std::vector<std::array<double, Model6::kGroups>> starts{nominal};
  std::vector<std::string> names{ee ? "nominal (the equation error's start fitted the log less well)"
                                    : (o.equation_error_start ? "nominal (" + why + ")" : "nominal")};
  if (ee) {
    starts.push_back(start);
    names.push_back(why.empty() ? "equation error" : "equation error (" + why + ")");
    // The force balance's groups with the nominal hydraulic ones.
    std::array<double, Model6::kGroups> mixed = nominal;
    for (auto k : {Model6::A1, Model6::A2, Model6::A3, Model6::FL}) mixed[k] = start[k];
    starts.push_back(mixed);
    names.push_back("equation error for a1, a2, a3, F_L; nominal h2, h3, b_u");
  }
  std::size_t chosen = 0;
  FitResult r = fit_impl<Model6>(log, known, starts, o, chosen);
  r.start_source = names[chosen];
  r.fit_rows = n_fit;
  if (n_val > 0) {
    std::array<double, Model6::kGroups> g{};
    for (std::size_t k = 0; k < Model6::kGroups; ++k) g[k] = r.groups[k].value;
    r.validation = validate_model6(full, n_fit, known, g, nominal, o);
  }
  return r;
}

}  // namespace ehs::identify
