// SPDX-License-Identifier: BSD-3-Clause
// The signal handling of a publication: see publication_signals.hpp.
#include "publication_signals.hpp"

#include <fcntl.h>
#include <sys/syscall.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "ehs/results/publication.hpp"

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

void sleep_ms(long ms) noexcept {
  struct timespec t {0, ms * 1000000L};
  while (::nanosleep(&t, &t) != 0 && errno == EINTR) {
  }
}

// SIGTERM to the helper group; its leader (our child) waited for, SIGKILL to the group after 2 s;
// then the rest of the group (the leader's children, ours once orphaned) reaped and given 1 s to
// vanish, SIGKILL to what is left after 0.5 s. Bounded: at most about 3 s in all.
void stop_helper_group() noexcept {
  const pid_t g = g_sig.helper_group;
  if (g <= 0) return;
  ::kill(-g, SIGTERM);
  bool leader_gone = false;
  for (int i = 0; i < 400 && !leader_gone; ++i) {
    int status = 0;
    const pid_t r = ::waitpid(g, &status, WNOHANG);
    leader_gone = r == g || (r < 0 && errno != EINTR);
    if (!leader_gone) sleep_ms(5);
  }
  if (!leader_gone) {
    ::kill(-g, SIGKILL);
    int status = 0;
    while (::waitpid(g, &status, 0) < 0 && errno == EINTR) {
    }
  }
  // The leader's orphaned children are ours (spawn_helper makes this process a child subreaper):
  // reaped here, so that the group is gone as soon as they are, not when init gets to them.
  for (int i = 0; i < 200 && ::kill(-g, 0) == 0; ++i) {
    if (i == 100) ::kill(-g, SIGKILL);
    int status = 0;
    while (::waitpid(-g, &status, WNOHANG) > 0) {
    }
    if (::kill(-g, 0) == 0) sleep_ms(5);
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

void stop_helper_group_on_signal(pid_t pgid) noexcept { detail::g_sig.helper_group = pgid > 0 ? pgid : 0; }

}  // namespace ehs::results
