// SPDX-License-Identifier: BSD-3-Clause
// Publication of a results directory as a whole (see ehs/results/publication.hpp): staging, lock, swap,
// stale siblings, test hooks. Its signal handling: publication_signals.hpp.
#include "ehs/results/publication.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "ehs/scenario/scenario.hpp"
#include "out_dir.hpp"
#include "publication_signals.hpp"

namespace ehs::results {
namespace fs = std::filesystem;
using detail::OutPath;
using detail::g_sig;
using detail::kAside;
using detail::kIdle;
using detail::kStaged;
using detail::kSwapped;
using detail::SignalsBlocked;
using detail::copy_path;
using detail::install_handlers;
using detail::restore_handlers;

// ---------------------------------------------------------------------------------------------
// Test hook

void test_hook(const char* step) {
  if (const char* f = std::getenv("EHS_TEST_FAIL_AT"); f != nullptr && std::strcmp(f, step) == 0) {
    throw std::runtime_error(std::string("injected failure at publication step '") + step + "' (EHS_TEST_FAIL_AT)");
  }
  if (const char* k = std::getenv("EHS_TEST_KILL_AT"); k != nullptr && std::strcmp(k, step) == 0) {
    int sig = SIGKILL;
    if (const char* s = std::getenv("EHS_TEST_SIGNAL"); s != nullptr) sig = std::atoi(s);
    std::raise(sig);
  }
}

namespace {

class Lock {
 public:
  explicit Lock(const OutPath& p) {
    const fs::path lock = p.parent / ("." + p.name + ".lock");
    fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error("cannot open the lock file " + lock.string() + ": " + std::strerror(errno));
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno != EINTR) {
        const int e = errno;
        ::close(fd_);
        throw std::runtime_error("cannot lock " + lock.string() + ": " + std::strerror(e));
      }
    }
  }
  ~Lock() { ::close(fd_); }  // closing releases the flock
  Lock(const Lock&) = delete;
  Lock& operator=(const Lock&) = delete;

 private:
  int fd_ = -1;
};

// Under the lock of DIR: staging directories of dead processes beside DIR, whatever results
// directory they were for, and moved-aside copies of DIR of dead processes (put back if DIR is
// missing: a process killed between its two renames; else removed). A moved-aside copy of
// another directory is left to that directory's next publication (under its own lock).
void clean_stale(const OutPath& p) {
  std::error_code ec;
  std::vector<std::pair<fs::path, bool>> stale;  // path, is a moved-aside DIR
  for (const auto& e : fs::directory_iterator(p.parent, ec)) {
    const detail::Sibling s = detail::parse_sibling(e.path().filename().string());
    if (s.pid <= 0 || detail::pid_alive(s.pid)) continue;
    if (s.old && s.name != p.name) {
      // Another directory's moved-aside copy: garbage if that directory exists, else left to its
      // next publication (which restores it under that directory's lock).
      std::error_code e1;
      if (fs::exists(fs::symlink_status(p.parent / s.name, e1))) stale.emplace_back(e.path(), false);
      continue;
    }
    stale.emplace_back(e.path(), s.old);
  }
  for (const auto& [path, is_old] : stale) {
    std::error_code e2;
    if (is_old && !fs::exists(fs::symlink_status(p.dir, e2))) {
      fs::rename(path, p.dir, e2);
      if (!e2) continue;
    }
    fs::remove_all(path, e2);
  }
}

// renameat2(RENAME_EXCHANGE): both paths must exist; swaps them in one step.
bool swap_paths(const fs::path& a, const fs::path& b) {
#ifdef SYS_renameat2
  constexpr unsigned kExchange = 1u << 1;  // RENAME_EXCHANGE
  if (::syscall(SYS_renameat2, AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), kExchange) == 0) return true;
  if (errno == EINVAL || errno == ENOSYS || errno == ENOTSUP) return false;
  throw std::runtime_error("cannot swap " + a.string() + " and " + b.string() + ": " + std::strerror(errno));
#else
  (void)a;
  (void)b;
  return false;
#endif
}

class FdSink final : public ByteSink {
 public:
  FdSink(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  void write(std::string_view b) override {
    while (!b.empty()) {
      const ssize_t n = ::write(fd_, b.data(), b.size());
      if (n < 0) {
        if (errno == EINTR) continue;
        throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
      }
      b.remove_prefix(static_cast<std::size_t>(n));
    }
  }

 private:
  int fd_;
  std::string path_;
};

}  // namespace

Publication::Publication(const std::string& dir) {
  check_output_dir(dir);
  const OutPath p = detail::resolve_out(dir);
  dir_ = p.dir.string();
  parent_ = p.parent.string();
  name_ = p.name;
  std::error_code ec;
  fs::create_directories(p.parent, ec);
  if (ec) throw std::runtime_error("cannot create " + parent_ + ": " + ec.message());
  {
    const Lock lock(p);
    clean_stale(p);
  }
  copy_path(g_sig.dir, dir_);
  copy_path(g_sig.old, (p.parent / fmt::format("{}{}", detail::old_prefix(name_), ::getpid())).string());
  {
    const SignalsBlocked blocked;
    for (int attempt = 0; attempt < 1000 && staging_.empty(); ++attempt) {
      const fs::path staged = p.parent / fmt::format("{}{}-{}", detail::staging_prefix(name_), ::getpid(), attempt);
      if (staged.string().size() >= PATH_MAX) throw std::runtime_error("path too long: " + staged.string());
      if (::mkdir(staged.c_str(), 0755) == 0) {
        staging_ = staged.string();
      } else if (errno != EEXIST) {
        throw std::runtime_error("cannot create " + staged.string() + ": " + std::strerror(errno));
      }
    }
    if (staging_.empty()) throw std::runtime_error("cannot create a staging directory beside " + dir_);
    copy_path(g_sig.staging, staging_);
    install_handlers();
    g_sig.phase = kStaged;
  }
  try {
    test_hook("staged");
  } catch (...) {
    std::error_code e2;
    fs::remove_all(staging_, e2);
    g_sig.phase = kIdle;
    restore_handlers();
    throw;
  }
}

Publication::~Publication() {
  const SignalsBlocked blocked;
  std::error_code ec;
  if (!committed_ && g_sig.phase == kAside) fs::rename(g_sig.old, dir_, ec);  // the old result back
  // Not committed: the new files. Committed: what was DIR (a failure between swap and removal).
  fs::remove_all(staging_, ec);
  if (committed_) fs::remove_all(g_sig.old, ec);
  g_sig.phase = kIdle;
  restore_handlers();
}

void Publication::write(const std::vector<OutputFile>& files) {
  for (const auto& f : files) {
    const fs::path path = fs::path(staging_) / f.relative_path;
    if (f.relative_path.empty() || path.lexically_normal().string().rfind(staging_ + "/", 0) != 0) {
      throw std::runtime_error("output file name '" + f.relative_path + "' leaves the results directory");
    }
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
    if (ec) throw std::runtime_error("cannot create " + path.parent_path().string() + ": " + ec.message());
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) throw std::runtime_error("cannot create " + path.string() + ": " + std::strerror(errno));
    try {
      FdSink sink(fd, path.string());
      if (f.write) {
        f.write(sink);
      } else {
        sink.write(f.content);
      }
    } catch (...) {
      ::close(fd);
      throw;
    }
    if (::close(fd) != 0) throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
  }
  test_hook("written");
}

void Publication::commit() {
  const OutPath p{dir_, parent_, name_};
  const Lock lock(p);
  test_hook("locked");
  // The rules again: DIR may have changed since the run began.
  check_output_dir(dir_);
  std::error_code ec;
  const bool exists = fs::exists(fs::symlink_status(p.dir, ec));
  bool swapped = false;
  // EHS_TEST_NO_EXCHANGE=1: take the two-rename path, as on a file system without RENAME_EXCHANGE.
  const char* no_exchange = std::getenv("EHS_TEST_NO_EXCHANGE");
  if (exists && !(no_exchange != nullptr && std::strcmp(no_exchange, "1") == 0)) {
    const SignalsBlocked blocked;
    swapped = swap_paths(staging_, dir_);  // staging now holds the old DIR
    if (swapped) g_sig.phase = kSwapped;
  }
  if (!swapped) {
    if (exists) {
      {
        const SignalsBlocked blocked;
        if (::rename(dir_.c_str(), g_sig.old) != 0) {
          throw std::runtime_error("cannot move " + dir_ + " aside: " + std::strerror(errno));
        }
        g_sig.phase = kAside;
      }
      test_hook("aside");  // DIR absent until the next rename (the fallback's one window)
    }
    const SignalsBlocked blocked;
    if (::rename(staging_.c_str(), dir_.c_str()) != 0) {
      const int e = errno;
      if (exists && ::rename(g_sig.old, dir_.c_str()) == 0) g_sig.phase = kStaged;
      throw std::runtime_error("cannot rename " + staging_ + " to " + dir_ + ": " + std::strerror(e));
    }
    g_sig.phase = kSwapped;
  }
  committed_ = true;
  test_hook("swapped");
  fs::remove_all(staging_, ec);
  fs::remove_all(g_sig.old, ec);
  g_sig.phase = kIdle;
  test_hook("done");
}

void publish_directory(const std::string& dir, const std::vector<OutputFile>& files) {
  Publication pub(dir);
  pub.write(files);
  pub.commit();
}

void check_output_file(const std::string& path, const std::string& option) {
  const std::string rule = "it must name a regular file to create or replace (written whole: a temporary beside it, "
                           "then renamed over it)";
  if (path.empty()) throw scenario::ScenarioError(option + " '': is empty; " + rule);
  const fs::path target(path);
  if (target.filename().empty() || target.filename() == "." || target.filename() == "..") {
    throw scenario::ScenarioError(option + " " + path + ": is not a file name; " + rule);
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    const auto m = st.st_mode;
    const char* what = S_ISDIR(m)    ? "a directory"
                       : S_ISCHR(m)  ? "a character device"
                       : S_ISBLK(m)  ? "a block device"
                       : S_ISFIFO(m) ? "a FIFO (named pipe)"
                       : S_ISSOCK(m) ? "a socket"
                       : S_ISREG(m)  ? nullptr
                                     : "not a regular file";
    if (what != nullptr) throw scenario::ScenarioError(option + " " + path + ": is " + what + ", not a regular file; " + rule);
  } else if (errno != ENOENT) {
    throw scenario::ScenarioError(option + " " + path + ": " + std::strerror(errno) + "; " + rule);
  } else {
    struct stat lst {};
    if (::lstat(path.c_str(), &lst) == 0) {
      throw scenario::ScenarioError(option + " " + path + ": is a symbolic link whose target does not exist (dangling); " + rule);
    }
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
      throw scenario::ScenarioError(option + " " + path + ": the directory " + dir.string() + " does not exist; " + rule);
    }
  }
}

void write_file_atomic(const std::string& path, const std::string& content) {
  check_output_file(path, "output");
  const fs::path target(path);
  if (target.filename().empty()) throw std::runtime_error("cannot write " + path + ": not a file name");
  const fs::path tmp = target.parent_path() / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  const int e = errno;
  const bool ok = done == content.size() && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok || ::rename(tmp.c_str(), target.c_str()) != 0) {
    const int e2 = ok ? errno : e;
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(e2));
  }
}

}  // namespace ehs::results
