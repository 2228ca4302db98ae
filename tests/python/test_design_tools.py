# SPDX-License-Identifier: BSD-3-Clause
"""ehs.tune / check / montecarlo / sweep against the CLI's files, and Monte Carlo on a Dask cluster.

Run by tests/python/python.cmake (PYTHONPATH=<build>/python, EHS_CLI, EHS_SOURCE_DIR); by hand:
    PYTHONPATH=build/python EHS_CLI=build/bin/ehs EHS_SOURCE_DIR=. \
        /usr/bin/python3 -m pytest -q tests/python/test_design_tools.py
"""
import io
import json
import os
import subprocess
import tempfile

import pandas as pd
import pytest

import ehs
import gil_probe  # tests/python/gil_probe.py (pytest puts this folder on the path)

SOURCE = os.path.abspath(os.environ.get("EHS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")))
CLI = os.environ.get("EHS_CLI", os.path.join(SOURCE, "build", "bin", "ehs"))

# A short sampled study: the default box at +-10 %, a normal load range, and a range on k4 wide
# enough that some draws are refused (k4 < 0 breaks its rule), so every outcome's row is compared.
SMALL = """\
[scenario]
name = "mc_small"
[sim]
mode = "sampled"
duration_s = 0.4
[controller]
type = "proposed"
[montecarlo]
default_relative = 0.1
[montecarlo.ranges]
"load.value_N" = { distribution = "normal", absolute = 100.0, center = 1000.0 }
"controller.k4" = { distribution = "uniform", absolute = 1.5, center = 1.0 }
"""


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    p = tmp_path_factory.mktemp("mc") / "mc_small.toml"
    p.write_text(SMALL)
    return str(p)


def cli(*args):
    return subprocess.run([CLI, *args], capture_output=True, text=True)


def cli_error(*args):
    p = cli(*args)
    assert p.returncode == 2, (p.returncode, p.stderr)
    first = p.stderr.splitlines()[0]
    assert first.startswith("ehs: error: "), p.stderr
    return first[len("ehs: error: "):]


def read_csv(path):
    return pd.read_csv(path, float_precision="round_trip", keep_default_na=False, na_values=[""])


def same_frame(a, b):
    a = a.copy()
    b = b.copy()
    for df in (a, b):
        if "message" in df.columns:
            df["message"] = df["message"].fillna("").astype(str)
    pd.testing.assert_frame_equal(a, b, check_exact=True, check_dtype=False)


def test_montecarlo_equals_cli_runs_csv_and_summary(small, tmp_path):
    p = cli("montecarlo", small, "--runs", "12", "--seed", "7", "--threads", "2", "--set", "sim.duration_s=0.3",
            "--out", str(tmp_path / "o"), "--no-plots")
    assert p.returncode == 0, p.stderr
    expected = read_csv(tmp_path / "o" / "runs.csv")
    with open(tmp_path / "o" / "summary.json") as fh:
        expected_summary = json.load(fh)
    df, summary = ehs.montecarlo(small, runs=12, seed=7, threads=2, sim__duration_s=0.3)
    assert set(df["outcome"]) >= {"ok", "refused"}, df["outcome"].value_counts()
    same_frame(df, expected)
    assert df.loc[df["outcome"] == "refused", "steady_peak_error_m"].isna().all()
    assert (df.loc[df["outcome"] == "refused", "message"].str.contains("controller.k4")).all()
    for k in ("wall_time_s", "threads"):
        expected_summary.pop(k)
        summary.pop(k)
    assert summary == expected_summary


def test_montecarlo_is_the_same_for_any_thread_count_and_source(small):
    a, sa = ehs.montecarlo(small, runs=8, seed=3, threads=1)
    b, sb = ehs.montecarlo(small, runs=8, seed=3, threads=3)
    same_frame(a, b)
    with open(small) as fh:
        text = fh.read()
    c, sc = ehs.montecarlo(text, runs=8, seed=3, threads=2)  # TOML text keeps its [montecarlo] table
    same_frame(a.drop(columns="message"), c.drop(columns="message"))  # messages name the origin
    assert list(c["message"].str.replace("<string>", small, regex=False)) == list(a["message"])
    assert sc["file"] == "<string>" and sa["file"] == small
    d, _ = ehs.montecarlo(small, runs=8, seed=4, threads=2)
    assert not a["load.value_N"].equals(d["load.value_N"])  # another seed, other draws


def test_montecarlo_bad_input_raises_the_cli_message(small, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SMALL.replace('distribution = "normal"', 'distribution = "cauchy"'))
    expected = cli_error("montecarlo", str(bad), "--runs", "2", "--out", str(tmp_path / "o"), "--no-plots")
    with pytest.raises(ehs.ScenarioError) as e:
        ehs.montecarlo(str(bad), runs=2)
    assert str(e.value) == expected
    assert not (tmp_path / "o").exists()


def test_check_equals_cli_json(small, tmp_path):
    out = tmp_path / "check.json"
    p = cli("check", small, "--set", "sim.duration_s=0.3", "--json", str(out))
    assert p.returncode in (0, 4, 5), p.stderr
    with open(out) as fh:
        expected = json.load(fh)
    df, report = ehs.check(small, sim__duration_s=0.3)
    assert report == expected
    assert list(df.columns) == ["t_s", "spectral_radius"] and len(df) == len(expected["check"]["radius"]) > 10
    assert df["spectral_radius"].max() == expected["check"]["max_spectral_radius"]
    verdict_exit = {"stable": 0, "marginal": 4, "unstable": 5}
    assert verdict_exit[report["check"]["verdict"]] == p.returncode


def test_check_worst_case_equals_cli_json(small, tmp_path):
    out = tmp_path / "check.json"
    p = cli("check", small, "--set", "sim.duration_s=0.2", "--worst-case", "--random-points", "2", "--seed", "5", "--json", str(out))
    assert p.returncode in (0, 4, 5), p.stderr
    with open(out) as fh:
        expected = json.load(fh)
    _, report = ehs.check(small, worst_case=True, random_points=2, seed=5, sim__duration_s=0.2)
    assert "worst_case" in report and report == expected


def test_check_refuses_a_baseline_with_the_cli_message(small):
    expected = cli_error("check", small, "--set", "controller.type=pid")
    with pytest.raises(ehs.ScenarioError) as e:
        ehs.check(small, controller__type="pid")
    assert str(e.value) == expected


def test_tune_equals_cli_json_and_text(tmp_path):
    path = os.path.join(SOURCE, "scenarios", "paper", "experiment_1khz.toml")
    out = tmp_path / "tune.json"
    p = cli("tune", path, "--wn", "387.3", "--zeta", "1.03", "--k3", "300", "--json", str(out))
    assert p.returncode == 0, p.stderr
    with open(out) as fh:
        expected = json.load(fh)
    t = ehs.tune(387.3, 1.03, path, k3=300)
    assert t.pop("toml") == p.stdout
    assert t == expected
    # Without a file: the default plant, 1 ms, kappa 0.5.
    p = cli("tune", "--wn", "400", "--zeta", "1.2", "--json", str(out))
    with open(out) as fh:
        expected = json.load(fh)
    t = ehs.tune(400, 1.2)
    assert t.pop("toml") == p.stdout and t == expected and t["sample_time_s"] == 0.001


def test_tune_bad_zeta_raises_the_cli_message():
    expected = cli_error("tune", "--wn", "400", "--zeta", "0.5")
    with pytest.raises(ehs.ScenarioError) as e:
        ehs.tune(400, 0.5)
    assert str(e.value) == expected


def test_sweep_equals_cli_sweep_csv(small, tmp_path):
    p = cli("sweep", small, "--key", "controller.k4", "--values", "0,0.5,2", "--key2", "reference.frequency_Hz",
            "--values2", "1:2:2", "--set", "sim.duration_s=0.3", "--out", str(tmp_path / "o"), "--no-plots")
    assert p.returncode == 0, p.stderr
    expected = read_csv(tmp_path / "o" / "sweep.csv")
    df = ehs.sweep(small, "controller.k4", [0, 0.5, 2], "reference.frequency_Hz", "1:2:2", sim__duration_s=0.3)
    assert len(df) == 6
    same_frame(df, expected)
    # The same from a Scenario object (no file) and from the CLI's value text.
    df2 = ehs.sweep(ehs.load(small, sim__duration_s=0.3), "controller.k4", "0,0.5,2", "reference.frequency_Hz", [1, 2])
    same_frame(df, df2)


def test_sweep_unknown_key_raises_the_cli_message(small, tmp_path):
    expected = cli_error("sweep", small, "--key", "controller.k44", "--values", "1,2", "--out", str(tmp_path / "o"),
                         "--no-plots")
    with pytest.raises(ehs.ScenarioError) as e:
        ehs.sweep(small, "controller.k44", [1, 2])
    assert str(e.value) == expected


def test_montecarlo_on_a_dask_cluster_equals_the_threaded_run(small):
    import distributed  # Debian python3-distributed (scripts/install-deps.sh)
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None,
                                  host="127.0.0.1") as cluster, distributed.Client(cluster) as client:
        df, summary = ehs.montecarlo(small, runs=10, seed=11, client=client, chunk=3)
        # The tasks ran in the worker processes, not here.
        pids = set(client.run(os.getpid).values())
        assert len(pids) == 2 and os.getpid() not in pids
    ref, ref_summary = ehs.montecarlo(small, runs=10, seed=11, threads=2)
    same_frame(df, ref)
    assert list(df["draw"]) == list(range(10))
    assert summary["threads"] == 2
    for k in ("wall_time_s", "threads"):
        summary.pop(k)
        ref_summary.pop(k)
    assert summary == ref_summary


def test_other_thread_runs_during_a_montecarlo_study(small):
    """The draws run without the GIL: a Python thread keeps counting meanwhile."""
    (df, _), wall, during, free_rate = gil_probe.count_during(
        lambda: ehs.montecarlo(small, runs=64, seed=2, threads=1, sim__duration_s=10.0))
    assert len(df) == 64 and wall > 0.3, wall
    assert during > 0.2 * free_rate * wall, (during, free_rate, wall)
