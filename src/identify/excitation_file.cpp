// SPDX-License-Identifier: BSD-3-Clause
// The [excitation] table of a scenario file (ehs/identify/excitation.hpp; docs/identification.md):
// read through ExcitationSettings::describe by the one reader of described keys
// (ehs/config/key_reader.hpp) with --set overrides, unknown keys refused, and the keys' table of
// docs/identification.md written from the same description.
#include <fmt/format.h>

#include <fstream>
#include <sstream>
#include <string_view>

#include "ehs/config/key_reader.hpp"
#include "ehs/identify/excitation.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/scenario/toml_limits.hpp"

namespace ehs::identify {

namespace {

// The [excitation] table of a scenario file, as a description with one section: its keys are
// excitation.KEY, read by the one reader of described keys (ehs/config/key_reader.hpp).
struct ExcitationFile {
  ExcitationSettings settings;
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    v.section(self.settings, {"excitation", "-", "ehs excite's experiment (docs/identification.md)"});
  }
};

const param::KeyLister& excitation_keys() {
  static const param::KeyLister keys = [] {
    param::KeyLister l;
    const ExcitationFile f;
    param::describe(f, l);
    return l;
  }();
  return keys;
}

// The excitation.* overrides as given values (scenario::given_overrides); the others go to the scenario.
config::GivenValues excitation_overrides(const std::vector<scenario::Override>& overrides, const config::KnownNames& known,
                                         std::vector<scenario::Override>& scenario_overrides) {
  std::vector<scenario::Override> mine;
  scenario_overrides.clear();
  for (const scenario::Override& o : overrides) {
    (o.key.rfind("excitation.", 0) == 0 ? mine : scenario_overrides).push_back(o);
  }
  return scenario::given_overrides(mine, known);
}

}  // namespace

ExcitationSettings parse_excitation(const std::string& text, const std::string& origin,
                                    const std::vector<scenario::Override>& overrides,
                                    std::vector<scenario::Override>& scenario_overrides) {
  if (auto e = scenario::check_toml_limits(text, origin); !e.empty()) throw scenario::ScenarioError(e);
  const config::KnownNames known{excitation_keys(), {}, "docs/identification.md lists every excitation key"};
  ExcitationFile f;
  try {
    config::Leaves leaves =
        config::read_toml(text, origin, [](std::string_view top) { return top != "excitation"; }, origin);
    config::check_names(leaves, known, origin);
    (void)config::assign_values(f, leaves.values);
    config::GivenValues given = excitation_overrides(overrides, known, scenario_overrides);
    (void)config::assign_values(f, given);
  } catch (const config::TomlSyntaxError& e) {
    throw scenario::ScenarioError(fmt::format("{}:{}:{}: TOML syntax error: {}", origin, e.line, e.column, e.what()));
  } catch (const config::ConfigError& e) {
    throw scenario::ScenarioError(e.what());  // the reader's message, located at the file or --set
  }
  return f.settings;
}

ExcitationSettings load_excitation(const std::string& path, const std::vector<scenario::Override>& overrides,
                                   std::vector<scenario::Override>& scenario_overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw scenario::ScenarioError(path + ": cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_excitation(ss.str(), path, overrides, scenario_overrides);
}

std::string excitation_keys_markdown() {
  // The one lister's keys (excitation_keys() above), as a table.
  std::string out = "| key | unit | default | rule | meaning |\n|---|---|---|---|---|\n";
  for (const param::KeyEntry& k : excitation_keys().keys) {
    std::string def;
    switch (k.kind) {
      case param::KeyKind::Number: def = param::format_number(k.number); break;
      case param::KeyKind::Integer: def = std::to_string(k.integer); break;
      case param::KeyKind::Boolean: def = k.flag ? "true" : "false"; break;
      default: def = "\"" + k.text + "\""; break;
    }
    out += fmt::format("| `{}` | {} | {} | {} | {} |\n", k.key, k.unit, def, k.rule, k.doc);
  }
  return out;
}

}  // namespace ehs::identify
