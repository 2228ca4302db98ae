# SPDX-License-Identifier: BSD-3-Clause
"""Reading a run directory (trace.csv, scenario.toml, metrics.json) and describing what was run."""
import json
import math
import os
import tomllib

import numpy as np

_UNCERTAINTY_NAMES = {"beta_e": "βe", "rho": "ρ"}


class Run:
    """One run directory of `ehs run` (or one controller of `ehs compare`)."""

    def __init__(self, path):
        self.path = path
        self.trace = load_trace(os.path.join(path, "trace.csv"))
        self.scenario = _load_toml(os.path.join(path, "scenario.toml"))
        self.metrics = _load_json(os.path.join(path, "metrics.json"))

    @classmethod
    def from_result(cls, result):
        """A Run of an ``ehs.run`` Result (its trace, metrics and resolved scenario), no files."""
        run = cls.__new__(cls)
        scenario = getattr(result, "scenario", None)
        if scenario is None:
            raise TypeError("ehs.plot: the Result carries no scenario (make it with ehs.run)")
        run.scenario = tomllib.loads(scenario.to_toml())
        run.path = run.scenario.get("scenario", {}).get("name", "run")
        run.trace = {k: np.asarray(v, dtype=float) for k, v in result.trace.items()}
        run.metrics = dict(result.metrics)
        return run

    @staticmethod
    def as_run(source):
        """A Run of a run directory (str or os.PathLike), an ``ehs.run`` Result, or a Run."""
        if isinstance(source, Run):
            return source
        if isinstance(source, (str, os.PathLike)):
            return Run(os.fspath(source))
        if hasattr(source, "trace") and hasattr(source, "metrics"):
            return Run.from_result(source)
        raise TypeError(f"ehs.plot: expected a run directory, an ehs.run Result or a Run, not {type(source).__name__}")

    @staticmethod
    def controller_of(path):
        """controller.type of the run directory's scenario.toml ("proposed" if absent)."""
        return _load_toml(os.path.join(path, "scenario.toml")).get("controller", {}).get("type", "proposed")

    # --- settings (read in one place; tolerate the axis.* section that replaces controller.*) ---
    def get(self, *keys, default=None):
        """The first of the dotted `keys` present in scenario.toml, else `default`."""
        for key in keys:
            node = self.scenario
            for part in key.split("."):
                if not isinstance(node, dict) or part not in node:
                    node = None
                    break
                node = node[part]
            if node is not None:
                return node
        return default

    @property
    def name(self):
        return self.get("scenario.name", default=os.path.basename(os.path.normpath(self.path)))

    @property
    def controller(self):
        return self.get("controller.type", default="proposed")

    @property
    def sampled(self):
        return self.get("sim.mode", default="continuous") == "sampled"

    @property
    def sample_time_s(self):
        return float(self.get("axis.sample_time_s", "controller.sample_time_s", default=float("nan")))

    @property
    def observer_bandwidth_rad_s(self):
        return self.get("observer.bandwidth_rad_s")


def load_trace(path):
    """trace.csv as {column: numpy array}."""
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, i] for i, name in enumerate(header)}


def _load_toml(path):
    if not os.path.exists(path):
        return {}
    with open(path, "rb") as f:
        return tomllib.load(f)


def _load_json(path):
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        return json.load(f)


def _g(v):
    return f"{v:g}"


def reference_text(run):
    """x1d as a formula, e.g. 'x1d = 20 mm sin(2π 0.5 Hz t)'."""
    kind = run.get("reference.type", default="sine")
    a_mm = 1e3 * float(run.get("reference.amplitude_m", default=0.0))
    off_mm = 1e3 * float(run.get("reference.offset_m", default=0.0))
    if kind == "step":
        t0 = float(run.get("reference.step_time_s", default=0.0))
        wf = float(run.get("reference.filter_bandwidth_rad_s", default=0.0))
        return f"{_g(a_mm)} mm step at {_g(t0)} s (prefilter {_g(wf)} rad/s)"
    f_hz = float(run.get("reference.frequency_Hz", default=0.0))
    s = f"{_g(a_mm)} mm sin(2π·{_g(f_hz)} Hz·t)"
    ph = float(run.get("reference.phase_rad", default=0.0))
    if ph:
        s = s.replace("t)", f"t {ph:+g})")
    if off_mm:
        s = f"{_g(off_mm)} mm + " + s
    return s


def loop_text(run):
    """'continuous time' or 'Ts = 1 ms, 12-bit ADC' (and the other non-ideal sensors)."""
    if not run.sampled:
        return "continuous time"
    parts = [f"Ts = {_g(run.sample_time_s * 1e3)} ms"]
    bits = int(run.get("sensors.position.adc_bits", default=0))
    if bits:
        parts.append(f"{bits}-bit position ADC")
    noise = float(run.get("sensors.position.noise_std_m", default=0.0))
    if noise:
        parts.append(f"{_g(noise * 1e6)} µm position noise")
    p_noise = float(run.get("sensors.pressure.noise_std_Pa", default=0.0))
    if p_noise and run.get("sensors.pressure.enabled", default=True):
        parts.append(f"{_g(p_noise / 1e6)} MPa pressure noise")
    if run.get("sim.computation_delay", default=False):
        parts.append("1-sample delay")
    order = int(run.get("actuator.spool.order", "actuator.spool_order", default=0))
    if order:
        parts.append(f"spool order {order}")
    return ", ".join(parts)


def uncertainty_text(run):
    """The plant's deviations from the nominal model, e.g. 'm +20 %, k -20 %', or 'nominal plant'."""
    unc = run.get("uncertainty", default={}) or {}
    groups = {}
    for k, v in unc.items():
        if v:
            groups.setdefault(round(100 * float(v), 3), []).append(_UNCERTAINTY_NAMES.get(k, k))
    if not groups:
        return "nominal plant"
    parts = [f"{', '.join(names)} {pct:+g} %" for pct, names in sorted(groups.items(), reverse=True)]
    return "plant vs model: " + "; ".join(parts)


def load_text(run):
    kind = run.get("load.type", default="constant")
    v = float(run.get("load.value_N", default=0.0))
    if kind == "step":
        return f"load {_g(v)} N step at {_g(float(run.get('load.step_time_s', default=0.0)))} s"
    if kind == "sine":
        a = float(run.get("load.amplitude_N", default=0.0))
        f = float(run.get("load.frequency_Hz", default=0.0))
        return f"load {_g(v)} + {_g(a)} sin(2π·{_g(f)} Hz·t) N"
    return f"load {_g(v)} N" if v else "no load"


def controller_text(run):
    """The controller's name in figures and captions: the registry's label, which ehs writes into
    metrics.json (controller_label); the bare controller.type for a run written without it."""
    return run.metrics.get("controller_label") or run.controller


def title_segments(run, label=None):
    """What was run, as segments for _style.pack_title: name and controller; reference and loop
    (continuous, or Ts and sensors); plant uncertainty and load."""
    head = label or run.name
    if run.controller != "proposed" or label:
        head += f": {controller_text(run)}"
    return [head, (f"x1d = {reference_text(run)}",), loop_text(run), (uncertainty_text(run),), load_text(run)]


def startup_window_s(t, err):
    """Length of the start-up transient: until |err| stays below 3x its steady peak (the second
    half's peak), within [2 %, 25 %] of the run."""
    t0, t1 = float(t[0]), float(t[-1])
    dur = t1 - t0
    if dur <= 0:
        return 0.0
    a = np.abs(err)
    second = t >= t0 + 0.5 * dur
    steady = float(np.max(a[second])) if second.any() else 0.0
    thr = max(3.0 * steady, 0.02 * float(np.max(a)), 1e-15)
    first = ~second
    above = np.nonzero(first & (a > thr))[0]
    settle = float(t[above[-1]]) - t0 if above.size else 0.0
    return min(max(1.2 * settle, 0.02 * dur), 0.25 * dur)


def finite_max(values):
    m = max((float(np.max(np.abs(v))) for v in values if len(v)), default=0.0)
    return m if math.isfinite(m) else 0.0
