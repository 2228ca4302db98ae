// SPDX-License-Identifier: BSD-3-Clause
// The [excitation] table of a scenario file (ehs/identify/excitation.hpp; docs/identification.md):
// read through ExcitationSettings::describe with --set overrides, unknown keys refused, and the
// keys' table of docs/identification.md written from the same description.
#include <fmt/format.h>
#include <toml++/toml.h>

#include <fstream>
#include <map>
#include <sstream>

#include "ehs/identify/excitation.hpp"

namespace ehs::identify {

namespace {

struct KeyNames {
  std::vector<std::string>* out;
  void number(double&, const param::Info& i, const param::Range&) { out->emplace_back(i.name); }
  void integer(int&, const param::Info& i, const param::Range&) { out->emplace_back(i.name); }
  void flag(bool&, const param::Info& i) { out->emplace_back(i.name); }
  template <class E>
  void choice(E&, const param::Info& i, const param::Choices<E>&) {
    out->emplace_back(i.name);
  }
};

// Assigns the [excitation] values (TOML nodes) to the described fields; unknown keys refused.
class Reader {
 public:
  Reader(std::map<std::string, std::pair<const toml::node*, std::string>> given) : given_(std::move(given)) {}
  void number(double& x, const param::Info& i, const param::Range&) {
    if (auto* g = take(i)) {
      if (auto v = g->first->value<double>()) {
        x = *v;
      } else {
        throw scenario::ScenarioError(fmt::format("{}: excitation.{}: must be a number", g->second, i.name));
      }
    }
  }
  template <class Int>
  void integer(Int& x, const param::Info& i, const param::Range&) {
    if (auto* g = take(i)) {
      if (auto v = g->first->template value_exact<std::int64_t>()) {
        x = static_cast<Int>(*v);
      } else {
        throw scenario::ScenarioError(fmt::format("{}: excitation.{}: must be an integer", g->second, i.name));
      }
    }
  }
  void flag(bool& x, const param::Info& i) {
    if (auto* g = take(i)) {
      if (auto v = g->first->value_exact<bool>()) {
        x = *v;
      } else {
        throw scenario::ScenarioError(fmt::format("{}: excitation.{}: must be true or false", g->second, i.name));
      }
    }
  }
  template <class E>
  void choice(E& x, const param::Info& i, const param::Choices<E>& c) {
    if (auto* g = take(i)) {
      auto v = g->first->value_exact<std::string>();
      if (!v || !c.parse(*v, x)) {
        throw scenario::ScenarioError(fmt::format("{}: excitation.{}: must be {} (got {})", g->second, i.name,
                                            c.text(), v ? *v : std::string("a non-string")));
      }
    }
  }
  void leftovers() const {
    if (given_.empty()) return;
    std::vector<std::string> names;
    ExcitationSettings e;
    KeyNames nv{&names};
    param::describe(e, nv);
    const auto& [key, g] = *given_.begin();
    const auto near = scenario::nearest_name(key, names);
    throw scenario::ScenarioError(
        fmt::format("{}: excitation.{}: unknown setting{}", g.second, key,
                    near.distance <= 2 ? fmt::format("; did you mean excitation.{}?", near.name) : ""));
  }

 private:
  const std::pair<const toml::node*, std::string>* take(const param::Info& i) {
    auto it = given_.find(std::string(i.name));
    if (it == given_.end()) return nullptr;
    taken_ = it->second;
    given_.erase(it);
    return &taken_;
  }
  std::map<std::string, std::pair<const toml::node*, std::string>> given_;
  std::pair<const toml::node*, std::string> taken_;
};

}  // namespace

ExcitationSettings parse_excitation(const std::string& text, const std::string& origin,
                                    const std::vector<scenario::Override>& overrides,
                                    std::vector<scenario::Override>& scenario_overrides) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    throw scenario::ScenarioError(fmt::format("{}: {}", origin, e.description()));
  }
  std::map<std::string, std::pair<const toml::node*, std::string>> given;
  if (auto* node = root.get("excitation")) {
    const toml::table* t = node->as_table();
    if (!t) throw scenario::ScenarioError(origin + ": excitation: must be a table");
    for (const auto& [k, v] : *t) given[std::string(k.str())] = {&v, origin};
  }
  std::vector<toml::table> docs;
  std::vector<std::string> docs_text;
  docs.reserve(overrides.size());
  docs_text.reserve(2 * overrides.size());
  scenario_overrides.clear();
  for (const scenario::Override& o : overrides) {
    if (o.key.rfind("excitation.", 0) != 0) {
      scenario_overrides.push_back(o);
      continue;
    }
    try {
      docs.push_back(
          toml::parse(std::string_view(docs_text.emplace_back("v = " + o.value)), std::string_view("--set")));
    } catch (const toml::parse_error&) {
      docs.push_back(toml::parse(std::string_view(docs_text.emplace_back("v = \"" + o.value + "\"")),
                                 std::string_view("--set")));  // a bare word: a choice's name
    }
    given[o.key.substr(11)] = {docs.back().get("v"), "--set " + o.key};
  }
  ExcitationSettings e;
  Reader r(std::move(given));
  param::describe(e, r);
  r.leftovers();
  return e;
}

ExcitationSettings load_excitation(const std::string& path, const std::vector<scenario::Override>& overrides,
                                   std::vector<scenario::Override>& scenario_overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw scenario::ScenarioError(path + ": cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_excitation(ss.str(), path, overrides, scenario_overrides);
}

namespace {
struct KeyRows {
  std::string out;
  void row(const param::Info& i, const std::string& def, const std::string& rule) {
    out += fmt::format("| `excitation.{}` | {} | {} | {} | {} |\n", i.name, i.unit, def, rule, i.doc);
  }
  void number(double& x, const param::Info& i, const param::Range& r) {
    row(i, param::format_number(x), r.text());
  }
  void integer(int& x, const param::Info& i, const param::Range& r) {
    row(i, std::to_string(x), r.text(true));
  }
  void flag(bool& x, const param::Info& i) { row(i, x ? "true" : "false", "true or false"); }
  template <class E>
  void choice(E& x, const param::Info& i, const param::Choices<E>& c) {
    row(i, std::string("\"") + c.name_of(x) + "\"", c.text());
  }
};
}  // namespace

std::string excitation_keys_markdown() {
  KeyRows rows;
  rows.out = "| key | unit | default | rule | meaning |\n|---|---|---|---|---|\n";
  ExcitationSettings e;
  param::describe(e, rows);
  return rows.out;
}

}  // namespace ehs::identify
