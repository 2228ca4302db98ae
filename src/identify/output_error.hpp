// SPDX-License-Identifier: BSD-3-Clause
// The output error of the fit (ehs/identify/fit.hpp, step 2; docs/identification.md), private to
// src/identify: the segments of the multiple shooting, their RK4 run under the held current, the
// Huber-transformed residuals of one segment and the Ceres cost functions around them. The fit
// (fit.cpp) and the held-out validation (validation.cpp) run the same simulate().
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include <ceres/ceres.h>

#include "ehs/identify/fit.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define EHS_IDENTIFY_FLATTEN
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define EHS_IDENTIFY_FLATTEN
#endif
#endif
#ifndef EHS_IDENTIFY_FLATTEN
#define EHS_IDENTIFY_FLATTEN [[gnu::flatten]]
#endif

namespace ehs::identify::detail {

// Everything a segment's cost needs, shared by all segments of one fit.
template <class Model>
struct Shared {
  const AxisLog* log = nullptr;
  typename Model::Known known;
  std::array<double, Model::kGroups> start{};
  std::array<double, Model::kGroups> scale{};  ///< non-log groups: value = scale * parameter
  std::vector<int> substeps;                   ///< per interval k -> k+1
  double sigma_y = 1e-6;
  std::array<double, 2> sigma_p{1e4, 1e4};  ///< per pressure channel
  double delta = 3.0;
  std::array<double, Model::kStates> cont_sigma{};
  std::size_t n_pressure = 0;  ///< pressure channels compared (Model::pressure_channels)
};

struct Segment {
  std::size_t begin = 0, end = 0;  ///< residual samples [begin, end); next segment starts at `end`
  bool has_next = false;
};

// The mean sampling interval of the log.
inline double mean_dt(const AxisLog& log) {
  return (log.t_s.back() - log.t_s.front()) / static_cast<double>(log.size() - 1);
}

inline double rms_of(const std::vector<double>& e) {
  if (e.empty()) return 0.0;
  double s = 0;
  for (double v : e) s += v * v;
  return std::sqrt(s / static_cast<double>(e.size()));
}

inline double max_abs_of(const std::vector<double>& e) {
  double m = 0.0;
  for (double v : e) m = std::max(m, std::abs(v));
  return m;
}

// The RK4 sub-steps of every interval k -> k+1 of the log for a step of at most h_max; returns
// the largest.
inline std::size_t rk4_substeps(const AxisLog& log, double h_max, std::vector<int>& substeps) {
  const std::size_t n = log.size();
  substeps.assign(n - 1, 1);
  std::size_t max_sub = 1;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    substeps[k] = std::max(1, static_cast<int>(std::ceil((log.t_s[k + 1] - log.t_s[k]) / h_max - 1e-9)));
    max_sub = std::max<std::size_t>(max_sub, static_cast<std::size_t>(substeps[k]));
  }
  return max_sub;
}

// Segments of L samples from `first` to n; a short remainder (under L / 2) joins the last one.
inline std::vector<Segment> segments_of(std::size_t first, std::size_t n, std::size_t L) {
  std::vector<Segment> segs;
  for (std::size_t b = first; b < n;) {
    std::size_t e = std::min(n, b + L);
    if (n - e < L / 2) e = n;
    segs.push_back({b, e, e < n});
    b = e;
  }
  return segs;
}

// A segment's starting state (scaled by Model::kStateScale) read off the smoothed log at its row
// (Model::state_from_log: x, dx/dt, d2x/dt2 from the Savitzky-Golay filter, the pressures from
// the smoothed pressure channels p, or nullptr without them).
template <class Model>
std::array<double, Model::kStates> state_from_log(const typename Model::Known& known,
                                                  const std::array<double, Model::kGroups>& g, double x, double v,
                                                  double a, const double* p) {
  std::array<double, Model::kStates> s = Model::state_from_log(known, g, x, v, a, p);
  for (std::size_t i = 0; i < Model::kStates; ++i) s[i] /= Model::kStateScale[i];  // the parameters are scaled states
  return s;
}

template <class T>
T huber(const T& e, double d) {
  using std::abs;
  using std::sqrt;
  const T a = abs(e);
  if (a <= T(d)) return e;
  return e / a * sqrt(2.0 * d * a - d * d);
}

// The groups from the fitted parameters q: log groups start * exp(q), the others scale * q.
template <class Model, class T>
void groups_from(const Shared<Model>& s, const T* q, T* g) {
  using std::exp;
  for (std::size_t k = 0; k < Model::kGroups; ++k) {
    g[k] = Model::kInfo[k].log_parameter ? s.start[k] * exp(q[k]) : s.scale[k] * q[k];
  }
}

// Integrates segment `seg` from state x0 with fixed-step RK4 under the held current, calling
// at_sample(k, x) at every residual sample and leaving the state at sample seg.end (if has_next)
// in xe. Flattened: GCC's own inlining left the Jet arithmetic of the RK4 stages out of line
// once the fit's code was split over several files (bench/bench_identify.cpp about 50 % slower).
// Not in a sanitizer build: there (-O1 plus instrumentation) flattening makes this one file take
// many minutes and gigabytes to compile, and speed is not what such a build is for.
template <class Model, class T, class F>
EHS_IDENTIFY_FLATTEN void simulate(const Shared<Model>& s, const Segment& seg, const T* g, const T* x0, T* xe, F&& at_sample) {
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
    // The input of each stage: held (Model6: the coil current on [t_k, t_k+1)), or, for
    // Model::linear_input (the spool's output, which moves within an interval), cubic between the
    // rows from the values and rates there (AxisLog::current_rate_mA_per_s; linear without rates).
    const bool linear = Model::linear_input(s.known);
    auto input = [&](double tau) {
      if (!linear) return u;
      const double u1 = log.current_mA[k + 1];
      if (log.current_rate_mA_per_s.empty()) return u + (u1 - u) * tau;
      const double dt = log.t_s[k + 1] - log.t_s[k], t2 = tau * tau, t3 = t2 * tau;
      return (2.0 * t3 - 3.0 * t2 + 1.0) * u + (t3 - 2.0 * t2 + tau) * dt * log.current_rate_mA_per_s[k] +
             (3.0 * t2 - 2.0 * t3) * u1 + (t3 - t2) * dt * log.current_rate_mA_per_s[k + 1];
    };
    for (int j = 0; j < ns; ++j) {
      const double ua = input(j / static_cast<double>(ns)), um = input((j + 0.5) / ns), ub = input((j + 1.0) / ns);
      Model::rhs(s.known, g, x.data(), ua, k1.data());
      for (std::size_t i = 0; i < N; ++i) tmp[i] = x[i] + (0.5 * h) * k1[i];
      Model::rhs(s.known, g, tmp.data(), um, k2.data());
      for (std::size_t i = 0; i < N; ++i) tmp[i] = x[i] + (0.5 * h) * k2[i];
      Model::rhs(s.known, g, tmp.data(), um, k3.data());
      for (std::size_t i = 0; i < N; ++i) tmp[i] = x[i] + h * k3[i];
      Model::rhs(s.known, g, tmp.data(), ub, k4.data());
      for (std::size_t i = 0; i < N; ++i) x[i] += (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
  }
  for (std::size_t i = 0; i < N; ++i) xe[i] = x[i];
}

// The Huber-transformed normalised position (and pressure) errors of one segment at its samples
// (r), and its end state xe (if seg.has_next).
template <class Model, class T>
void segment_outputs(const Shared<Model>& s, const Segment& seg, const T* q, const T* x0, T* r, T* xe) {
  T g[Model::kGroups];
  groups_from(s, q, g);
  std::size_t i = 0;
  const AxisLog& log = *s.log;
  simulate(s, seg, g, x0, xe, [&](std::size_t k, const T* x) {
    r[i++] = huber((x[0] - log.position_m[k]) / s.sigma_y, s.delta);
    for (std::size_t c = 0; c < s.n_pressure; ++c) {
      r[i++] = huber((Model::pressure_output(x, c) - Model::pressure_column(log, c)[k]) / s.sigma_p[c], s.delta);
    }
  });
}

// The last segment's cost (no next segment): its sample residuals.
template <class Model>
struct LastSegmentCost {
  const Shared<Model>* s;
  Segment seg;
  template <class T>
  bool operator()(const T* q, const T* x0, T* r) const {
    T xe[Model::kStates];
    segment_outputs(*s, seg, q, x0, r, xe);
    return true;
  }
};

// A segment with a next one, differentiated in (q, x0) only: its sample residuals, then its end
// state xe (the rows the continuity is formed from, outside the automatic differentiation).
template <class Model>
struct SegmentEnd {
  const Shared<Model>* s;
  Segment seg;
  std::size_t samples;  ///< sample residuals before xe
  template <class T>
  bool operator()(const T* q, const T* x0, T* r) const {
    segment_outputs(*s, seg, q, x0, r, r + samples);
    return true;
  }
};

// The cost of a segment with a next one: SegmentEnd's sample residuals and the continuity
// residuals (xe_j - x1_j scale_j) / sigma_j with the next segment's start x1. x1 enters only
// there, linearly, so it is kept out of the Jets of the RK4 (G + NS derivatives instead of G + 2 NS:
// about a quarter less arithmetic); the values and derivatives are the ones automatic
// differentiation of the whole gave (the same operations: a Jet divided by a double is multiplied
// by its inverse, a double divided).
template <class Model>
class SegmentCost final : public ceres::CostFunction {
 public:
  static constexpr int G = static_cast<int>(Model::kGroups), NS = static_cast<int>(Model::kStates);
  SegmentCost(const Shared<Model>* s, const Segment& seg, int samples)
      : s_(s), n_(samples), inner_(new SegmentEnd<Model>{s, seg, static_cast<std::size_t>(samples)}, samples + NS) {
    set_num_residuals(n_ + NS);
    *mutable_parameter_block_sizes() = {G, NS, NS};
  }

  bool Evaluate(double const* const* p, double* r, double** J) const override {
    const int m = n_ + NS;
    std::vector<double> jq(J != nullptr && J[0] != nullptr ? m * G : 0), jx(J != nullptr && J[1] != nullptr ? m * NS : 0);
    double* jin[2] = {jq.empty() ? nullptr : jq.data(), jx.empty() ? nullptr : jx.data()};
    const double* pin[2] = {p[0], p[1]};
    if (!inner_.Evaluate(pin, r, J != nullptr ? jin : nullptr)) return false;
    for (int j = 0; j < NS; ++j) {
      const double sigma = s_->cont_sigma[static_cast<std::size_t>(j)], S = Model::kStateScale[static_cast<std::size_t>(j)];
      const double inv = 1.0 / sigma, d = r[n_ + j] - p[2][j] * S;
      r[n_ + j] = J != nullptr ? d * inv : d / sigma;
    }
    if (J == nullptr) return true;
    scale_rows(jq, J[0], G);
    scale_rows(jx, J[1], NS);
    if (J[2] != nullptr) {
      std::fill(J[2], J[2] + m * NS, 0.0);
      for (int j = 0; j < NS; ++j) {
        const double inv = 1.0 / s_->cont_sigma[static_cast<std::size_t>(j)];
        J[2][(n_ + j) * NS + j] = (0.0 - Model::kStateScale[static_cast<std::size_t>(j)]) * inv;
      }
    }
    return true;
  }

 private:
  // The inner Jacobian (rows: samples, then xe) into out, the xe rows divided by sigma.
  void scale_rows(const std::vector<double>& in, double* out, int cols) const {
    if (out == nullptr) return;
    std::copy(in.begin(), in.end(), out);
    for (int j = 0; j < NS; ++j) {
      const double inv = 1.0 / s_->cont_sigma[static_cast<std::size_t>(j)];
      for (int c = 0; c < cols; ++c) out[(n_ + j) * cols + c] *= inv;
    }
  }

  const Shared<Model>* s_;
  int n_;
  ceres::AutoDiffCostFunction<SegmentEnd<Model>, ceres::DYNAMIC, Model::kGroups, Model::kStates> inner_;
};

}  // namespace ehs::identify::detail
