// SPDX-License-Identifier: BSD-3-Clause
// ehs._core: the compiled part of the Python package (python/ehs). Thin wrappers over the
// entry points of the scenario, results and studies libraries (scenario::load_scenario, scenario::parse_scenario, scenario::apply_overrides, scenario::to_toml,
// scenario::scenario_keys, studies::run_scenario, scenario::make_controller, studies::tune_report, studies::check_scenario,
// studies::worst_case_check, studies::run_montecarlo_text, studies::run_sweep), so that Python sees the same keys,
// rules, messages and numbers as the `ehs` CLI. The C++ work runs with the GIL released. The friendlier API (keyword overrides, DataFrames) is in
// python/ehs/__init__.py.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <optional>
#include <span>
#include <thread>
#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ehs/identify/identify.hpp"
#include "ehs/scenario/controllers.hpp"
#include "ehs/studies/design.hpp"
#include "ehs/studies/montecarlo.hpp"
#include "ehs/results/output.hpp"
#include "ehs/studies/sweep.hpp"
#include "ehs/studies/tune_report.hpp"
#include "ehs/studies/replay.hpp"
#include "ehs/studies/runner.hpp"
#include "ehs/results/trace_columns.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/rt/axis_controller.hpp"
#include "ehs/sim/recorder.hpp"
#include "ehs/sim/run_budget.hpp"

namespace py = pybind11;
using namespace ehs;

namespace {

using OverrideList = std::vector<std::pair<std::string, std::string>>;

std::vector<scenario::Override> to_overrides(const OverrideList& list) {
  std::vector<scenario::Override> out;
  out.reserve(list.size());
  for (const auto& [k, v] : list) out.push_back(scenario::Override{k, v});
  return out;
}

/// The outcome of studies::run_scenario as Python values (built with the GIL held).
struct PyRunResult {
  std::string status;   ///< "completed" or "diverged"
  std::string message;  ///< why a run stopped early (empty if it completed)
  py::dict metrics;
  py::dict trace;
  double wall_time_s = 0.0;
  std::size_t samples = 0;
  std::size_t rejected_samples = 0;
  std::size_t saturated_samples = 0;
  std::string check_verdict;  ///< the pre-flight check's verdict, as `ehs run` records it ("" = not applicable)
  std::string check_warning;  ///< `ehs run`'s warning when the verdict is not "stable" (else empty)
};

/// Runs `work` (no Python inside) on a worker thread with the GIL released, while the calling
/// thread checks Python's signals every 20 ms (PyErr_CheckSignals): on a KeyboardInterrupt (or any
/// signal handler that raises) the work is asked to stop (sim::stop_requested(): runs end within
/// 64 steps, study loops start nothing new), waited for, and the exception is raised. An
/// exception of the work is raised in the caller's thread (pybind11 translates ScenarioError).
/// Interrupts so far: the stop request is process-wide, so a call that another thread's Ctrl-C
/// stopped raises KeyboardInterrupt too instead of returning a cut-short result.
std::atomic<unsigned> g_interrupts{0};

template <class F>
auto interruptible(F&& work) -> decltype(work()) {
  using R = decltype(work());
  const unsigned interrupts_at_start = g_interrupts.load();
  // A stop request still being cleared by an interrupted call would cut this one short: wait it
  // out (counted first, then waited for: an interrupt in between is seen by the count).
  while (sim::stop_requested().load()) {
    py::gil_scoped_release release;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::optional<R> result;
  std::exception_ptr error;
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  std::thread worker;
  {
    py::gil_scoped_release release;
    worker = std::thread([&] {
      try {
        result.emplace(work());
      } catch (...) {
        error = std::current_exception();
      }
      const std::lock_guard<std::mutex> lock(m);
      done = true;
      cv.notify_one();
    });
  }
  bool interrupted = false;
  for (;;) {
    {
      py::gil_scoped_release release;
      std::unique_lock<std::mutex> lock(m);
      if (cv.wait_for(lock, std::chrono::milliseconds(20), [&] { return done; })) break;
    }
    if (!interrupted && PyErr_CheckSignals() != 0) {
      interrupted = true;
      sim::stop_requested().store(true);  // before the count: see the wait at the start
      ++g_interrupts;
    }
  }
  {
    py::gil_scoped_release release;
    worker.join();
  }
  if (interrupted) {
    sim::stop_requested().store(false);
    throw py::error_already_set();
  }
  if (g_interrupts.load() != interrupts_at_start) {  // stopped by another thread's interrupt
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  if (error) std::rethrow_exception(error);
  return std::move(*result);
}

PyRunResult run(const scenario::Scenario& s) {
  std::string verdict, warning;
  studies::RunOutcome o = interruptible([&] {
    studies::RunOutcome r = studies::run_scenario(s);
    verdict = studies::run_check_verdict(s, r.result, warning);  // as `ehs run` (docs/design-tools.md)
    return r;
  });
  PyRunResult r;
  r.check_verdict = verdict;
  r.check_warning = warning;
  r.status = o.result.status == sim::RunStatus::Completed ? "completed" : "diverged";
  r.message = o.result.message;
  // The entries of metrics.json, from the function that writes it (results::metrics_json; a number
  // metrics.json leaves out because it is not finite is NaN here), and ehs run's check_verdict.
  const results::JsonObject j = results::metrics_json(o.metrics, o.result.stats, s, o.wall_time_s);
  for (const auto& [k, v] : j.strings) r.metrics[py::str(k)] = v;
  for (const auto& [k, v] : j.numbers) r.metrics[py::str(k)] = std::isfinite(v) ? v : std::nan("");
  {
    std::string warning;
    std::string verdict;
    {
      py::gil_scoped_release release;
      verdict = studies::run_check_verdict(s, o.result, warning);
    }
    if (!verdict.empty()) r.metrics["check_verdict"] = verdict;
    r.check_warning = warning;
  }
  const auto& rows = o.result.trace;
  const auto n = static_cast<py::ssize_t>(rows.size());
  const std::size_t trace_columns = results::trace_column_count(s);
  for (std::size_t c = 0; c < trace_columns; ++c) {
    py::array_t<double> col(n);
    auto w = col.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) w(i) = sim::trace_value(rows[static_cast<std::size_t>(i)], c);
    r.trace[py::str(sim::kTraceColumns[c])] = std::move(col);
  }
  r.wall_time_s = o.wall_time_s;
  r.samples = o.result.stats.samples;
  r.rejected_samples = o.result.stats.rejected_samples;
  r.saturated_samples = o.result.stats.saturated_samples;
  return r;
}

/// Fills AxisInput's described fields from Python keyword arguments (numbers and the flag);
/// time_s and position_m come positionally, so they are skipped here.
struct InputFromKwargs {
  const py::dict& given;
  std::size_t used;
  std::vector<std::string> names{};
  void number(double& x, const param::Info& i, const param::Range&) {
    const std::string n(i.name);
    names.push_back(n);
    if (n == "time_s" || n == "position_m" || !given.contains(n)) return;
    x = given[py::str(n)].cast<double>();
    ++used;
  }
  void flag(bool& b, const param::Info& i) {
    const std::string n(i.name);
    names.push_back(n);
    if (!given.contains(n)) return;
    b = given[py::str(n)].cast<bool>();
    ++used;
  }
  void refuse_unknown() const {
    if (used == given.size()) return;
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    for (const auto& [k, v] : given) {
      const std::string n = py::str(k);
      if (std::find(names.begin(), names.end(), n) == names.end() || n == "time_s" || n == "position_m")
        throw py::value_error("Controller: unknown input field '" + n + "' (the fields of ehs_rt_input: " + list + ")");
    }
  }
};

/// Fills AxisInput's described fields (but time_s, position_m) from columns at row i; no allocation.
struct InputFromColumns {
  const std::vector<std::pair<std::string, const double*>>& cols;
  std::size_t i;
  const double* find(const param::Info& info) const {
    for (const auto& [n, p] : cols) {
      if (n == info.name) return p;
    }
    return nullptr;
  }
  void number(double& x, const param::Info& info, const param::Range&) {
    if (info.name == std::string_view("time_s") || info.name == std::string_view("position_m")) return;
    if (const double* p = find(info)) x = p[i];
  }
  void flag(bool& b, const param::Info& info) {
    if (const double* p = find(info)) b = p[i] != 0.0;
  }
};

py::dict output_dict(rt::Status st, const rt::AxisOutput& out, std::span<const rt::DiagnosticInfo> info) {
  py::dict d;
  d["current_mA"] = out.current_mA;
  d["reference_m"] = out.reference_m;
  d["status"] = std::string(rt::status_name(st));
  d["status_code"] = static_cast<int>(st);
  d["k_d"] = out.k_d;
  py::dict diag;
  for (std::size_t k = 0; k < info.size(); ++k) diag[py::str(std::string(info[k].name))] = out.diagnostics[k];
  d["diagnostics"] = diag;
  return d;
}

/// A sampled controller of a scenario (any controller.type), stepped from Python.
class PyController {
 public:
  explicit PyController(const scenario::Scenario& s) : type_(s.controller.type), c_(scenario::make_controller(s)) {}

  /// One sample. The input is AxisInput, field by field from its description (the C ABI's
  /// ehs_rt_input): time_s, position_m, load_pressure_Pa positionally or by name, every other
  /// described field (setpoint_m and its derivatives, enabled) by name; a field not given keeps
  /// its default (NaN = not given, enabled). The output is all of AxisOutput.
  py::dict step(double time_s, double position_m, double load_pressure_Pa, const py::kwargs& fields) {
    rt::AxisInput in;
    in.time_s = time_s;
    in.position_m = position_m;
    in.load_pressure_Pa = load_pressure_Pa;
    InputFromKwargs from{fields, 0};
    in.describe(from);
    from.refuse_unknown();
    rt::AxisOutput out;
    const rt::Status st = c_->step(in, out);
    return output_dict(st, out, c_->diagnostics());
  }

  /// Steps over arrays of samples (GIL released). Any described input field may be an array as long
  /// as times_s (setpoint_m=..., enabled=...). Returns the currents [mA], or with full=True a dict of
  /// arrays: current_mA, reference_m, status (the codes of ehs_rt.h), k_d, diagnostics={name: array}.
  py::object step_many(const py::array_t<double, py::array::c_style | py::array::forcecast>& times_s,
                       const py::array_t<double, py::array::c_style | py::array::forcecast>& positions_m,
                       const py::object& load_pressures_Pa, bool full, const py::kwargs& fields) {
    if (times_s.ndim() != 1 || positions_m.ndim() != 1 || times_s.shape(0) != positions_m.shape(0))
      throw py::value_error("step_many: times_s and positions_m must be 1-D arrays of the same length");
    const py::ssize_t n = times_s.shape(0);
    using Arr = py::array_t<double, py::array::c_style | py::array::forcecast>;
    // Every other described field given as an array: its column, in the description's order.
    std::vector<std::pair<std::string, Arr>> columns;
    if (!load_pressures_Pa.is_none()) columns.emplace_back("load_pressure_Pa", Arr::ensure(load_pressures_Pa));
    for (const auto& [k, v] : fields) {
      const std::string name = py::str(k);
      if (name == "load_pressure_Pa") throw py::value_error("step_many: load_pressure_Pa given twice");
      columns.emplace_back(name, Arr::ensure(v));
    }
    for (const auto& [name, a] : columns) {
      if (!a || a.ndim() != 1 || a.shape(0) != n)
        throw py::value_error("step_many: " + name + " must be a 1-D array as long as times_s");
    }
    {
      rt::AxisInput probe;
      py::dict names;
      for (const auto& [name, a] : columns) names[py::str(name)] = 0.0;
      InputFromKwargs check{names, 0};
      probe.describe(check);
      check.refuse_unknown();
    }
    const std::size_t nd = c_->diagnostics().size();
    py::array_t<double> currents(n), reference(n), kd(n);
    py::array_t<std::int32_t> status(n);
    std::vector<py::array_t<double>> diag;
    for (std::size_t k = 0; k < nd; ++k) diag.emplace_back(n);
    const double* t = times_s.data();
    const double* y = positions_m.data();
    std::vector<std::pair<std::string, const double*>> cols;
    for (const auto& [name, a] : columns) cols.emplace_back(name, a.data());
    double* u = currents.mutable_data();
    double* r = reference.mutable_data();
    double* g = kd.mutable_data();
    std::int32_t* st = status.mutable_data();
    std::vector<double*> dp;
    for (auto& a : diag) dp.push_back(a.mutable_data());
    {
      py::gil_scoped_release release;
      for (py::ssize_t i = 0; i < n; ++i) {
        rt::AxisOutput out;  // fresh each sample, as step() (a disabled sample leaves k_d unwritten)
        rt::AxisInput in;
        in.time_s = t[i];
        in.position_m = y[i];
        InputFromColumns from{cols, static_cast<std::size_t>(i)};
        in.describe(from);
        const rt::Status s = c_->step(in, out);
        u[i] = out.current_mA;
        r[i] = out.reference_m;
        g[i] = out.k_d;
        st[i] = static_cast<std::int32_t>(s);
        for (std::size_t k = 0; k < nd; ++k) dp[k][i] = out.diagnostics[k];
      }
    }
    if (!full) return currents;
    py::dict d;
    d["current_mA"] = currents;
    d["reference_m"] = reference;
    d["status"] = status;
    d["k_d"] = kd;
    const auto info = c_->diagnostics();
    py::dict named;  // as step()'s: the output's k_d (0 when disabled) and the diagnostic k_d differ
    for (std::size_t k = 0; k < nd; ++k) named[py::str(std::string(info[k].name))] = diag[k];
    d["diagnostics"] = named;
    return d;
  }

  /// The names, units and meanings of the controller's diagnostics.
  [[nodiscard]] py::list diagnostics() const {
    py::list l;
    for (const auto& i : c_->diagnostics()) {
      py::dict d;
      d["name"] = std::string(i.name);
      d["unit"] = std::string(i.unit);
      d["meaning"] = std::string(i.meaning);
      l.append(std::move(d));
    }
    return l;
  }

  void reset() { c_->reset(); }
  [[nodiscard]] double sample_time_s() const { return c_->sample_time_s(); }
  [[nodiscard]] const std::string& type() const { return type_; }

 private:
  std::string type_;
  std::unique_ptr<rt::AxisController> c_;
};

// --- identification (docs/identification.md) ---------------------------------------------------

/// The fit's settings from a dict keyed by their described names (identify::FitOptions::describe,
/// as the CLI's --segment-s ...); an unknown name is refused naming the known ones.
struct FitOptionsFromDict {
  const py::dict* d;
  std::size_t used = 0;
  std::string names;
  template <class T>
  void take(T& x, const param::Info& i) {
    names += (names.empty() ? "" : ", ") + std::string(i.name);
    const py::str key(std::string(i.name));
    if (!d->contains(key)) return;
    ++used;
    try {
      x = (*d)[key].cast<T>();
    } catch (const py::cast_error&) {
      throw scenario::ScenarioError(
          "identify." + std::string(i.name) + ": must be a " +
          (std::is_same_v<T, bool> ? "bool"
                                   : (std::is_same_v<T, int> ? "int" : (std::is_same_v<T, std::string> ? "str" : "number"))));
    }
  }
  void number(double& x, const param::Info& i, const param::Range&) { take(x, i); }
  void integer(int& x, const param::Info& i, const param::Range&) { take(x, i); }
  void flag(bool& x, const param::Info& i) { take(x, i); }
  template <class E>
  void choice(E& x, const param::Info& i, const param::Choices<E>& c) {
    std::string v = c.name_of(x);
    take(v, i);
    if (!c.parse(v, x)) {
      throw scenario::ScenarioError("identify." + std::string(i.name) + ": must be " + c.text() + " (got \"" + v +
                                    "\")");
    }
  }
};

identify::FitOptions fit_options_of(const py::dict& d) {
  identify::FitOptions o;
  FitOptionsFromDict r{&d, 0, {}};
  param::describe(o, r);
  if (r.used != d.size()) {
    for (const auto& [k, v] : d) {
      const std::string key = py::str(k);
      if ((", " + r.names + ", ").find(", " + key + ", ") == std::string::npos)
        throw scenario::ScenarioError("identify." + key + ": unknown setting (the settings: " + r.names + ")");
    }
  }
  return o;
}

/// `ehs identify`: the log (CSV text, read as the CLI reads a file) fitted to the scenario's axis;
/// the files it writes, as text. An unusable log or group raises ScenarioError (the CLI's exit 2).
py::dict identify_axis(const scenario::Scenario& s, const std::string& log_csv, const std::string& origin,
                       const py::dict& fit, double sigmas) {
  std::string toml, json, csv;
  const identify::FitOptions o = fit_options_of(fit);
  {
    py::gil_scoped_release release;
    try {
      const identify::AxisLog log = identify::parse_axis_log(log_csv, origin);
      if (!(sigmas >= 0.0 && sigmas <= 100.0)) throw identify::IdentifyError("identify: sigmas must be in [0, 100]");
      const identify::Identification id = identify::identify_axis(log, s, o, origin);
      toml = identify::identified_toml(id, sigmas);
      json = identify::fit_json(id, sigmas);
      csv = identify::fit_csv(id, log);
    } catch (const identify::IdentifyError& e) {
      throw scenario::ScenarioError(e.what());
    }
  }
  py::dict d;
  d["identified_toml"] = toml;
  d["fit_json"] = json;
  d["fit_csv"] = csv;
  return d;
}

/// `ehs replay` of a log's CSV text: the files it writes (as text) and its counts.
py::dict replay(const scenario::Scenario& s, const std::string& log_csv, const std::string& origin,
                const std::vector<std::string>& columns, bool adc, bool nominal_times) {
  studies::ReplayOptions o;
  o.adc = adc;
  o.nominal_times = nominal_times;
  for (const auto& c : columns) studies::add_column_rename(o, c);
  studies::ReplayResult r;
  {
    py::gil_scoped_release release;
    r = studies::run_replay_text(s, log_csv, origin, o);
  }
  py::dict files;
  for (const auto& f : r.files) files[py::str(f.relative_path)] = f.content;
  py::dict d;
  d["files"] = files;
  d["rows"] = r.rows;
  d["accepted"] = r.accepted;
  d["non_finite"] = r.non_finite;
  d["ok"] = r.ok();
  return d;
}

// --- design tools ---------------------------------------------------------------------------

/// The `ehs check` report of a scenario (and of the worst point of its file's box) as its --json text.
std::string check(const scenario::Scenario& s, std::size_t window, bool along_simulated, const std::string& worst_case_file,
                  const OverrideList& overrides, std::size_t random_points, std::uint64_t seed) {
  const auto o = to_overrides(overrides);
  return interruptible([&] {
    analysis::SampledCheckOptions co;
    co.window = window;
    co.along_reference = !along_simulated;
    const analysis::SampledCheckReport r = studies::check_scenario(s, co);
    if (worst_case_file.empty()) return studies::check_json(s, r);
    const studies::WorstCase w = studies::worst_case_check(worst_case_file, o, random_points, seed);
    return studies::check_json(s, r, &w);
  });
}

/// A Monte Carlo draw as a picklable tuple: (index, values, outcome, message, metrics).
using DrawRecord = py::tuple;
constexpr const char* kMetricNames[] = {"peak_error_m",       "steady_peak_error_m", "rms_error_m",
                                        "steady_rms_error_m", "max_abs_current_mA",  "current_total_variation_mA",
                                        "duration_s"};
constexpr double analysis::TrackingMetrics::*kMetricMembers[] = {
    &analysis::TrackingMetrics::peak_error_m,       &analysis::TrackingMetrics::steady_peak_error_m,
    &analysis::TrackingMetrics::rms_error_m,        &analysis::TrackingMetrics::steady_rms_error_m,
    &analysis::TrackingMetrics::max_abs_current_mA, &analysis::TrackingMetrics::current_total_variation_mA,
    &analysis::TrackingMetrics::duration_s};

DrawRecord to_record(const studies::DrawResult& d) {
  py::dict m;
  for (std::size_t k = 0; k < std::size(kMetricNames); ++k) m[kMetricNames[k]] = d.metrics.*kMetricMembers[k];
  return py::make_tuple(d.index, d.values, std::string(studies::outcome_name(d.outcome)), d.message, m);
}

studies::DrawResult from_record(const py::handle& h) {
  const auto t = h.cast<py::tuple>();
  if (t.size() != 5) throw py::value_error("a Monte Carlo draw record is (index, values, outcome, message, metrics)");
  studies::DrawResult d;
  d.index = t[0].cast<std::uint64_t>();
  d.values = t[1].cast<std::vector<double>>();
  const auto outcome = t[2].cast<std::string>();
  if (outcome == "ok") d.outcome = studies::DrawOutcome::Ok;
  else if (outcome == "diverged") d.outcome = studies::DrawOutcome::Diverged;
  else if (outcome == "refused") d.outcome = studies::DrawOutcome::Refused;
  else throw py::value_error("unknown draw outcome '" + outcome + "'");
  d.message = t[3].cast<std::string>();
  const auto m = t[4].cast<py::dict>();
  for (std::size_t k = 0; k < std::size(kMetricNames); ++k) d.metrics.*kMetricMembers[k] = m[kMetricNames[k]].cast<double>();
  return d;
}

/// Draws first .. first + runs - 1 of the study (and the nominal run if asked) as records.
py::dict montecarlo_draws(const std::string& text, const std::string& origin, const OverrideList& overrides,
                          std::size_t runs, std::uint64_t seed, unsigned threads, std::uint64_t first, bool nominal) {
  const auto ov = to_overrides(overrides);
  studies::MonteCarloResult r = interruptible([&] {
    studies::MonteCarloOptions o;
    o.runs = runs;
    o.seed = seed;
    o.threads = std::max(1u, threads);
    return studies::run_montecarlo_text(text, origin, ov, o, first, nominal);
  });
  py::list draws;
  for (const auto& d : r.draws) draws.append(to_record(d));
  py::list keys;
  for (const auto& g : r.box.ranges) keys.append(g.key);
  py::dict out;
  out["keys"] = keys;
  out["draws"] = draws;
  out["nominal"] = nominal ? py::object(to_record(r.nominal)) : py::object(py::none());
  out["wall_time_s"] = r.wall_time_s;
  out["threads"] = r.threads;
  return out;
}

/// runs.csv and summary.json (the text `ehs montecarlo` writes) of gathered draw records.
py::dict montecarlo_files(const std::string& text, const std::string& origin, const OverrideList& overrides,
                          const py::list& draws, const py::handle& nominal, double wall_time_s, unsigned threads) {
  studies::MonteCarloResult r;
  r.file = origin;
  r.base_overrides = to_overrides(overrides);
  for (const auto& h : draws) r.draws.push_back(from_record(h));
  r.nominal = from_record(nominal);
  r.wall_time_s = wall_time_s;
  r.threads = threads;
  std::vector<results::OutputFile> files;
  {
    py::gil_scoped_release release;
    r.box = studies::parse_montecarlo_box(text, origin, scenario::parse_scenario(text, origin, r.base_overrides));
    for (const auto& d : r.draws) {
      if (d.values.size() != r.box.ranges.size())
        throw scenario::ScenarioError("montecarlo: a draw has " + std::to_string(d.values.size()) + " values, the box " +
                                std::to_string(r.box.ranges.size()) + " ranges");
    }
    files = studies::montecarlo_files(r);
  }
  py::dict out;
  for (const auto& f : files) out[py::str(f.relative_path)] = py::bytes(f.content);
  return out;
}

/// sweep.csv (the text `ehs sweep` writes) of a sweep of the scenario file.
std::string sweep(const std::string& file, const OverrideList& overrides, const std::string& key,
                  const std::vector<double>& values, const std::string& key2, const std::vector<double>& values2,
                  unsigned threads) {
  if (values.empty()) throw scenario::ScenarioError("sweep: no values of " + key);
  if (!key2.empty() && values2.empty()) throw scenario::ScenarioError("sweep: no values of " + key2);
  const auto ov = to_overrides(overrides);
  const studies::SweepResult r = interruptible(
      [&] { return studies::run_sweep(file, ov, key, values, key2, values2, std::max(1u, threads)); });
  py::gil_scoped_release release;
  for (const auto& f : studies::sweep_files(r)) {
    if (f.relative_path == "sweep.csv") return f.content;
  }
  return {};
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "ehs compiled core: scenarios, runs and real-time controllers (see the ehs package)";
  py::register_exception<scenario::ScenarioError>(m, "ScenarioError", PyExc_ValueError);

  py::class_<scenario::Scenario>(m, "Scenario", "A resolved, validated scenario (one TOML file's run).")
      .def_property_readonly("name", [](const scenario::Scenario& s) { return s.name; }, "scenario.name")
      .def_property_readonly("controller_type", [](const scenario::Scenario& s) { return s.controller.type; },
                             "controller.type")
      .def("to_toml", [](const scenario::Scenario& s) { return scenario::to_toml(s); },
           "The fully resolved scenario as TOML text (what scenario.toml of a run holds).")
      .def("copy", [](const scenario::Scenario& s) { return scenario::Scenario(s); }, "An independent copy.")
      .def("__repr__", [](const scenario::Scenario& s) { return "<ehs.Scenario '" + s.name + "'>"; });

  m.def(
      "load_scenario",
      [](const std::string& path, const OverrideList& o) { return scenario::load_scenario(path, to_overrides(o)); },
      py::arg("path"), py::arg("overrides") = OverrideList{},
      "Loads a scenario file and applies (key, value) overrides as --set does.");
  m.def(
      "parse_scenario",
      [](const std::string& text, const std::string& origin, const OverrideList& o) {
        return scenario::parse_scenario(text, origin, to_overrides(o));
      },
      py::arg("text"), py::arg("origin") = "<string>", py::arg("overrides") = OverrideList{},
      "Parses TOML text as a scenario file named `origin` in messages.");
  m.def(
      "apply_overrides",
      [](const scenario::Scenario& s, const OverrideList& o) {
        scenario::Scenario c = s;
        scenario::apply_overrides(c, to_overrides(o));
        return c;
      },
      py::arg("scenario"), py::arg("overrides"), "A copy of the scenario with (key, value) overrides applied.");
  m.def(
      "scenario_keys",
      [] {
        py::list out;
        for (const auto& k : scenario::scenario_keys()) {
          py::dict d;
          d["name"] = k.key;
          d["unit"] = k.unit;
          d["rule"] = k.rule;
          d["meaning"] = k.meaning;
          d["default"] = k.default_value;
          d["kind"] = k.kind;
          d["choices"] = k.choices;
          out.append(std::move(d));
        }
        return out;
      },
      "Every scenario key: dicts with name, unit, rule, meaning, default, kind, choices (as `ehs keys`).");

  py::class_<PyRunResult>(m, "RunResult", "The outcome of one run.")
      .def_readonly("status", &PyRunResult::status, "'completed' or 'diverged'")
      .def_readonly("message", &PyRunResult::message, "why the run stopped early (empty if completed)")
      .def_readonly("metrics", &PyRunResult::metrics, "tracking metrics (the numbers of metrics.json)")
      .def_readonly("trace", &PyRunResult::trace, "trace columns (as trace.csv) as numpy arrays")
      .def_readonly("wall_time_s", &PyRunResult::wall_time_s)
      .def_readonly("samples", &PyRunResult::samples)
      .def_readonly("rejected_samples", &PyRunResult::rejected_samples)
      .def_readonly("saturated_samples", &PyRunResult::saturated_samples)
      .def_readonly("check_verdict", &PyRunResult::check_verdict,
                    "the pre-flight check's verdict as `ehs run` records it in metrics.json ('' = not applicable)")
      .def_readonly("check_warning", &PyRunResult::check_warning, "`ehs run`'s warning when the verdict is not stable");
  m.def("run", &run, py::arg("scenario"),
        "Simulates the scenario (the GIL is released while it runs). Raises ScenarioError on settings "
        "the simulator refuses; divergence is reported in .status.");
  m.attr("trace_columns") = [] {
    py::list l;
    for (std::size_t c = 0; c < sim::kBaseTraceColumnCount; ++c) l.append(sim::kTraceColumns[c]);
    return l;
  }();

  m.def(
      "tune",
      [](double wn, double zeta, const std::string& file, double k3, double k4, double v, double bw, double epsilon,
         double Ts, double kappa, double max_current_mA, double max_pl_fraction) {
        studies::TuneRequest q;
        q.file = file;
        q.wn_rad_s = wn;
        q.zeta = zeta;
        q.k3 = k3;
        q.k4 = k4;
        q.v = v;
        q.observer_bandwidth_rad_s = bw;
        q.epsilon = epsilon;
        q.sample_time_s = Ts;
        q.kappa = kappa;
        q.range.max_current_mA = max_current_mA;
        q.range.max_load_pressure_fraction = max_pl_fraction;
        studies::TuneReport rep;
        {
          py::gil_scoped_release release;
          rep = studies::tune_report(q);
        }
        return py::make_tuple(rep.toml, rep.json);
      },
      py::arg("wn_rad_s"), py::arg("zeta"), py::arg("file") = std::string(), py::arg("k3") = studies::TuneRequest{}.k3,
      py::arg("k4") = studies::TuneRequest{}.k4, py::arg("v") = studies::TuneRequest{}.v,
      py::arg("observer_bandwidth_rad_s") = studies::TuneRequest{}.observer_bandwidth_rad_s,
      py::arg("epsilon") = studies::TuneRequest{}.epsilon, py::arg("sample_time_s") = studies::TuneRequest{}.sample_time_s, py::arg("kappa") = studies::TuneRequest{}.kappa,
      py::arg("max_current_mA") = analysis::OperatingRange{}.max_current_mA,
      py::arg("max_load_pressure_fraction") = analysis::OperatingRange{}.max_load_pressure_fraction,
      "`ehs tune`: (TOML text it prints, JSON text of --json). sample_time_s/kappa NaN = the file's (else 1 ms, 0.5).");
  m.def("check", &check, py::arg("scenario"), py::arg("window") = analysis::SampledCheckOptions{}.window,
        py::arg("along_simulated") = false, py::arg("worst_case_file") = std::string(),
        py::arg("overrides") = OverrideList{}, py::arg("random_points") = 16, py::arg("seed") = 1,
        "`ehs check`: the report as its --json text; with worst_case_file (the scenario file and its --set "
        "overrides) also the worst point of the file's [montecarlo] box.");
  m.def("identify", &identify_axis, py::arg("scenario"), py::arg("log_csv"), py::arg("origin") = "<log>",
        py::arg("fit") = py::dict(), py::arg("sigmas") = 3.0,
        "`ehs identify`: the log's CSV text fitted to the scenario's axis (GIL released); fit: the fit's settings "
        "by name (segment_s, validation_fraction, ...: ehs identify's options); dict(identified_toml, fit_json, "
        "fit_csv) of the files the CLI writes.");
  m.def("replay", &replay, py::arg("scenario"), py::arg("log_csv"), py::arg("origin") = "<log>",
        py::arg("columns") = std::vector<std::string>{}, py::arg("adc") = false, py::arg("nominal_times") = false,
        "`ehs replay`: the scenario's controller over the log's CSV text (GIL released); dict(files, rows, "
        "accepted, non_finite, ok) with files the text of replay.csv, replay.columns.json, summary.json.");
  m.def("montecarlo_draws", &montecarlo_draws, py::arg("text"), py::arg("origin"), py::arg("overrides"),
        py::arg("runs"), py::arg("seed"), py::arg("threads") = 1, py::arg("first") = 0, py::arg("nominal") = true,
        "Draws first .. first+runs-1 of the Monte Carlo study of TOML text (GIL released): dict(keys, draws, "
        "nominal, wall_time_s, threads); a draw is a picklable (index, values, outcome, message, metrics) record "
        "that depends only on (text, overrides, seed, index).");
  m.def("montecarlo_files", &montecarlo_files, py::arg("text"), py::arg("origin"), py::arg("overrides"),
        py::arg("draws"), py::arg("nominal"), py::arg("wall_time_s"), py::arg("threads"),
        "The files `ehs montecarlo` writes (runs.csv, summary.json, summary.md) of gathered draw records, as bytes.");
  m.def("parse_sweep_values", &studies::parse_sweep_values, py::arg("text"), py::arg("option"),
        "Values as `ehs sweep --values` reads them: \"1,2,5\", \"start:stop:n\" or \"start:stop:n:log\".");
  m.def("sweep", &sweep, py::arg("file"), py::arg("overrides"), py::arg("key"), py::arg("values"),
        py::arg("key2") = std::string(), py::arg("values2") = std::vector<double>{}, py::arg("threads") = 1,
        "`ehs sweep` of a scenario file: the text of its sweep.csv (GIL released).");

  py::class_<PyController>(m, "Controller",
                           "The sampled controller of a scenario (any controller.type). One thread at a time "
                           "per controller (step_many runs without the GIL).")
      .def(py::init<const scenario::Scenario&>(), py::arg("scenario"))
      .def("step", &PyController::step, py::arg("time_s"), py::arg("position_m"),
           py::arg("load_pressure_Pa") = rt::AxisInput::kNotGiven,
           "One sample; the other fields of ehs_rt_input by name (setpoint_m, setpoint_velocity_m_s, "
           "setpoint_acceleration_m_s2, setpoint_jerk_m_s3, enabled). Returns dict(current_mA, reference_m, "
           "status, status_code, k_d, diagnostics={name: value}).")
      .def("step_many", &PyController::step_many, py::arg("times_s"), py::arg("positions_m"),
           py::arg("load_pressures_Pa") = py::none(), py::kw_only(), py::arg("full") = false,
           "Steps over arrays of samples (GIL released); other input fields as arrays by name. Returns the "
           "currents [mA] as a numpy array, or with full=True a dict of arrays (current_mA, reference_m, status "
           "codes, k_d, diagnostics={name: array}).")
      .def("diagnostics", &PyController::diagnostics, "The controller's diagnostics: name, unit, meaning.")
      .def("reset", &PyController::reset, "Back to the state before the first sample.")
      .def_property_readonly("sample_time_s", &PyController::sample_time_s)
      .def_property_readonly("type", &PyController::type);
}
