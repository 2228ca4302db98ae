// SPDX-License-Identifier: BSD-3-Clause
// Writing a results directory as a whole (results::Publication): every file into a staging directory,
// the figures plotted there, and only then the staging directory swapped in for DIR. A failure at
// any step leaves an existing DIR untouched and no staging directory behind. The one publication
// path of `ehs run`, `ehs compare` and `ehs reproduce`. Also the plotting process that `ehs
// reproduce` feeds while its simulations run (PlotStream, plot_stream.hpp).
#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "commands.hpp"
#include "ehs/results/publication.hpp"
#include "plot_stream.hpp"

extern char** environ;

namespace ehs::app {
namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string exit_text(int status) {
  if (WIFEXITED(status)) return fmt::format("exit status {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {}", WTERMSIG(status));
  return fmt::format("wait status {}", status);
}

// Starts argv[0] (searched on PATH) in a process group of its own, with `stdin_fd` (if >= 0) as
// its stdin and this process's stdout and stderr, signals unblocked and at their defaults. The
// publication's signal handler stops that group before it removes the staging directory
// (results::stop_helper_group_on_signal): a Ctrl-C or SIGTERM of ehs never leaves a plotting process
// drawing from files that are being removed. The group is not the terminal's foreground group, so
// the helper is started with SIGTTOU and SIGTTIN ignored (a terminal with `stty tostop` would
// otherwise stop it at its first progress line). Returns the pid (= the group id); throws.
pid_t spawn_helper(std::vector<std::string> args, int stdin_fd, const std::string& cmdline) {
  // Signals blocked until the group is registered: a signal in between would miss the helper.
  sigset_t stop_signals, old_mask;
  sigemptyset(&stop_signals);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&stop_signals, sig);
  ::sigprocmask(SIG_BLOCK, &stop_signals, &old_mask);
  // Orphans of the helper (its workers, when it is stopped) become our children, so that the
  // signal handler can reap them instead of waiting for init to (results::stop_helper_group_on_signal).
  ::prctl(PR_SET_CHILD_SUBREAPER, 1);
  struct sigaction ign {}, old_ttou {}, old_ttin {};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  ::sigaction(SIGTTOU, &ign, &old_ttou);  // inherited as ignored through exec
  ::sigaction(SIGTTIN, &ign, &old_ttin);
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attr;
  posix_spawn_file_actions_init(&actions);
  if (stdin_fd >= 0) posix_spawn_file_actions_adddup2(&actions, stdin_fd, 0);  // clears close-on-exec
  posix_spawnattr_init(&attr);
  sigset_t none, dfl;
  sigemptyset(&none);
  sigemptyset(&dfl);
  for (int sig : {SIGPIPE, SIGINT, SIGTERM, SIGHUP}) sigaddset(&dfl, sig);
  posix_spawnattr_setsigmask(&attr, &none);  // the publication blocks signals around its steps
  posix_spawnattr_setsigdefault(&attr, &dfl);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETPGROUP);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  pid_t pid = -1;
  const int rc = ::posix_spawnp(&pid, argv[0], &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (rc == 0) results::stop_helper_group_on_signal(pid);
  ::sigaction(SIGTTOU, &old_ttou, nullptr);
  ::sigaction(SIGTTIN, &old_ttin, nullptr);
  ::sigprocmask(SIG_SETMASK, &old_mask, nullptr);
  if (rc != 0) {
    throw std::runtime_error("cannot start the plotting process " + cmdline + ": " + std::strerror(rc) +
                             " (--python names the interpreter)");
  }
  return pid;
}

// Waits for a helper started by spawn_helper; returns its wait status (-1 if it cannot be had).
int wait_helper(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      status = -1;
      break;
    }
  }
  results::stop_helper_group_on_signal(0);
  ::prctl(PR_SET_CHILD_SUBREAPER, 0);  // set by spawn_helper for this helper's lifetime
  return status;
}

}  // namespace

PlotStream::PlotStream(const PlotOptions& plots, const std::string& dir) {
  const std::string script = data_dir("scripts") + "/" + (plots.scripts.empty() ? "plot_results.py" : plots.scripts[0]);
  cmdline_ = shell_quote(plots.python) + " " + shell_quote(script) + " --stream " + shell_quote(dir);
  int p[2];
  if (::pipe2(p, O_CLOEXEC) != 0) throw std::runtime_error(std::string("cannot make a pipe: ") + std::strerror(errno));
  try {
    pid_ = spawn_helper({plots.python, script, "--stream", dir}, p[0], cmdline_);
  } catch (...) {
    ::close(p[0]);
    ::close(p[1]);
    throw;
  }
  ::close(p[0]);
  fd_ = p[1];
  // A plotting process that died makes writes fail with EPIPE (reported by finish()), not kill us.
  struct sigaction ign {};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  ::sigaction(SIGPIPE, &ign, &old_pipe_);
}

PlotStream::~PlotStream() {
  if (pid_ > 0) wait_child();  // closes the pipe first: end of input without `end` = stop
  if (fd_ >= 0) ::close(fd_);
  ::sigaction(SIGPIPE, &old_pipe_, nullptr);
}

void PlotStream::send(const std::string& line) {
  if (fd_ < 0) return;
  const std::string text = line + "\n";
  std::size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + off, text.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {  // the process is gone (EPIPE): stop here rather than run on for nothing
      const int status = wait_child();
      throw std::runtime_error("the plotting process ended early (" + exit_text(status) + "): " + cmdline_);
    }
    off += static_cast<std::size_t>(n);
  }
}

void PlotStream::expect(const std::string& rel, const std::string& controller) { send("expect " + rel + " " + controller); }

void PlotStream::ready(const std::string& rel) { send("ready " + rel); }

int PlotStream::wait_child() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  const int status = wait_helper(pid_);
  pid_ = -1;
  return status;
}

void PlotStream::finish() {
  send("end");
  const int status = wait_child();
  if (status != 0) throw std::runtime_error("plotting failed (" + exit_text(status) + "): " + cmdline_);
}

void publish_results(const std::string& out, const std::vector<results::OutputFile>& files, const PlotOptions& plots) {
  results::Publication pub(out);  // checks --out, stages beside it (see ehs/results/publication.hpp)
  pub.write(files);
  if (plots.enabled) {
    for (const auto& script : plots.scripts) {
      const std::string path = data_dir("scripts") + "/" + script;
      const std::string cmdline =
          shell_quote(plots.python) + " " + shell_quote(path) + " " + shell_quote(pub.staging_dir());
      const int status = wait_helper(spawn_helper({plots.python, path, pub.staging_dir()}, -1, cmdline));
      if (status != 0) throw std::runtime_error("plotting failed (" + exit_text(status) + "): " + cmdline);
    }
    results::test_hook("plotted");
  }
  pub.commit();  // the staging directory swapped in as a whole, under the lock beside --out
}

void add_plot_options(CLI::App& cmd, PlotOptions& plots) {
  cmd.add_option("--python", plots.python, "Python interpreter with matplotlib")->capture_default_str();
  cmd.add_flag("--no-plots", [&plots](std::int64_t) { plots.enabled = false; }, "skip the figures");
  // The plotting processes inherit the environment: ehs.plot reads EHS_PLOT_TITLES (docs/figures.md).
  cmd.add_flag("--titles", [](std::int64_t) { ::setenv("EHS_PLOT_TITLES", "1", 1); },
               "titles inside the figures (default: none; the captions go to captions.md beside them)");
}

}  // namespace ehs::app
