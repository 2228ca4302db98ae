// SPDX-License-Identifier: BSD-3-Clause
// scenario/log_csv.hpp: the fields of a log line and their numbers.
#ifdef EHS_HAVE_IO
#include <gtest/gtest.h>

#include <cmath>

#include "ehs/scenario/log_csv.hpp"

namespace ehs::scenario {
namespace {

TEST(LogCsv, FieldsAreSplitAtCommasAndTrimmed) {
  const auto f = split_log_line(" t ,\ty, 1.5e-3 ,\r");
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[0], "t");
  EXPECT_EQ(f[1], "y");
  EXPECT_EQ(f[2], "1.5e-3");
  EXPECT_EQ(f[3], "");
  EXPECT_EQ(split_log_line("").size(), 1u);
}

TEST(LogCsv, ANumberIsTheWholeField) {
  EXPECT_EQ(parse_log_number("+2.5"), 2.5);
  EXPECT_EQ(parse_log_number("-1e-3"), -1e-3);
  EXPECT_TRUE(std::isnan(*parse_log_number("nan")));
  EXPECT_TRUE(std::isinf(*parse_log_number("inf")));
  EXPECT_FALSE(parse_log_number(""));
  EXPECT_FALSE(parse_log_number("1.5m"));
  EXPECT_FALSE(parse_log_number("abc"));
}

}  // namespace
}  // namespace ehs::scenario
#endif
