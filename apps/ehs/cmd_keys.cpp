// SPDX-License-Identifier: BSD-3-Clause
// ehs keys: the reference of every scenario key (Markdown), from the schema table.
#include <fmt/format.h>

#include "commands.hpp"
#include "ehs/results/output.hpp"
#include "ehs/scenario/scenario.hpp"

namespace ehs::app {

void add_keys_command(CLI::App& app, Runner& run) {
  auto* cmd = app.add_subcommand("keys", "Print every scenario key with unit, default, rule and meaning (Markdown)");
  auto json = std::make_shared<bool>(false);
  auto rules = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "print the keys and their rules as a JSON array instead");
  cmd->add_flag("--rules", *rules, "print docs/input-rules.md: each rule, a value breaking it and its message");
  cmd->callback([&run, json, rules] {
    run = [json, rules] {
      fmt::print("{}", *json ? results::keys_json() : *rules ? scenario::input_rules_markdown() : scenario::keys_markdown());
      return kExitOk;
    };
  });
}

}  // namespace ehs::app
