// SPDX-License-Identifier: BSD-3-Clause
// The covariance and the report of the groups' fit (src/identify/fit_report.hpp).
#include "fit_report.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace ehs::identify::detail {

namespace {

bool is_fixed(const GroupsAtEstimate& g, std::size_t k) {
  return std::find(g.fixed->begin(), g.fixed->end(), static_cast<int>(k)) != g.fixed->end();
}

// The Fisher information of the groups with the segment states eliminated (Schur complement), from
// the Jacobian at the current point; used to name the group a log does not determine.
// Parameter blocks are ordered as added: the groups' q first.
Eigen::MatrixXd group_information(ceres::Problem& problem, std::size_t n_groups) {
  ceres::CRSMatrix J;
  ceres::Problem::EvaluateOptions eo;
  problem.Evaluate(eo, nullptr, nullptr, nullptr, &J);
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

// One group's estimate: its value, standard error (first order through the log for log groups;
// a load judged against the force scale of the axis) and 95 % interval.
GroupEstimate estimate_of(const FitResult& res, const GroupsAtEstimate& g, std::size_t k) {
  GroupEstimate e;
  const GroupInfo& gi = g.info[k];
  e.name = gi.name;
  e.unit = gi.unit;
  e.meaning = gi.meaning;
  e.start = g.start[k];
  e.value = g.value[k];
  e.param_std = std::sqrt(std::max(res.covariance[k][k], 0.0));
  e.fixed = is_fixed(g, k);
  if (gi.log_parameter) {
    e.std_error = e.value * e.param_std;
    e.ci95_lo = e.value * std::exp(-1.96 * e.param_std);
    e.ci95_hi = e.value * std::exp(1.96 * e.param_std);
    e.rel_std_error = e.param_std;
  } else {
    e.std_error = g.scale[k] * e.param_std;
    e.ci95_lo = e.value - 1.96 * e.std_error;
    e.ci95_hi = e.value + 1.96 * e.std_error;
    // A load is judged against the force scale of the axis, not its own value (which may be 0).
    e.rel_std_error = e.std_error / std::max(std::abs(e.value), g.load_floor_N);
  }
  return e;
}

}  // namespace

std::vector<double> group_covariance(ceres::Problem& problem, double* q, const GroupsAtEstimate& g) {
  std::vector<double> C(g.count * g.count, 0.0);
  ceres::Covariance::Options co;
  co.num_threads = 1;
  ceres::Covariance cov(co);
  const std::vector<std::pair<const double*, const double*>> blocks{{q, q}};
  if (cov.Compute(blocks, &problem) && cov.GetCovarianceBlock(q, q, C.data())) return C;
  // Singular information: name the group the weakest direction points at.
  // The Jacobian's columns are the tangent space: the free groups, in order.
  std::vector<std::size_t> free_groups;
  for (std::size_t k = 0; k < g.count; ++k) {
    if (!is_fixed(g, k)) free_groups.push_back(k);
  }
  const Eigen::MatrixXd I = group_information(problem, free_groups.size());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(I);
  const Eigen::VectorXd w = es.eigenvectors().col(0).cwiseAbs();
  Eigen::Index worst = 0;
  w.maxCoeff(&worst);
  const GroupInfo& gi = g.info[free_groups[static_cast<std::size_t>(worst)]];
  throw IdentifyError(
      fmt::format("identify: group {} ({}) is not identifiable from this log: the information matrix is "
                  "singular in its "
                  "direction; {}",
                  gi.name, gi.meaning, gi.needs));
}

void report_groups(FitResult& res, const std::vector<double>& C, const GroupsAtEstimate& g,
                   double max_relative_std_error) {
  const std::size_t G = g.count;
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
    GroupEstimate e = estimate_of(res, g, k);
    const GroupInfo& gi = g.info[k];
    if (!e.fixed && !(e.rel_std_error <= max_relative_std_error)) {
      poorly += fmt::format("{}{} ({}): relative standard error {:.3g} % > {:.3g} %; {}",
                            poorly.empty() ? "" : "; ", gi.name, gi.meaning, 100.0 * e.rel_std_error,
                            100.0 * max_relative_std_error, gi.needs);
    }
    res.groups.push_back(std::move(e));
  }
  if (!poorly.empty()) throw IdentifyError("identify: the log is too poorly excited to identify " + poorly);
}

}  // namespace ehs::identify::detail
