// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/studies/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "ehs/sim/run_budget.hpp"

namespace ehs::studies {

std::size_t parallel_for(std::size_t count, const ParallelOptions& o, const std::function<void(std::size_t)>& body) {
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr first_error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (std::size_t i = next++; i < count; i = next++) {
      if (failed.load(std::memory_order_relaxed)) break;
      if (o.stop_on_request && sim::stop_requested().load(std::memory_order_relaxed)) break;
      try {
        body(i);
        ++done;
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!first_error) first_error = std::current_exception();
        failed = true;
      }
    }
  };
  const unsigned threads = std::max(1u, o.threads);
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  std::thread reporter;
  std::atomic<bool> stop_reporting{false};
  if (o.progress) {
    reporter = std::thread([&] {
      while (!stop_reporting.load()) {
        o.progress(done.load(), count);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
      }
    });
  }
  worker();
  for (auto& t : pool) t.join();
  if (reporter.joinable()) {
    stop_reporting = true;
    reporter.join();
    o.progress(done.load(), count);
  }
  if (first_error) std::rethrow_exception(first_error);
  return done.load();
}

}  // namespace ehs::studies
