// SPDX-License-Identifier: BSD-3-Clause
// Publication of --out DIR, one path for `ehs run`, `ehs compare` and `ehs reproduce`:
//   1. check DIR by rule (check_output_dir): a new path, or an existing directory that is empty
//      or holds an ehs result; never a file, a path below a file, an empty name, a dangling link;
//   2. remove stale staging siblings beside DIR left by killed runs (their pid is dead), under
//      the lock of step 4;
//   3. write every file into a fresh staging directory beside DIR, .DIR.staging-<pid>-<n>;
//   4. take an exclusive lock (flock) on the sibling .DIR.lock: a concurrent publication into the
//      same DIR waits for this one to finish;
//   5. swap the staging directory in: renameat2(RENAME_EXCHANGE) where the file system has it (DIR
//      is never absent), else DIR renamed aside to .DIR.old-<pid> and staging renamed to DIR;
//   6. remove what was DIR, release the lock.
// A failure at any step, SIGINT, SIGTERM or SIGHUP (a handler stops the plotting process, then
// removes the staging directory) leaves DIR as it was: the complete old result or, after step 5, the
// complete new one. SIGKILL leaves a staging directory that step 2 of the next publication beside
// DIR removes. Nothing outside DIR is written or removed except these siblings (and missing
// parents of DIR, created).
#pragma once

#include <string>
#include <vector>

#include "ehs/results/output.hpp"

namespace ehs::results {

/// Checks `dir` as a --out value by the rules above (step 1); throws scenario::ScenarioError (exit 2)
/// naming --out, the path and the rule. Called before a run (fail early) and again at publication.
void check_output_dir(const std::string& dir);

/// A publication of the results directory `dir` in progress (steps 1-3 in the constructor,
/// 4-6 in commit()). The destructor, if commit() did not complete, removes the staging directory.
/// One publication per process at a time (the signal handler knows one staging directory).
class Publication {
 public:
  explicit Publication(const std::string& dir);
  ~Publication();
  Publication(const Publication&) = delete;
  Publication& operator=(const Publication&) = delete;

  /// The staging directory (absolute): write files there, run plotting scripts on it.
  [[nodiscard]] const std::string& staging_dir() const noexcept { return staging_; }
  /// Writes `files` into the staging directory. Throws std::runtime_error naming the path.
  void write(const std::vector<OutputFile>& files);
  /// Steps 4-6. Throws std::runtime_error on failure (DIR then holds the old result).
  void commit();
  /// Runs the helper `argv` (argv[0] searched on PATH; the plotting process, which writes into the
  /// staging directory) in a process group of its own, with this process's stdout and stderr,
  /// and waits for it. Returns its wait status once every process of its group is gone: the
  /// workers it left behind are killed (SIGKILL) and reaped before this returns, and a SIGINT,
  /// SIGTERM or SIGHUP meanwhile kills and reaps the group before the handler removes the staging
  /// directory. So nothing of it reads or writes there when the staging directory goes. Throws
  /// std::system_error if it cannot be started.
  int run_helper(std::vector<std::string> argv);

 private:
  std::string dir_, parent_, name_, staging_;
  bool committed_ = false;
};

/// Publication of `files` as the whole directory `dir` (no plotting step).
void publish_directory(const std::string& dir, const std::vector<OutputFile>& files);

/// Checks `path` as the value of the file option `option` (--json, --out of `ehs export`) before
/// any work: a non-empty name whose directory exists and which is a new path or an existing regular
/// file (or a link to one). A device, FIFO, socket or directory is refused by name (it would be
/// replaced by the rename of write_file_atomic, never written through). Throws scenario::ScenarioError (exit 2).
void check_output_file(const std::string& path, const std::string& option);

/// One file written whole or not at all: `content` into a temporary sibling ".NAME.tmp-<pid>" of
/// `path`, flushed, then renamed over `path` (an existing file is replaced only by a complete one).
/// Throws std::runtime_error naming the path (the temporary is removed). Used for --json reports.
/// A target that is not a regular file is refused first (check_output_file, option "output").
void write_file_atomic(const std::string& path, const std::string& content);

/// Test hook: if the environment variable EHS_TEST_FAIL_AT equals `step`, throws
/// std::runtime_error; if EHS_TEST_KILL_AT equals `step`, raises EHS_TEST_SIGNAL (a signal
/// number, default SIGKILL) on this process. Steps, in order: staged (staging directory made),
/// written (files written), plotted (figures made, publish_results only), locked, aside (only
/// with EHS_TEST_NO_EXCHANGE=1, which takes the two-rename path: DIR moved aside, staging not yet
/// renamed in), swapped (new DIR in place, old not yet removed), done. Unset variables: no effect.
void test_hook(const char* step);

}  // namespace ehs::results
