// SPDX-License-Identifier: BSD-3-Clause
// ehs excite FILE --out DIR [--set KEY=VALUE]...: the excitation experiment of an identification
// on the scenario's simulated axis (docs/identification.md): the [excitation] table of FILE (a
// chirp, multisine or PRBS on the valve current over a slow P position loop, or constant-velocity
// ramps of the set point for the friction curve). Writes, atomically:
// log.csv (what a rig records: time_s, current_mA, position_m through the position ADC and, with
// excitation.log_pressure, load_pressure_Pa through the pressure sensor), profile.csv and
// profile.h (the excitation current alone, for a PLC: CSV and a C99 header) and excitation.json.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "ehs/identify/excitation.hpp"
#include "ehs/identify/identify.hpp"
#include "ehs/results/json_text.hpp"
#include "ehs/results/publication.hpp"

namespace ehs::app {
namespace {

// The settings as a flat JSON object, from their description.
struct SettingsJson {
  nlohmann::ordered_json& out;
  void number(const double& x, const param::Info& i, const param::Range&) { out[i.name] = x; }
  void integer(const int& x, const param::Info& i, const param::Range&) { out[i.name] = x; }
  void flag(const bool& x, const param::Info& i) { out[i.name] = x; }
  template <class E>
  void choice(const E& x, const param::Info& i, const param::Choices<E>& c) {
    out[i.name] = c.name_of(x);
  }
};

}  // namespace

void add_excite_command(CLI::App& app, Runner& run) {
  struct Options {
    std::string file, out;
    std::vector<std::string> sets;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("excite",
                                 "Run the [excitation] experiment on the scenario's simulated axis; writes "
                                 "DIR/log.csv, profile.csv, excitation.json");
  cmd->add_option("file", opt->file, "scenario file (TOML) with an optional [excitation] table")->required();
  cmd->add_option("--out", opt->out, "output directory")->required();
  cmd->add_option("--set", opt->sets, "override a key, excitation.* or a scenario key (repeatable)");
  cmd->callback([&run, opt] {
    run = [opt] {
      results::check_output_dir(opt->out);
      std::vector<scenario::Override> all, scenario_sets;
      for (const auto& s : opt->sets) all.push_back(scenario::parse_override(s));
      const identify::ExcitationSettings e = identify::load_excitation(opt->file, all, scenario_sets);
      const scenario::Scenario s = scenario::load_scenario(opt->file, scenario_sets);
      const identify::ExcitationRun r = identify::run_excitation(s, e);
      if (!r.completed) {
        fmt::print(stderr, "ehs: error: the excitation experiment stopped: {}\n", r.message);
        return kExitDiverged;
      }
      nlohmann::ordered_json settings = nlohmann::ordered_json::object();
      SettingsJson j{settings};
      param::describe(e, j);
      settings["sample_time_s"] = s.axis.sample_time_s;
      settings["rows"] = r.log.size();
      const double kff = identify::ramp_feedforward_mA_per_m_per_s(s);
      results::publish_directory(
          opt->out,
          {results::OutputFile("log.csv", identify::axis_log_csv(r.log)),
           results::OutputFile("profile.csv", identify::excitation_profile_csv(e, s.axis.sample_time_s, kff)),
           results::OutputFile("profile.h", identify::excitation_profile_header(e, s.axis.sample_time_s, opt->file, kff)),
           results::OutputFile("excitation.json", results::json_text(settings))});
      fmt::print("{}: {} rows over {:.4g} s -> {}/log.csv\n", opt->file, r.log.size(),
                 r.log.t_s.empty() ? 0.0 : r.log.t_s.back(), opt->out);
      return kExitOk;
    };
  });
}

}  // namespace ehs::app
