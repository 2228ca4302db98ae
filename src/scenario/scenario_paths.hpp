// SPDX-License-Identifier: BSD-3-Clause
// Internal to ehs::scenario: the scenario's keys, listed by the one lister of both doors
// (param::KeyLister, ehs/model/describe_walk.hpp) with their values as TOML and
// the names the reader knows (ehs/config/key_reader.hpp); shared by the reader
// (scenario_toml.cpp), the writer and key reference (scenario_keys.cpp) and the renamed keys
// (scenario_names.cpp).
#pragma once

#include <string>

#include "ehs/config/key_reader.hpp"
#include "ehs/model/describe_walk.hpp"
#include "ehs/scenario/scenario.hpp"

namespace ehs::scenario::detail {

/// number, integer, boolean, choice, text.
[[nodiscard]] const char* kind_name(param::KeyKind k);
/// A string as a TOML string literal.
[[nodiscard]] std::string quoted(const std::string& s);
/// A double as TOML (shortest round trip; "1.0" rather than "1").
[[nodiscard]] std::string render_double(double d);
/// A key's value as TOML writes it.
[[nodiscard]] std::string toml_value(const param::KeyEntry& k);

/// Every key of a default scenario (and its sections), described once.
[[nodiscard]] const param::KeyLister& default_keys();
/// What the reader knows: the scenario's keys, and the keys renamed since (scenario_names.cpp).
[[nodiscard]] config::KnownNames known_names();

}  // namespace ehs::scenario::detail
