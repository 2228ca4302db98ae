# SPDX-License-Identifier: BSD-3-Clause
"""Type stubs of the ehs package's scenario API (python/ehs/__init__.py)."""
from os import PathLike
from typing import Any, Mapping, Sequence

import numpy as np
import numpy.typing as npt
import pandas as pd

from . import plot as plot
from ._core import Controller as Controller, Scenario as Scenario, ScenarioError as ScenarioError

__version__: str

def load(source: str | PathLike[str] | Mapping[str, Any] | Scenario,
         overrides: Mapping[str, Any] | None = None, **kw: Any) -> Scenario:
    """A validated Scenario from a path, TOML text, a dict or a Scenario; overrides as --set (k__k4=0)."""
def keys() -> list[dict[str, Any]]:
    """Every scenario key as a dict (name, unit, rule, meaning, default, kind, choices)."""

class Result:
    """The outcome of run(): metrics, trace (numpy arrays), status, message."""
    status: str
    message: str
    metrics: dict[str, float]
    trace: dict[str, npt.NDArray[np.float64]]
    wall_time_s: float
    samples: int
    check_verdict: str  # as metrics.json's check_verdict; a verdict other than stable also warns (RuntimeWarning)
    def dataframe(self) -> pd.DataFrame: """The trace as a pandas DataFrame."""

def run(scenario: Scenario | str | PathLike[str] | Mapping[str, Any],
        overrides: Mapping[str, Any] | None = None, **kw: Any) -> Result:
    """Simulates a scenario (GIL released while it runs)."""

def tune(wn_rad_s: float, zeta: float, scenario: str | PathLike[str] | None = None, *, k3: float = 350.0,
         k4: float = 1.0, v: float = 0.001, observer_bandwidth_rad_s: float = 2000.0, epsilon: float = 0.1,
         sample_time_s: float | None = None, kappa: float | None = None, max_current_mA: float = 50.0,
         max_load_pressure_fraction: float = 0.8) -> dict[str, Any]:
    """`ehs tune`: the dict of its --json, with the text it prints under "toml"."""
def check(scenario: Scenario | str | PathLike[str] | Mapping[str, Any], worst_case: bool = False, *,
          overrides: Mapping[str, Any] | None = None, random_points: int = 16, seed: int = 1, window: int = 1,
          along_simulated: bool = False, **kw: Any) -> tuple[pd.DataFrame, dict[str, Any]]:
    """`ehs check`: (spectral radius along the trajectory: t_s, spectral_radius; the dict of --json)."""
def montecarlo(scenario: Scenario | str | PathLike[str] | Mapping[str, Any], runs: int = 100, seed: int = 1,
               threads: int | None = None, client: Any = None, *, overrides: Mapping[str, Any] | None = None,
               chunk: int | None = None, **kw: Any) -> tuple[pd.DataFrame, dict[str, Any]]:
    """`ehs montecarlo`: (runs.csv, summary.json); on threads or a dask.distributed Client, row for row equal."""
def sweep(scenario: Scenario | str | PathLike[str] | Mapping[str, Any], key: str, values: str | Sequence[float],
          key2: str | None = None, values2: str | Sequence[float] | None = None, *, threads: int | None = None,
          overrides: Mapping[str, Any] | None = None, **kw: Any) -> pd.DataFrame:
    """`ehs sweep`: the DataFrame of sweep.csv."""
class Identification:
    """`ehs identify`'s outcome: groups (DataFrame), fit (fit.json), toml, scenario, fit_csv."""
    groups: pd.DataFrame
    fit: dict[str, Any]
    toml: str
    scenario: Scenario
    fit_csv: pd.DataFrame
def identify(log: str | PathLike[str] | pd.DataFrame | Mapping[str, Any],
             scenario: Scenario | str | PathLike[str] | Mapping[str, Any], *,
             overrides: Mapping[str, Any] | None = None, segment_s: float = 0.5, max_relative_std_error: float = 0.2,
             validation_fraction: float = 0.0, fit_options: Mapping[str, float | int | bool] | None = None,
             sigmas: float = 3.0, **kw: Any) -> Identification:
    """`ehs identify LOG --scenario FILE`: the groups of model (6) fitted to an excitation log."""
class Replay:
    """`ehs replay`'s outcome: table (replay.csv), summary, columns, files, ok."""
    table: pd.DataFrame
    summary: dict[str, Any]
    columns: dict[str, Any]
    files: dict[str, str]
    ok: bool
    def save(self, directory: str | PathLike[str]) -> None: ...
def replay(log: str | PathLike[str] | pd.DataFrame | Mapping[str, Any],
           scenario: Scenario | str | PathLike[str] | Mapping[str, Any], *,
           overrides: Mapping[str, Any] | None = None, columns: Mapping[str, str] | None = None, adc: bool = False,
           nominal_times: bool = False, **kw: Any) -> Replay:
    """`ehs replay LOG --scenario FILE`: the scenario's controller over a logged sequence."""
