// SPDX-License-Identifier: BSD-3-Clause
// The output-error fit of a model to one log (ehs/identify/fit.hpp, step 2; docs/identification.md),
// private to src/identify: a class template on the model (Model6, ModelTwoChamber), instantiated
// in fit.cpp and fit_two_chamber.cpp. The residuals: output_error.hpp; the covariance and the
// report: fit_report.hpp.
#pragma once

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "fit_report.hpp"
#include "output_error.hpp"

namespace ehs::identify::detail {

// Noise level of a signal: the RMS of its difference from a short Savitzky-Golay fit, corrected
// for the share of the noise the fit follows.
inline double noise_level(const std::vector<double>& y, double dt) {
  constexpr int M = 3;
  const auto sm = savitzky_golay(y, dt, M);
  std::vector<double> e(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) e[i] = y[i] - sm[0][i];
  // Centre weight of the cubic 7-point filter: 7/21 = 1/3; residual variance (1 - 1/3) sigma^2.
  return rms_of(e) / std::sqrt(1.0 - 1.0 / 3.0);
}

// The output-error fit of Model to one log from candidate starts: pass 0 from each, the lowest
// cost on to pass 1 with the noise levels re-estimated, then the covariance and the report.
template <class Model>
class OutputErrorFit {
 public:
  static constexpr std::size_t G = Model::kGroups, NS = Model::kStates;
  using Groups = std::array<double, G>;

  OutputErrorFit(const AxisLog& log, const typename Model::Known& known, const FitOptions& o)
      : t_begin_(std::chrono::steady_clock::now()), log_(log), known_(known), o_(o), n_(log.size()),
        dt_(mean_dt(log)), sh_(std::make_unique<Shared<Model>>()) {
    sh_->log = &log;
    sh_->known = known;
    sh_->n_pressure = Model::pressure_channels(log);
    sh_->delta = o.huber_delta;
    sh_->sigma_y = std::max(noise_level(log.position_m, dt_), 1e-7);
    for (std::size_t c = 0; c < sh_->n_pressure; ++c) {
      sh_->sigma_p[c] = std::max(noise_level(Model::pressure_column(log, c), dt_), 100.0);
      res_.pressure_columns.emplace_back(Model::pressure_column_name(c));
    }
    // Segments of about segment_s; a short remainder joins the last one.
    const std::size_t L = std::max<std::size_t>(10, static_cast<std::size_t>(std::llround(o.segment_s / dt_)));
    segs_ = segments_of(0, n_, L);
    // Starting states from the smoothed log.
    xs_ = savitzky_golay(log.position_m, dt_, std::max(3, o.savgol_half_width));
    for (std::size_t c = 0; c < sh_->n_pressure; ++c)
      ps_.push_back(savitzky_golay(Model::pressure_column(log, c), dt_, std::max(3, o.savgol_half_width))[0]);
    states_.resize(segs_.size());
    res_.segments = segs_.size();
  }

  FitResult run(const std::vector<Groups>& starts, std::size_t& chosen) {
    chosen = best_start(starts);
    run_pass(1);
    res_.rk4_substeps = max_sub_;
    res_.final_cost = summary_.final_cost;
    for (const Segment& sg : segs_) res_.segment_begin.push_back(sg.begin);
    res_.termination = summary_.message;
    const double dof = static_cast<double>(summary_.num_residuals - summary_.num_effective_parameters);
    res_.variance_factor = dof > 0 ? 2.0 * summary_.final_cost / dof : 1.0;
    // Covariance of the group parameters (segment states marginalised), and the groups from it.
    Groups g;
    groups_from(*sh_, q_.data(), g.data());
    const GroupsAtEstimate at{Model::kInfo.data(), G, start_.data(), g.data(), sh_->scale.data(), &fixed_,
                              0.01 * known_.Ap_m2 * known_.Ps_Pa};
    const std::vector<double> C = group_covariance(*problem_, q_.data(), at);
    report_groups(res_, C, at, o_.max_relative_std_error);
    res_.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin_).count();
    return std::move(res_);
  }

 private:
  // Pass 0 from every candidate start (equation error, nominal, ...), with the same noise levels,
  // so that the final costs compare: a start in another basin of the output error (the equation
  // error's h2 and b_u from a quantised position can be off by a factor of 3) converges to a wrong
  // minimum with a confident covariance. The lowest cost goes on to pass 1: its start is adopted
  // again and its estimate and noise levels restored.
  std::size_t best_start(const std::vector<Groups>& starts) {
    const double sigma_y0 = sh_->sigma_y;
    const std::array<double, 2> sigma_p0 = sh_->sigma_p;
    double best = INFINITY;
    std::size_t chosen = 0;
    Groups best_q{};
    std::vector<std::array<double, NS>> best_states;
    double best_sy = sigma_y0, best_initial = 0.0;
    std::array<double, 2> best_sp = sigma_p0;
    for (std::size_t c = 0; c < starts.size(); ++c) {
      const auto before = starts.begin() + static_cast<std::ptrdiff_t>(c);
      if (std::find(starts.begin(), before, starts[c]) != before) continue;  // the same start as an earlier one
      adopt(starts[c]);
      initial_states();
      initial_q();
      sh_->sigma_y = sigma_y0;
      sh_->sigma_p = sigma_p0;
      run_pass(0);
      if (summary_.final_cost < best) {
        best = summary_.final_cost;
        chosen = c;
        best_q = q_;
        best_states = states_;
        best_sy = sh_->sigma_y;
        best_sp = sh_->sigma_p;
        best_initial = summary_.initial_cost;
      }
    }
    if (!std::isfinite(best)) throw IdentifyError("identify: the fit diverged (non-finite cost)");
    adopt(starts[chosen]);
    q_ = best_q;
    states_ = best_states;
    sh_->sigma_y = best_sy;
    sh_->sigma_p = best_sp;
    res_.initial_cost = best_initial;
    return chosen;
  }

  // A start: the groups' reference values, the given groups, the non-log groups' scales and the
  // RK4 sub-steps for its natural frequency. A log group whose start is 0 (the scenario's k = 0:
  // no spring) stays 0 whatever its parameter: it is given, not fitted (held constant, so that the
  // information is not singular).
  void adopt(const Groups& st) {
    start_ = st;
    sh_->start = st;
    fixed_.clear();
    for (std::size_t k = 0; k < G; ++k) {
      if (Model::kInfo[k].log_parameter && st[k] == 0.0) fixed_.push_back(static_cast<int>(k));
    }
    for (std::size_t k = 0; k < G; ++k) sh_->scale[k] = std::max(std::abs(st[k]), 0.01 * known_.Ap_m2 * known_.Ps_Pa);
    max_sub_ = rk4_substeps(log_, o_.max_step_omega / Model::natural_frequency_rad_s(known_, st), sh_->substeps);
  }

  // Every segment's starting state read off the smoothed log (P_L from the start's force balance
  // without the pressure column).
  void initial_states() {
    for (std::size_t j = 0; j < segs_.size(); ++j) {
      const std::size_t k = segs_[j].begin;
      double p[2] = {0.0, 0.0};
      for (std::size_t c = 0; c < sh_->n_pressure; ++c) p[c] = ps_[c][k];
      states_[j] = state_from_log<Model>(known_, start_, xs_[0][k], xs_[1][k], xs_[2][k],
                                         sh_->n_pressure > 0 ? p : nullptr);
    }
  }

  // The parameters at the start: 0 for the log groups, value / scale for the others.
  void initial_q() {
    for (std::size_t k = 0; k < G; ++k) q_[k] = Model::kInfo[k].log_parameter ? 0.0 : start_[k] / sh_->scale[k];
  }

  // One pass of the fit from (q, states); pass 0 ends by re-estimating the noise levels from its
  // output-error residuals, for pass 1.
  void run_pass(int pass) {
    build_problem();
    solve(pass);
    residuals_at_estimate(pass);
  }

  // The Ceres problem: one residual block per segment (with the next segment's start, for the
  // continuity), the given groups held, the groups and the pressure states bounded.
  void build_problem() {
    // Continuity weights: a tenth of the noise level of the position, its rate and each pressure.
    sh_->cont_sigma[0] = 0.1 * sh_->sigma_y;
    sh_->cont_sigma[1] = 0.1 * sh_->sigma_y / dt_;
    for (std::size_t i = 2; i < NS; ++i) sh_->cont_sigma[i] = 0.1 * (i - 2 < sh_->n_pressure ? sh_->sigma_p[i - 2] : 1e4);
    ceres::Problem::Options po;
    problem_ = std::make_unique<ceres::Problem>(po);
    problem_->AddParameterBlock(q_.data(), static_cast<int>(G));
    for (auto& st : states_) problem_->AddParameterBlock(st.data(), static_cast<int>(NS));
    for (std::size_t j = 0; j < segs_.size(); ++j) {
      const Segment& sg = segs_[j];
      const int nres = static_cast<int>((sg.end - sg.begin) * (1 + sh_->n_pressure) + (sg.has_next ? NS : 0));
      if (sg.has_next) {
        auto* cf = new SegmentCost<Model>(sh_.get(), sg, nres - static_cast<int>(NS));
        problem_->AddResidualBlock(cf, nullptr, q_.data(), states_[j].data(), states_[j + 1].data());
      } else {
        auto* cf = new ceres::AutoDiffCostFunction<LastSegmentCost<Model>, ceres::DYNAMIC, G, NS>(
            new LastSegmentCost<Model>{sh_.get(), sg}, nres);
        problem_->AddResidualBlock(cf, nullptr, q_.data(), states_[j].data());
      }
    }
    if (!fixed_.empty()) problem_->SetManifold(q_.data(), new ceres::SubsetManifold(static_cast<int>(G), fixed_));
    for (std::size_t k = 0; k < G; ++k) {
      const int ik = static_cast<int>(k);
      if (std::find(fixed_.begin(), fixed_.end(), ik) != fixed_.end()) continue;
      const double lim = Model::kInfo[k].log_parameter ? std::log(o_.bound_factor)
                                                       : known_.Ap_m2 * known_.Ps_Pa / sh_->scale[k];
      problem_->SetParameterLowerBound(q_.data(), ik, -lim);
      problem_->SetParameterUpperBound(q_.data(), ik, lim);
    }
    for (std::size_t i = 0; i < NS; ++i) {
      double lo = 0.0, hi = 0.0;
      if (!Model::state_bounds(known_, i, lo, hi)) continue;
      for (auto& st : states_) {
        problem_->SetParameterLowerBound(st.data(), static_cast<int>(i), lo / Model::kStateScale[i]);
        problem_->SetParameterUpperBound(st.data(), static_cast<int>(i), hi / Model::kStateScale[i]);
      }
    }
  }

  // Levenberg-Marquardt on the problem (EHS_IDENTIFY_TRACE: each pass' report and groups to stderr).
  void solve(int pass) {
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    if (!ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) &&
        !ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)) {
      so.linear_solver_type = ceres::DENSE_QR;
    }
    so.max_num_iterations = o_.max_iterations;
    so.function_tolerance = 1e-10;
    so.parameter_tolerance = 1e-10;
    so.gradient_tolerance = 1e-12;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    ceres::Solve(so, problem_.get(), &summary_);
    if (std::getenv("EHS_IDENTIFY_TRACE") != nullptr) {
      std::fprintf(stderr, "identify pass %d: %s\n", pass, summary_.BriefReport().c_str());
      Groups gg;
      groups_from(*sh_, q_.data(), gg.data());
      for (std::size_t k = 0; k < G; ++k)
        std::fprintf(stderr, "  %s = %.6g (start %.6g)\n", Model::kInfo[k].name.data(), gg[k], start_[k]);
    }
    res_.iterations += summary_.iterations.size();
    if (!std::isfinite(summary_.final_cost)) throw IdentifyError("identify: the fit diverged (non-finite cost)");
  }

  // The residuals at the estimate, in physical units (and the simulated outputs, for fit.csv);
  // after pass 0 they are the noise levels.
  void residuals_at_estimate(int pass) {
    Groups g;
    groups_from(*sh_, q_.data(), g.data());
    const std::size_t nc = sh_->n_pressure;
    std::vector<double> ey, ep_all;
    std::vector<std::vector<double>> ep(nc);
    res_.simulated_position_m.clear();
    res_.simulated_pressures_Pa.assign(nc, {});
    for (std::size_t j = 0; j < segs_.size(); ++j) {
      double xe[NS];
      simulate(*sh_, segs_[j], g.data(), states_[j].data(), xe, [&](std::size_t k, const double* x) {
        ey.push_back(x[0] - log_.position_m[k]);
        res_.simulated_position_m.push_back(x[0]);
        for (std::size_t c = 0; c < nc; ++c) {
          const double pc = Model::pressure_output(x, c);
          res_.simulated_pressures_Pa[c].push_back(pc);
          ep[c].push_back(pc - Model::pressure_column(log_, c)[k]);
          ep_all.push_back(ep[c].back());
        }
      });
    }
    res_.position = {ey.size(), rms_of(ey), max_abs_of(ey), sh_->sigma_y};
    if (nc > 0) res_.pressure = {ep_all.size(), rms_of(ep_all), max_abs_of(ep_all), sh_->sigma_p[0]};
    if (pass == 0) {
      sh_->sigma_y = std::max(res_.position.rms, 1e-8);
      for (std::size_t c = 0; c < nc; ++c) sh_->sigma_p[c] = std::max(rms_of(ep[c]), 1.0);
    }
  }

  std::chrono::steady_clock::time_point t_begin_;
  const AxisLog& log_;
  typename Model::Known known_;
  const FitOptions& o_;
  std::size_t n_;
  double dt_;
  std::unique_ptr<Shared<Model>> sh_;  ///< the segments' costs point at it
  std::size_t max_sub_ = 1;
  Groups start_{};
  std::vector<int> fixed_;
  std::vector<Segment> segs_;
  std::array<std::vector<double>, 3> xs_;  ///< smoothed position and its derivatives
  std::vector<std::vector<double>> ps_;    ///< smoothed pressure channels (if logged)
  std::vector<std::array<double, NS>> states_;
  Groups q_{};
  FitResult res_;
  ceres::Solver::Summary summary_;
  std::unique_ptr<ceres::Problem> problem_;
};

}  // namespace ehs::identify::detail
