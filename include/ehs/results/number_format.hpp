// SPDX-License-Identifier: BSD-3-Clause
// printf's "%.10g" of a double, byte for byte (std::to_chars with chars_format::general and
// precision 10, C++20 [charconv.to.chars]), for trace.csv: a fast path for finite values whose
// correctly rounded 10 digits are certain from one exactly-scaled multiplication (4x faster),
// else std::to_chars itself. The fast path is checked against std::to_chars in tests/results/test_number_format.cpp.
#pragma once

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace ehs::results {

namespace detail {
inline constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
inline constexpr char kDigitPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";
}  // namespace detail

/// Writes "%.10g" of v at p; returns the end. p must have 32 writable bytes (the text is at most
/// 17 characters; the fast path writes fixed-size blocks past it).
inline char* format_g10(char* p, double v) noexcept {
  using detail::kPow10;
  const double a = std::fabs(v);
  // Fast path: 1e-13 <= |v| < 1e30, where a * 10^s or a / 10^-s with |s| <= 22 is one rounding.
  if (a >= 1e-13 && a < 1e30) {
    // The decimal exponent: floor(e2 log10(2)) from the binary one, plus one where a >= 10^(e+1).
    const int e2 = static_cast<int>((std::bit_cast<std::uint64_t>(a) >> 52) & 0x7ff) - 1023;
    int e = (e2 * 78913) >> 18;
    const int s0 = 8 - e;  // 10^(9-(e+1)), the scale if the exponent is e + 1
    double scaled = s0 >= 0 ? a * kPow10[s0] : a / kPow10[-s0];
    if (scaled >= 1e9) {
      ++e;
    } else {
      // a * 10^(9-e) with one rounding: a product for e <= 9, a quotient above (e <= 29 here).
      scaled = 9 - e >= 0 ? a * kPow10[9 - e] : a / kPow10[e - 9];
    }
    // The product carries one rounding: relative 2^-53, i.e. < 1.2e-6 absolute below 1e10. Away
    // from a rounding tie by more than that, the rounded integer is the exact value's (near an
    // integer either side rounds to it; across 1e9 or 1e10 the carry below gives the same text).
    const auto whole = static_cast<std::uint64_t>(scaled);
    const double frac = scaled - static_cast<double>(whole);
    if (9 - e <= 22 && scaled >= 1e9 && scaled < 1e10 && std::fabs(frac - 0.5) > 1e-5) {
      std::uint64_t n = whole + (frac > 0.5 ? 1 : 0);
      if (n == 10000000000ULL) {  // 9999999999.7 -> 1.000000000e(e+1)
        n = 1000000000ULL;
        ++e;
      }
      char d[24];  // the ten significant digits, then room for the fixed-size copies below
      for (int i = 8; i >= 0; i -= 2) {
        std::memcpy(d + i, detail::kDigitPairs + 2 * (n % 100), 2);
        n /= 100;
      }
      std::memset(d + 10, '0', 14);
      int nd = 10;  // %g drops trailing zeros
      while (nd > 1 && d[nd - 1] == '0') --nd;
      *p = '-';
      p += v < 0 ? 1 : 0;
      if (e >= 0 && e < 10) {  // fixed notation, d.dd or dddd.d
        const int int_digits = e + 1;
        std::memcpy(p, d, 10);
        p += int_digits;
        *p = '.';
        std::memcpy(p + 1, d + int_digits, 10);
        p += nd > int_digits ? nd - int_digits + 1 : 0;
      } else if (e < 0 && e >= -4) {  // 0.000ddd
        std::memcpy(p, "0.0000", 6);
        p += 1 - e;
        std::memcpy(p, d, 10);
        p += nd;
      } else {  // d.ddde+XX
        *p = d[0];
        p[1] = '.';
        std::memcpy(p + 2, d + 1, 10);
        p += nd > 1 ? nd + 1 : 1;
        *p++ = 'e';
        *p++ = e < 0 ? '-' : '+';
        const int x = e < 0 ? -e : e;  // < 100 here
        std::memcpy(p, detail::kDigitPairs + 2 * x, 2);
        p += 2;
      }
      return p;
    }
  }
  return std::to_chars(p, p + 32, v, std::chars_format::general, 10).ptr;
}

}  // namespace ehs::results
