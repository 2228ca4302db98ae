# SPDX-License-Identifier: BSD-3-Clause
"""ehs.replay: the same study as `ehs replay` (the same files, byte for byte), a DataFrame log
accepted, a bad log refused with the CLI's message naming the line and the column, and a replay
that went badly (every sample rejected) warned about, as the CLI exits 3."""
import os
import subprocess
import tempfile

import pandas as pd
import pytest

import ehs

SRC = os.environ["EHS_SOURCE_DIR"]
CLI = os.environ["EHS_CLI"]
S = os.path.join(SRC, "scenarios", "paper", "experiment_1khz.toml")
SHORT = {"sim.duration_s": 0.3}


@pytest.fixture(scope="module")
def trace(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("run") / "run")
    subprocess.run([CLI, "run", S, "--set", "sim.duration_s=0.3", "--out", out], check=True, capture_output=True)
    return os.path.join(out, "trace.csv")


COLS = {"time_s": "t", "position_m": "y", "current_mA": "u"}


def test_the_same_files_as_the_cli(trace):
    r = ehs.replay(trace, S, overrides=SHORT, columns=COLS, adc=True, nominal_times=True)
    assert r.ok
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "replay")
        argv = [CLI, "replay", trace, "--scenario", S, "--set", "sim.duration_s=0.3", "--out", out, "--adc",
                "--nominal-times"] + [a for k, v in COLS.items() for a in ("--column", f"{k}={v}")]
        subprocess.run(argv, check=True, capture_output=True)
        for name in ("replay.csv", "replay.columns.json"):
            with open(os.path.join(out, name)) as f:
                assert r.files[name] == f.read(), name
    # summary.json names the log by its path in both
    assert r.summary["rows"] == len(r.table)
    assert r.summary["logged_command"]["max_abs_difference_mA"] < 1e-6
    assert list(r.table.columns) == ["t", "setpoint", "position", "command", "status", "logged_command",
                                     "difference"]


def test_a_dataframe_log(trace):
    df = pd.read_csv(trace)
    r = ehs.replay(df, S, overrides=SHORT, columns=COLS, adc=True, nominal_times=True)
    assert r.ok and r.summary["log"] == "<DataFrame>"
    assert r.table["command"].to_numpy() == pytest.approx(df["u"].to_numpy(), abs=1e-6)


def test_a_bad_log_names_the_line_and_column():
    log = "time_s,position_m\n0.0,0.0\n0.001,abc\n"
    with pytest.raises(ehs.ScenarioError, match=r"line 3, column 'position_m': 'abc' is not a number"):
        ehs.replay(log, S)
    with pytest.raises(ehs.ScenarioError, match=r"--column: must be NAME=HEADER"):
        ehs.replay(log, S, columns={"no_such": "x"})


def test_every_sample_rejected_warns():
    log = "time_s,position_m\n0.0,nan\n0.001,nan\n"
    with pytest.warns(RuntimeWarning, match="took no sample"):
        r = ehs.replay(log, S)
    assert not r.ok and r.summary["status_counts"]
