// SPDX-License-Identifier: BSD-3-Clause
// The plotting process of `ehs reproduce`, started before the simulations: it imports matplotlib
// and forks its workers while they run, and draws each scenario's figures as soon as its files
// are written into the staging directory. Protocol (lines on the process's stdin) and figure
// rules: python/ehs/plot/_tree.py (`python3 -m ehs.plot --stream DIR`); docs/figures.md.
#pragma once

#include <sys/types.h>

#include <csignal>
#include <string>

#include "commands.hpp"

namespace ehs::app {

class PlotStream {
 public:
  /// Starts `plots.python data_dir(scripts)/plots.scripts[0] --stream dir`, its stdin a pipe from
  /// this process, its stdout and stderr this process's. Throws std::runtime_error.
  PlotStream(const PlotOptions& plots, const std::string& dir);
  /// If finish() was not called (a run failed, an exception): closes the pipe without `end`, so
  /// that the process stops without drawing more, and waits for it (it writes into `dir`, which
  /// the caller removes next).
  ~PlotStream();
  PlotStream(const PlotStream&) = delete;
  PlotStream& operator=(const PlotStream&) = delete;

  /// A run directory `rel` (relative to dir) that will come, and its controller.type; or a
  /// comparison directory, with controller "comparison". Counts its figures in advance.
  void expect(const std::string& rel, const std::string& controller);
  /// `rel` and everything below it are written: its figures can be drawn.
  void ready(const std::string& rel);
  /// Nothing more comes: waits for the last figures. Throws std::runtime_error (naming the
  /// command and its exit status) if the process failed or any figure did.
  void finish();

 private:
  void send(const std::string& line);
  int wait_child();

  std::string cmdline_;
  int fd_ = -1;
  pid_t pid_ = -1;
  struct sigaction old_pipe_ {};
};

}  // namespace ehs::app
