// SPDX-License-Identifier: BSD-3-Clause
// The two-chamber fit (ehs/identify/model_two_chamber.hpp; docs/identification.md): the logged
// current through the spool, the force balance's starting values, the output error of
// output_error_fit.hpp on ModelTwoChamber and the held-out validation.
#include <fmt/format.h>
#include <glog/logging.h>

#include <Eigen/Dense>
#include <cmath>

#include "ehs/identify/model_two_chamber.hpp"
#include "output_error_fit.hpp"
#include "validation.hpp"

namespace ehs::identify {

namespace {

using M = ModelTwoChamber;
using Groups = std::array<double, M::kGroups>;

// The force balance (F8), A_A p_A - A_B p_B - F_F(v) = m a + k x + b v + F_L, linear in (m, k, b,
// F_L) with x, v, a and the pressures from the Savitzky-Golay filter (k left out where the
// scenario's k = 0: given). Its mechanical groups, with the nominal hydraulic ones; false with `why`
// if a value is implausible (a log group outside nominal x/ 4).
bool force_balance_start(const AxisLog& log, const M::Known& k, const Groups& nominal, int half_width, Groups& out,
                         std::string& why) {
  const double dt = detail::mean_dt(log);
  const auto x = savitzky_golay(log.position_m, dt, half_width);
  const auto pa = savitzky_golay(log.pressure_A_Pa, dt, half_width)[0];
  const auto pb = savitzky_golay(log.pressure_B_Pa, dt, half_width)[0];
  const bool spring = nominal[M::A1] != 0.0;
  const auto n = static_cast<Eigen::Index>(log.size());
  Eigen::MatrixXd A(n, spring ? 4 : 3);
  Eigen::VectorXd rhs(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(i);
    const double v = x[1][j];
    if (spring) {
      A.row(i) << x[2][j], v, 1.0, x[0][j];
    } else {
      A.row(i) << x[2][j], v, 1.0;
    }
    rhs[i] = k.Ap_m2 * pa[j] - k.area_ratio * k.Ap_m2 * pb[j] - sim::friction_force_N(k.friction, v);
  }
  const Eigen::VectorXd sol = A.colPivHouseholderQr().solve(rhs);
  out = nominal;
  const double m = sol[0];
  out[M::A2] = sol[1] / m;
  out[M::A3] = k.Ap_m2 / m;
  out[M::FL] = sol[2];
  if (spring) out[M::A1] = sol[3] / m;
  for (auto g : {M::A1, M::A2, M::A3}) {
    if (nominal[g] == 0.0) continue;
    if (!(std::isfinite(out[g]) && out[g] > nominal[g] / 4.0 && out[g] < nominal[g] * 4.0)) {
      why = fmt::format("the force balance's {} = {:.4g} is implausible", M::kInfo[g].name, out[g]);
      return false;
    }
  }
  return std::isfinite(out[M::FL]);
}

// The columns the two-chamber fit compares with the model.
void require_chamber_pressures(const AxisLog& log) {
  for (std::size_t c = 0; c < 2; ++c) {
    if (M::pressure_column(log, c).size() != log.size()) {
      throw IdentifyError(fmt::format(
          "identify.model = two_chamber: the log has no '{}' column (line 1, header): the two-chamber fit "
          "compares p_A and p_B with the model (ehs excite logs them with excitation.log_chamber_pressures = "
          "true)",
          M::pressure_column_name(c)));
    }
  }
}

}  // namespace

FitResult fit_two_chamber(const AxisLog& logged, const M::Known& known, const Groups& nominal, const FitOptions& o) {
  using namespace detail;
  if (auto e = o.validate(); !e.empty()) throw IdentifyError(e);
  require_chamber_pressures(logged);
  if (logged.size() < 2) {
    throw IdentifyError(
        fmt::format("identify: the log is too short to identify the groups: {} rows", logged.size()));
  }
  // The flow follows the spool's output, not the coil current: the given spool dynamics first.
  AxisLog full = logged;
  full.current_mA = spool_current_mA(logged, known.spool, &full.current_rate_mA_per_s);
  const std::size_t n_val = held_out_rows(full, o);
  const std::size_t n_fit = full.size() - n_val;
  const AxisLog log = n_val > 0 ? head_of(full, n_fit) : full;
  if (!google::IsGoogleLoggingInitialized()) FLAGS_minloglevel = google::GLOG_ERROR;
  check_excited(log, n_val, o);
  std::vector<Groups> starts{nominal};
  std::vector<std::string> names{"nominal"};
  Groups fb{};
  std::string why;
  if (o.equation_error_start && force_balance_start(log, known, nominal, o.savgol_half_width, fb, why)) {
    starts.push_back(fb);
    names.push_back("force balance for a1, a2, a3, F_L; nominal c_A, c_B, K, C_i");
  } else if (o.equation_error_start) {
    names[0] = "nominal (" + why + ")";
  }
  std::size_t chosen = 0;
  FitResult r = OutputErrorFit<M>(log, known, o).run(starts, chosen);
  r.start_source = names[chosen];
  r.fit_rows = n_fit;
  if (n_val > 0) {
    Groups g{};
    for (std::size_t k = 0; k < M::kGroups; ++k) g[k] = r.groups[k].value;
    r.validation = validate_fit<M>(full, n_fit, known, g, nominal, o);
  }
  return r;
}

}  // namespace ehs::identify
