// SPDX-License-Identifier: BSD-3-Clause
// The signal handling of a publication (src/results/publication.cpp): SIGINT / SIGTERM / SIGHUP during
// a publication kill and reap the helper process group that writes into its staging directory
// (the plotting process, Publication::run_helper), remove the staging directory (and put a
// moved-aside DIR back), then the signal takes its default action. Everything the handler uses is
// async-signal-safe: fixed buffers, open/getdents64/unlinkat/rename, kill/waitpid.
// Private to src/results.
#pragma once

#include <climits>
#include <csignal>
#include <string>

namespace ehs::results::detail {

enum Phase : int { kIdle = 0, kStaged = 1, kAside = 2, kSwapped = 3 };

/// What the handler acts on. The paths and the phase are changed with the signals blocked
/// (SignalsBlocked), so the handler never sees a half-written path.
struct SignalState {
  volatile sig_atomic_t phase = kIdle;
  char staging[PATH_MAX] = {};
  char old[PATH_MAX] = {};  // DIR moved aside (fallback swap)
  char dir[PATH_MAX] = {};
  volatile sig_atomic_t helper_group = 0;  // process group id of the plotting process; 0: none
  struct sigaction previous_int {}, previous_term {}, previous_hup {};
};
extern SignalState g_sig;

/// Copies `src` into a handler buffer; throws std::runtime_error if it does not fit.
void copy_path(char (&dst)[PATH_MAX], const std::string& src);
/// The handler for SIGINT, SIGTERM and SIGHUP (the previous ones kept in g_sig), and back.
void install_handlers();
void restore_handlers();

/// SIGINT, SIGTERM and SIGHUP blocked for the object's lifetime.
class SignalsBlocked {
 public:
  SignalsBlocked() {
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGINT);
    sigaddset(&s, SIGTERM);
    sigaddset(&s, SIGHUP);
    ::sigprocmask(SIG_BLOCK, &s, &old_);
  }
  ~SignalsBlocked() { ::sigprocmask(SIG_SETMASK, &old_, nullptr); }
  SignalsBlocked(const SignalsBlocked&) = delete;
  SignalsBlocked& operator=(const SignalsBlocked&) = delete;

 private:
  sigset_t old_;
};

}  // namespace ehs::results::detail
