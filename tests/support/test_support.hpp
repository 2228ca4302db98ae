// SPDX-License-Identifier: BSD-3-Clause
// Shared test support.
// - Seeded randomized test cases that can be replayed: the seed and the number of cases come from
//   the environment (EHS_TEST_SEED, EHS_TEST_CASES) with fixed defaults, and every failure message
//   carries the line that replays it. Never seeded from std::random_device.
// - Central differences.
// - names_field_and_rule: a validate() message names the field ("section.key", optionally with
//   its unit suffix) and states the rule.
// - thrown_message<E>: the message of the E that a call throws (a failure if it throws none).
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <random>
#include <string>

namespace ehs::test {

struct SeededCases {
  std::uint64_t seed = 0;
  int count = 0;

  /// Defaults unless EHS_TEST_SEED / EHS_TEST_CASES are set.
  static SeededCases from_env(std::uint64_t default_seed, int default_count) {
    SeededCases s{default_seed, default_count};
    if (const char* v = std::getenv("EHS_TEST_SEED"); v && *v) s.seed = std::strtoull(v, nullptr, 10);
    if (const char* v = std::getenv("EHS_TEST_CASES"); v && *v) s.count = std::atoi(v);
    return s;
  }

  /// "replay: EHS_TEST_SEED=... EHS_TEST_CASES=... (case i)", for SCOPED_TRACE.
  [[nodiscard]] std::string replay(int i) const {
    return "replay: EHS_TEST_SEED=" + std::to_string(seed) + " EHS_TEST_CASES=" + std::to_string(count) +
           " (failing case " + std::to_string(i) + ")";
  }
};

/// Uniform doubles from one seeded engine.
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : eng_(seed) {}
  double operator()(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(eng_); }
  /// +1 or -1.
  double sign() { return std::bernoulli_distribution(0.5)(eng_) ? 1.0 : -1.0; }

 private:
  std::mt19937_64 eng_;
};

/// Five-point central difference of f at t with step h: error O(h^4).
template <class F>
double central_difference(F&& f, double t, double h) {
  return (f(t - 2.0 * h) - 8.0 * f(t - h) + 8.0 * f(t + h) - f(t + 2.0 * h)) / (12.0 * h);
}

/// msg is "<field>[_unit]: <rule>...": it starts with the field and contains ": <rule>".
inline testing::AssertionResult names_field_and_rule(const std::string& msg, const std::string& field,
                                                     const std::string& rule) {
  if (msg.rfind(field, 0) != 0) return testing::AssertionFailure() << "'" << msg << "' does not start with " << field;
  const auto colon = msg.find(": ");
  if (colon == std::string::npos || msg.substr(0, colon).find(' ') != std::string::npos) {
    return testing::AssertionFailure() << "'" << msg << "' has no '<field>: ' prefix";
  }
  if (msg.find(": " + rule) == std::string::npos) {
    return testing::AssertionFailure() << "'" << msg << "' does not state the rule '" << rule << "'";
  }
  return testing::AssertionSuccess();
}

/// The what() of the E that f() throws; a test failure (and "") if it throws none.
template <class E, class F>
std::string thrown_message(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception of the expected type";
  return {};
}

}  // namespace ehs::test
