# SPDX-License-Identifier: BSD-3-Clause
"""Type stubs of ehs._core, the compiled part of ehs (python/src/bindings.cpp)."""
from typing import Any, Mapping, Sequence

import numpy as np
import numpy.typing as npt

trace_columns: list[str]
"""The trace's column names, in the order of trace.csv."""

class ScenarioError(ValueError):
    """Bad input: the message is the CLI's (what `ehs` prints after 'ehs: error: ')."""

class Scenario:
    """A resolved, validated scenario (one TOML file's run)."""
    @property
    def name(self) -> str: """scenario.name"""
    @property
    def controller_type(self) -> str: """controller.type"""
    def to_toml(self) -> str: """The fully resolved scenario as TOML text (what scenario.toml of a run holds)."""
    def copy(self) -> Scenario: """An independent copy."""

class RunResult:
    """The outcome of one run."""
    status: str  # 'completed' or 'diverged'
    message: str  # why the run stopped early (empty if completed)
    metrics: dict[str, float | str]  # the entries of metrics.json (NaN where it leaves a number out)
    trace: dict[str, npt.NDArray[np.float64]]  # one array per trace column
    wall_time_s: float
    samples: int
    rejected_samples: int
    saturated_samples: int
    check_verdict: str  # the pre-flight check's verdict as `ehs run` records it ('' = not applicable)
    check_warning: str  # `ehs run`'s warning when the verdict is not stable (else '')

class Controller:
    """The sampled controller of a scenario (any controller.type)."""
    def __init__(self, scenario: Scenario) -> None: """Builds it; raises ScenarioError on refused settings."""
    def step(self, time_s: float, position_m: float, load_pressure_Pa: float = ..., *,
             setpoint_m: float = ..., setpoint_velocity_m_s: float = ..., setpoint_acceleration_m_s2: float = ...,
             setpoint_jerk_m_s3: float = ..., enabled: bool = ...) -> dict[str, Any]:
        """One sample (the fields of ehs_rt_input; NaN = not given): dict(current_mA, reference_m, status,
        status_code, k_d, diagnostics={name: value})."""
    def step_many(self, times_s: npt.ArrayLike, positions_m: npt.ArrayLike,
                  load_pressures_Pa: npt.ArrayLike | None = None, *, full: bool = False,
                  **fields: npt.ArrayLike) -> npt.NDArray[np.float64] | dict[str, npt.NDArray[Any]]:
        """Steps over arrays of samples (GIL released); the currents [mA], or with full=True a dict of arrays."""
    def diagnostics(self) -> list[dict[str, str]]: """The controller's diagnostics: name, unit, meaning."""
    def reset(self) -> None: """Back to the state before the first sample."""
    @property
    def sample_time_s(self) -> float: """Ts [s]"""
    @property
    def type(self) -> str: """controller.type"""

def load_scenario(path: str, overrides: Sequence[tuple[str, str]] = ...) -> Scenario:
    """Loads a scenario file and applies (key, value) overrides as --set does."""
def parse_scenario(text: str, origin: str = "<string>", overrides: Sequence[tuple[str, str]] = ...) -> Scenario:
    """Parses TOML text as a scenario file named `origin` in messages."""
def apply_overrides(scenario: Scenario, overrides: Sequence[tuple[str, str]]) -> Scenario:
    """A copy of the scenario with (key, value) overrides applied."""
def scenario_keys() -> list[dict[str, Any]]:
    """Every scenario key: dicts with name, unit, rule, meaning, default, kind, choices."""
def run(scenario: Scenario) -> RunResult:
    """Simulates the scenario (GIL released); divergence is reported in .status."""

# --- design tools (the CLI's tune, check, montecarlo, sweep; the friendlier forms are ehs.tune etc.)
def tune(wn_rad_s: float, zeta: float, file: str = "", k3: float = 350.0, k4: float = 1.0, v: float = 0.001,
         observer_bandwidth_rad_s: float = 2000.0, epsilon: float = 0.1, sample_time_s: float = 0.0,
         kappa: float = 0.0, max_current_mA: float = 50.0,
         max_load_pressure_fraction: float = 0.8) -> tuple[str, str]:
    """`ehs tune`: (the TOML text it prints, the JSON text of --json); 0 = the file's Ts / kappa."""
def check(scenario: Scenario, window: int = 1, along_simulated: bool = False, worst_case_file: str = "",
          overrides: Sequence[tuple[str, str]] = ..., random_points: int = 16, seed: int = 1) -> str:
    """`ehs check`: its --json text; with worst_case_file also the worst point of that file's box."""
def identify(scenario: Scenario, log_csv: str, origin: str = "<log>", fit: Mapping[str, float | int | bool] = ...,
             sigmas: float = 3.0) -> dict[str, str]:
    """`ehs identify` of a log's CSV text (GIL released): dict(identified_toml, fit_json, fit_csv)."""
def replay(scenario: Scenario, log_csv: str, origin: str = "<log>", columns: Sequence[str] = ...,
           adc: bool = False, nominal_times: bool = False) -> dict[str, Any]:
    """`ehs replay` of a log's CSV text (GIL released): dict(files, rows, accepted, non_finite, ok)."""
DrawRecord = tuple[int, list[float], str, str, dict[str, float]]
"""A Monte Carlo draw: (index, values per box range, outcome, message, metrics)."""
def montecarlo_draws(text: str, origin: str, overrides: Sequence[tuple[str, str]], runs: int, seed: int,
                     threads: int = 1, first: int = 0, nominal: bool = True) -> dict[str, Any]:
    """Draws first .. first+runs-1 of the study of TOML text (GIL released):
    dict(keys, draws: list[DrawRecord], nominal: DrawRecord | None, wall_time_s, threads)."""
def montecarlo_files(text: str, origin: str, overrides: Sequence[tuple[str, str]], draws: Sequence[DrawRecord],
                     nominal: DrawRecord, wall_time_s: float, threads: int) -> dict[str, bytes]:
    """runs.csv, summary.json, summary.md (as `ehs montecarlo` writes them) of gathered draws."""
def parse_sweep_values(text: str, option: str) -> list[float]:
    """Values as `ehs sweep --values` reads them: "1,2,5", "start:stop:n" or "start:stop:n:log"."""
def sweep(file: str, overrides: Sequence[tuple[str, str]], key: str, values: Sequence[float], key2: str = "",
          values2: Sequence[float] = ..., threads: int = 1) -> str:
    """`ehs sweep` of a scenario file: the text of its sweep.csv (GIL released)."""
