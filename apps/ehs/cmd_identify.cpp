// SPDX-License-Identifier: BSD-3-Clause
// ehs identify LOG.csv --scenario FILE --out DIR [--set KEY=VALUE]... [--segment-s S] [--sigmas N]
//              [--validation-fraction F] [... one option per identify setting]:
// a grey-box fit of the identifiable groups of model (6) to an excitation log (docs/identification.md);
// with --validation-fraction F the log's last F is held out and the identified model validated on it.
// With --friction: the friction curve (33) fitted to a velocity_ramps log instead (friction.json,
// friction.toml; the scenario's [excitation] gives the plateaus).
// Writes, atomically (staged beside DIR, plotted, swapped in as a whole): identified.toml (the
// scenario with the estimated plant and a [montecarlo] box of +-N standard errors), fit.json,
// fit.csv and fit.png (scripts/plot_identify.py; --no-plots skips it).
// A bad log (missing column, NaN, time not increasing, too short, a group not excited): exit 2,
// naming the line and column or the group and why.
#include <fmt/format.h>

#include <algorithm>

#include "commands.hpp"
#include "ehs/identify/excitation.hpp"
#include "ehs/identify/identify.hpp"
#include "ehs/results/publication.hpp"

namespace ehs::app {
namespace {

// One --option per described setting of the fit (identify::FitOptions::describe): segment_s is
// --segment-s; the rule is checked by the fit (exit 2 naming identify.KEY).
struct FitOptionFlags {
  CLI::App* cmd;
  static std::string flag(const param::Info& i) {
    std::string f = "--" + std::string(i.name);
    std::replace(f.begin(), f.end(), '_', '-');
    return f;
  }
  static std::string help(const param::Info& i) {
    return std::string(i.doc) + (i.unit == "-" ? "" : " [" + std::string(i.unit) + "]");
  }
  void number(double& x, const param::Info& i, const param::Range&) {
    cmd->add_option(flag(i), x, help(i))->capture_default_str();
  }
  void integer(int& x, const param::Info& i, const param::Range&) {
    cmd->add_option(flag(i), x, help(i))->capture_default_str();
  }
  void flag(bool& x, const param::Info& i) { cmd->add_option(flag(i), x, help(i))->capture_default_str(); }
  // A choice: the name given, parsed after CLI11 (a name outside the list: exit 2 naming identify.KEY).
  template <class E>
  void choice(E& x, const param::Info& i, const param::Choices<E>& c) {
    // The names are copied: the Choices' list is a temporary of describe().
    std::vector<std::pair<std::string, E>> names;
    for (const auto& [n, e] : c.items) names.emplace_back(n, e);
    const std::string key = "identify." + std::string(i.name), rule = c.text();
    cmd->add_option_function<std::string>(
           flag(i),
           [&x, names, key, rule](const std::string& v) {
             for (const auto& [n, e] : names) {
               if (n == v) {
                 x = e;
                 return;
               }
             }
             throw CLI::ValidationError(key + ": must be " + rule + " (got \"" + v + "\")");
           },
           help(i) + " (" + rule + ")")
        ->default_str(c.name_of(x));
  }
};

struct IdentifyOptions {
  std::string log, scenario, out;
  std::vector<std::string> sets;
  identify::FitOptions fit;
  double sigmas = 3.0;
  bool friction = false;
  PlotOptions plots;
};

// --friction: the friction curve (33) fitted to the plateaus of a velocity_ramps log.
int run_friction(const IdentifyOptions& opt, const identify::ExcitationSettings& ramps, const scenario::Scenario& s) {
  const identify::AxisLog log = identify::read_axis_log(opt.log);
  const identify::FrictionFit f = identify::fit_friction(log, ramps, s);
  const auto& fr = f.friction;
  results::publish_directory(opt.out, {results::OutputFile("friction.json", identify::friction_json(f, opt.log)),
                                       results::OutputFile("friction.toml", identify::friction_toml(f, opt.log))});
  fmt::print(
      "{}: {} plateaus, force residual rms {:.3g} N\n  fv = {:.4g} +- {:.2g} N s/m (b = {:.4g} given)\n"
      "  fc = {:.4g} {} N\n  fs = {:.4g} +- {:.2g} N\n  cs = {:.4g} +- {:.2g} m/s\n"
      "  F_L = {:.4g} +- {:.2g} N\n-> {}\n",
      opt.log, f.plateaus.size(), f.rms_force_N, fr.fv_Ns_per_m, f.fv_se, s.plant.b_Ns_per_m, fr.fc_N,
      f.fc_given ? fmt::format("(given: at tanh_slope {:g} s/m the Coulomb term acts as viscous friction "
                               "over these speeds)", fr.tanh_slope_s_per_m)
                 : fmt::format("+- {:.2g}", f.fc_se),
      fr.fs_N, f.fs_se, fr.cs_m_per_s, f.cs_se, f.load_N, f.load_se, opt.out);
  return kExitOk;
}

// The groups' fit: DIR/identified.toml, fit.json, fit.csv (and the plots), and a summary.
int run_groups(const IdentifyOptions& opt, const scenario::Scenario& s) {
  const identify::AxisLog log = identify::read_axis_log(opt.log);
  const identify::Identification id = identify::identify_axis(log, s, opt.fit, opt.log);
  publish_results(opt.out, identify::identification_files(id, log, opt.sigmas), opt.plots);
  fmt::print("{}: {} rows, {} segments, {} iterations, {:.2f} s; position residual rms {:.3g} um", opt.log,
             log.size(), id.fit.segments, id.fit.iterations, id.fit.solve_time_s, id.fit.position.rms * 1e6);
  if (id.fit.pressure.samples > 0) fmt::print(", pressure residual rms {:.3g} kPa", id.fit.pressure.rms * 1e-3);
  fmt::print("\n");
  for (const auto& g : id.fit.groups) {
    if (g.fixed) {
      fmt::print("  {:4} = {:.6g} {} (given: the scenario's value is 0, not fitted)\n", g.name, g.value, g.unit);
    } else {
      fmt::print("  {:4} = {:.6g} {} +- {:.3g} % (1 sigma)\n", g.name, g.value, g.unit, 100.0 * g.rel_std_error);
    }
  }
  if (const std::string v = identify::validation_summary(id); !v.empty()) fmt::print("{}\n", v);
  fmt::print("-> {}\n", opt.out);
  return kExitOk;
}

}  // namespace

void add_identify_command(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<IdentifyOptions>();
  opt->plots.scripts = {"plot_identify.py"};
  auto* cmd = app.add_subcommand("identify",
                                 "Fit the identifiable groups of model (6) or (--model two_chamber) of the two-chamber plant to an "
                                 "excitation log; writes "
                                 "DIR/identified.toml, fit.json, fit.csv");
  cmd->add_option("log", opt->log, "log CSV: time_s, current_mA, position_m [, load_pressure_Pa, pressure_A_Pa, pressure_B_Pa]")
      ->required();
  cmd->add_option("--scenario", opt->scenario,
                  "scenario of the axis: A_p, P_s, friction and the nominal plant")
      ->required();
  cmd->add_option("--out", opt->out, "output directory")->required();
  cmd->add_option("--set", opt->sets, "override a scenario key (repeatable)");
  FitOptionFlags flags{cmd};
  param::describe(opt->fit, flags);
  cmd->add_option("--sigmas", opt->sigmas, "half-width of the [montecarlo] box in standard errors")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_flag("--friction", opt->friction,
               "fit the friction curve (33) to a velocity_ramps log (the scenario's [excitation] made it); writes "
               "DIR/friction.json and friction.toml");
  add_plot_options(*cmd, opt->plots);
  cmd->callback([&run, opt] {
    run = [opt] {
      results::check_output_dir(opt->out);
      std::vector<scenario::Override> all, overrides;
      for (const auto& s : opt->sets) all.push_back(scenario::parse_override(s));
      const identify::ExcitationSettings ramps = identify::load_excitation(opt->scenario, all, overrides);
      const scenario::Scenario s = scenario::load_scenario(opt->scenario, overrides);
      try {
        return opt->friction ? run_friction(*opt, ramps, s) : run_groups(*opt, s);
      } catch (const identify::IdentifyError& e) {
        throw scenario::ScenarioError(e.what());  // bad input: exit 2
      }
    };
  });
}

}  // namespace ehs::app
