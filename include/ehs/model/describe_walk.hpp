// SPDX-License-Identifier: BSD-3-Clause
// Walks over the descriptions (describe.hpp) that every text front end needs: the key path of a
// field (PathVisitor) and the nearest known name for a misspelt one ("did you mean"). Shared by
// the scenario loader (ehs::scenario) and the configuration library (ehs::config). Standard library only.
#pragma once

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "ehs/model/describe.hpp"

namespace ehs::param {

/// The key path of a walk through the descriptions: a section adds "<name>.", inlined fields
/// nothing. Self (CRTP) gets entered(path) for each section it enters and builds keys with key_of().
template <class Self>
class PathVisitor {
 public:
  template <class Sub>
  void section(Sub& sub, const Info& i) {
    const std::string saved = prefix_;
    prefix_ += std::string(i.name);
    static_cast<Self&>(*this).entered(prefix_);
    prefix_ += ".";
    param::describe(sub, static_cast<Self&>(*this));
    prefix_ = saved;
  }
  template <class Sub>
  void inline_fields(Sub& sub) {
    param::describe(sub, static_cast<Self&>(*this));
  }
  void entered(const std::string&) {}

 protected:
  [[nodiscard]] std::string key_of(const Info& i) const { return prefix_ + std::string(i.name); }

 private:
  std::string prefix_;
};

/// Validates each section of a walk: its validate(prefix) where it has one (field rules and its
/// own cross-field rules), else only the field rules; the prefix is the section's key. The first
/// problem is kept in `error`.
class SectionValidator {
 public:
  std::string error;
  template <class Sub>
  void section(Sub& sub, const Info& i) {
    if (!error.empty()) return;
    const std::string prefix = std::string(i.name) + ".";
    if constexpr (requires { sub.validate(std::string_view{}); }) {
      error = sub.validate(prefix);
    } else {
      error = param::check(sub, prefix);
    }
  }
};

/// Levenshtein distance, case-insensitive.
[[nodiscard]] inline std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (std::tolower(a[i - 1]) == std::tolower(b[j - 1]) ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

/// The name of `names` nearest to `s` (the first of equals) and its distance.
struct Nearest {
  std::string name;
  std::size_t distance = ~std::size_t{0};
};
template <class Names>
[[nodiscard]] Nearest nearest(const std::string& s, const Names& names) {
  Nearest best;
  for (const auto& n : names) {
    const std::string t(n);
    if (const std::size_t d = edit_distance(s, t); d < best.distance) best = {t, d};
  }
  return best;
}

}  // namespace ehs::param
