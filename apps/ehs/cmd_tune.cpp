// SPDX-License-Identifier: BSD-3-Clause
// ehs tune [FILE] --wn W --zeta Z [...]: the gain procedure of Section III (steps 1-6), the
// observer conditions of Theorem 2 and the sampled design's discrete gains; TOML to paste into a
// scenario, and JSON (docs/design-tools.md).
#include <fmt/format.h>

#include <cmath>

#include "commands.hpp"
#include "ehs/results/publication.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/studies/tune_report.hpp"

namespace ehs::app {

void add_tune_command(CLI::App& app, Runner& run) {
  struct Options {
    studies::TuneRequest q;
    std::string json;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("tune", "Gains from the sensitivity function's w_n and zeta (Section III), observer "
                                         "conditions (Theorem 2), sampled gains; prints TOML for a scenario");
  cmd->add_option("file", opt->q.file, "scenario file: its plant, sample time, kappa and rated current (optional)");
  cmd->add_option("--wn", opt->q.wn_rad_s, "natural frequency w_n of the sensitivity function (27) [rad/s]")->required();
  cmd->add_option("--zeta", opt->q.zeta, "damping ratio of (27), >= 1 (Step 5: overdamped)")->required();
  cmd->add_option("--k3", opt->q.k3, "k3 [1/s] (Step 6)")->capture_default_str();
  cmd->add_option("--k4", opt->q.k4, "k4 of the nonlinear gain (13)")->capture_default_str();
  cmd->add_option("--v", opt->q.v, "v of (13)")->capture_default_str();
  cmd->add_option("--observer-bandwidth", opt->q.observer_bandwidth_rad_s, "observer bandwidth omega_o [rad/s]")->capture_default_str();
  cmd->add_option("--epsilon", opt->q.epsilon, "epsilon of the HGESO (38)")->capture_default_str();
  cmd->add_option("--sample-time", opt->q.sample_time_s, "Ts [s] of the sampled design (default: the file's, else 1 ms)");
  cmd->add_option("--kappa", opt->q.kappa, "(k3 + k_d) Ts <= kappa (default: the file's, else 0.5)");
  cmd->add_option("--max-current-mA", opt->q.range.max_current_mA, "operating range of (47)-(48): |u| <= this")
      ->capture_default_str();
  cmd->add_option("--max-load-pressure-fraction", opt->q.range.max_load_pressure_fraction,
                  "operating range of (47)-(48): |P_L| <= this * P_s")->capture_default_str();
  cmd->add_option("--json", opt->json, "also write everything as JSON to this file");
  cmd->callback([&run, opt, cmd] {
    run = [opt, cmd] {
      const bool json = cmd->get_option("--json")->count() > 0;
      if (json) results::check_output_file(opt->json, "--json");  // before any work (an empty name too)
      for (const char* o : {"--sample-time", "--kappa"}) {
        if (cmd->get_option(o)->count() > 0 && std::isnan(o[2] == 's' ? opt->q.sample_time_s : opt->q.kappa)) {
          throw scenario::ScenarioError(fmt::format("tune: {}: nan is not a value (leave the option out for the default)", o));
        }
      }
      const studies::TuneReport r = studies::tune_report(opt->q);
      fmt::print("{}", r.toml);
      if (json) results::write_file_atomic(opt->json, r.json);
      return kExitOk;
    };
  });
}

}  // namespace ehs::app
