# SPDX-License-Identifier: BSD-3-Clause
"""The two-chamber plant from Python: the same run as `ehs run` (metrics equal to metrics.json to
the digits written), the chamber columns in the trace, and its rules named as on the CLI."""
import json
import os
import subprocess
import tempfile

import numpy as np
import pytest

import ehs

SRC = os.environ["EHS_SOURCE_DIR"]
CLI = os.environ["EHS_CLI"]
AXIS = os.path.join(SRC, "scenarios", "axes", "single_rod_1khz.toml")


def test_single_rod_axis_matches_the_cli():
    r = ehs.run(AXIS)
    assert r.status == "completed"
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "run")
        subprocess.run([CLI, "run", AXIS, "--out", out], check=True, capture_output=True)
        with open(os.path.join(out, "metrics.json")) as f:
            m = json.load(f)
    assert r.metrics["steady_peak_error_m"] == pytest.approx(m["steady_peak_error_m"], rel=1e-12)
    pA, pB, x3 = (np.asarray(r.trace[k]) for k in ("p_A", "p_B", "x3"))
    assert np.allclose(x3, pA - 0.609 * pB, rtol=0, atol=1e-6 * 12e6)
    assert (pA >= -0.09e6 - 1.0).all() and (pB >= -0.09e6 - 1.0).all()


def test_rules_are_named_as_on_the_cli():
    with pytest.raises(ehs.ScenarioError, match=r"true_plant\.fluid\.air_fraction: must be in \[0, 0\.2\]"):
        ehs.run(AXIS, true_plant__fluid__air_fraction=0.5)
    with pytest.raises(ehs.ScenarioError, match=r"plant\.area_ratio: must be in \(0, 1\]"):
        ehs.run(AXIS, plant__area_ratio=1.2)


def test_dataframe_has_the_chamber_columns():
    df = ehs.run(AXIS, sim__duration_s=1.0).to_pandas()
    assert df.index.name == "t"
    for c in ("x1", "x3", "p_A", "p_B", "F_stop"):
        assert c in df.columns
