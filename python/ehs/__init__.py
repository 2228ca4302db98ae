"""ehs: position control of electro-hydraulic servo actuators, from Python.

Pure-Python parts live here (``ehs.plot``: the figures of ``ehs run`` / ``ehs reproduce`` result
directories). Nothing in this file imports compiled code at import time, so ``import ehs.plot``
works with only Debian's python3-matplotlib and python3-numpy. The compiled module ``ehs._core``
(built with pybind11 when CMake finds it) is imported on first use of the names below:

- ``load(source, overrides=None, **kw)``: a Scenario from a file path, TOML text, a dict of keys
  or another Scenario; overrides as ``controller__k4=0`` or ``{"controller.k4": 0}`` (``--set``);
- ``keys()``: every scenario key (name, unit, rule, meaning, default), as ``ehs keys``;
- ``run(scenario)``: a Result with ``.metrics``, ``.trace`` (numpy arrays), ``.status``,
  ``.message`` and ``.dataframe()``;
- ``Controller(scenario)``: the scenario's real-time controller, ``step`` / ``step_many`` / ``reset``;
- ``tune(wn_rad_s, zeta, ...)``: ``ehs tune`` (its JSON as a dict, plus its TOML under "toml");
- ``check(scenario, worst_case=False)``: ``ehs check`` as (DataFrame of the spectral radius along
  the trajectory, dict of its JSON);
- ``montecarlo(scenario, runs, seed, threads=None, client=None)``: ``ehs montecarlo`` as
  (DataFrame of runs.csv, dict of summary.json), on threads or on a dask.distributed Client;
- ``sweep(scenario, key, values)``: ``ehs sweep`` as a DataFrame of sweep.csv;
- ``ScenarioError`` (a ValueError): bad input, with the CLI's message.
"""

import importlib as _importlib
import os as _os

__all__ = ["plot", "load", "keys", "run", "Result", "Controller", "Scenario", "ScenarioError",
           "tune", "check", "montecarlo", "sweep"]

_CORE_NAMES = ("Controller", "Scenario", "ScenarioError")


def _lib():
    try:
        core = _importlib.import_module(__name__ + "._core")
    except ImportError as e:  # pragma: no cover - depends on the build
        raise ImportError(
            "ehs._core is not built: configure with pybind11 (Debian: pybind11-dev python3-dev) and "
            "build the target ehs_python, then use PYTHONPATH=<build>/python") from e
    return core


def __getattr__(name):  # PEP 562: the compiled names, imported on first use
    if name in _CORE_NAMES:
        return getattr(_lib(), name)
    raise AttributeError(f"module 'ehs' has no attribute '{name}'")


def _text(value):
    """A Python value in the form ``--set KEY=VALUE`` takes."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _flatten(d, prefix=""):
    out = []
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out += _flatten(v, key + ".")
        else:
            out.append((key, _text(v)))
    return out


def _overrides(overrides, kw):
    for k in kw:  # a scenario key is section__key; anything else is a mistyped option
        if "__" not in k:
            raise TypeError(f"unexpected keyword argument '{k}' (not an option of this function; a scenario key "
                            f"is written section__key, e.g. controller__k4=0)")
    pairs = _flatten(overrides) if overrides else []
    pairs += [(k.replace("__", "."), _text(v)) for k, v in kw.items()]
    return pairs


def load(source, overrides=None, **kw):
    """A validated Scenario from a path, TOML text, a dict ({"controller.k4": 0} or nested) or a Scenario.

    Overrides are applied after the source, as ``ehs run --set``: a dict ``{"controller.k4": 0}``
    and/or keyword arguments with ``__`` for ``.`` (``controller__k4=0``). Raises ScenarioError.
    """
    core = _lib()
    pairs = _overrides(overrides, kw)
    if isinstance(source, core.Scenario):
        return core.apply_overrides(source, pairs)
    if isinstance(source, dict):
        return core.parse_scenario("", "<dict>", _flatten(source) + pairs)
    if isinstance(source, _os.PathLike):
        return core.load_scenario(_os.fspath(source), pairs)
    if isinstance(source, str):
        if "\n" in source or ("=" in source and not _os.path.exists(source)):
            return core.parse_scenario(source, "<string>", pairs)
        return core.load_scenario(source, pairs)
    raise TypeError(f"ehs.load: expected a path, TOML text, a dict or a Scenario, not {type(source).__name__}")


def keys():
    """Every scenario key as a dict (name, unit, rule, meaning, default, kind), as ``ehs keys``."""
    return _lib().scenario_keys()


class Result:
    """The outcome of ``run``: metrics (dict), trace (dict of numpy arrays), status, message."""

    def __init__(self, raw):
        self.status = raw.status
        self.message = raw.message
        self.metrics = dict(raw.metrics)
        self.trace = dict(raw.trace)
        self.wall_time_s = raw.wall_time_s
        self.samples = raw.samples
        self.check_verdict = raw.check_verdict  # as metrics.json's check_verdict of `ehs run`

    def dataframe(self):
        """The trace as a pandas DataFrame (columns as trace.csv)."""
        import pandas as pd
        return pd.DataFrame({c: self.trace[c] for c in _lib().trace_columns})

    def __repr__(self):
        return f"<ehs.Result {self.status}, steady peak error {self.metrics['steady_peak_error_m']:.4g} m>"


def run(scenario, overrides=None, **kw):
    """Simulates a scenario (a Scenario, or anything ``load`` takes); the GIL is released meanwhile."""
    core = _lib()
    if not isinstance(scenario, core.Scenario) or overrides or kw:
        scenario = load(scenario, overrides, **kw)
    raw = core.run(scenario)
    if raw.check_warning:  # `ehs run` prints it as "ehs: warning: ..."
        import warnings
        warnings.warn(raw.check_warning, RuntimeWarning, stacklevel=2)
    return Result(raw)


# --- design tools: tune, check, montecarlo, sweep (as the CLI's commands) ----------------------

def _whole(value, name, lo, hi):
    """The CLI's rule for a count option: a whole number (an int, not 2.5 or True) in [lo, hi]."""
    import operator
    if isinstance(value, bool):
        raise TypeError(f"{name} must be a whole number, not {value!r}")
    try:
        v = operator.index(value)
    except TypeError:
        raise TypeError(f"{name} must be a whole number (int), not {value!r}") from None
    if not lo <= v <= hi:
        raise _lib().ScenarioError(f"{name}: must be in [{lo}, {hi}] (got {v})")
    return v


def _threads(threads):
    return _cores() if threads is None else _whole(threads, "threads", 1, 4096)


_MAX_SEED = 2 ** 64 - 1
_MAX_RUNS = 10_000_000  # as ehs montecarlo --runs


def _cores():
    return max(1, len(_os.sched_getaffinity(0)) if hasattr(_os, "sched_getaffinity") else (_os.cpu_count() or 1))


def _source(scenario, overrides, kw):
    """(TOML text (str, or a file's bytes), origin, path or None, --set pairs) of a scenario source.

    A path is read as the CLI reads it (its [montecarlo] table included; origin = the path). TOML
    text keeps its [montecarlo] table too (origin "<string>"). A Scenario or a dict is its resolved
    TOML (``Scenario.to_toml()``), which has no [montecarlo] table: the default box applies.
    """
    core = _lib()
    pairs = _overrides(overrides, kw)
    if isinstance(scenario, _os.PathLike) or (isinstance(scenario, str) and "\n" not in scenario
                                               and ("=" not in scenario or _os.path.exists(scenario))):
        path = _os.fspath(scenario)
        core.load_scenario(path, pairs)  # the CLI's message for a missing or bad file
        with open(path, "rb") as fh:  # the bytes, as the CLI reads them (C++ takes bytes as std::string)
            return fh.read(), path, path, pairs
    if isinstance(scenario, str):
        core.parse_scenario(scenario, "<string>", pairs)
        return scenario, "<string>", None, pairs
    s = load(scenario)
    return s.to_toml(), f"<scenario {s.name}>", None, pairs


class _ScenarioFile:
    """A path to the scenario source: the file itself, or a temporary copy of text / a Scenario."""

    def __init__(self, scenario, overrides, kw):
        self.text, self.origin, self.path, self.pairs = _source(scenario, overrides, kw)
        self.is_file = self.path is not None
        self._dir = None

    def __enter__(self):
        if self.path is None:
            import tempfile
            self._dir = tempfile.TemporaryDirectory(prefix="ehs-")
            self.path = _os.path.join(self._dir.name, "scenario.toml")
            with open(self.path, "wb" if isinstance(self.text, bytes) else "w") as fh:
                fh.write(self.text)
        return self

    def __exit__(self, *exc):
        if self._dir is not None:
            self._dir.cleanup()


def _read_csv(text):
    import io
    import pandas as pd
    df = pd.read_csv(io.StringIO(text), float_precision="round_trip", keep_default_na=False,
                     na_values=[""])
    if "message" in df.columns:
        df["message"] = df["message"].astype(str).where(df["message"].notna(), "")
    return df


def tune(wn_rad_s, zeta, scenario=None, *, k3=350.0, k4=1.0, v=0.001, observer_bandwidth_rad_s=2000.0,
         epsilon=0.1, sample_time_s=None, kappa=None, max_current_mA=50.0, max_load_pressure_fraction=0.8):
    """``ehs tune [FILE] --wn W --zeta Z ...``: gains from the sensitivity function's w_n and zeta.

    Returns the dict of ``ehs tune --json`` (k1, k2, ..., the observer conditions of Theorem 2)
    with the text the command prints (TOML to paste into a scenario) under ``"toml"``.
    ``scenario`` (a path) gives the plant, sample time and kappa; ``sample_time_s`` / ``kappa``
    default to the file's (else 1 ms, 0.5). Raises ScenarioError with the CLI's message.
    """
    import json
    import math
    for name, x in (("sample_time_s", sample_time_s), ("kappa", kappa)):
        if x is not None and math.isnan(float(x)):
            raise _lib().ScenarioError(f"tune: {name}: nan is not a value (None = the default)")
    file = "" if scenario is None else _os.fspath(scenario)
    text, js = _lib().tune(float(wn_rad_s), float(zeta), file, float(k3), float(k4), float(v),
                           float(observer_bandwidth_rad_s), float(epsilon),
                           float("nan") if sample_time_s is None else float(sample_time_s),
                           float("nan") if kappa is None else float(kappa), float(max_current_mA),
                           float(max_load_pressure_fraction))
    out = json.loads(js)
    out["toml"] = text
    return out


def check(scenario, worst_case=False, *, overrides=None, random_points=16, seed=1, window=1,
          along_simulated=False, **kw):
    """``ehs check FILE [--worst-case]``: the pre-flight check of a sampled proposed design.

    Returns ``(df, report)``: ``df`` the spectral radius along the trajectory (columns ``t_s``,
    ``spectral_radius``), ``report`` the dict of ``ehs check --json`` (verdict under
    ``report["check"]["verdict"]``: "stable", "marginal" or "unstable"; with ``worst_case`` also
    ``report["worst_case"]``, the worst point of the [montecarlo] box). Raises ScenarioError.
    """
    import json
    import pandas as pd
    core = _lib()
    with _ScenarioFile(scenario, overrides, kw) as f:
        s = core.load_scenario(f.path, f.pairs) if f.is_file else core.parse_scenario(f.text, f.origin, f.pairs)
        js = core.check(s, _whole(window, "window", 1, 1000), bool(along_simulated), f.path if worst_case else "",
                        f.pairs, _whole(random_points, "random_points", 0, 100000), _whole(seed, "seed", 0, _MAX_SEED))
    report = json.loads(js)
    c = report["check"]
    return pd.DataFrame({"t_s": c["radius_times_s"], "spectral_radius": c["radius"]}), report


def _montecarlo_task(text, origin, pairs, seed, first, count):
    """One Dask task: draws first .. first+count-1 on one thread (picklable arguments only)."""
    from ehs import _core
    return _core.montecarlo_draws(text, origin, pairs, count, seed, 1, first, False)["draws"]


def montecarlo(scenario, runs=100, seed=1, threads=None, client=None, *, overrides=None, chunk=None, **kw):
    """``ehs montecarlo FILE --runs N --seed S``: draws from the scenario's [montecarlo] box.

    Returns ``(runs_df, summary)``: the DataFrame of runs.csv (draw, one column per box key, the
    metrics, outcome, message; metrics NaN for refused draws) and the dict of summary.json. Draw i
    depends only on (scenario, overrides, seed, i), so the result is the same row for row for any
    ``threads`` and with ``client``, a ``dask.distributed.Client``: then the draws go to the
    cluster's workers in tasks of ``chunk`` draws (default: about four tasks per worker thread),
    the scenario sent as its TOML text. ``threads`` (local run) defaults to all cores. A path keeps
    its [montecarlo] table; a Scenario object has none (the default box, +-20 %).
    """
    import json
    import time
    core = _lib()
    text, origin, _, pairs = _source(scenario, overrides, kw)
    runs, seed = _whole(runs, "runs", 1, _MAX_RUNS), _whole(seed, "seed", 0, _MAX_SEED)
    if client is None:
        nthreads = _threads(threads)
        r = core.montecarlo_draws(text, origin, pairs, runs, seed, nthreads, 0, True)
        draws, nominal, wall, used = r["draws"], r["nominal"], r["wall_time_s"], r["threads"]
    else:
        t0 = time.perf_counter()
        workers = client.nthreads()
        used = max(1, sum(workers.values()))
        size = int(chunk) if chunk else max(1, -(-runs // (4 * used)))
        futures = [client.submit(_montecarlo_task, text, origin, pairs, seed, first, min(size, runs - first),
                                 pure=False)
                   for first in range(0, runs, size)]
        nominal = core.montecarlo_draws(text, origin, pairs, 0, seed, 1, 0, True)["nominal"]
        draws = [d for part in client.gather(futures) for d in part]
        draws.sort(key=lambda d: d[0])
        wall = time.perf_counter() - t0
    files = core.montecarlo_files(text, origin, pairs, draws, nominal, wall, used)
    return _read_csv(files["runs.csv"].decode()), json.loads(files["summary.json"].decode())


def sweep(scenario, key, values, key2=None, values2=None, *, threads=None, overrides=None, **kw):
    """``ehs sweep FILE --key KEY --values ...``: one run per value (or per pair with key2/values2).

    ``values`` is a sequence of numbers or the CLI's text ("1,2,5", "start:stop:n[:log]").
    Returns the DataFrame of sweep.csv: the key column(s), the metrics, phase lag, error over
    amplitude, the normalised sensitivity (27), outcome and message. Raises ScenarioError.
    """
    core = _lib()

    def as_list(v, option):
        if isinstance(v, str):
            return list(core.parse_sweep_values(v, option))
        return [float(x) for x in v]

    if (key2 is None) != (values2 is None):
        raise core.ScenarioError("--key2 and --values2 go together")
    vals = as_list(values, "--values")
    vals2 = as_list(values2, "--values2") if key2 is not None else []
    nthreads = _threads(threads)
    with _ScenarioFile(scenario, overrides, kw) as f:
        csv = core.sweep(f.path, f.pairs, key, vals, key2 or "", vals2, nthreads)
    df = _read_csv(csv)
    bad = df["check_verdict"].fillna("").astype(str)
    bad = bad[(bad != "") & (bad != "stable")]
    if len(bad):  # as `ehs sweep` (and `ehs run` of one design) warns
        import warnings
        warnings.warn(f"the pre-flight check finds {len(bad)} of the {len(df)} designs not stable "
                      f"(column check_verdict; see ehs.check)", RuntimeWarning, stacklevel=2)
    return df
