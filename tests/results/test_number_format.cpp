// SPDX-License-Identifier: BSD-3-Clause
// format_g10 (number_format.hpp) is std::to_chars(general, 10), i.e. printf's "%.10g", byte for
// byte: on random bit patterns, on every decade, on values near rounding ties and carries, and on
// the kind of values a trace holds (multiples of the output interval, small states).
#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cstdint>
#include <limits>
#include <random>
#include <string>

#include "ehs/results/number_format.hpp"

namespace {

std::string reference(double v) {
  char b[64];
  return std::string(b, std::to_chars(b, b + sizeof b, v, std::chars_format::general, 10).ptr);
}
std::string fast(double v) {
  char b[64];
  return std::string(b, ehs::results::format_g10(b, v));
}

TEST(NumberFormat, SameAsToCharsGeneral10) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> mant(1.0, 10.0);
  std::uniform_int_distribution<int> ex(-330, 330);
  long checked = 0;
  auto check = [&](double v) {
    ASSERT_EQ(fast(v), reference(v)) << "bits " << std::bit_cast<std::uint64_t>(v);
    ++checked;
  };
  for (int i = 0; i < 300000; ++i) check(std::bit_cast<double>(rng()));               // any double
  for (int i = 0; i < 300000; ++i) check((i % 2 ? -1 : 1) * mant(rng) * std::pow(10.0, ex(rng)));
  std::uniform_int_distribution<int> fast_ex(-15, 31);  // the fast path's range and its edges
  for (int i = 0; i < 600000; ++i) check((i % 2 ? -1 : 1) * mant(rng) * std::pow(10.0, fast_ex(rng)));
  std::normal_distribution<double> state(0.0, 0.02);
  for (int i = 0; i < 100000; ++i) check(state(rng));                                 // trace-like values
  for (int k = 0; k <= 40000; ++k) check(k * 1e-4);                                   // a time column
  for (int k = -330; k <= 330; ++k) {
    const double p = std::pow(10.0, k);
    for (double v : {p, std::nextafter(p, 0.0), std::nextafter(p, 1e308), 9.9999999995 * p, 9.99999999949 * p,
                     9.99999999951 * p, 1.0000000005 * p, 1.23456789015 * p, 5e-5 * p}) {
      check(v);
      check(-v);
    }
  }
  for (double v : {0.0, -0.0, std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::denorm_min(),
                   std::numeric_limits<double>::max(), std::numeric_limits<double>::min(), 0.1, 0.5, 1e-4, 9.99999e-5,
                   123456789.0, 1234567890.0, 12345678901.0, 0.02, -0.00011019504925699781}) {
    check(v);
  }
  EXPECT_GT(checked, 1300000);
}

}  // namespace
