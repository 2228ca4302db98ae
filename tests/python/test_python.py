# SPDX-License-Identifier: BSD-3-Clause
"""Tests of the Python module ehs (ehs._core): run by tests/python/python.cmake with
PYTHONPATH=<build>/python, EHS_CLI=<the ehs binary> and EHS_SOURCE_DIR=<the source tree>.

Run by hand: PYTHONPATH=build/python EHS_CLI=build/bin/ehs EHS_SOURCE_DIR=. \
    /usr/bin/python3 -m pytest -q tests/python/test_python.py
"""
import glob
import json
import math
import os
import subprocess
import tempfile
import tomllib

import numpy as np
import pytest

import ehs
import gil_probe  # tests/python/gil_probe.py (pytest puts this folder on the path)

SOURCE = os.path.abspath(os.environ.get("EHS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")))
CLI = os.environ.get("EHS_CLI", os.path.join(SOURCE, "build", "bin", "ehs"))
PAPER = sorted(glob.glob(os.path.join(SOURCE, "scenarios", "paper", "*.toml")))
METRICS = ["peak_error_m", "steady_peak_error_m", "rms_error_m", "steady_rms_error_m",
           "max_abs_current_mA", "current_total_variation_mA", "duration_s"]


def single_run_scenarios():
    out = []
    for f in PAPER:
        with open(f, "rb") as fh:
            if not tomllib.load(fh).get("compare", {}).get("controllers"):
                out.append(f)
    return out


def cli(*args):
    return subprocess.run([CLI, *args], capture_output=True, text=True)


def cli_error(*args):
    """The CLI's message for bad input: stderr after 'ehs: error: ' (exit 2)."""
    with tempfile.TemporaryDirectory() as d:
        p = cli("run", *args, "--out", os.path.join(d, "out"))
    assert p.returncode == 2, p.stderr
    first = p.stderr.splitlines()[0]
    assert first.startswith("ehs: error: "), p.stderr
    return first[len("ehs: error: "):]


def test_paper_scenarios_found():
    assert len(single_run_scenarios()) >= 5, PAPER


@pytest.mark.parametrize("path", single_run_scenarios(), ids=os.path.basename)
def test_metrics_equal_cli(path):
    with tempfile.TemporaryDirectory() as d:
        p = cli("run", path, "--out", os.path.join(d, "out"))
        assert p.returncode == 0, p.stderr
        with open(os.path.join(d, "out", "metrics.json")) as fh:
            expected = json.load(fh)
    r = ehs.run(ehs.load(path))
    assert r.status == "completed" and r.message == ""
    # The same entries as metrics.json (check_verdict, integrator_steps, ... included); a number
    # metrics.json leaves out (not finite) is NaN.
    assert set(METRICS) <= set(r.metrics)
    assert set(expected) == {k for k, v in r.metrics.items() if not (isinstance(v, float) and math.isnan(v))}
    for k in expected:
        if k == "wall_time_s":
            assert r.metrics[k] > 0
        elif isinstance(expected[k], str):
            assert r.metrics[k] == expected[k], k
        else:
            assert r.metrics[k] == pytest.approx(expected[k], rel=1e-12, abs=0.0), k
    # The trace: one numpy array per trace.csv column, all as long as the time axis.
    assert list(r.trace) == list(ehs._core.trace_columns)
    n = len(r.trace["t"])
    assert n > 100 and all(isinstance(v, np.ndarray) and v.shape == (n,) for v in r.trace.values())
    df = r.to_pandas()  # time as the index, the other columns in trace.csv's order
    assert df.index.name == "t" and np.array_equal(df.index.to_numpy(), r.trace["t"])
    assert list(df.columns) == list(r.trace)[1:] and len(df) == n
    assert np.array_equal(df["x1"].to_numpy(), r.trace["x1"])
    assert r.dataframe().equals(df)  # the former name, kept


def test_overrides_kwargs_dict_and_cli_agree():
    path = os.path.join(SOURCE, "scenarios", "paper", "fig1_sine.toml")
    a = ehs.load(path, controller__k4=0.0, sim__duration_s=1.0)
    b = ehs.load(path, {"controller.k4": 0, "sim.duration_s": 1})
    c = ehs.load(ehs.load(path), {"controller": {"k4": 0.0}}, sim__duration_s=1.0)
    assert a.to_toml() == b.to_toml() == c.to_toml()
    assert a.to_toml() != ehs.load(path).to_toml()
    assert a.name == "fig1_sine"
    # TOML text and a dict of keys load too; to_toml() round-trips.
    assert ehs.load(a.to_toml()).to_toml() == a.to_toml()
    assert ehs.load({"controller": {"k4": 1.5}}).to_toml() == ehs.load("[controller]\nk4 = 1.5\n").to_toml()
    with tempfile.TemporaryDirectory() as d:
        p = cli("run", path, "--set", "controller.k4=0", "--set", "sim.duration_s=1", "--out", os.path.join(d, "o"))
        assert p.returncode == 0, p.stderr
        with open(os.path.join(d, "o", "metrics.json")) as fh:
            expected = json.load(fh)
    r = ehs.run(a)
    for k in METRICS:
        assert r.metrics[k] == pytest.approx(expected[k], rel=1e-12, abs=0.0), k


def test_keys_match_cli():
    keys = ehs.keys()
    p = cli("keys", "--json")
    if p.returncode == 0 and p.stdout.lstrip().startswith("["):
        names = [k.get("key", k.get("name")) for k in json.loads(p.stdout)]
        assert [k["name"] for k in keys] == names
    by_name = {k["name"]: k for k in keys}
    k4 = by_name["controller.k4"]
    assert set(k4) >= {"name", "unit", "rule", "meaning", "default"} and k4["meaning"]
    assert "proposed" in by_name["controller.type"]["choices"]


BAD = [
    ("bad_value", "fig1_sine.toml", {"controller.k4": "-1"}),
    ("unknown_key", "fig1_sine.toml", {"controller.k5": "1"}),
    ("bad_choice", "fig1_sine.toml", {"controller.type": "nonesuch"}),
    ("not_a_number", "fig4_step.toml", {"sim.duration_s": "abc"}),
    ("missing_file", "no_such_file.toml", {}),
]


@pytest.mark.parametrize("name,file,sets", BAD, ids=[b[0] for b in BAD])
def test_bad_input_raises_with_cli_message(name, file, sets):
    path = os.path.join(SOURCE, "scenarios", "paper", file)
    args = [path]
    for k, v in sets.items():
        args += ["--set", f"{k}={v}"]
    expected = cli_error(*args)
    with pytest.raises(ehs.ScenarioError) as e:
        ehs.load(path, sets)
    assert isinstance(e.value, ValueError)
    assert str(e.value) == expected


def test_toml_syntax_error_has_cli_message():
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "bad.toml")
        with open(path, "w") as fh:
            fh.write("[controller]\nk4 = [\n")
        expected = cli_error(path)
        with pytest.raises(ehs.ScenarioError) as e:
            ehs.load(path)
    assert str(e.value) == expected and "TOML syntax error" in expected


def test_other_thread_runs_during_a_long_run():
    """ehs.run releases the GIL: a Python thread keeps counting while a long simulation runs."""
    s = ehs.load(os.path.join(SOURCE, "scenarios", "paper", "experiment_1khz.toml"),
                 sim__duration_s=600.0, sim__output_interval_s=0.01)
    r, wall, during, free_rate = gil_probe.count_during(lambda: ehs.run(s))
    assert r.status == "completed"
    assert wall > 0.3, wall  # long enough to tell
    # Holding the GIL for the run would let the counter run for at most one switch interval
    # (5 ms) of it; released, it counts at a good part of its free rate.
    assert during > 0.2 * free_rate * wall, (during, free_rate, wall)


@pytest.mark.parametrize("ctype", [t for t in ehs.keys() if t["name"] == "controller.type"][0]["choices"])
def test_step_many_equals_step_loop(ctype):
    s = ehs.load(os.path.join(SOURCE, "scenarios", "paper", "experiment_1khz.toml"), controller__type=ctype)
    c = ehs.Controller(s)
    ts = c.sample_time_s
    n = 2000
    t = np.arange(n) * ts
    y = 0.01 * np.sin(2 * np.pi * 0.5 * t) + 1e-6 * np.sin(977.0 * t)
    y[700] = math.nan  # a rejected sample and the recovery after it
    y[701:704] = 0.5   # out of stroke
    p = np.full(n, 1e5)
    u_many = c.step_many(t, y, p)
    c.reset()
    loop = [c.step(t[i], y[i], p[i]) for i in range(n)]
    u_loop = np.array([o["current_mA"] for o in loop])
    assert np.array_equal(u_many, u_loop)
    assert np.all(np.isfinite(u_many)) and np.any(u_many != 0.0)
    statuses = {o["status"] for o in loop}
    assert "ok" in statuses or "saturated" in statuses
    assert any(st.startswith("non_finite") for st in statuses) and "out_of_stroke" in statuses
    # After reset the same samples give the same currents again.
    c.reset()
    assert np.array_equal(c.step_many(t, y, p), u_many)


def test_step_many_rejects_mismatched_arrays():
    c = ehs.Controller(ehs.load(os.path.join(SOURCE, "scenarios", "paper", "experiment_1khz.toml")))
    with pytest.raises(ValueError):
        c.step_many(np.zeros(3), np.zeros(4))


def test_stubs_cover_the_module():
    """python/ehs/_core.pyi names every public name of ehs._core, and every class's members."""
    import ast
    import inspect
    with open(os.path.join(os.path.dirname(ehs.__file__), "_core.pyi")) as fh:
        tree = ast.parse(fh.read())
    stub = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            stub[node.name] = {n.name if hasattr(n, "name") else n.target.id for n in node.body
                               if isinstance(n, (ast.FunctionDef, ast.AnnAssign))} if isinstance(node, ast.ClassDef) else set()
        elif isinstance(node, ast.AnnAssign):
            stub[node.target.id] = set()
    public = {n for n in dir(ehs._core) if not n.startswith("_")}
    assert public == set(stub), public ^ set(stub)
    for name, members in stub.items():
        obj = getattr(ehs._core, name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            have = {n for n in dir(obj) if not n.startswith("_")}
            assert have == {m for m in members if not m.startswith("_")}, (name, have ^ members)


def test_pure_python_package_imports_without_the_compiled_module():
    src = os.path.join(SOURCE, "python")
    code = ("import ehs, ehs.plot, importlib.util as u; assert u.find_spec('ehs._core') is None; "
            "print(ehs.plot.__name__)")
    p = subprocess.run(["/usr/bin/python3", "-c", code], capture_output=True, text=True,
                       env={**os.environ, "PYTHONPATH": src}, cwd=tempfile.gettempdir())
    assert p.returncode == 0 and p.stdout.strip() == "ehs.plot", p.stderr


def test_diverged_run_reports_status_and_cli_message():
    path = os.path.join(SOURCE, "scenarios", "paper", "experiment_1khz.toml")
    with tempfile.TemporaryDirectory() as d:
        # The plain sine (starting at full speed, docs/paper-deviations.md item 14) makes it diverge.
        p = cli("run", path, "--set", "controller.k1=1e7", "--set", "reference.smooth_start_s=0",
                "--out", os.path.join(d, "o"))
    assert p.returncode == 3, p.stderr
    prefix = "ehs: experiment_1khz: "
    expected = [ln[len(prefix):] for ln in p.stderr.splitlines() if ln.startswith(prefix)]
    assert len(expected) == 1, p.stderr
    r = ehs.run(path, controller__k1=1e7, reference__smooth_start_s=0)
    assert r.status == "diverged" and r.message == expected[0]
    assert r.trace["t"][-1] < 4.0 and np.all(np.isfinite(r.trace["u"]))


def test_every_registry_controller_has_a_plot_label():
    """The figures name a controller by its registry row's label (`ehs keys`' controller table),
    which ehs writes into metrics.json (controller_label) and ehs.plot reads: no list of names
    in Python to forget a new controller in."""
    import re
    from ehs.plot._data import Run, controller_text
    text = subprocess.run([os.environ["EHS_CLI"], "keys"], check=True, capture_output=True, text=True).stdout
    table = text[text.index("## Controllers"):]
    rows = dict(re.findall(r"^\| `(\w+)` \| ([^|]+?) \|", table, re.M))
    assert len(rows) >= 7 and "p_vff" in rows
    assert all(rows.values()) and len(set(rows.values())) == len(rows)  # each its own label
    path = os.path.join(SOURCE, "scenarios", "paper", "experiment_1khz.toml")
    for ctype in ("p_vff", "proposed"):
        r = ehs.run(ehs.load(path, controller__type=ctype, sim__duration_s=0.05))
        assert r.metrics["controller_label"] == rows[ctype]
        assert controller_text(Run.from_result(r)) == rows[ctype]