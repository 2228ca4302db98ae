# SPDX-License-Identifier: BSD-3-Clause
"""The package as Python users expect it (docs/python.md): ehs.__version__, ehs.data_path(),
ehs.plot from an ehs.run Result, __dir__, numpydoc docstrings with an example. Run by
tests/python/python_api.cmake with PYTHONPATH=<build>/python, EHS_CLI, EHS_SOURCE_DIR, EHS_VERSION.
"""
import inspect
import os
import re
import subprocess
import tempfile

import numpy as np
import pytest

import ehs

SOURCE = os.path.abspath(os.environ.get("EHS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")))
CLI = os.environ.get("EHS_CLI", os.path.join(SOURCE, "build", "bin", "ehs"))


def test_version_is_the_projects():
    assert ehs.__version__ == os.environ["EHS_VERSION"]
    assert re.fullmatch(r"[0-9]+\.[0-9]+\.[0-9]+", ehs.__version__)


def test_data_path_is_the_shipped_scenarios():
    base = ehs.data_path()
    assert os.path.isabs(base) and os.path.isdir(os.path.join(base, "paper"))
    f = ehs.data_path("paper", "fig1_sine.toml")
    assert os.path.samefile(f, os.path.join(SOURCE, "scenarios", "paper", "fig1_sine.toml"))  # the build tree's
    assert ehs.load(f).name == "fig1_sine"
    with pytest.raises(FileNotFoundError, match="no such file below the scenarios directory"):
        ehs.data_path("paper", "no_such.toml")


def test_dir_shows_the_api():
    names = dir(ehs)
    assert set(ehs.__all__) | {"__version__"} <= set(names)
    assert not [n for n in names if n.startswith("_") and n != "__version__"]
    for n in names:
        getattr(ehs, n)  # every name shown resolves (the compiled ones on first use)


def _lines(fig, skip_error_column=False):
    """The data lines of a figure; without the estimates figure's error column (every third
    axes), whose z_hat - z of two 10-digit trace.csv values is as coarse as that rounding."""
    return [np.asarray(line.get_xydata(), dtype=float) for i, ax in enumerate(fig.axes)
            if not (skip_error_column and i % 3 == 2) for line in ax.get_lines() if len(line.get_xydata()) > 1]


def test_plot_draws_a_result_as_its_run_directory():
    path = ehs.data_path("paper", "fig1_sine.toml")
    r = ehs.run(path, sim__duration_s=1.0)
    figs = ehs.plot.run_figures(r)
    assert set(figs) == {"position", "estimates"}
    with tempfile.TemporaryDirectory() as d:
        p = subprocess.run([CLI, "run", path, "--set", "sim.duration_s=1", "--out", os.path.join(d, "o")],
                           capture_output=True, text=True)
        assert p.returncode == 0, p.stderr
        from_dir = ehs.plot.run_figures(os.path.join(d, "o"))
    for name in figs:
        skip = name == "estimates"
        a, b = _lines(figs[name], skip), _lines(from_dir[name], skip)
        assert len(a) == len(b) > 3, name
        # trace.csv keeps 10 significant digits; a drawn difference of two such values (x1 - x1d,
        # z_hat - z) loses up to ~1e-5 of its own range to that rounding.
        for x, y in zip(a, b):
            assert x.shape == y.shape, name
            assert np.all(np.abs(x - y) <= 1e-3 * np.abs(y).max(axis=0) + 1e-15), name
    with tempfile.TemporaryDirectory() as d:
        written = ehs.plot.save(figs["position"], os.path.join(d, "position"), formats=("pdf",))
        assert os.path.getsize(written[0]) > 1000
    r.scenario = None
    with pytest.raises(TypeError, match="carries no scenario"):
        ehs.plot.run_figures(r)
    with pytest.raises(TypeError, match="expected a run directory"):
        ehs.plot.run_figures(42)


PUBLIC = [ehs.load, ehs.keys, ehs.run, ehs.tune, ehs.check, ehs.montecarlo, ehs.sweep, ehs.data_path,
          ehs.Result, ehs.Result.to_pandas, ehs.plot.run_figures]


@pytest.mark.parametrize("fn", PUBLIC, ids=lambda f: f.__qualname__)
def test_numpydoc_docstring_with_an_example(fn):
    doc = inspect.getdoc(fn)
    assert doc and len(doc.splitlines()) > 5, fn
    for section in ("Examples",) + (("Returns",) if fn is not ehs.Result else ("Attributes",)):
        assert re.search(rf"^{section}\n-{{{len(section)}}}$", doc, re.M), (fn.__qualname__, section)
    assert ">>> " in doc.split("Examples")[1]
    if inspect.isfunction(fn) and list(inspect.signature(fn).parameters) not in ([], ["self"]):
        assert re.search(r"^Parameters\n-{10}$", doc, re.M), fn.__qualname__


def test_examples_in_data_path_and_to_pandas_run():
    """The examples of data_path, keys and Result.to_pandas, run as doctests (quick ones)."""
    import doctest
    for fn in (ehs.data_path, ehs.keys, ehs.Result.to_pandas):
        t = doctest.DocTestFinder().find(fn, globs={})
        runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
        for test in t:
            runner.run(test)
        assert runner.failures == 0 and runner.tries > 0, fn.__qualname__
