// SPDX-License-Identifier: BSD-3-Clause
// --out by rule, and the names of a publication's siblings (see ehs/results/publication.hpp).
#include <signal.h>

#include <cerrno>
#include <charconv>
#include <filesystem>
#include <string>

#include "ehs/results/publication.hpp"
#include "ehs/scenario/scenario.hpp"
#include "out_dir.hpp"

namespace ehs::results {
namespace fs = std::filesystem;
namespace {

const char* kOutRule =
    "--out must name a directory to create, or an existing directory that is empty or holds an ehs result "
    "(trace.csv, metrics.json, comparison.json, summary.md, replay.csv, sweep.csv, effects.json, fit.json, "
    "excitation.json, recovery.md or friction.json at its top); it is replaced as a whole";

[[noreturn]] void out_error(const std::string& dir, const std::string& why) {
  throw scenario::ScenarioError("--out " + (dir.empty() ? std::string("''") : dir) + ": " + why + "; " + kOutRule);
}

bool holds_ehs_result(const fs::path& d) {
  // fit.json, excitation.json, recovery.md, friction.json: ehs identify, ehs excite, ehs recovery,
  // ehs identify --friction (docs/identification.md).
  for (const char* f : {"trace.csv", "metrics.json", "comparison.json", "summary.md", "replay.csv", "sweep.csv",
                        "effects.json", "fit.json", "excitation.json", "recovery.md", "friction.json"}) {
    std::error_code ec;
    if (fs::exists(d / f, ec)) return true;
  }
  return false;
}

// The pid in ".NAME.staging-<pid>-<n>" (with_attempt) or ".NAME.old-<pid>"; -1 if `entry` is not one.
long pid_after(const std::string& entry, const std::string& prefix, bool with_attempt) {
  if (entry.rfind(prefix, 0) != 0) return -1;
  const char* s = entry.c_str() + prefix.size();
  const char* end = entry.c_str() + entry.size();
  long pid = 0;
  auto r = std::from_chars(s, end, pid);
  if (r.ec != std::errc() || r.ptr == s) return -1;
  if (with_attempt) {
    if (r.ptr == end || *r.ptr != '-') return -1;
    long attempt = 0;
    const char* a = r.ptr + 1;
    r = std::from_chars(a, end, attempt);
    if (r.ec != std::errc() || r.ptr == a) return -1;
  }
  return r.ptr == end ? pid : -1;
}

}  // namespace

namespace detail {

OutPath resolve_out(const std::string& dir) {
  if (dir.empty()) out_error(dir, "is empty");
  std::error_code ec;
  fs::path d = fs::absolute(fs::path(dir), ec).lexically_normal();
  if (ec) out_error(dir, "cannot be made absolute (" + ec.message() + ")");
  if (d.filename().empty()) d = d.parent_path();
  const auto st = fs::symlink_status(d, ec);
  if (!ec && fs::is_symlink(st)) {
    const fs::path target = fs::canonical(d, ec);
    if (ec) out_error(dir, "is a symbolic link whose target does not exist (dangling)");
    if (!fs::is_directory(target)) out_error(dir, "is a symbolic link to " + target.string() + ", not a directory");
    d = target;  // publish where the link points; the link stays
  }
  if (d == d.root_path() || d.filename() == "..") out_error(dir, "is the root of the file system");
  return {d, d.parent_path(), d.filename().string()};
}

// Siblings: .NAME.staging-<pid>-<n>, .NAME.old-<pid>, .NAME.lock
std::string staging_prefix(const std::string& name) { return "." + name + ".staging-"; }
std::string old_prefix(const std::string& name) { return "." + name + ".old-"; }

bool pid_alive(long pid) { return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM); }

Sibling parse_sibling(const std::string& entry) {
  if (entry.size() < 2 || entry[0] != '.') return {};
  for (const bool old : {false, true}) {
    const std::string tag = old ? ".old-" : ".staging-";
    const auto at = entry.rfind(tag);
    if (at == std::string::npos || at < 2) continue;
    const std::string name = entry.substr(1, at - 1);
    const long pid = pid_after(entry, "." + name + tag, !old);
    if (pid > 0) return {name, pid, old};
  }
  return {};
}

}  // namespace detail

void check_output_dir(const std::string& dir) {
  const detail::OutPath p = detail::resolve_out(dir);
  std::error_code ec;
  const auto st = fs::status(p.dir, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) out_error(dir, "exists and is not a directory");
    std::error_code e2;
    const fs::path cwd = fs::current_path(e2);
    if (!e2) {
      const auto rel = cwd.lexically_relative(p.dir);
      if (!rel.empty() && *rel.begin() != "..") out_error(dir, "is the working directory or one of its parents");
    }
    if (!fs::is_empty(p.dir, e2) && !holds_ehs_result(p.dir)) {
      out_error(dir, "is a directory that is neither empty nor an ehs result");
    }
    return;
  }
  // A new path: its nearest existing ancestor must be a directory.
  for (fs::path a = p.parent; !a.empty(); a = a.parent_path()) {
    const auto sa = fs::status(a, ec);
    if (fs::exists(sa)) {
      if (!fs::is_directory(sa)) out_error(dir, a.string() + " is not a directory (--out would be below a file)");
      break;
    }
    if (a == a.root_path()) break;
  }
}

}  // namespace ehs::results
