// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/rt/hgeso.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

namespace ehs::rt {

HgesoGains HgesoGains::from_bandwidth(double bandwidth_rad_s, double epsilon) noexcept {
  const double w = bandwidth_rad_s * epsilon;
  HgesoGains g;
  g.l = {4.0 * w, 6.0 * w * w, 4.0 * w * w * w, w * w * w * w};
  g.epsilon = epsilon;
  return g;
}

std::array<double, 4> HgesoGains::injection() const noexcept {
  const double e = epsilon;
  return {l[0] / e, l[1] / (e * e), l[2] / (e * e * e), l[3] / (e * e * e * e)};
}

std::string HgesoGains::validate(std::string_view prefix) const {
  if (std::string e = param::check(*this, prefix); !e.empty()) return e;
  // A_eta of (43): first column -l, ones on the superdiagonal.
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  for (int i = 0; i < 4; ++i) A(i, 0) = -l[i];
  for (int i = 0; i < 3; ++i) A(i, i + 1) = 1.0;
  const Eigen::Vector4cd ev = Eigen::EigenSolver<Eigen::Matrix4d>(A, false).eigenvalues();
  std::string bad;
  for (int i = 0; i < 4; ++i) {
    if (ev[i].real() >= 0.0) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s%.3g%+.3gi", bad.empty() ? "" : ", ", ev[i].real(), ev[i].imag());
      bad += buf;
    }
  }
  if (!bad.empty()) {
    return param::join(prefix, "l1..l4") + ": A_eta is not Hurwitz (eigenvalue(s) with real part >= 0: " + bad +
           "); choose l1..l4 so that s^4 + l1 s^3 + l2 s^2 + l3 s + l4 has all roots in the open "
           "left half-plane, or design the observer from a bandwidth (pole placement)";
  }
  return {};
}

}  // namespace ehs::rt
