// SPDX-License-Identifier: BSD-3-Clause
// The one thread pool of the studies (Monte Carlo, sweep): index i of [0, count) goes to the next
// free thread, and each body writes only its own slot i, so a result never depends on the thread
// count. The calling thread is one of the workers.
#pragma once

#include <cstddef>
#include <functional>

namespace ehs::studies {

struct ParallelOptions {
  unsigned threads = 1;  ///< workers, the calling thread among them (0 = 1)
  /// Stop taking new indices once sim::stop_requested() is set (an interrupted host call, e.g.
  /// Ctrl-C in Python); the indices not taken are not run.
  bool stop_on_request = false;
  /// If set: called with (done, count) about every 200 ms while the work runs, and once at the end,
  /// from a reporting thread (then from the calling thread).
  std::function<void(std::size_t, std::size_t)> progress;
};

/// Runs body(i) for every i in [0, count) on o.threads threads. If a body throws, the other
/// threads take no new index, and the first exception is rethrown once every thread has stopped.
/// Returns how many bodies ran to the end.
std::size_t parallel_for(std::size_t count, const ParallelOptions& o, const std::function<void(std::size_t)>& body);

}  // namespace ehs::studies
