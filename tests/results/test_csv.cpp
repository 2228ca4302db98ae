// SPDX-License-Identifier: BSD-3-Clause
// results/csv.hpp: RFC 4180 fields, quoted exactly when needed.
#ifdef EHS_HAVE_IO
#include <gtest/gtest.h>

#include "ehs/results/csv.hpp"

namespace ehs::results {
namespace {

TEST(Csv, FieldsAreQuotedExactlyWhenRfc4180NeedsIt) {
  EXPECT_EQ(csv_field("plain"), "plain");
  EXPECT_EQ(csv_field(""), "");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(csv_field("cr\r"), "\"cr\r\"");
}

TEST(Csv, RowsJoinCellsWithCommas) {
  CsvWriter w;
  w.cell("x").cell("1.5").cell("a \"q\", b").end_row();
  w.cell("").cell("").end_row();
  EXPECT_EQ(w.take(), "x,1.5,\"a \"\"q\"\", b\"\n,\n");
}

}  // namespace
}  // namespace ehs::results
#endif
