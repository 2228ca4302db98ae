"""Type stubs of ehs._core, the compiled part of ehs (python/src/bindings.cpp)."""
from typing import Any, Sequence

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
    metrics: dict[str, float]  # the tracking metrics of metrics.json
    trace: dict[str, npt.NDArray[np.float64]]  # one array per trace column
    wall_time_s: float
    samples: int
    rejected_samples: int
    saturated_samples: int

class Controller:
    """The sampled controller of a scenario (any controller.type)."""
    def __init__(self, scenario: Scenario) -> None: """Builds it; raises ScenarioError on refused settings."""
    def step(self, time_s: float, position_m: float, load_pressure_Pa: float = ...) -> dict[str, Any]:
        """One sample: dict(current_mA, reference_m, status); load pressure NaN = not measured."""
    def step_many(self, times_s: npt.ArrayLike, positions_m: npt.ArrayLike,
                  load_pressures_Pa: npt.ArrayLike | None = None) -> npt.NDArray[np.float64]:
        """Steps over arrays of samples (GIL released); returns the currents [mA]."""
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
