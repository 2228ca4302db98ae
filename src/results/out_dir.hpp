// SPDX-License-Identifier: BSD-3-Clause
// Internal to ehs::results: the --out path of a publication and the names of its siblings
// (.NAME.staging-<pid>-<n>, .NAME.old-<pid>, .NAME.lock), shared by out_dir.cpp and publication.cpp.
#pragma once

#include <filesystem>
#include <string>

namespace ehs::results::detail {

struct OutPath {
  std::filesystem::path dir;  ///< absolute, normalised; a symlink to a directory resolved to its target
  std::filesystem::path parent;
  std::string name;
};

/// --out resolved; throws scenario::ScenarioError (naming --out and the rule) if empty, a dangling link, the root.
[[nodiscard]] OutPath resolve_out(const std::string& dir);

[[nodiscard]] std::string staging_prefix(const std::string& name);  ///< ".NAME.staging-"
[[nodiscard]] std::string old_prefix(const std::string& name);      ///< ".NAME.old-"
[[nodiscard]] bool pid_alive(long pid);

/// A sibling ".X.staging-<pid>-<n>" or ".X.old-<pid>" of a results directory X: X and the pid
/// (pid -1 if the entry is neither).
struct Sibling {
  std::string name;
  long pid = -1;
  bool old = false;
};
[[nodiscard]] Sibling parse_sibling(const std::string& entry);

}  // namespace ehs::results::detail
