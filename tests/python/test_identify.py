# SPDX-License-Identifier: BSD-3-Clause
"""ehs.identify (docs/identification.md) against `ehs identify`: the same log as a path and as a
DataFrame gives the CLI's estimates exactly; a bad DataFrame is refused with the CLI's message."""
import json
import os
import subprocess
import tempfile

import pandas as pd
import pytest

import ehs

CLI = os.environ["EHS_CLI"]
SOURCE = os.environ["EHS_SOURCE_DIR"]
SCENARIO = os.path.join(SOURCE, "scenarios", "paper", "experiment_1khz_fast.toml")


@pytest.fixture(scope="module")
def cli_run():
    tmp = tempfile.TemporaryDirectory(prefix="ehs-pyid-")
    ex, out = os.path.join(tmp.name, "ex"), os.path.join(tmp.name, "id")
    subprocess.run([CLI, "excite", SCENARIO, "--out", ex, "--set", "excitation.duration_s=4"], check=True,
                   capture_output=True)
    subprocess.run([CLI, "identify", os.path.join(ex, "log.csv"), "--scenario", SCENARIO, "--out", out], check=True,
                   capture_output=True)
    with open(os.path.join(out, "fit.json")) as f:
        fit = json.load(f)
    yield os.path.join(ex, "log.csv"), fit
    tmp.cleanup()


def test_path_and_dataframe_match_the_cli(cli_run):
    log, fit = cli_run
    want = [g["estimate"] for g in fit["groups"]]
    a = ehs.identify(log, SCENARIO)
    assert list(a.groups["estimate"]) == want
    df = pd.read_csv(log, float_precision="round_trip")
    b = ehs.identify(df, SCENARIO)
    assert list(b.groups["estimate"]) == want
    assert b.scenario.name == "experiment_1khz_fast"
    assert set(b.fit_csv.columns) >= {"time_s", "position_m", "simulated_position_m"}
    with open(log) as fh:
        c = ehs.identify(fh.read(), SCENARIO)  # CSV text
    assert list(c.groups["estimate"]) == want


def test_bad_dataframe_is_refused_with_the_cli_message(cli_run):
    log, _ = cli_run
    df = pd.read_csv(log).drop(columns=["current_mA"])
    with pytest.raises(ehs.ScenarioError, match="the required column 'current_mA' is missing"):
        ehs.identify(df, SCENARIO)


def test_validation_fraction_and_fit_options_match_the_cli(cli_run, tmp_path):
    log, _ = cli_run
    out = tmp_path / "val"
    subprocess.run([CLI, "identify", log, "--scenario", SCENARIO, "--out", str(out), "--no-plots",
                    "--validation-fraction", "0.25", "--huber-delta", "2.5"], check=True, capture_output=True)
    with open(out / "fit.json") as f:
        want = json.load(f)
    a = ehs.identify(log, SCENARIO, validation_fraction=0.25, fit_options={"huber_delta": 2.5})
    assert list(a.groups["estimate"]) == [g["estimate"] for g in want["groups"]]
    assert a.fit["validation"] == want["validation"]
    assert a.fit["validation"]["rows"] > 0
    b = ehs.identify(log, SCENARIO, fit_options={"validation_fraction": 0.25, "huber_delta": 2.5})
    assert b.fit["validation"] == want["validation"]


def test_fit_option_rules_are_the_cli_rules(cli_run):
    log, _ = cli_run
    with pytest.raises(ehs.ScenarioError, match=r"identify.validation_fraction: must be in \[0, 0.5\]"):
        ehs.identify(log, SCENARIO, validation_fraction=0.7)
    with pytest.raises(ehs.ScenarioError, match="identify.huber_deltaa: unknown setting"):
        ehs.identify(log, SCENARIO, fit_options={"huber_deltaa": 2.0})


def test_model_option_and_its_rules_are_the_cli_ones(cli_run):
    log, _ = cli_run
    with pytest.raises(ehs.ScenarioError, match="identify.model: must be one of: 6, two_chamber"):
        ehs.identify(log, SCENARIO, model="seven")
    # The fast axis's scenario has no two-chamber plant: the same refusal as the CLI's.
    with pytest.raises(ehs.ScenarioError, match=r"needs the scenario's true_plant.model = \"two_chamber\""):
        ehs.identify(log, SCENARIO, model="two_chamber")
    single_rod = os.path.join(SOURCE, "scenarios", "axes", "single_rod_1khz.toml")
    with pytest.raises(ehs.ScenarioError, match="the log has no 'pressure_A_Pa' column"):
        ehs.identify(log, single_rod, model="two_chamber")
