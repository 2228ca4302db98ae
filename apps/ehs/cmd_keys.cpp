// ehs keys: the reference of every scenario key (Markdown), from the schema table.
#include <fmt/format.h>

#include "commands.hpp"
#include "ehs/io/scenario.hpp"

namespace ehs::app {

void add_keys_command(CLI::App& app, Runner& run) {
  auto* cmd = app.add_subcommand("keys", "Print every scenario key with unit, default, rule and meaning (Markdown)");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "print the keys and their rules as a JSON array instead");
  cmd->callback([&run, json] {
    run = [json] {
      fmt::print("{}", *json ? io::keys_json() : io::keys_markdown());
      return kExitOk;
    };
  });
}

}  // namespace ehs::app
