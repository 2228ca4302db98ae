// SPDX-License-Identifier: BSD-3-Clause
// The TOML depth scanner (ehs/config/toml_depth.hpp; the levels are defined in ehs/scenario/toml_limits.hpp).
#include "ehs/config/toml_depth.hpp"

#include <string_view>

namespace ehs::config {
namespace {

// A one-pass scanner of TOML's lexical structure, just enough to measure nesting (see the
// header). It never recurses deeper than `stop` levels: it stops as soon as that depth is seen.
class DepthScanner {
 public:
  DepthScanner(std::string_view text, int stop) : s_(text), stop_(stop < 1 ? 1 : stop) {}

  void run() {
    if (s_.substr(0, 3) == "\xEF\xBB\xBF") i_ = 3;  // a UTF-8 byte order mark, which TOML parsers skip
    while (!eof() && !done()) {
      skip_blank_lines();
      if (eof()) break;
      bool ok = peek() == '[' ? header() : key_value();
      if (ok) {
        skip_ws();
        skip_comment();
        ok = eof() || peek() == '\n' || peek() == '\r';
      }
      if (!ok) to_next_line();
    }
  }

  [[nodiscard]] int depth() const noexcept { return max_; }
  [[nodiscard]] std::size_t line() const noexcept { return max_line_; }

 private:
  [[nodiscard]] bool eof() const noexcept { return i_ >= s_.size(); }
  [[nodiscard]] char peek(std::size_t k = 0) const noexcept { return i_ + k < s_.size() ? s_[i_ + k] : '\0'; }
  [[nodiscard]] bool done() const noexcept { return max_ >= stop_; }
  void advance() noexcept {
    if (eof()) return;
    if (s_[i_] == '\n') ++line_;
    ++i_;
  }
  void note(long d) noexcept {
    const int di = d > stop_ ? stop_ : static_cast<int>(d);
    if (di > max_) {
      max_ = di;
      max_line_ = line_;
    }
  }
  void skip_ws() noexcept {
    while (peek() == ' ' || peek() == '\t') advance();
  }
  void skip_comment() noexcept {
    if (peek() != '#') return;
    while (!eof() && peek() != '\n') advance();
  }
  void skip_blank_lines() noexcept {  // whitespace, comments and newlines
    for (;;) {
      skip_ws();
      skip_comment();
      if (peek() == '\n' || peek() == '\r') {
        advance();
      } else {
        return;
      }
    }
  }
  void to_next_line() noexcept {
    while (!eof() && peek() != '\n') advance();
  }
  [[nodiscard]] static bool bare(char c) noexcept {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  }

  // A quoted key or single-line string at the current quote; false if it does not end on its line.
  bool single_line_string() noexcept {
    const char q = peek();
    advance();
    while (!eof() && peek() != q) {
      if (peek() == '\n') return false;
      if (q == '"' && peek() == '\\') advance();  // the escaped character is skipped too
      if (peek() == '\n') return false;
      advance();
    }
    if (eof()) return false;
    advance();
    return true;
  }

  // Any string value at the current quote, multi-line ones included.
  bool string_value() noexcept {
    const char q = peek();
    if (peek(1) != q || peek(2) != q) return single_line_string();
    for (int k = 0; k < 3; ++k) advance();
    while (!eof()) {
      if (q == '"' && peek() == '\\') {
        advance();
        advance();
        continue;
      }
      if (peek() == q && peek(1) == q && peek(2) == q) {
        for (int k = 0; k < 3; ++k) advance();
        for (int k = 0; k < 2 && peek() == q; ++k) advance();  // up to two quotes end the content
        return true;
      }
      advance();
    }
    return false;
  }

  // A (dotted) key; the number of its components, 0 if there is none.
  long key() noexcept {
    long n = 0;
    for (;;) {
      skip_ws();
      const char c = peek();
      if (c == '"' || c == '\'') {
        if (!single_line_string()) return 0;
      } else if (bare(c)) {
        while (bare(peek())) advance();
      } else {
        return 0;
      }
      ++n;
      skip_ws();
      if (peek() != '.') return n;
      advance();
    }
  }

  // Levels of a key of n components: once an array of tables exists ([[x]]), any component may
  // name one and step through it and its last table, two levels.
  [[nodiscard]] long levels(long n) const noexcept { return aot_ ? 2 * n : n; }

  bool header() noexcept {
    advance();
    const bool array = peek() == '[';
    if (array) advance();
    const long n0 = key();
    if (n0 == 0) return false;
    if (array) aot_ = true;
    const long n = levels(n0);
    note(n);
    table_ = n;
    skip_ws();
    if (peek() != ']') return false;
    advance();
    if (array) {
      if (peek() != ']') return false;
      advance();
    }
    return true;
  }

  bool key_value() noexcept {
    const long n0 = key();
    if (n0 == 0) return false;
    const long n = levels(n0);
    note(table_ + n);
    if (done()) return false;
    skip_ws();
    if (peek() != '=') return false;
    advance();
    skip_ws();
    return value(table_ + n);
  }

  // A value whose key is at depth `depth`; arrays and inline tables open one more level each.
  bool value(long depth) noexcept {
    const char c = peek();
    if (c == '"' || c == '\'') return string_value();
    if (c == '[') {
      const long d = depth + 1;
      note(d);
      if (done()) return false;
      advance();
      for (;;) {
        skip_blank_lines();
        if (eof()) return false;
        if (peek() == ']') {
          advance();
          return true;
        }
        if (!value(d)) return false;
        skip_blank_lines();
        if (peek() == ',') {
          advance();
          continue;
        }
        if (peek() != ']') return false;
        advance();
        return true;
      }
    }
    if (c == '{') {
      const long d = depth + 1;
      note(d);
      if (done()) return false;
      advance();
      for (;;) {
        skip_ws();
        if (peek() == '}') {
          advance();
          return true;
        }
        const long n0 = key();
        if (n0 == 0) return false;
        const long n = levels(n0);
        note(d + n);
        if (done()) return false;
        skip_ws();
        if (peek() != '=') return false;
        advance();
        skip_ws();
        if (!value(d + n)) return false;
        skip_ws();
        if (peek() == ',') {
          advance();
          continue;
        }
        if (peek() != '}') return false;
        advance();
        return true;
      }
    }
    // A number, boolean or date: up to the next delimiter.
    const std::size_t start = i_;
    while (!eof()) {
      const char k = peek();
      if (k == ',' || k == ']' || k == '}' || k == '#' || k == '\n' || k == '\r') break;
      advance();
    }
    return i_ > start;
  }

  std::string_view s_;
  int stop_;
  std::size_t i_ = 0;
  std::size_t line_ = 1;
  int max_ = 0;
  std::size_t max_line_ = 0;
  long table_ = 0;  // levels of the current [table] header
  bool aot_ = false;  // an array of tables has been seen
};

}  // namespace

TomlDepth toml_nesting_depth(std::string_view text, int stop_at) noexcept {
  DepthScanner s(text, stop_at);
  s.run();
  return {s.depth(), s.line()};
}

}  // namespace ehs::config
