// SPDX-License-Identifier: BSD-3-Clause
// The whole toolkit through pkg-config (ehs.pc): load a scenario, build its controller.
//   c++ -std=c++20 main.cpp $(pkg-config --cflags --libs ehs) -o full && ./full scenario.toml
#include <cstdio>

#include "ehs/scenario/controllers.hpp"
#include "ehs/scenario/scenario.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const ehs::scenario::Scenario s = ehs::scenario::load_scenario(argv[1]);
  const auto c = ehs::scenario::make_controller(s);
  std::printf("%s: %zu diagnostics\nconsumer_full ok\n", s.name.c_str(), c->diagnostics().size());
  return 0;
}
