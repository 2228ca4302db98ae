// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/results/trace_formatter.hpp"

#include <system_error>
#include <utility>

#include "ehs/results/output.hpp"

namespace ehs::results {

TraceCsvFormatter::TraceCsvFormatter(std::size_t columns) : text_(trace_csv_header(columns)), columns_(columns) {
  block_.reserve(kBlockRows);
  try {
    worker_ = std::thread([this] { work(); });
  } catch (const std::system_error&) {
    // No thread: the blocks wait in the queue and finish() formats them.
  }
}

TraceCsvFormatter::~TraceCsvFormatter() {
  if (worker_.joinable()) {
    {
      const std::lock_guard lock(mutex_);
      done_ = true;
    }
    ready_.notify_one();
    worker_.join();
  }
}

void TraceCsvFormatter::sample(const sim::TraceRow& row) {
  block_.push_back(row);
  if (block_.size() == kBlockRows) hand_over();
}

void TraceCsvFormatter::hand_over() {
  std::vector<sim::TraceRow> next;
  next.reserve(kBlockRows);
  {
    const std::lock_guard lock(mutex_);
    queue_.push_back(std::exchange(block_, std::move(next)));
  }
  ready_.notify_one();
}

void TraceCsvFormatter::format(const std::vector<sim::TraceRow>& rows) {
  const std::size_t at = text_.size();
  text_.resize(at + rows.size() * kTraceRowMaxChars);
  char* const begin = text_.data() + at;
  char* p = begin;
  for (const auto& r : rows) p = format_trace_row(p, r, columns_);
  text_.resize(at + static_cast<std::size_t>(p - begin));
}

void TraceCsvFormatter::work() {
  std::unique_lock lock(mutex_);
  for (;;) {
    ready_.wait(lock, [this] { return done_ || !queue_.empty(); });
    while (!queue_.empty()) {
      std::vector<sim::TraceRow> rows = std::move(queue_.front());
      queue_.pop_front();
      lock.unlock();
      format(rows);
      lock.lock();
    }
    if (done_) return;
  }
}

std::string TraceCsvFormatter::finish() {
  if (!block_.empty()) hand_over();
  if (worker_.joinable()) {
    {
      const std::lock_guard lock(mutex_);
      done_ = true;
    }
    ready_.notify_one();
    worker_.join();
  }
  // Without a worker (or if it never ran) the queue still holds blocks: formatted here, in order.
  for (const auto& rows : queue_) format(rows);
  queue_.clear();
  return std::move(text_);
}

}  // namespace ehs::results
