// SPDX-License-Identifier: BSD-3-Clause
// The signal handling of a publication and the helper process it runs (the plotting process):
// see publication_signals.hpp.
#include "publication_signals.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "ehs/results/publication.hpp"

extern char** environ;

namespace ehs::results {
namespace detail {

SignalState g_sig;

namespace {

// Removes the tree at `path` (relative to directory fd `at`), depth-limited. True if it is gone.
bool remove_tree_at(int at, const char* path, int depth) noexcept {
  if (::unlinkat(at, path, 0) == 0 || errno == ENOENT) return true;
  if (depth > 32) return false;
  const int fd = ::openat(at, path, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return false;
  struct Dirent64 {
    unsigned long long d_ino;
    long long d_off;
    unsigned short d_reclen;
    unsigned char d_type;
    char d_name[1];
  };
  alignas(8) char buf[4096];
  // Passes over the directory until it reads empty or a pass removes nothing.
  for (;;) {
    bool seen = false, removed = false;
    ::lseek(fd, 0, SEEK_SET);
    for (;;) {
      const long n = ::syscall(SYS_getdents64, fd, buf, sizeof buf);
      if (n <= 0) break;
      for (long off = 0; off < n;) {
        const auto* d = reinterpret_cast<const Dirent64*>(buf + off);
        off += d->d_reclen;
        const char* nm = d->d_name;
        if (nm[0] == '.' && (nm[1] == 0 || (nm[1] == '.' && nm[2] == 0))) continue;
        seen = true;
        if (remove_tree_at(fd, nm, depth + 1)) removed = true;
      }
    }
    if (!seen || !removed) break;
  }
  ::close(fd);
  return ::unlinkat(at, path, AT_REMOVEDIR) == 0;
}

// SIGKILL to the helper's process group, then every process of it reaped: the leader (our
// child) and its orphaned workers (ours too: run_helper makes this process a child subreaper
// while a helper runs). Once it returns nothing of the group reads or writes the staging directory.
void stop_helper_group() noexcept {
  const pid_t g = g_sig.helper_group;
  if (g <= 0) return;
  ::kill(-g, SIGKILL);
  while (::waitpid(-g, nullptr, 0) > 0 || errno == EINTR) {
  }
  g_sig.helper_group = 0;
}

void on_signal(int sig) {
  const int saved = errno;
  stop_helper_group();
  switch (g_sig.phase) {
    case kStaged: remove_tree_at(AT_FDCWD, g_sig.staging, 0); break;
    case kAside:
      ::rename(g_sig.old, g_sig.dir);  // the old result back in place
      remove_tree_at(AT_FDCWD, g_sig.staging, 0);
      break;
    case kSwapped:  // the new result is in place; remove what was DIR
      remove_tree_at(AT_FDCWD, g_sig.staging, 0);
      remove_tree_at(AT_FDCWD, g_sig.old, 0);
      break;
    default: break;
  }
  g_sig.phase = kIdle;
  errno = saved;
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  ::raise(sig);
}

}  // namespace

void copy_path(char (&dst)[PATH_MAX], const std::string& src) {
  if (src.size() >= PATH_MAX) throw std::runtime_error("path too long: " + src);
  std::memcpy(dst, src.c_str(), src.size() + 1);
}

void install_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, &g_sig.previous_int);
  ::sigaction(SIGTERM, &sa, &g_sig.previous_term);
  ::sigaction(SIGHUP, &sa, &g_sig.previous_hup);
}

void restore_handlers() {
  ::sigaction(SIGINT, &g_sig.previous_int, nullptr);
  ::sigaction(SIGTERM, &g_sig.previous_term, nullptr);
  ::sigaction(SIGHUP, &g_sig.previous_hup, nullptr);
}

}  // namespace detail

namespace {

// Starts the helper: a process group of its own (not the terminal's foreground group, so a Ctrl-C
// reaches ehs alone, whose handler stops the group), stdout and stderr inherited, signals unblocked
// and at their defaults, SIGTTOU and SIGTTIN ignored (a terminal with `stty tostop` would
// otherwise stop it at its first progress line; posix_spawn cannot set SIG_IGN, so they are
// ignored here around the spawn and inherited). The group is registered for the handler before
// a signal can be taken. Returns the pid (= the group id); throws std::system_error.
pid_t spawn_helper(std::vector<std::string> args) {
  const detail::SignalsBlocked blocked;
  ::prctl(PR_SET_CHILD_SUBREAPER, 1);  // the leader's orphans become ours (stop_helper_group)
  struct sigaction ign {}, old_ttou {}, old_ttin {};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  ::sigaction(SIGTTOU, &ign, &old_ttou);
  ::sigaction(SIGTTIN, &ign, &old_ttin);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, dfl;
  sigemptyset(&none);
  sigemptyset(&dfl);
  for (int sig : {SIGPIPE, SIGINT, SIGTERM, SIGHUP}) sigaddset(&dfl, sig);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &dfl);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETPGROUP);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  pid_t pid = -1;
  const int rc = ::posix_spawnp(&pid, argv[0], nullptr, &attr, argv.data(), environ);
  posix_spawnattr_destroy(&attr);
  ::sigaction(SIGTTOU, &old_ttou, nullptr);
  ::sigaction(SIGTTIN, &old_ttin, nullptr);
  if (rc != 0) {
    ::prctl(PR_SET_CHILD_SUBREAPER, 0);
    throw std::system_error(rc, std::generic_category(), "cannot start " + args[0]);
  }
  detail::g_sig.helper_group = pid;
  return pid;
}

}  // namespace

int Publication::run_helper(std::vector<std::string> argv) {
  const pid_t pid = spawn_helper(std::move(argv));
  siginfo_t info{};
  // The leader's exit, without reaping it: its zombie keeps the group id from being reused
  // until the rest of the group is killed below.
  while (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOWAIT) != 0 && errno == EINTR) {
  }
  const detail::SignalsBlocked blocked;
  ::kill(-pid, SIGKILL);  // workers the leader left behind (it exits only after its pool did)
  int status = -1;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  while (::waitpid(-pid, nullptr, 0) > 0 || errno == EINTR) {
  }
  detail::g_sig.helper_group = 0;
  ::prctl(PR_SET_CHILD_SUBREAPER, 0);
  return status;
}

}  // namespace ehs::results
