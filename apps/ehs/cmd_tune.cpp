// ehs tune [FILE] --wn W --zeta Z [...]: the gain procedure of Section III (steps 1-6), the
// observer conditions of Theorem 2 and the sampled design's discrete gains; TOML to paste into a
// scenario, and JSON (docs/design-tools.md).
#include <fmt/format.h>

#include <fstream>
#include <stdexcept>

#include "commands.hpp"
#include "ehs/analysis/tune.hpp"
#include "ehs/io/scenario.hpp"
#include "ehs/rt/discrete_hgeso.hpp"
#include "ehs/rt/hgeso_controller.hpp"

namespace ehs::app {

namespace {
/// Shortest round-trip text, always a TOML float (350 -> 350.0).
std::string num(double v) {
  std::string t = fmt::format("{}", v);
  if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
  return t;
}
std::string cplx(std::complex<double> z) { return fmt::format("{:.6g}{:+.6g}i", z.real(), z.imag()); }
}  // namespace

void add_tune_command(CLI::App& app, Runner& run) {
  struct Options {
    std::string file, json;
    double wn = 0, zeta = 0;
    double k3 = 350.0, k4 = 1.0, v = 0.001;
    double observer_bandwidth = 2000.0, epsilon = 0.1;
    double sample_time = 0.0, kappa = 0.0;
    analysis::OperatingRange range;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("tune", "Gains from the sensitivity function's w_n and zeta (Section III), observer "
                                         "conditions (Theorem 2), sampled gains; prints TOML for a scenario");
  cmd->add_option("file", opt->file, "scenario file: its plant, sample time, kappa and rated current (optional)");
  cmd->add_option("--wn", opt->wn, "natural frequency w_n of the sensitivity function (27) [rad/s]")->required();
  cmd->add_option("--zeta", opt->zeta, "damping ratio of (27), >= 1 (Step 5: overdamped)")->required();
  cmd->add_option("--k3", opt->k3, "k3 [1/s] (Step 6)")->capture_default_str();
  cmd->add_option("--k4", opt->k4, "k4 of the nonlinear gain (13)")->capture_default_str();
  cmd->add_option("--v", opt->v, "v of (13)")->capture_default_str();
  cmd->add_option("--observer-bandwidth", opt->observer_bandwidth, "observer bandwidth omega_o [rad/s]")->capture_default_str();
  cmd->add_option("--epsilon", opt->epsilon, "epsilon of the HGESO (38)")->capture_default_str();
  cmd->add_option("--sample-time", opt->sample_time, "Ts [s] of the sampled design (default: the file's, else 1 ms)");
  cmd->add_option("--kappa", opt->kappa, "(k3 + k_d) Ts <= kappa (default: the file's, else 0.5)");
  cmd->add_option("--max-current-mA", opt->range.max_current_mA, "operating range of (47)-(48): |u| <= this")
      ->capture_default_str();
  cmd->add_option("--max-load-pressure-fraction", opt->range.max_load_pressure_fraction,
                  "operating range of (47)-(48): |P_L| <= this * P_s")->capture_default_str();
  cmd->add_option("--json", opt->json, "also write everything as JSON to this file");
  cmd->callback([&run, opt] {
    run = [opt] {
      model::PlantParams plant;
      double Ts = 1e-3, kappa = 0.5;
      if (!opt->file.empty()) {
        const io::Scenario s = io::load_scenario(opt->file);
        const rt::HgesoControllerParams p = io::proposed_controller_params(s);
        plant = p.plant;
        Ts = p.axis.sample_time_s;
        kappa = p.kappa;
      }
      if (opt->sample_time > 0.0) Ts = opt->sample_time;
      if (opt->kappa > 0.0) kappa = opt->kappa;
      analysis::SensitivityGains sg;
      try {
        sg = analysis::sensitivity_gains(opt->wn, opt->zeta);
      } catch (const std::invalid_argument& e) {
        throw io::ScenarioError(e.what());
      }
      rt::HgesoControllerParams p;
      p.plant = plant;
      p.gains.k1 = sg.k1_slow;
      p.gains.k2 = sg.k2_fast;
      p.gains.k3 = opt->k3;
      p.gains.k4 = opt->k4;
      p.gains.v = opt->v;
      p.axis.sample_time_s = Ts;
      p.kappa = kappa;
      p.observer.bandwidth_rad_s = opt->observer_bandwidth;
      if (auto e = p.validate(); !e.empty()) throw io::ScenarioError("tune: " + e);
      const rt::HgesoGains hg = rt::HgesoGains::from_bandwidth(opt->observer_bandwidth, opt->epsilon);
      analysis::ObserverConditions oc;
      try {
        oc = analysis::observer_conditions(plant, hg, opt->range);
      } catch (const std::invalid_argument& e) {
        throw io::ScenarioError(std::string("tune: ") + e.what());
      }
      rt::DiscreteHgesoParams dp;
      dp.bandwidth_rad_s = opt->observer_bandwidth;
      const rt::DiscreteHgeso dobs(model::derive_coefficients(plant), dp, Ts);
      const auto Lc = dobs.gains();
      const double kd = p.kd_bound_rad_s();
      const double fastest = std::max(sg.k2_fast, opt->k3 + kd);

      std::string t;
      t += fmt::format("# ehs tune: Section III steps 1-6 with w_n = {} rad/s, zeta = {}\n", opt->wn, opt->zeta);
      t += fmt::format("# (28): k1 k2 = w_n^2 = {:.6g}, k1 + k2 = 2 zeta w_n = {:.6g}. Two solutions: (k1, k2) = "
                       "({:.6g}, {:.6g}) or ({:.6g}, {:.6g}).\n",
                       opt->wn * opt->wn, 2 * opt->zeta * opt->wn, sg.k1_slow, sg.k2_fast, sg.k1_alt, sg.k2_alt);
      t += "# Chosen: k1 <= k2, the inner e2 loop faster than the outer e1 loop (Table I: 300, 500).\n";
      t += fmt::format("# Step 6: k3 between the mechanical poles is enough with the nonlinear gain (13) (Table I: 350);"
                       " k4 and v small (1, 0.001).\n");
      t += fmt::format("# Sampled at Ts = {} s: k_d <= kappa / Ts - k3 = {:.6g} rad/s; fastest error pole {:.6g} rad/s "
                       "= {:.3g} rad per sample; observer / fastest pole = {:.3g} (keep >= 2; `ehs check` decides).\n",
                       Ts, kd, fastest, fastest * Ts, opt->observer_bandwidth / fastest);
      t += "[controller]\n";
      t += fmt::format("k1 = {}\nk2 = {}\nk3 = {}\nk4 = {}\nv = {}\nkappa = {}\n", num(sg.k1_slow), num(sg.k2_fast),
                       num(opt->k3), num(opt->k4), num(opt->v), num(kappa));
      t += "\n[observer]\n";
      t += fmt::format("bandwidth_rad_s = {}\n", num(opt->observer_bandwidth));
      t += fmt::format("# sampled (discrete HGESO at Ts = {} s): Lc = [{}, {}, {}, {}], poles at exp(-omega_o Ts) = {:.6g}\n",
                       Ts, num(Lc[0]), num(Lc[1]), num(Lc[2]), num(Lc[3]), std::exp(-opt->observer_bandwidth * Ts));
      t += "# continuous HGESO (38) with the same poles (use instead of bandwidth_rad_s in sim.mode = \"continuous\"):\n";
      t += fmt::format("# l1 = {}\n# l2 = {}\n# l3 = {}\n# l4 = {}\n# epsilon = {}\n", num(hg.l[0]), num(hg.l[1]),
                       num(hg.l[2]), num(hg.l[3]), num(hg.epsilon));
      t += fmt::format("# Theorem 2: eig(A_eta) = {}, {}, {}, {}; lambda_max(P_eta) = {:.6g} ((51))\n", cplx(oc.eig_A_eta[0]),
                       cplx(oc.eig_A_eta[1]), cplx(oc.eig_A_eta[2]), cplx(oc.eig_A_eta[3]), oc.lambda_max_P);
      t += fmt::format("# gamma_A1 (45) = {:.6g}, gamma_phi (47)-(48) = {:.6g} over |u| <= {} mA, |P_L| <= {} P_s\n",
                       oc.gamma_A1, oc.gamma_phi, opt->range.max_current_mA, opt->range.max_load_pressure_fraction);
      t += fmt::format("# (49) with theta = 1/2: epsilon < {:.6g}: {} for epsilon = {} (largest epsilon with these l_i: {:.6g})\n",
                       oc.epsilon_bound, oc.satisfied ? "satisfied" : "NOT satisfied", opt->epsilon, oc.epsilon_max);
      fmt::print("{}", t);
      if (!opt->json.empty()) {
        std::string P;
        for (std::size_t i = 0; i < 16; ++i) P += (i ? ", " : "") + num(oc.P_eta[i]);
        const std::string j = fmt::format(
            "{{\"wn_rad_s\": {}, \"zeta\": {}, \"k1\": {}, \"k2\": {}, \"k1_alt\": {}, \"k2_alt\": {}, \"k3\": {}, "
            "\"k4\": {}, \"v\": {}, \"sample_time_s\": {}, \"kappa\": {}, \"kd_bound_rad_s\": {}, "
            "\"observer_bandwidth_rad_s\": {}, \"discrete_gains\": [{}, {}, {}, {}], \"l\": [{}, {}, {}, {}], "
            "\"epsilon\": {}, \"eig_A_eta\": [{}], \"P_eta\": [{}], \"lambda_max_P_eta\": {}, \"gamma_A1\": {}, "
            "\"gamma_phi\": {}, \"epsilon_bound\": {}, \"bound_satisfied\": {}, \"epsilon_max\": {}, "
            "\"operating_range\": {{\"max_current_mA\": {}, \"max_load_pressure_fraction\": {}}}}}\n",
            opt->wn, opt->zeta, num(sg.k1_slow), num(sg.k2_fast), num(sg.k1_alt), num(sg.k2_alt), num(opt->k3),
            num(opt->k4), num(opt->v), num(Ts), num(kappa), num(kd), num(opt->observer_bandwidth), num(Lc[0]),
            num(Lc[1]), num(Lc[2]), num(Lc[3]), num(hg.l[0]), num(hg.l[1]), num(hg.l[2]), num(hg.l[3]),
            num(hg.epsilon),
            fmt::format("[{}, {}], [{}, {}], [{}, {}], [{}, {}]", num(oc.eig_A_eta[0].real()), num(oc.eig_A_eta[0].imag()),
                        num(oc.eig_A_eta[1].real()), num(oc.eig_A_eta[1].imag()), num(oc.eig_A_eta[2].real()),
                        num(oc.eig_A_eta[2].imag()), num(oc.eig_A_eta[3].real()), num(oc.eig_A_eta[3].imag())),
            P, num(oc.lambda_max_P), num(oc.gamma_A1), num(oc.gamma_phi), num(oc.epsilon_bound),
            oc.satisfied ? "true" : "false", num(oc.epsilon_max), num(opt->range.max_current_mA),
            num(opt->range.max_load_pressure_fraction));
        std::ofstream out(opt->json, std::ios::binary);
        out << j;
        if (!out) throw std::runtime_error("cannot write " + opt->json);
      }
      return kExitOk;
    };
  });
}

}  // namespace ehs::app
