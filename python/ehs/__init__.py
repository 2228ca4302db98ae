# SPDX-License-Identifier: BSD-3-Clause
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
- ``identify(log, scenario)``: ``ehs identify`` (docs/identification.md) of a log (a CSV path, a
  DataFrame or a dict of columns) as an Identification (groups, fit, identified scenario);
- ``ScenarioError`` (a ValueError): bad input, with the CLI's message;
- ``data_path(*parts)``: the shipped scenarios (``data_path("paper", "fig1_sine.toml")``), wherever
  ehs is installed, in the build tree and in the source tree;
- ``__version__``: ehs's version (``ehs --version``).

Example
-------
>>> import ehs
>>> r = ehs.run(ehs.data_path("paper", "fig1_sine.toml"))
>>> r.metrics["steady_peak_error_m"]          # doctest: +SKIP
2.59...e-06
>>> df = r.to_pandas()                        # time as the index
>>> figs = ehs.plot.run_figures(r)            # doctest: +SKIP
"""

import importlib as _importlib
import os as _os


def _source_tree_version():
    """project(ehs VERSION x.y.z) of the CMakeLists.txt two folders up (python/ehs in a checkout)."""
    import re
    path = _os.path.join(_os.path.dirname(_os.path.abspath(__file__)), _os.pardir, _os.pardir, "CMakeLists.txt")
    try:
        with open(path, encoding="utf-8") as fh:
            m = re.search(r"project\(ehs\s+VERSION\s+([0-9]+\.[0-9]+\.[0-9]+)", fh.read())
    except OSError:
        m = None
    return m.group(1) if m else "unknown"


try:  # written by CMake from project(VERSION) (cmake/_version.py.in), in the build tree and installed
    from ._version import __version__
except ImportError:  # the source tree's python/ehs, used without a build (scripts/plot_results.py)
    __version__ = _source_tree_version()

__all__ = ["plot", "load", "keys", "run", "Result", "Controller", "Scenario", "ScenarioError",
           "tune", "check", "montecarlo", "sweep", "data_path", "identify", "Identification",
           "replay", "Replay"]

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
    if name == "plot":  # ehs.plot without importing it first (matplotlib only when asked for)
        return _importlib.import_module(__name__ + ".plot")
    raise AttributeError(f"module 'ehs' has no attribute '{name}'")


def __dir__():
    """The public API (``__all__`` and ``__version__``), the compiled names included."""
    return sorted(set(__all__) | {"__version__"})


def _data_dir():
    try:  # written by CMake (cmake/_paths.py.in): the build tree's scenarios, or the installed ones
        from ._paths import DATA_DIR
        return DATA_DIR
    except ImportError:  # the source tree's python/ehs: scenarios/ two folders up
        return _os.path.normpath(_os.path.join(_os.path.dirname(_os.path.abspath(__file__)),
                                               _os.pardir, _os.pardir, "scenarios"))


def data_path(*parts):
    """The path of the scenarios shipped with ehs, or of a file or folder below it.

    Installed, the scenarios are in ``<prefix>/share/ehs/scenarios`` (found relative to the
    package, so a moved prefix works); in the build tree and in a source checkout they are the
    checkout's ``scenarios/``. The paper's scenarios are under ``paper/``.

    Parameters
    ----------
    *parts : str
        Path components below the scenarios directory, e.g. ``"paper", "fig1_sine.toml"``.

    Returns
    -------
    str
        An absolute path that exists.

    Raises
    ------
    FileNotFoundError
        If the scenarios directory, or the file named by ``parts``, is not there.

    Examples
    --------
    >>> import ehs, os
    >>> os.path.isdir(ehs.data_path("paper"))
    True
    >>> s = ehs.load(ehs.data_path("paper", "fig1_sine.toml"), controller__k4=0.0)
    """
    base = _data_dir()
    path = _os.path.join(base, *parts)
    if not _os.path.exists(path):
        what = "the scenarios directory" if not parts else "no such file below the scenarios directory"
        raise FileNotFoundError(f"ehs.data_path: {what}: {path} (ehs {__version__} at {_os.path.dirname(__file__)})")
    return path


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
    """A validated Scenario from a file, TOML text, a dict of keys or another Scenario.

    The scenario is loaded and validated as ``ehs run FILE --set ...`` does it: the same keys
    (``ehs.keys()``, docs/scenario-keys.md), rules and messages.

    Parameters
    ----------
    source : str, os.PathLike, dict or Scenario
        A path to a TOML file; TOML text (a string with a newline or ``=`` that is not a path);
        a dict of keys, flat (``{"controller.k4": 0}``) or nested (``{"controller": {"k4": 0}}``);
        or a Scenario, to which the overrides are applied.
    overrides : dict, optional
        Keys and values applied after the source, as ``--set KEY=VALUE``.
    **kw
        More overrides, with ``__`` for ``.``: ``controller__k4=0``.

    Returns
    -------
    Scenario
        The resolved scenario (``.to_toml()`` gives the text that reproduces it).

    Raises
    ------
    ScenarioError
        A key is unknown or a value breaks its rule; the message names the key and the rule.

    Examples
    --------
    >>> import ehs
    >>> s = ehs.load(ehs.data_path("paper", "fig1_sine.toml"), controller__k4=0.0)
    >>> s2 = ehs.load(s, {"sim.duration_s": 1.0})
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
    """Every scenario key, as ``ehs keys`` lists them.

    Returns
    -------
    list of dict
        One dict per key with ``name`` (``"plant.m"``), ``unit``, ``rule``, ``meaning``,
        ``default``, ``kind`` and ``choices``.

    Examples
    --------
    >>> import ehs
    >>> units = {k["name"]: k["unit"] for k in ehs.keys()}
    >>> units["plant.m"]
    'kg'
    """
    return _lib().scenario_keys()


class Result:
    """The outcome of ``run``: what ``ehs run`` writes, as Python values.

    Attributes
    ----------
    status : str
        ``"completed"`` or ``"diverged"``.
    message : str
        Why the run stopped early (empty if it completed).
    metrics : dict
        The entries of metrics.json, with the same keys (``peak_error_m``,
        ``steady_peak_error_m``, ..., ``integrator_steps``, ``rhs_evaluations``, ``wall_time_s``,
        ``scenario`` and, for a sampled run of the proposed controller, ``check_verdict``); a
        number metrics.json leaves out because it is not finite is NaN. Units in the names.
    trace : dict of numpy.ndarray
        The columns of trace.csv (``t``, ``x1d``, ``x1``, ..., docs/outputs.md).
    scenario : Scenario
        The resolved scenario that was run.
    check_warning : str
        The pre-flight check's warning ``ehs run`` prints (empty if none).

    Examples
    --------
    >>> import ehs
    >>> r = ehs.run(ehs.data_path("paper", "fig1_sine.toml"), sim__duration_s=1.0)
    >>> r.status
    'completed'
    >>> df = r.to_pandas()
    >>> df.index.name
    't'
    """

    def __init__(self, raw, scenario=None):
        self.status = raw.status
        self.message = raw.message
        self.metrics = dict(raw.metrics)
        self.trace = dict(raw.trace)
        self.wall_time_s = raw.wall_time_s
        self.samples = raw.samples
        self.check_warning = getattr(raw, "check_warning", "")
        self.check_verdict = getattr(raw, "check_verdict", "")  # as metrics.json's check_verdict of `ehs run`
        self.scenario = scenario

    def to_pandas(self):
        """The trace as a pandas DataFrame indexed by time.

        Returns
        -------
        pandas.DataFrame
            Index ``t`` [s]; one column per other column of trace.csv, in its order (units:
            ``trace.columns.json``, docs/outputs.md).

        Examples
        --------
        >>> import ehs
        >>> df = ehs.run(ehs.data_path("paper", "fig1_sine.toml"), sim__duration_s=1.0).to_pandas()
        >>> err_m = (df["x1"] - df["x1d"]).abs().max()
        """
        import pandas as pd
        cols = list(self.trace)  # trace.csv's columns in order (a two-chamber run's p_A, p_B, F_stop too)
        df = pd.DataFrame({c: self.trace[c] for c in cols})
        return df.set_index(cols[0])

    def dataframe(self):
        """The trace as a pandas DataFrame: ``to_pandas()`` (kept as an alias)."""
        return self.to_pandas()

    def __repr__(self):
        return f"<ehs.Result {self.status}, steady peak error {self.metrics['steady_peak_error_m']:.4g} m>"


def run(scenario, overrides=None, **kw):
    """Simulates a scenario, as ``ehs run`` does (without writing files).

    The GIL is released while C++ simulates, so other Python threads keep running.

    Parameters
    ----------
    scenario : Scenario, str, os.PathLike or dict
        A Scenario, or anything ``load`` takes (a path, TOML text, a dict of keys).
    overrides : dict, optional
        Keys and values applied as ``--set`` (see ``load``).
    **kw
        More overrides, ``__`` for ``.`` (``controller__k4=0``).

    Returns
    -------
    Result
        ``.metrics`` (the entries of metrics.json), ``.trace``, ``.to_pandas()``, ``.status``
        (``"diverged"`` where ``ehs run`` exits 3), ``.message``.

    Raises
    ------
    ScenarioError
        Bad input (``ehs run`` exits 2 with the same message).

    Examples
    --------
    >>> import ehs
    >>> r = ehs.run(ehs.data_path("paper", "fig1_sine.toml"), controller__k4=0.0)
    >>> print(f"{r.metrics['steady_peak_error_m'] * 1e6:.2f} um")   # doctest: +SKIP
    8.37 um
    """
    core = _lib()
    if not isinstance(scenario, core.Scenario) or overrides or kw:
        scenario = load(scenario, overrides, **kw)
    raw = core.run(scenario)
    if raw.check_warning:  # `ehs run` prints it as "ehs: warning: ..."
        import warnings
        warnings.warn(raw.check_warning, RuntimeWarning, stacklevel=2)
    return Result(raw, scenario)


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
    default to the file's (else 1 ms, 0.5).

    Parameters
    ----------
    wn_rad_s, zeta : float
        The sensitivity function's natural frequency [rad/s] and damping (>= 1), Section III.
    scenario : str or os.PathLike, optional
        A scenario file: its plant, sample time and kappa.
    k3, k4, v, observer_bandwidth_rad_s, epsilon, sample_time_s, kappa, max_current_mA, max_load_pressure_fraction
        As the options of ``ehs tune`` (``ehs tune --help``).

    Returns
    -------
    dict
        The JSON of ``ehs tune --json`` plus ``"toml"``, the text to paste into a scenario.

    Raises
    ------
    ScenarioError
        Bad input, with the CLI's message.

    Examples
    --------
    >>> import ehs
    >>> g = ehs.tune(387.3, 1.033, ehs.data_path("paper", "experiment_1khz.toml"))
    >>> print(g["toml"])                                              # doctest: +SKIP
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
    ``report["worst_case"]``, the worst point of the [montecarlo] box).

    Parameters
    ----------
    scenario : Scenario, str, os.PathLike or dict
        Anything ``load`` takes; a path keeps its [montecarlo] table for ``worst_case``.
    worst_case : bool
        Also search the uncertainty box for its worst point (``--worst-case``).
    overrides, **kw
        ``--set`` overrides (see ``load``).
    random_points, seed, window, along_simulated
        As the options of ``ehs check``.

    Returns
    -------
    (pandas.DataFrame, dict)
        The spectral radius along the trajectory and the report.

    Raises
    ------
    ScenarioError
        Bad input, with the CLI's message.

    Examples
    --------
    >>> import ehs
    >>> df, report = ehs.check(ehs.data_path("paper", "experiment_1khz.toml"))
    >>> report["check"]["verdict"]                                    # doctest: +SKIP
    'stable'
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

    Parameters
    ----------
    scenario : Scenario, str, os.PathLike or dict
        Anything ``load`` takes.
    runs, seed : int
        The number of draws and the seed every draw derives from.
    threads : int, optional
        Local threads (default: all cores).
    client : dask.distributed.Client, optional
        Run the draws on this cluster instead.
    overrides, chunk, **kw
        ``--set`` overrides; draws per Dask task.

    Returns
    -------
    (pandas.DataFrame, dict)
        runs.csv and summary.json of ``ehs montecarlo``.

    Raises
    ------
    ScenarioError
        Bad input, with the CLI's message.

    Examples
    --------
    >>> import ehs
    >>> runs, summary = ehs.montecarlo(ehs.data_path("paper", "experiment_1khz_fast.toml"), runs=4, seed=1)
    >>> summary["outcomes"]["ok"]                                     # doctest: +SKIP
    4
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
    amplitude, the normalised sensitivity (27), outcome and message.

    Parameters
    ----------
    scenario : Scenario, str, os.PathLike or dict
        Anything ``load`` takes.
    key, values
        The key to sweep and its values (numbers, or the CLI's text).
    key2, values2 : optional
        A second key and its values: a grid.
    threads, overrides, **kw
        Local threads; ``--set`` overrides.

    Returns
    -------
    pandas.DataFrame
        sweep.csv of ``ehs sweep``, one row per value (or pair).

    Raises
    ------
    ScenarioError
        Bad input, with the CLI's message.

    Examples
    --------
    >>> import ehs
    >>> df = ehs.sweep(ehs.data_path("paper", "fig1_sine.toml"), "controller.k4", [0, 1])
    >>> list(df["outcome"])                                           # doctest: +SKIP
    ['ok', 'ok']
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


# --- identification (docs/identification.md) -----------------------------------------------------

class Identification:
    """The outcome of ``identify``: ``groups`` (DataFrame: name, unit, estimate, std_error,
    relative_std_error, ci95_lo, ci95_hi), ``fit`` (dict of fit.json), ``toml`` (identified.toml
    text), ``scenario`` (the identified Scenario) and ``fit_csv`` (DataFrame of fit.csv)."""

    def __init__(self, raw):
        import json
        import pandas as pd
        self.toml = raw["identified_toml"]
        self.fit = json.loads(raw["fit_json"])
        self.fit_csv = _read_csv(raw["fit_csv"])
        self.groups = pd.DataFrame([{"name": g["name"], "unit": g["unit"], "estimate": g["estimate"],
                                     "std_error": g["std_error"], "relative_std_error": g["relative_std_error"],
                                     "ci95_lo": g["ci95"][0], "ci95_hi": g["ci95"][1]} for g in self.fit["groups"]])
        self.scenario = _lib().parse_scenario(self.toml, "identified.toml")

    def __repr__(self):
        return "<ehs.Identification " + ", ".join(f"{n}={v:.6g}" for n, v in zip(self.groups["name"],
                                                                                 self.groups["estimate"])) + ">"


def _log_csv(log, what="identify"):
    """(CSV text, origin) of a log: a path, CSV text, a pandas DataFrame or a dict of columns."""
    if isinstance(log, str) and "\n" in log:
        return log, "<string>"
    if isinstance(log, (str, _os.PathLike)) and "\n" not in _os.fspath(log):
        path = _os.fspath(log)
        try:
            with open(path) as fh:
                return fh.read(), path
        except OSError as e:
            raise _lib().ScenarioError(f"{what} log {path}: cannot be read ({e.strerror})") from None
    import pandas as pd
    df = log if isinstance(log, pd.DataFrame) else pd.DataFrame(log)
    return df.to_csv(index=False, float_format="%.17g"), "<DataFrame>"


def identify(log, scenario, *, overrides=None, segment_s=0.5, max_relative_std_error=0.2, validation_fraction=0.0,
             model="6", fit_options=None, sigmas=3.0, **kw):
    """``ehs identify LOG --scenario FILE``: fits the groups of model (6) (``model="6"``) or of the
    two-chamber model (``model="two_chamber"``, docs/identification.md) to an excitation log.

    ``log``: a CSV path, CSV text, a DataFrame or a dict with the columns time_s, current_mA, position_m and
    optionally load_pressure_Pa, pressure_A_Pa, pressure_B_Pa (the two-chamber fit needs the last two;
    read exactly as the CLI reads a file, so a bad value is named by its line and column). ``scenario``: anything ``check`` takes (A_p, P_s and friction come from it).
    ``validation_fraction``: the share of the log, at its end, held out of the fit and used to validate
    it (fit["validation"]: position error RMS and maximum in um). ``fit_options``: the fit's other
    settings by name (``ehs identify``'s options: huber_delta, max_iterations, bound_factor, ...; a
    name given there wins over the keyword).
    Returns an Identification. Raises ScenarioError with the CLI's message.
    """
    core = _lib()
    text, origin = _log_csv(log)
    src, sorigin, path, pairs = _source(scenario, overrides, kw)
    s = core.load_scenario(path, pairs) if path is not None else core.parse_scenario(src, sorigin, pairs)
    fit = {"segment_s": float(segment_s), "max_relative_std_error": float(max_relative_std_error),
           "validation_fraction": float(validation_fraction), "model": str(model)}
    fit.update(fit_options or {})  # a name given in fit_options wins over the keyword's default
    return Identification(core.identify(s, text, origin, fit, float(sigmas)))


class Replay:
    """The outcome of ``replay``: ``table`` (DataFrame of replay.csv: t, setpoint, position, command,
    status, and logged_command, difference when the log has current_mA), ``summary`` (dict of
    summary.json), ``columns`` (dict of replay.columns.json: unit and meaning of each column),
    ``files`` (name -> text of the three files ``ehs replay`` writes) and ``ok`` (False when the
    controller took no sample or gave a non-finite output: ``ehs replay`` exits 3)."""

    def __init__(self, raw):
        import io
        import json
        import pandas as pd
        self.files = dict(raw["files"])
        self.table = pd.read_csv(io.StringIO(self.files["replay.csv"]), float_precision="round_trip")
        self.summary = json.loads(self.files["summary.json"])
        self.columns = json.loads(self.files["replay.columns.json"])
        self.ok = bool(raw["ok"])

    def save(self, directory):
        """Writes the three files into ``directory`` (created if needed)."""
        _os.makedirs(directory, exist_ok=True)
        for name, text in self.files.items():
            with open(_os.path.join(directory, name), "w") as fh:
                fh.write(text)

    def __repr__(self):
        return f"<ehs.Replay rows={self.summary['rows']} ok={self.ok}>"


def replay(log, scenario, *, overrides=None, columns=None, adc=False, nominal_times=False, **kw):
    """``ehs replay LOG --scenario FILE``: the scenario's sampled controller run over a logged sequence.

    ``log``: a CSV path, CSV text, a DataFrame or a dict of columns (time_s and position_m required;
    load_pressure_Pa, setpoint_m and its derivatives, current_mA optional; docs/outputs.md).
    ``columns``: a dict {name: the log's header} (``--column NAME=HEADER``). ``adc``: pass the logged
    position through the scenario's ADC first; ``nominal_times``: take each time as the nearest
    sample instant. Returns a Replay; warns (RuntimeWarning) when the replay went badly (``ehs
    replay`` exits 3 then). Raises ScenarioError with the CLI's message for a bad log or scenario.
    """
    core = _lib()
    text, origin = _log_csv(log, "replay")
    src, sorigin, path, pairs = _source(scenario, overrides, kw)
    s = core.load_scenario(path, pairs) if path is not None else core.parse_scenario(src, sorigin, pairs)
    specs = [f"{k}={v}" for k, v in (columns or {}).items()]
    r = Replay(core.replay(s, text, origin, specs, bool(adc), bool(nominal_times)))
    if not r.ok:
        import warnings
        warnings.warn(f"replay of {origin}: the controller took no sample or gave a non-finite output "
                      f"(status counts: {r.summary['status_counts']})", RuntimeWarning, stacklevel=2)
    return r
