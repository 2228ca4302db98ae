// SPDX-License-Identifier: BSD-3-Clause
// High-gain extended state observer (HGESO), eq. (38), in continuous time:
//
//   d(z_hat)/dt = A_a z_hat + A_1(z_hat) + phi(z_hat, u) + L (y - z1_hat)             (38)
//   L = [l1/eps, l2/eps^2, l3/eps^3, l4/eps^4]^T
//
// with A_a the 4x4 integrator chain, A_1 = [0 0 alpha(z_hat) 0]^T and phi = [0 0 beta u 0]^T
// (36). Theorem 2 needs A_eta (43) Hurwitz; its characteristic polynomial is
// s^4 + l1 s^3 + l2 s^2 + l3 s + l4, so the error dynamics of (40) without the nonlinear terms
// have the poles of A_eta divided by eps. from_bandwidth() puts all of them at -bandwidth:
// l = (4 w, 6 w^2, 4 w^3, w^4) with w = bandwidth * eps.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "ehs/model/describe.hpp"

#include "ehs/model/normal_form.hpp"

namespace ehs::rt {

/// Observer gains as printed in (38). validate() refuses a non-Hurwitz A_eta.
struct HgesoGains {
  std::array<double, 4> l{2000.0, 1.5e6, 5.0e8, 6.25e10};  ///< l1..l4 (default: 5000 rad/s, eps 0.1)
  double epsilon = 0.1;                                    ///< eps > 0

  /// All poles of the (linear) estimation error dynamics at -bandwidth_rad_s.
  [[nodiscard]] static HgesoGains from_bandwidth(double bandwidth_rad_s, double epsilon = 0.1) noexcept;
  /// The injection gains L_i = l_i / eps^i of (38).
  [[nodiscard]] std::array<double, 4> injection() const noexcept;
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.number(self.l[0], {"l1", "-", "HGESO gain l1 of (38); L1 = l1 / epsilon"}, finite());
    v.number(self.l[1], {"l2", "-", "HGESO gain l2 of (38); L2 = l2 / epsilon^2"}, finite());
    v.number(self.l[2], {"l3", "-", "HGESO gain l3 of (38); L3 = l3 / epsilon^3"}, finite());
    v.number(self.l[3], {"l4", "-", "HGESO gain l4 of (38); L4 = l4 / epsilon^4"}, finite());
    v.number(self.epsilon, {"epsilon", "-", "HGESO epsilon of (38)"}, positive());
  }
  /// Empty if valid; else the first problem naming prefix + the field, e.g.
  /// "observer.l1..l4: A_eta is not Hurwitz (eigenvalue(s) with real part >= 0: 1.59e+03+0i) ...".
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const;
};

/// The right-hand side of (38). z_hat = (z1_hat, z2_hat, z3_hat, z4_hat = d_hat), u in mA.
/// L is HgesoGains::injection(); the coefficients are the nominal ones.
[[nodiscard]] inline std::array<double, 4> hgeso_derivative(const model::Coefficients& c,
                                                            const std::array<double, 4>& L,
                                                            const std::array<double, 4>& zh,
                                                            double y, double u) noexcept {
  const double innov = y - zh[0];
  const double beta_u = model::beta(c, zh[0], zh[1], zh[2], model::sgn(u)) * u;
  return {zh[1] + L[0] * innov, zh[2] + L[1] * innov,
          zh[3] + model::alpha(c, zh[0], zh[1], zh[2]) + beta_u + L[2] * innov, L[3] * innov};
}

}  // namespace ehs::rt
