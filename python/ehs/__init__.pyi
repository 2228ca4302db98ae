"""Type stubs of the ehs package's scenario API (python/ehs/__init__.py)."""
from os import PathLike
from typing import Any, Mapping

import numpy as np
import numpy.typing as npt

from . import plot as plot
from ._core import Controller as Controller, Scenario as Scenario, ScenarioError as ScenarioError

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
    def dataframe(self) -> Any: """The trace as a pandas DataFrame."""

def run(scenario: Scenario | str | PathLike[str] | Mapping[str, Any],
        overrides: Mapping[str, Any] | None = None, **kw: Any) -> Result:
    """Simulates a scenario (GIL released while it runs)."""
