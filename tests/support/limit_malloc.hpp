// SPDX-License-Identifier: BSD-3-Clause
// Counting heap allocations in a test (Drake's LimitMalloc idea): the test binary replaces the
// global operator new (limit_malloc.cpp, once per binary), which counts while a CountAllocations
// is alive. Use it around the stepping loop whose promise is "no heap allocation":
//
//   ehs::test::CountAllocations counter;
//   for (...) controller.step(in, out);
//   counter.stop();
//   EXPECT_EQ(counter.count(), 0);
#pragma once

namespace ehs::test {

class CountAllocations {
 public:
  CountAllocations() noexcept;  ///< starts counting from 0 (one counter at a time)
  ~CountAllocations();          ///< stops counting
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;
  void stop() noexcept;  ///< stops counting now; count() keeps the value
  [[nodiscard]] long count() const noexcept;
};

}  // namespace ehs::test
