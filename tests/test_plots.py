#!/usr/bin/python3
"""Tests of the figures (python/ehs/plot) on small real run directories made with the `ehs` tool.

usage: test_plots.py EHS_BINARY SOURCE_DIR   (registered with ctest by tests/plots.cmake)
"""
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest

EHS = None
SRC = None


def ehs(*args):
    r = subprocess.run([EHS, *args], capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        raise RuntimeError(f"ehs {' '.join(args)}: exit {r.returncode}: {r.stderr}")
    return r


def scenario(name):
    return os.path.join(SRC, "scenarios", "paper", name + ".toml")


def drawn_texts(fig):
    """Every text the figure draws: titles, labels, notes, legends, offsets, and the tick labels
    of ticks inside the axis limits (matplotlib keeps, but does not draw, the others)."""
    ticklabels = set()
    out = []
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            eps = 1e-9 * max(1.0, abs(hi - lo))
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                for lab in (tick.label1, tick.label2):
                    ticklabels.add(id(lab))
                    if lo - eps <= tick.get_loc() <= hi + eps and lab.get_visible():
                        out.append(lab)
    out += [t for t in fig.findobj(Text) if id(t) not in ticklabels]
    return out


class Plots(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        sys.path.insert(0, os.path.join(SRC, "python"))
        import matplotlib

        matplotlib.use("Agg")
        global plot, figures, Text, FigureCanvasAgg
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.text import Text

        from ehs import plot
        from ehs.plot import figures

        cls.tmp = tempfile.mkdtemp(prefix="ehs-plots-")
        cls.cont = os.path.join(cls.tmp, "fig1")
        cls.sampled = os.path.join(cls.tmp, "exp")
        cls.comp = os.path.join(cls.tmp, "comp")
        ehs("run", scenario("fig1_sine"), "--set", "sim.duration_s=1", "--out", cls.cont)
        ehs("run", scenario("experiment_1khz"), "--set", "sim.duration_s=1", "--out", cls.sampled)
        ehs("compare", scenario("table2"), "--controllers", "proposed,backstepping,pid", "--set", "sim.duration_s=1",
            "--no-plots", "--out", cls.comp)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def all_figures(self):
        figs = {}
        for name, d in (("cont", self.cont), ("sampled", self.sampled)):
            for kind, f in plot.run_figures(d).items():
                figs[f"{name}/{kind}"] = f
        figs["comparison"] = plot.comparison_figure(self.comp)
        return figs

    def test_sizes_and_fonts_at_the_physical_size(self):
        for name, fig in self.all_figures().items():
            with self.subTest(figure=name):
                w, h = fig.get_size_inches()
                expected = plot.ONE_COLUMN_IN if name.endswith("position") else plot.TWO_COLUMN_IN
                self.assertAlmostEqual(w, expected, places=6)
                self.assertLess(h, 9.0)  # fits a page
                # Draw (as the saving does) so that every tick label exists, then look at every text.
                canvas = FigureCanvasAgg(fig)
                with plot.style():
                    canvas.draw()
                renderer = canvas.get_renderer()
                fig_box = fig.bbox
                texts = [t for t in drawn_texts(fig) if t.get_visible() and t.get_text().strip()]
                self.assertGreater(len(texts), 20)
                for t in texts:
                    # Points are physical: the figure is printed at get_size_inches().
                    self.assertGreaterEqual(t.get_fontsize(), plot.MIN_FONT_PT, repr(t.get_text()))
                    # ... and nothing is cut off at the figure's edges.
                    bb = t.get_window_extent(renderer)
                    tol = 1.0
                    self.assertTrue(bb.x0 >= fig_box.x0 - tol and bb.x1 <= fig_box.x1 + tol and
                                    bb.y0 >= fig_box.y0 - tol and bb.y1 <= fig_box.y1 + tol,
                                    f"{t.get_text()!r} at {bb} outside the figure {fig_box}")

    def test_python_m_ehs_plot_writes_png_pdf_svg(self):
        env = dict(os.environ, PYTHONPATH=os.path.join(SRC, "python"))
        r = subprocess.run(["/usr/bin/python3", "-m", "ehs.plot", self.tmp, "--jobs", "2"], capture_output=True,
                           text=True, env=env, timeout=600)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("plotting", r.stdout)
        expect = [(self.cont, "position"), (self.cont, "estimates"), (self.sampled, "position"),
                  (self.sampled, "estimates"), (self.comp, "comparison"), (os.path.join(self.comp, "pid"), "position")]
        for d, kind in expect:
            base = os.path.join(d, kind)
            with open(base + ".png", "rb") as f:
                head = f.read(24)
            self.assertEqual(head[:8], b"\x89PNG\r\n\x1a\n", base)
            width_px = struct.unpack(">I", head[16:20])[0]
            inches = plot.ONE_COLUMN_IN if kind == "position" else plot.TWO_COLUMN_IN
            self.assertEqual(width_px, round(inches * 150), base)
            with open(base + ".pdf", "rb") as f:
                self.assertEqual(f.read(5), b"%PDF-", base)
            with open(base + ".svg") as f:
                self.assertIn("<svg", f.read(2000), base)
        # A baseline's z_hat is not an HGESO estimate: no estimates figure for it.
        self.assertFalse(os.path.exists(os.path.join(self.comp, "pid", "estimates.png")))
        # The scripts/ shim draws the same for one run directory.
        r = subprocess.run(["/usr/bin/python3", os.path.join(SRC, "scripts", "plot_paper.py"), self.cont],
                           capture_output=True, text=True, timeout=600)
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_bad_directory_is_refused(self):
        env = dict(os.environ, PYTHONPATH=os.path.join(SRC, "python"))
        empty = os.path.join(self.tmp, "empty")
        os.makedirs(empty, exist_ok=True)
        r = subprocess.run(["/usr/bin/python3", "-m", "ehs.plot", empty], capture_output=True, text=True, env=env)
        self.assertEqual(r.returncode, 2)
        self.assertIn("no trace.csv or comparison.json", r.stderr)

    def test_titles_say_what_was_run(self):
        cont = plot.position_figure(self.cont)._suptitle.get_text()
        for s in ("fig1_sine", "20 mm sin(2π·0.5 Hz·t)", "continuous time", "m, Vt +20 %", "-20 %", "load 1000 N"):
            self.assertIn(s, cont)
        sampled = plot.estimates_figure(self.sampled)._suptitle.get_text()
        for s in ("experiment_1khz", "Ts = 1 ms", "12-bit position ADC", "observer bandwidth 2750 rad/s", "rig"):
            self.assertIn(s, sampled)
        comp = plot.comparison_figure(self.comp)._suptitle.get_text()
        self.assertIn("controller comparison", comp)
        self.assertIn("Ts = 1 ms", comp)

    def test_startup_transient_has_its_own_panels_and_is_not_clipped(self):
        run = plot.Run(self.cont)
        fig = plot.position_figure(run)
        d = run.trace
        err = (d["x1"] - d["x1d"]) * 1e6
        e0, e1 = fig.axes[1], fig.axes[2]  # error: start-up, after start-up
        ts = e0.get_xlim()[1]
        self.assertAlmostEqual(e1.get_xlim()[0], ts)
        start = d["t"] <= ts
        lo, hi = e0.get_ylim()
        self.assertLessEqual(lo, err[start].min())
        self.assertGreaterEqual(hi, err[start].max())
        lo, hi = e1.get_ylim()
        self.assertLessEqual(lo, err[~start].min())
        self.assertGreaterEqual(hi, err[~start].max())
        # The start-up peak is far larger than the rest, which gets its own scale.
        self.assertGreater(abs(err[start]).max(), 10 * abs(err[~start]).max())
        self.assertLess(e1.get_ylim()[1] - e1.get_ylim()[0], 0.2 * (e0.get_ylim()[1] - e0.get_ylim()[0]))

    def test_estimates_have_error_panels_and_rig_signals(self):
        run = plot.Run(self.sampled)
        fig = plot.estimates_figure(run)
        self.assertEqual(len(fig.axes), 12)  # z1..z4 x (start-up, after start-up, error)
        d = run.trace
        rig = figures.rig_signals(d)
        dt = d["t"][1] - d["t"][0]
        self.assertAlmostEqual(rig["z2"][10], (d["y"][11] - d["y"][10]) / dt)  # forward Euler, as on the rig
        z3_err_axes = fig.axes[3 * 2 + 2]
        self.assertIn("rig", z3_err_axes.texts[0].get_text())

    def test_z3_error_of_fig1_is_the_observer_lag(self):
        # docs/figures.md: in continuous time z3_hat - z3 = -(L2/L4) dd/dt = -6 dd/dt / w^2 to first order.
        import numpy as np

        run = plot.Run(self.cont)
        d = run.trace
        pred = figures.lag_prediction(run, d)
        t = d["t"]
        late = t >= 0.5
        e3 = (d["z3_hat"] - d["z3"])[late]
        self.assertGreater(np.corrcoef(e3, pred[late])[0, 1], 0.99)
        self.assertLess(np.abs(e3 - pred[late]).max(), 0.2 * np.abs(e3).max())

    def test_reproduce_summary_has_the_paper_value_and_the_target_beside_each_row(self):
        scen = os.path.join(self.tmp, "scen")
        os.makedirs(scen, exist_ok=True)
        for name in ("fig1_sine", "table2"):
            with open(scenario(name)) as f:
                text = f.read().replace("duration_s = 4.0", "duration_s = 1.0").replace("duration_s = 6.0",
                                                                                       "duration_s = 1.0")
            with open(os.path.join(scen, name + ".toml"), "w") as f:
                f.write(text)
        out = os.path.join(self.tmp, "repro")
        r = ehs("reproduce", "--scenarios", scen, "--no-plots", "--out", out)
        self.assertIn("[1/2] fig1_sine", r.stdout)
        self.assertIn("[2/2] table2: comparing 6 controllers", r.stdout)
        with open(os.path.join(out, "summary.md")) as f:
            md = f.read()
        header = next(line for line in md.splitlines() if line.startswith("| scenario |"))
        cols = [c.strip() for c in header.strip("|").split("|")]
        self.assertEqual(cols[1:5], ["steady peak error [um]", "peak error [um]", "paper", "target"])
        rows = {line.split("|")[1].strip(): [c.strip() for c in line.strip("|").split("|")]
                for line in md.splitlines() if line.startswith("| ") and not line.startswith("| scenario")}
        self.assertIn("2.6 um", rows["fig1_sine"][4])
        self.assertIn("0.39 mm", rows["table2/proposed"][3])
        self.assertIn("1.11 mm", rows["table2/backstepping"][3])
        self.assertIn("docs/figures.md", md)

    def test_comparison_has_a_row_per_controller_with_its_own_current_scale(self):
        import numpy as np

        comp, runs = __import__("ehs.plot.comparison", fromlist=["x"]).comparison_runs(self.comp)
        fig = plot.comparison_figure(self.comp)
        self.assertEqual(len(fig.axes), 3 * len(runs))
        for i, (c, r) in enumerate(runs):
            u_ax = fig.axes[3 * i + 2]
            umax = float(np.abs(r.trace["u"]).max())
            lo, hi = u_ax.get_ylim()
            # Each controller's current fills its own panel: a chattering one cannot hide the others.
            self.assertLessEqual(max(abs(lo), abs(hi)), 1.3 * umax + 1e-9, c["controller"])
            self.assertGreaterEqual(max(abs(lo), abs(hi)), umax, c["controller"])


if __name__ == "__main__":
    EHS, SRC = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0], "-v"])
