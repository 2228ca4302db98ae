# SPDX-License-Identifier: BSD-3-Clause
"""Third hardening round of the Python door: the CLI's option rules (whole counts, ranges,
unknown keywords are TypeError, not scenario keys), and long calls that a Ctrl-C stops: the
KeyboardInterrupt arrives while the call runs (the C++ work checks a stop flag), not when it ends."""
import math
import os
import signal
import threading
import time

import pytest

import ehs

SRC = os.environ.get("EHS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
S = os.path.join(SRC, "scenarios", "paper", "experiment_1khz.toml")


def test_unknown_keyword_is_a_type_error_not_a_scenario_key():
    with pytest.raises(TypeError, match="unexpected keyword argument 'threads'"):
        ehs.run(S, threads=2)
    with pytest.raises(TypeError, match="unexpected keyword argument 'windw'"):
        ehs.check(S, windw=3)


@pytest.mark.parametrize("window", [0, 100000])
def test_check_window_out_of_range(window):
    with pytest.raises(ehs.ScenarioError, match="window"):
        ehs.check(S, window=window)


def test_check_window_is_refused_in_the_library_too():
    # The rule lives in studies::check_scenario: the binding itself refuses it (no Python-side check).
    from ehs import _core
    s = _core.load_scenario(S, [])
    with pytest.raises(ehs.ScenarioError, match=r"--window\) = 0"):
        _core.check(s, 0, False, "", [], 16, 1)


def test_sweep_refuses_nan_values():
    with pytest.raises(ehs.ScenarioError, match="not a finite number"):
        ehs.sweep(S, "controller.k4", [math.nan])


def test_sweep_refuses_the_same_key_twice():
    with pytest.raises(ehs.ScenarioError, match="the same key as --key"):
        ehs.sweep(S, "controller.kappa", [0.3], key2="controller.kappa", values2=[0.4, 0.5])


@pytest.mark.parametrize("kw,exc", [({"runs": 2.5}, TypeError), ({"runs": 10**9}, ehs.ScenarioError),
                                    ({"runs": 0}, ehs.ScenarioError), ({"threads": -1}, ehs.ScenarioError),
                                    ({"threads": 0}, ehs.ScenarioError), ({"seed": -1}, ehs.ScenarioError),
                                    ({"seed": 2**64}, ehs.ScenarioError), ({"seed": 1.5}, TypeError)])
def test_montecarlo_options_follow_the_cli_rules(kw, exc):
    args = {"runs": 2, **kw}
    with pytest.raises(exc):
        ehs.montecarlo(S, **args)


def test_tune_sample_time_zero_is_refused_not_the_default():
    with pytest.raises(ehs.ScenarioError, match="--sample-time"):
        ehs.tune(387, 1.03, sample_time_s=0)
    with pytest.raises(ehs.ScenarioError, match="--kappa"):
        ehs.tune(387, 1.03, kappa=0)
    assert ehs.tune(387, 1.03, kappa=math.inf)["kappa"] == "inf"


def interrupt_after(delay_s):
    """Sends SIGINT to this process after delay_s; returns the time it was sent (a list, filled)."""
    sent = []

    def fire():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)
    t = threading.Timer(delay_s, fire)
    t.start()
    return t, sent


@pytest.mark.parametrize("call", [
    lambda: ehs.run(S, sim__duration_s=400.0),
    lambda: ehs.check(S, worst_case=True, random_points=100000),
    lambda: ehs.montecarlo(S, runs=3000, threads=1),
], ids=["run_400s", "check_worst_case", "montecarlo_3000"])
def test_long_calls_stop_on_ctrl_c(call):
    timer, sent = interrupt_after(0.5)
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
        late = time.monotonic() - sent[0]
    finally:
        timer.cancel()
    print(f"KeyboardInterrupt {late * 1e3:.0f} ms after SIGINT")
    # The goal is 0.2 s; the bound leaves room for a loaded machine (before: 6-23 s, the whole call).
    assert late < 1.0
    # The stop request is cleared: the next call runs to its end.
    assert ehs.run(S, sim__duration_s=0.2).status == "completed"


def door_cases():
    with open(os.path.join(SRC, "tests", "data", "four_doors.tsv")) as f:
        rows = [line.rstrip("\n").split("\t") for line in f if line.strip() and not line.startswith("#")]
    assert len(rows) >= 10
    return rows


@pytest.mark.parametrize("key,value,rule", door_cases())
def test_four_doors_cli_and_python(key, value, rule, tmp_path):
    """The CLI and Python doors of tests/data/four_doors.tsv (the C ABI and the configuration
    library: tests/studies/test_harden3.cpp): the same key and rule named."""
    import subprocess
    cli = os.environ.get("EHS_CLI")
    if cli:
        r = subprocess.run([cli, "run", S, "--set", f"{key}={value}", "--out", str(tmp_path / "out")],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 2, r.stderr
        assert f"{key}: {rule}" in r.stderr
    with pytest.raises(ehs.ScenarioError) as e:
        ehs.load(S, {key: float(value)})
    assert f"{key}: {rule}" in str(e.value)


def test_run_warns_of_a_failed_check_as_the_cli_does():
    with pytest.warns(RuntimeWarning, match="pre-flight check finds this design unstable"):
        r = ehs.run(S, sim__duration_s=1.0, observer__bandwidth_rad_s=700.0)
    assert r.check_verdict == "unstable"
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the shipped design: no warning
        assert ehs.run(S).check_verdict == "stable"


def test_sweep_warns_of_a_failed_check_as_the_cli_does():
    with pytest.warns(RuntimeWarning, match="finds 1 of the 2 designs not stable"):
        df = ehs.sweep(S, "observer.bandwidth_rad_s", [700.0, 2500.0])
    assert list(df["check_verdict"]) == ["unstable", "stable"]
