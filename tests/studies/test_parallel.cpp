// SPDX-License-Identifier: BSD-3-Clause
// studies/parallel.hpp: every index once, results independent of the thread count, the first
// exception rethrown after the threads stop, progress reported at the end.
#ifdef EHS_HAVE_IO
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

#include "ehs/sim/run_budget.hpp"
#include "ehs/studies/parallel.hpp"

namespace ehs::studies {
namespace {

TEST(Parallel, EveryIndexOnceWhateverTheThreadCount) {
  for (unsigned threads : {0u, 1u, 2u, 7u}) {
    std::vector<int> hits(1000, 0);
    ParallelOptions o;
    o.threads = threads;
    EXPECT_EQ(parallel_for(hits.size(), o, [&](std::size_t i) { hits[i] += static_cast<int>(i % 7) + 1; }), 1000u);
    for (std::size_t i = 0; i < hits.size(); ++i) ASSERT_EQ(hits[i], static_cast<int>(i % 7) + 1) << threads;
  }
}

TEST(Parallel, TheFirstExceptionIsRethrownAndTheRestStop) {
  // One thread: nothing after the failing index runs (deterministic).
  std::atomic<int> ran{0};
  ParallelOptions o;
  auto body = [&](std::size_t i) {
    ++ran;
    if (i == 10) throw std::runtime_error("draw 10");
  };
  EXPECT_THROW(parallel_for(1000, o, body), std::runtime_error);
  EXPECT_EQ(ran.load(), 11);
  // Two threads: the exception still reaches the caller, after both threads stopped.
  o.threads = 2;
  EXPECT_THROW(parallel_for(1000, o, body), std::runtime_error);
}

TEST(Parallel, ProgressEndsAtTheCount) {
  std::size_t last_done = 0, last_total = 0;
  ParallelOptions o;
  o.threads = 2;
  o.progress = [&](std::size_t done, std::size_t total) {
    last_done = done;
    last_total = total;
  };
  parallel_for(50, o, [](std::size_t) {});
  EXPECT_EQ(last_done, 50u);
  EXPECT_EQ(last_total, 50u);
}

TEST(Parallel, AStopRequestEndsTheWorkWhenAsked) {
  sim::stop_requested() = true;
  ParallelOptions o;
  o.stop_on_request = true;
  EXPECT_EQ(parallel_for(10, o, [](std::size_t) {}), 0u);
  o.stop_on_request = false;
  EXPECT_EQ(parallel_for(10, o, [](std::size_t) {}), 10u);
  sim::stop_requested() = false;
}

}  // namespace
}  // namespace ehs::studies
#endif
