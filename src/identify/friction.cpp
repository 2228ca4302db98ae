// SPDX-License-Identifier: BSD-3-Clause
// The friction curve (33) from a velocity_ramps log (docs/identification.md): the force balance of
// each constant-velocity plateau, fitted for the load and the friction parameters.
#include <ceres/ceres.h>
#include <fmt/format.h>
#include <glog/logging.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "ehs/identify/excitation.hpp"

namespace ehs::identify {

namespace {

// Residual of one plateau: measured force minus the model's, in newtons.
struct PlateauResidual {
  double v, x, force, k, slope;
  template <class T>
  bool operator()(const T* p, T* r) const {
    // p: F_L, viscous (b + f_v), F_c, F_s, log c_s
    using std::exp;
    const T cs = exp(p[4]);
    const T q = T(v) / cs;
    const double th = std::tanh(slope * v);
    r[0] = T(force) - (T(k * x) + p[0] + p[1] * v + th * (p[2] + (p[3] - p[2]) * exp(-q * q)));
    return true;
  }
};

// The plateaus' force balance: mean velocity (slope of x over t), position and force A_p P_L over
// the middle of every constant-velocity phase.
struct Plateaus {
  std::vector<double> v, x, force;
};

// The middle of each ramp of the schedule (a `settle` share cut at both ends), averaged.
Plateaus plateau_averages(const AxisLog& log, const std::vector<RampPhase>& phases, double Ap, double settle,
                          FrictionFit& out) {
  Plateaus pl;
  for (std::size_t i = 1; i < phases.size(); ++i) {  // phases[0]: the first move to the start
    const RampPhase& ph = phases[i];
    if (ph.v_m_per_s == 0.0) continue;
    // The middle of the ramp: the first share for the transient, the same share at the end so that
    // the window is centred on the set point (k x then the same both ways: into F_L, not friction).
    const double t0 = ph.t0_s + settle * (ph.t1_s - ph.t0_s), t1 = ph.t1_s - settle * (ph.t1_s - ph.t0_s);
    double st = 0, sx = 0, stt = 0, stx = 0, sp = 0;
    std::size_t n = 0;
    for (std::size_t r = 0; r < log.size(); ++r) {
      const double t = log.t_s[r];
      if (t < t0 || t >= t1) continue;
      st += t;
      sx += log.position_m[r];
      stt += t * t;
      stx += t * log.position_m[r];
      sp += log.load_pressure_Pa[r];
      ++n;
    }
    if (n < 10) {
      throw IdentifyError(fmt::format(
          "identify --friction: the plateau at {:.4g} m/s over {:.4g} s to {:.4g} s has {} rows of the log after its "
          "settling (at least 10 are needed: a longer excitation.ramp_travel_m, a slower ramp_speed_max_m_per_s, or "
          "the log of this [excitation])",
          ph.v_m_per_s, t0, t1, n));
    }
    const double dn = static_cast<double>(n);
    const double v = (dn * stx - st * sx) / (dn * stt - st * st);
    const double x = sx / dn, force = Ap * sp / dn;
    pl.v.push_back(v);
    pl.x.push_back(x);
    pl.force.push_back(force);
    out.plateaus.push_back({t0, t1, v, force, 0.0});
  }
  return pl;
}

// The start of the nonlinear fit: for c_s on a grid the balance is linear in (F_L, b + f_v, F_c,
// F_s) (F_c given: in the other three); the c_s of the least squares' smallest cost goes on.
Eigen::Matrix<double, 5, 1> linear_start(const Plateaus& pl, double k, double slope, bool fc_given, double fc) {
  const std::size_t m = pl.v.size();
  const std::vector<double>&vs = pl.v, &xs = pl.x, &fs = pl.force;
  double best = INFINITY;
  Eigen::Matrix<double, 5, 1> p0 = Eigen::Matrix<double, 5, 1>::Zero();
  for (double lcs = std::log(1e-3); lcs <= std::log(2.0); lcs += 0.05) {
    const double cs = std::exp(lcs);
    const int nc = fc_given ? 3 : 4;
    Eigen::MatrixXd A(m, nc);
    Eigen::VectorXd y(m);
    for (std::size_t j = 0; j < m; ++j) {
      const double th = std::tanh(slope * vs[j]), st = std::exp(-std::pow(vs[j] / cs, 2));
      const auto r = static_cast<Eigen::Index>(j);
      y[r] = fs[j] - k * xs[j];
      if (fc_given) {
        A.row(r) << 1.0, vs[j], th * st;
        y[r] -= th * (1.0 - st) * fc;
      } else {
        A.row(r) << 1.0, vs[j], th * (1.0 - st), th * st;
      }
    }
    const Eigen::VectorXd c = A.colPivHouseholderQr().solve(y);
    const double cost = (A * c - y).squaredNorm();
    if (cost < best) {
      best = cost;
      if (fc_given) {
        p0 << c[0], c[1], fc, c[2], lcs;
      } else {
        p0 << c[0], c[1], c[2], c[3], lcs;
      }
    }
  }
  return p0;
}

// The standard errors of the five parameters from Ceres' covariance scaled by the residual
// variance (NaN where the covariance is not available).
void standard_errors(ceres::Problem& problem, double* p, double ss, std::size_t m, FrictionFit& out) {
  ceres::Covariance::Options co;
  ceres::Covariance cov(co);
  // In the tangent space (F_c held: the four free parameters), lifted here: Ceres' own lift to the
  // ambient space allocates through Eigen inline code, which an AddressSanitizer build compiles
  // with its own aligned allocator against the library's free.
  const std::vector<int> free = out.fc_given ? std::vector<int>{0, 1, 3, 4} : std::vector<int>{0, 1, 2, 3, 4};
  const std::size_t nf = free.size();
  double Ct[25];
  double C[25] = {};
  const std::vector<std::pair<const double*, const double*>> blocks{{p, p}};
  const bool ok = cov.Compute(blocks, &problem) && cov.GetCovarianceBlockInTangentSpace(p, p, Ct);
  for (std::size_t i = 0; ok && i < nf; ++i) {
    for (std::size_t j = 0; j < nf; ++j) C[free[i] * 5 + free[j]] = Ct[i * nf + j];
  }
  if (ok) {
    const double vf = ss / static_cast<double>(m - (out.fc_given ? 4 : 5));
    auto se = [&](int i) { return std::sqrt(std::max(C[i * 5 + i] * vf, 0.0)); };
    out.load_se = se(0);
    out.fv_se = se(1);
    out.fc_se = se(2);
    out.fs_se = se(3);
    out.cs_se = out.friction.cs_m_per_s * se(4);
  } else {
    out.load_se = out.fv_se = out.fc_se = out.fs_se = out.cs_se = std::numeric_limits<double>::quiet_NaN();
  }
}

}  // namespace

FrictionFit fit_friction(const AxisLog& log, const ExcitationSettings& e, const scenario::Scenario& s, double settle) {
  if (e.signal != ExcitationSignal::VelocityRamps) {
    throw IdentifyError(
        "identify --friction: excitation.signal must be \"velocity_ramps\" (the plateaus' times come from the "
        "scenario's [excitation] that made the log)");
  }
  if (!log.has_pressure()) {
    throw IdentifyError(
        "identify --friction: the log has no load_pressure_Pa column; the friction curve is fitted to the force "
        "balance A_p P_L of each plateau (excitation.log_pressure = true)");
  }
  if (!(settle >= 0.0 && settle < 0.5)) throw IdentifyError("identify --friction: settle fraction must be in [0, 0.5)");
  const double Ap = s.plant.Ap_m2, k = s.plant.k_N_per_m, slope = s.friction.tanh_slope_s_per_m;
  FrictionFit out;
  const Plateaus pl = plateau_averages(log, ramp_schedule(e), Ap, settle, out);
  const std::vector<double>&vs = pl.v, &xs = pl.x, &fs = pl.force;
  const std::size_t m = vs.size();
  if (m < 6) throw IdentifyError("identify --friction: fewer than 6 plateaus in the log (5 parameters are fitted)");
  // At a gentle tanh slope (s |v| < 0.5 over every plateau: the paper's 1 s/m) tanh(s v) is s v
  // within 8 %: the Coulomb term is s F_c v, one more viscous term, and F_c cannot be told from
  // f_v. It is then given (the scenario's), and f_v, F_s, c_s are fitted with it.
  double vmax = 0.0;
  for (double v : vs) vmax = std::max(vmax, std::abs(v));
  out.fc_given = slope * vmax < 0.5;
  const Eigen::Matrix<double, 5, 1> p0 = linear_start(pl, k, slope, out.fc_given, s.friction.fc_N);
  // The nonlinear least squares of the plateaus' residuals from that start.
  if (!google::IsGoogleLoggingInitialized()) FLAGS_minloglevel = google::GLOG_ERROR;
  double p[5] = {p0[0], p0[1], p0[2], p0[3], p0[4]};
  ceres::Problem problem;
  for (std::size_t j = 0; j < m; ++j) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PlateauResidual, 1, 5>(
                                 new PlateauResidual{vs[j], xs[j], fs[j], k, slope}),
                             nullptr, p);
  }
  if (out.fc_given) problem.SetManifold(p, new ceres::SubsetManifold(5, {2}));
  problem.SetParameterLowerBound(p, 4, std::log(1e-4));
  problem.SetParameterUpperBound(p, 4, std::log(10.0));
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 200;
  so.function_tolerance = 1e-14;
  so.parameter_tolerance = 1e-14;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary sum;
  ceres::Solve(so, &problem, &sum);
  out.load_N = p[0];
  out.friction = s.friction;
  out.friction.fv_Ns_per_m = p[1] - s.plant.b_Ns_per_m;
  out.friction.fc_N = p[2];
  out.friction.fs_N = p[3];
  out.friction.cs_m_per_s = std::exp(p[4]);
  double ss = 0;
  for (std::size_t j = 0; j < m; ++j) {
    double r;
    PlateauResidual{vs[j], xs[j], fs[j], k, slope}(p, &r);
    out.plateaus[j].model_force_N = fs[j] - r;
    ss += r * r;
  }
  out.rms_force_N = std::sqrt(ss / static_cast<double>(m));
  standard_errors(problem, p, ss, m, out);
  return out;
}

std::string friction_json(const FrictionFit& f, const std::string& origin) {
  using nlohmann::json;
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json j;
  j["log"] = origin;
  j["model"] =
      "(33) at constant velocity: A_p P_L = k x + F_L + (b + f_v) v + tanh(s v) (F_c + (F_s - F_c) exp(-(v/c_s)^2)); "
      "A_p, k, b and the tanh slope s given";
  j["friction"] = {{"fv_Ns_per_m", num(f.friction.fv_Ns_per_m)}, {"fv_std_error", num(f.fv_se)},
                   {"fc_N", num(f.friction.fc_N)},               {"fc_std_error", num(f.fc_se)},
                   {"fs_N", num(f.friction.fs_N)},               {"fs_std_error", num(f.fs_se)},
                   {"cs_m_per_s", num(f.friction.cs_m_per_s)},   {"cs_std_error", num(f.cs_se)},
                   {"tanh_slope_s_per_m", num(f.friction.tanh_slope_s_per_m)}};
  j["fc_given"] = f.fc_given;
  if (f.fc_given) {
    j["fc_note"] =
        "given (the scenario's): at this tanh slope tanh(s v) is s v over the plateaus' speeds, so the Coulomb term is "
        "s F_c v, one more viscous term; f_v is fitted with F_c given";
  }
  j["load_N"] = num(f.load_N);
  j["load_std_error_N"] = num(f.load_se);
  j["rms_force_residual_N"] = num(f.rms_force_N);
  json pl = json::array();
  for (const auto& p : f.plateaus) {
    pl.push_back({{"t_begin_s", num(p.t0_s)},
                  {"t_end_s", num(p.t1_s)},
                  {"velocity_m_per_s", num(p.v_m_per_s)},
                  {"force_N", num(p.force_N)},
                  {"model_force_N", num(p.model_force_N)}});
  }
  j["plateaus"] = pl;
  return j.dump(2) + "\n";
}

std::string friction_toml(const FrictionFit& f, const std::string& origin) {
  const auto& fr = f.friction;
  std::string o = origin;
  std::replace(o.begin(), o.end(), '\n', ' ');
  return fmt::format(
      "# The friction curve (33) fitted by `ehs identify --friction` to {} (docs/identification.md){}\n"
      "[friction]\nfv = {}\nfc = {}\nfs = {}\ncs = {}\ntanh_slope = {}\n",
      o, f.fc_given ? "; fc given (the tanh slope makes it viscous over the plateaus)" : "",
      param::format_number(fr.fv_Ns_per_m), param::format_number(fr.fc_N), param::format_number(fr.fs_N),
      param::format_number(fr.cs_m_per_s), param::format_number(fr.tanh_slope_s_per_m));
}

}  // namespace ehs::identify
