// SPDX-License-Identifier: BSD-3-Clause
// The TOML side of the one reader (ehs/config/key_reader.hpp): a text into its leaves, the shown
// text of a value, the checks of unknown names, and the observer design of the keys given.
#include "ehs/config/key_reader.hpp"

#include <algorithm>
#include <sstream>
#include <type_traits>
#include <toml++/toml.h>

namespace ehs::config {
namespace {

GivenValue given_of(const toml::node& n, const std::string& where) {
  GivenValue g;
  g.where = where;
  std::ostringstream os;
  n.visit([&os](const auto& x) { os << x; });
  g.shown = os.str();
  if (const auto d = n.value_exact<double>()) {
    g.value = *d;
  } else if (const auto i = n.value_exact<std::int64_t>()) {
    g.value = *i;
  } else if (const auto b = n.value_exact<bool>()) {
    g.value = *b;
  } else if (const auto s = n.value_exact<std::string>()) {
    g.value = *s;
  }
  return g;
}

void flatten(const toml::table& t, const std::string& prefix, const SkipSection& skip, const std::string& where,
             Leaves& out) {
  for (const auto& [k, node] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (prefix.empty() && skip && skip(key)) continue;
    if (const auto* sub = node.as_table()) {
      out.tables.push_back(key);
      flatten(*sub, key, skip, where, out);
    } else if (node.is_array()) {
      out.arrays.push_back(key);
    } else {
      out.values.emplace(key, given_of(node, where));
    }
  }
}

}  // namespace

Leaves read_toml(std::string_view text, std::string_view source, const SkipSection& skip, const std::string& where) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw TomlSyntaxError(b.line, b.column, std::string(e.description()));
  }
  Leaves out;
  flatten(root, "", skip, where, out);
  return out;
}

GivenValue given_value(GivenValue::Value v, std::string where) {
  GivenValue g;
  g.where = std::move(where);
  std::ostringstream os;
  std::visit(
      [&os](const auto& x) {
        using X = std::decay_t<decltype(x)>;
        if constexpr (!std::is_same_v<X, std::monostate>) os << toml::value<X>(x);
      },
      v);
  g.shown = os.str();
  g.value = std::move(v);
  return g;
}

void decide_observer_design(ObserverSection& observer, const std::set<std::string>& applied, const std::string& where) {
  const bool gains = std::any_of(applied.begin(), applied.end(), [](const std::string& k) {
    return param::is_observer_gain_key(k);
  });
  const bool bandwidth = applied.count("observer.bandwidth_rad_s") > 0;
  if (gains && bandwidth) {
    throw ConfigError(located(where,
                              "observer.bandwidth_rad_s and observer.l1..l4/epsilon are two ways to set the same "
                              "gains; give one"));
  }
  if (gains) observer.use_gains = true;
  if (bandwidth) observer.use_gains = false;
}

const param::KeyEntry* KnownNames::find(const std::string& key) const {
  const auto& k = described.keys;
  const auto it = std::find_if(k.begin(), k.end(), [&](const param::KeyEntry& e) { return e.key == key; });
  return it == k.end() ? nullptr : &*it;
}

bool KnownNames::is_key(const std::string& key) const { return find(key) != nullptr; }

bool KnownNames::is_section(const std::string& path) const {
  const auto& s = described.sections;
  return std::find(s.begin(), s.end(), path) != s.end();
}

void KnownNames::unknown_key(const std::string& where, const std::string& key) const {
  for (const auto& [old_key, new_key] : renamed) {
    if (key == old_key) throw ConfigError(located(where, "key '" + key + "' was renamed to '" + new_key + "'"));
  }
  std::vector<std::string> names;
  for (const auto& k : described.keys) names.push_back(k.key);
  throw ConfigError(located(where, "unknown key '" + key + "'; did you mean '" + param::nearest(key, names).name +
                                       "'? (" + std::string(listed_in) + ")"));
}

void check_names(const Leaves& leaves, const KnownNames& known, const std::string& where) {
  for (const auto& a : leaves.arrays) {
    if (!known.is_key(a)) known.unknown_key(where, a);
    throw ConfigError(located(where, a + " must be a single value, not an array"));
  }
  for (const auto& t : leaves.tables) {
    if (known.is_section(t)) continue;
    if (known.is_key(t)) throw ConfigError(located(where, t + ": must be a single value, not a table"));
    throw ConfigError(located(where, "unknown section [" + t + "]; did you mean [" +
                                         param::nearest(t, known.described.sections).name + "]? (" +
                                         std::string(known.listed_in) + ")"));
  }
  for (const auto& [key, value] : leaves.values) {
    if (!known.is_key(key)) known.unknown_key(where, key);
  }
}

}  // namespace ehs::config
