// Writing a results directory as a whole (io::Publication): every file into a staging directory,
// the figures plotted there, and only then the staging directory swapped in for DIR. A failure at
// any step leaves an existing DIR untouched and no staging directory behind. The one publication
// path of `ehs run`, `ehs compare` and `ehs reproduce`. Also the plotting process that `ehs
// reproduce` feeds while its simulations run (PlotStream, plot_stream.hpp).
#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "commands.hpp"
#include "ehs/io/publication.hpp"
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

}  // namespace

PlotStream::PlotStream(const PlotOptions& plots, const std::string& dir) {
  const std::string script = data_dir("scripts") + "/" + (plots.scripts.empty() ? "plot_results.py" : plots.scripts[0]);
  cmdline_ = shell_quote(plots.python) + " " + shell_quote(script) + " --stream " + shell_quote(dir);
  int p[2];
  if (::pipe2(p, O_CLOEXEC) != 0) throw std::runtime_error(std::string("cannot make a pipe: ") + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attr;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, p[0], 0);  // dup2 clears close-on-exec on fd 0
  posix_spawnattr_init(&attr);
  sigset_t none, dfl;
  sigemptyset(&none);
  sigemptyset(&dfl);
  for (int sig : {SIGPIPE, SIGINT, SIGTERM, SIGHUP}) sigaddset(&dfl, sig);
  posix_spawnattr_setsigmask(&attr, &none);  // the publication blocks signals around its steps
  posix_spawnattr_setsigdefault(&attr, &dfl);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  std::string a0 = plots.python, a2 = "--stream", a3 = dir;
  std::string a1 = script;
  char* argv[] = {a0.data(), a1.data(), a2.data(), a3.data(), nullptr};
  std::fflush(stdout);
  const int rc = ::posix_spawnp(&pid_, a0.c_str(), &actions, &attr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(p[0]);
  if (rc != 0) {
    ::close(p[1]);
    pid_ = -1;
    throw std::runtime_error("cannot start the plotting process " + cmdline_ + ": " + std::strerror(rc) +
                             " (--python names the interpreter)");
  }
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
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0) {
    if (errno != EINTR) {
      status = -1;
      break;
    }
  }
  pid_ = -1;
  return status;
}

void PlotStream::finish() {
  send("end");
  const int status = wait_child();
  if (status != 0) throw std::runtime_error("plotting failed (" + exit_text(status) + "): " + cmdline_);
}

void publish_results(const std::string& out, const std::vector<io::OutputFile>& files, const PlotOptions& plots) {
  io::Publication pub(out);  // checks --out, stages beside it (see ehs/io/publication.hpp)
  pub.write(files);
  if (plots.enabled) {
    for (const auto& script : plots.scripts) {
      const std::string path = data_dir("scripts") + "/" + script;
      const std::string cmdline =
          shell_quote(plots.python) + " " + shell_quote(path) + " " + shell_quote(pub.staging_dir());
      if (std::system(cmdline.c_str()) != 0) throw std::runtime_error("plotting failed: " + cmdline);
    }
    io::test_hook("plotted");
  }
  pub.commit();  // the staging directory swapped in as a whole, under the lock beside --out
}

void add_plot_options(CLI::App& cmd, PlotOptions& plots) {
  cmd.add_option("--python", plots.python, "Python interpreter with matplotlib")->capture_default_str();
  cmd.add_flag("--no-plots", [&plots](std::int64_t) { plots.enabled = false; }, "skip the figures");
}

}  // namespace ehs::app
