// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/scenario/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "ehs/scenario/scenario.hpp"

namespace ehs::scenario {
namespace {

const char* kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string read_scenario_text(const std::string& path) {
  const std::string rule = "a scenario file must be a regular file of at most " +
                           std::to_string(kMaxScenarioFileBytes) + " bytes (1 MiB)";
  // O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused below anyway.
  const Fd f{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK)};
  if (f.fd < 0) {
    throw ScenarioError(path + ": cannot open scenario file: " + std::strerror(errno));
  }
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) throw ScenarioError(path + ": cannot stat scenario file: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw ScenarioError(path + ": is " + kind_of(st.st_mode) + "; " + rule);
  if (static_cast<unsigned long long>(st.st_size) > kMaxScenarioFileBytes) {
    throw ScenarioError(path + ": has " + std::to_string(st.st_size) + " bytes; " + rule);
  }
  // Read at most one byte beyond the cap, so that a file growing while it is read is refused too.
  std::string text;
  text.resize(static_cast<std::size_t>(st.st_size) + 1);
  std::size_t used = 0;
  for (;;) {
    if (used == text.size()) {
      if (text.size() > kMaxScenarioFileBytes) break;
      text.resize(std::min(kMaxScenarioFileBytes + 1, 2 * text.size()));
    }
    const ssize_t n = ::read(f.fd, text.data() + used, text.size() - used);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw ScenarioError(path + ": cannot read scenario file: " + std::strerror(errno));
    }
    if (n == 0) break;
    used += static_cast<std::size_t>(n);
  }
  if (used > kMaxScenarioFileBytes) throw ScenarioError(path + ": grew beyond the cap while read; " + rule);
  text.resize(used);
  return text;
}

}  // namespace ehs::scenario
