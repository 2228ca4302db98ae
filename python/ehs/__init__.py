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
- ``ScenarioError`` (a ValueError): bad input, with the CLI's message.
"""

import importlib as _importlib
import os as _os

__all__ = ["plot", "load", "keys", "run", "Result", "Controller", "Scenario", "ScenarioError"]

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
    return Result(core.run(scenario))
