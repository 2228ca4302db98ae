// SPDX-License-Identifier: BSD-3-Clause
// The output-feedback nonlinear-gain backstepping law (55) with the nonlinear gain (13) and the
// sign resolution (14)-(15), evaluated on the observer states z_hat = (z1, z2, z3, d_hat).
//
//   e1 = z1 - r,            z2d = -k1 e1 + r'                                         (10),(55)
//   e2 = z2 - z2d,          z3d = -k2 e2 + dz2d/dt                                    (55)
//   e3 = z3 - z3d
//   d_hat clipped to +-dhat_max (a bound on the compensated disturbance; inf = the paper's law)
//   k_d = k4 sqrt(d_hat^2 + v)  (bounded by kd_max_rad_s)                             (13)
//   u_n = -alpha(z) - k3 e3 + dz3d/dt - d_hat - k_d e3                                (15)
//   u   = u_n / beta_u,  beta_u = beta(z, sgn(u_n))                                   (14)-(15)
//
// The paper does not write out the derivatives of the virtual controls. Along the normal form
// (8) (dz1 = z2, dz2 = z3), with the reference derivatives r', r'', r''':
//   dz2d/dt  = -k1 (z2 - r') + r''                                                    [D1]
//   d2z2d/dt2 = -k1 (z3 - r'') + r'''                                                 [D2]
//   dz3d/dt  = -k2 (z3 - dz2d/dt) + d2z2d/dt2                                          [D3]
// None of them needs u, so (55) is explicit. They are unit-tested against finite differences.
// Real-time core: standard library only, no allocation, no exceptions.
#pragma once

#include <array>
#include <limits>
#include <string>
#include <string_view>

#include "ehs/model/describe.hpp"

#include "ehs/model/normal_form.hpp"
#include "ehs/rt/reference.hpp"

namespace ehs::rt {

/// Gains of (55) and (13). The paper's Table I, read as docs/paper-deviations.md item 1: k3 = 350, k4 = 1.
struct BacksteppingGains {
  double k1 = 300.0;   ///< [1/s]
  double k2 = 500.0;   ///< [1/s]
  double k3 = 350.0;   ///< [1/s]
  double k4 = 1.0;     ///< nonlinear gain factor of (13) [s^2/m]; 0 disables the nonlinear gain
  double v = 0.001;    ///< (13) [m^2/s^6]
  double kd_max_rad_s = std::numeric_limits<double>::infinity();  ///< bound on k_d (sampled loops)
  double dhat_max_m_s3 = std::numeric_limits<double>::infinity();  ///< bound on |d_hat| in (13), (15)

  template <class Self, class V>
  static void describe(Self& self, V& vis) {
    using namespace param;
    vis.number(self.k1, {"k1", "1/s", "backstepping gain k1 of (55)"}, positive());
    vis.number(self.k2, {"k2", "1/s", "backstepping gain k2 of (55)"}, positive());
    vis.number(self.k3, {"k3", "1/s", "backstepping gain k3 of (55) (Table I's \"k4 = 350\", docs/paper-deviations.md item 1)"},
               positive());
    vis.number(self.k4, {"k4", "s^2/m", "nonlinear gain factor of (13); 0 disables the nonlinear gain"}, non_negative());
    vis.number(self.v, {"v", "m^2/s^6", "v of (13)"}, positive());
    vis.number(self.kd_max_rad_s, {"kd_max_rad_s", "rad/s", "upper bound on k_d of (13); unbounded in continuous time"},
               non_negative_or_inf());
    vis.number(self.dhat_max_m_s3,
               {"dhat_max_m_s3", "m/s^3",
                "bound on the disturbance estimate |d_hat| that (15) compensates and (13) uses (limits a transient of "
                "the observer, e.g. after a fault); 0 = no compensation"},
               non_negative_or_inf());
  }
  /// Empty if valid; else the first problem naming prefix + the field, the rule and the value.
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const { return param::check(*this, prefix); }
};

/// Everything (55) computes; u_mA is the command, the rest is for logging and tests.
struct BacksteppingTerms {
  double e1 = 0, e2 = 0, e3 = 0;
  double z2d = 0, z3d = 0;
  double dz2d = 0, dz3d = 0;  ///< [D1], [D3]
  double k_d = 0;             ///< (13), after the bound
  double u_n = 0;             ///< (15)
  double beta_u = 0;          ///< (15)
  double u_mA = 0;            ///< (14)
};

/// Evaluates (55) at the observer state zh with the nominal coefficients c.
[[nodiscard]] inline BacksteppingTerms backstepping_law(const model::Coefficients& c,
                                                        const BacksteppingGains& g,
                                                        const std::array<double, 4>& zh,
                                                        const ReferenceSample& ref) noexcept {
  BacksteppingTerms t;
  const double z1 = zh[0], z2 = zh[1], z3 = zh[2];
  const double dhat = zh[3] < -g.dhat_max_m_s3 ? -g.dhat_max_m_s3 : (zh[3] > g.dhat_max_m_s3 ? g.dhat_max_m_s3 : zh[3]);
  t.e1 = z1 - ref.r;
  t.z2d = -g.k1 * t.e1 + ref.rd;
  t.e2 = z2 - t.z2d;
  t.dz2d = -g.k1 * (z2 - ref.rd) + ref.rdd;              // [D1]
  const double ddz2d = -g.k1 * (z3 - ref.rdd) + ref.rddd;  // [D2]
  t.z3d = -g.k2 * t.e2 + t.dz2d;
  t.e3 = z3 - t.z3d;
  t.dz3d = -g.k2 * (z3 - t.dz2d) + ddz2d;  // [D3]
  // (13); k4 = 0 means off, whatever d_hat is (0 * sqrt(inf) would be NaN for a huge d_hat).
  const double kd = g.k4 > 0.0 ? g.k4 * std::sqrt(dhat * dhat + g.v) : 0.0;
  t.k_d = kd < g.kd_max_rad_s ? kd : g.kd_max_rad_s;
  t.u_n = -model::alpha(c, z1, z2, z3) - g.k3 * t.e3 + t.dz3d - dhat - t.k_d * t.e3;  // (15)
  t.beta_u = model::beta(c, z1, z2, z3, model::sgn(t.u_n));                          // (15)
  t.u_mA = t.u_n / t.beta_u;                                                          // (14)
  return t;
}

}  // namespace ehs::rt
