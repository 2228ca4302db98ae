#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Tests of the figures (python/ehs/plot) on small real run directories made with the `ehs` tool.

usage: test_plots.py EHS_BINARY SOURCE_DIR   (registered with ctest by tests/cli/plots.cmake)
"""
import os
import re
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
        # Off by default (the caption says it, captions.md; tests/release/figures_journal_test.py), on with
        # EHS_PLOT_TITLES=1 (--titles); the caption has the same text.
        self.assertIn("fig1_sine", plot.position_figure(self.cont).ehs_caption)
        os.environ["EHS_PLOT_TITLES"] = "1"
        self.addCleanup(os.environ.pop, "EHS_PLOT_TITLES", None)
        cont = plot.position_figure(self.cont)._suptitle.get_text()
        for s in ("fig1_sine", "20 mm sin(2π·0.5 Hz·t)", "continuous time", "m, Vt +20 %", "-20 %", "load 1000 N"):
            self.assertIn(s, cont)
        sampled = plot.estimates_figure(self.sampled)._suptitle.get_text()
        # The observer bandwidth the run used (its resolved scenario.toml), in the title.
        import tomllib
        with open(os.path.join(self.sampled, "scenario.toml"), "rb") as f:
            bw = tomllib.load(f)["observer"]["bandwidth_rad_s"]
        for s in ("experiment_1khz", "Ts = 1 ms", "12-bit position ADC", f"observer bandwidth {bw:g} rad/s", "rig"):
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
        # Where each peak error comes from: fig1's is the start-up under the load (t = 2 ms).
        self.assertEqual(cols[-1], "peak from")
        self.assertEqual(rows["fig1_sine"][-1], "start-up")
        self.assertTrue(all(r[-1] in ("start-up", "steady") for r in rows.values()), rows)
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

    def test_a_reused_figure_draws_exactly_what_a_fresh_one_does(self):
        # Each worker of the pool keeps one figure per layout (_reuse.FigureCache) and draws the next
        # run of that layout into it: the SVG must be byte-for-byte that of a new figure.
        import io

        import matplotlib

        from ehs.plot._reuse import FigureCache

        def svg(fig):
            b = io.BytesIO()
            plot.save(fig, os.path.join(self.tmp, "reuse"), formats=("png",))  # freezes ticks, as saving does
            with plot.style(), matplotlib.rc_context({"svg.hashsalt": "ehs"}):
                fig.savefig(b, format="svg", metadata={"Date": None})
            return b.getvalue()

        cases = [("estimates", figures.estimates_figure, self.cont, self.sampled),
                 ("position", figures.position_figure, os.path.join(self.comp, "pid"),
                  os.path.join(self.comp, "backstepping"))]
        for kind, make, first, second in cases:
            with self.subTest(figure=kind):
                cache = FigureCache()
                fresh = [svg(make(plot.Run(d))) for d in (second, first)]
                reused = [svg(make(plot.Run(d), cache=cache)) for d in (first, second, first)]
                self.assertEqual(len(cache._layouts), 1, "the two runs should share a layout")
                self.assertEqual(reused[1], fresh[0])
                self.assertEqual(reused[2], fresh[1])
                self.assertNotEqual(fresh[0], fresh[1])

    def test_saving_shortcuts_leave_the_pixels_as_matplotlib_draws_them(self):
        # save() fixes the ticks once and draws each axis's tick marks as one marker line; the PNG
        # must be pixel for pixel a plain savefig of the same figure.
        import numpy as np
        from PIL import Image

        for kind, make, d in (("position", figures.position_figure, self.sampled),
                              ("estimates", figures.estimates_figure, self.cont)):
            with self.subTest(figure=kind):
                base = os.path.join(self.tmp, f"pixels_{kind}")
                plot.save(make(plot.Run(d)), base, formats=("png",))
                with plot.style():
                    make(plot.Run(d)).savefig(base + "_plain.png")
                a = np.asarray(Image.open(base + ".png").convert("RGB"))
                b = np.asarray(Image.open(base + "_plain.png").convert("RGB"))
                self.assertEqual(a.shape, b.shape)
                self.assertEqual(int(np.abs(a.astype(int) - b).max()), 0)

    def test_the_pool_draws_every_figure_and_names_the_one_that_failed(self):
        """python3 -m ehs.plot on a tree where one run's trace is broken: its figures fail (named
        with the traceback on stderr, FAILED in their progress line), every other figure is still
        drawn by the pool, and the exit status is 1; the same tree without it: exit 0."""
        root = tempfile.mkdtemp(prefix="ehs-plots-pool-")  # not under self.tmp, which other tests walk
        self.addCleanup(shutil.rmtree, root, True)
        good, bad = os.path.join(root, "good"), os.path.join(root, "bad")
        shutil.copytree(self.cont, good)
        shutil.copytree(self.cont, bad)
        with open(os.path.join(bad, "trace.csv"), "w") as f:
            f.write("t,x1\n0,zero\n")  # not a trace: its figures fail, the others are drawn
        for d in (good, bad):
            for name in os.listdir(d):
                if name.endswith((".png", ".pdf", ".svg")):
                    os.remove(os.path.join(d, name))
        env = dict(os.environ, PYTHONPATH=os.path.join(SRC, "python"))

        def draw(d):
            return subprocess.run(["/usr/bin/python3", "-m", "ehs.plot", d, "--jobs", "2"], capture_output=True,
                                  text=True, env=env, timeout=300)

        r = draw(root)
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("plotting 4 figures (png, pdf, svg) with 2 worker process(es)", r.stdout)
        self.assertEqual(len([line for line in r.stdout.splitlines() if line.startswith("  [")]), 4, r.stdout)
        self.assertIn("plotted 2 of 4 figures", r.stdout)
        self.assertRegex(r.stdout, r"bad/position \(.*\) FAILED")
        self.assertIn("ehs.plot: bad/position: failed:", r.stderr)
        self.assertIn("ehs.plot: bad/estimates: failed:", r.stderr)
        self.assertIn("could not convert string", r.stderr)  # the traceback's reason
        for kind in ("position", "estimates"):
            for ext in ("png", "pdf", "svg"):
                self.assertTrue(os.path.getsize(os.path.join(good, f"{kind}.{ext}")) > 0)
        self.assertFalse(os.path.exists(os.path.join(bad, "position.png")))
        shutil.rmtree(bad)
        r = draw(root)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("plotted 2 of 2 figures", r.stdout)

    def test_reproduce_reports_progress_line_by_line_and_exits_honestly(self):
        scen = os.path.join(self.tmp, "scen_progress")
        os.makedirs(scen, exist_ok=True)
        for name in ("fig1_sine", "table2"):
            with open(scenario(name)) as f:
                text = f.read().replace("duration_s = 4.0", "duration_s = 0.5").replace("duration_s = 6.0",
                                                                                       "duration_s = 0.5")
            with open(os.path.join(scen, name + ".toml"), "w") as f:
                f.write(text)
        out = os.path.join(self.tmp, "repro_progress")
        # stdout is a pipe here, as with `| cat`: every line arrives, in order.
        r = ehs("reproduce", "--scenarios", scen, "--out", out)
        lines = r.stdout.splitlines()

        def index(prefix):
            return next(i for i, line in enumerate(lines) if line.startswith(prefix))

        self.assertLess(index("[1/2] fig1_sine:"), index("[1/2] fig1_sine: done in"))
        self.assertLess(index("[1/2] fig1_sine: done in"), index("[2/2] table2: comparing 6 controllers"))
        self.assertLess(index("[2/2] table2: comparing"), index("[2/2] table2: done in"))
        # fig1: position + estimates; table2: the comparison, a position per controller, the proposed's estimates.
        self.assertIn("plotting 10 figures", r.stdout)
        figure_lines = [line for line in lines if line.startswith("  [")]
        self.assertEqual(len(figure_lines), 10, r.stdout)
        self.assertTrue(figure_lines[-1].startswith("  [10/10]"), figure_lines[-1])
        self.assertLess(index("plotted 10 of 10 figures"), index("wrote "))
        for rel in ("fig1_sine/estimates.svg", "table2/comparison.pdf", "table2/ladrc/position.png"):
            self.assertTrue(os.path.getsize(os.path.join(out, rel)) > 0, rel)
        # A plotting process that fails: exit 1, and the previous results stay as they were.
        before = sorted(os.listdir(out))
        r = subprocess.run([EHS, "reproduce", "--scenarios", scen, "--out", out, "--python", "/bin/false"],
                           capture_output=True, text=True, timeout=600)
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("plotting", r.stderr)
        self.assertEqual(sorted(os.listdir(out)), before)
        self.assertEqual([n for n in os.listdir(self.tmp) if "staging" in n], [])
        # A run that diverges after others were queued for plotting: exit 3, results kept as well.
        with open(os.path.join(scen, "fig1_sine.toml")) as f:
            text = f.read().replace('name = "fig1_sine"', 'name = "zz_diverges"')
        with open(os.path.join(scen, "zz_diverges.toml"), "w") as f:
            f.write(text + "\n[axis]\nstroke_m = 0.02\n")  # left by the tracking error (tests/cli/cli_test.py)
        r = subprocess.run([EHS, "reproduce", "--scenarios", scen, "--out", out], capture_output=True, text=True,
                           timeout=600)
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn("zz_diverges", r.stderr)
        self.assertEqual(sorted(os.listdir(out)), before)
        self.assertEqual([n for n in os.listdir(self.tmp) if "staging" in n], [])

    def test_reproduce_terminated_while_plotting_leaves_nothing_behind(self):
        import signal
        import time

        scen = os.path.join(self.tmp, "scen_term")
        os.makedirs(scen, exist_ok=True)
        with open(scenario("table2")) as f:
            text = f.read().replace("duration_s = 6.0", "duration_s = 0.5")
        with open(os.path.join(scen, "table2.toml"), "w") as f:
            f.write(text)
        parent = os.path.join(self.tmp, "term_parent")
        os.makedirs(parent, exist_ok=True)
        p = subprocess.Popen([EHS, "reproduce", "--scenarios", scen, "--out", os.path.join(parent, "r")],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for line in p.stdout:
            if line.startswith("plotting "):
                break
        p.send_signal(signal.SIGTERM)  # ehs only: ehs stops its plotting process (group), then cleans up
        _, err = p.communicate(timeout=120)
        self.assertEqual(p.returncode, -signal.SIGTERM)
        self.assertEqual([n for n in os.listdir(parent) if not n.endswith(".lock")], [])
        self.assertNotIn("Traceback", err)

        def plotters():
            found = []
            for pid in filter(str.isdigit, os.listdir("/proc")):
                try:
                    with open(f"/proc/{pid}/cmdline", "rb") as f:
                        if parent.encode() in f.read():
                            found.append(pid)
                except OSError:
                    pass
            return found

        deadline = time.monotonic() + 30
        while plotters() and time.monotonic() < deadline:
            time.sleep(0.1)
        self.assertEqual(plotters(), [])

    def test_a_missing_interpreter_is_refused_and_nothing_is_published(self):
        """--python naming no program: `ehs compare` and `ehs reproduce` exit 1 naming the command
        and --python, and leave nothing beside --out but the lock file."""
        scen = os.path.join(self.tmp, "scen_nopython")
        os.makedirs(scen, exist_ok=True)
        with open(scenario("fig1_sine")) as f:
            text = re.sub(r"(?m)^duration_s = .*$", "duration_s = 0.2", f.read())
        with open(os.path.join(scen, "fig1_sine.toml"), "w") as f:
            f.write(text)
        with open(scenario("table2")) as f:
            text = re.sub(r"(?m)^duration_s = .*$", "duration_s = 0.2", f.read())
        table2 = os.path.join(self.tmp, "table2_nopython.toml")
        with open(table2, "w") as f:
            f.write(text)
        missing = os.path.join(self.tmp, "no_such_python")
        for name, args in (("compare", ["compare", table2, "--controllers", "pid"]),
                           ("reproduce", ["reproduce", "--scenarios", scen])):
            with self.subTest(command=name):
                parent = os.path.join(self.tmp, "nopython_" + name)
                os.makedirs(parent, exist_ok=True)
                r = subprocess.run([EHS, *args, "--out", os.path.join(parent, "r"), "--python", missing],
                                   capture_output=True, text=True, timeout=120)
                self.assertEqual(r.returncode, 1, r.stderr)
                self.assertIn("cannot start the plotting process", r.stderr)
                self.assertIn(missing, r.stderr)
                self.assertIn("--python names the interpreter", r.stderr)
                self.assertEqual([n for n in os.listdir(parent) if not n.endswith(".lock")], [])

    def test_a_terminated_ehs_stops_its_plotting_processes_before_it_removes_their_files(self):
        """SIGTERM while a plotting process and its worker are busy in the staging directory:
        ehs stops them (their process group) before it removes the directory, so neither sees it
        go nor writes into it while it goes. A stand-in interpreter (--python) writes and lists
        files there without pause until it is killed; `ehs reproduce` (plot_results.py) and `ehs
        compare` (plot_paper.py, then plot_compare.py) both."""
        import signal
        import stat
        import threading
        import time

        probe = os.path.join(self.tmp, "probe_python")
        with open(probe, "w") as f:
            f.write("""#!/usr/bin/python3
import os, signal, sys
d = sys.argv[-1]  # the staging directory, as the plotting scripts get it
if os.environ.get("PROBE_IGNORES_SIGTERM"):
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # ehs must still end it (it sends SIGKILL)
os.fork()  # two writers, as the plotting process and its worker
os.write(1, b"probing %d\\n" % os.getpid())  # one write: the two lines do not interleave
n = 0
while True:
    try:
        with open(os.path.join(d, "probe-%d-%d" % (os.getpid(), n % 8)), "w") as f:
            f.write("x" * 4096)
        os.listdir(d)
    except OSError as e:
        print("PROBE: the staging directory went while its plotting process ran:", e, file=sys.stderr, flush=True)
        sys.exit(1)
    n += 1
""")
        os.chmod(probe, stat.S_IRWXU)
        scen = os.path.join(self.tmp, "scen_probe")
        os.makedirs(scen, exist_ok=True)
        with open(scenario("fig1_sine")) as f:
            text = re.sub(r"(?m)^duration_s = .*$", "duration_s = 0.2", f.read())
        with open(os.path.join(scen, "fig1_sine.toml"), "w") as f:
            f.write(text)
        with open(scenario("table2")) as f:
            text = re.sub(r"(?m)^duration_s = .*$", "duration_s = 0.2", f.read())
        with open(os.path.join(self.tmp, "table2.toml"), "w") as f:  # not in scen: reproduce runs only fig1
            f.write(text)

        def probes(parent):
            found = []
            for pid in filter(str.isdigit, os.listdir("/proc")):
                try:
                    with open(f"/proc/{pid}/cmdline", "rb") as f:
                        cmd = f.read()
                    if probe.encode() in cmd and parent.encode() in cmd:
                        found.append(pid)
                except OSError:
                    pass
            return found

        reproduce = ["reproduce", "--scenarios", scen]
        compare = ["compare", os.path.join(self.tmp, "table2.toml"), "--controllers", "pid"]
        for name, args, ignores in (("reproduce", reproduce, False), ("compare", compare, False),
                                    ("reproduce_sigterm_ignored", reproduce, True)):
            with self.subTest(command=name):
                parent = os.path.join(self.tmp, "probe_parent_" + name)
                os.makedirs(parent, exist_ok=True)
                env = dict(os.environ, **({"PROBE_IGNORES_SIGTERM": "1"} if ignores else {}))
                p = subprocess.Popen([EHS, *args, "--out", os.path.join(parent, "r"), "--python", probe],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
                # A test that fails, not one that hangs: everything killed after 60 s.
                watchdog = threading.Timer(60, lambda p=p, parent=parent: [p.kill()] + [
                    os.kill(int(q), signal.SIGKILL) for q in probes(parent)])
                watchdog.start()
                self.addCleanup(watchdog.cancel)  # also when an assertion below fails
                seen = 0
                for line in p.stdout:
                    seen += line.startswith("probing")
                    if seen == 2:
                        break
                self.assertEqual(seen, 2, "the stand-in plotting processes did not start")
                time.sleep(0.3)  # both writing
                t_signal = time.monotonic()
                p.send_signal(signal.SIGTERM)
                _, err = p.communicate(timeout=60)
                stop_s = time.monotonic() - t_signal
                self.assertEqual(p.returncode, -signal.SIGTERM, err)
                self.assertNotIn("PROBE", err)
                # The group is killed (SIGKILL), so ignoring SIGTERM changes nothing (the bound is
                # loose for a loaded machine).
                self.assertLess(stop_s, 10)
                self.assertEqual([n for n in os.listdir(parent) if not n.endswith(".lock")], [])
                self.assertEqual(probes(parent), [])
                watchdog.cancel()


    def _short_fig1(self, name):
        scen = os.path.join(self.tmp, name)
        os.makedirs(scen, exist_ok=True)
        with open(scenario("fig1_sine")) as f:
            text = re.sub(r"(?m)^duration_s = .*$", "duration_s = 0.2", f.read())
        with open(os.path.join(scen, "fig1_sine.toml"), "w") as f:
            f.write(text)
        return scen

    def _stand_in(self, name, text):
        import stat

        path = os.path.join(self.tmp, name)
        with open(path, "w") as f:
            f.write(text)
        os.chmod(path, stat.S_IRWXU)
        return path

    def test_a_failing_figure_publishes_nothing_and_exits_1(self):
        """One figure job of the real pool fails (the real interpreter and ehs.plot, with the
        estimates figure of fig1_sine made to raise in the workers): `ehs reproduce` exits 1
        naming that figure, the previous result stays as it was, no staging directory is left and
        no plotting process survives."""
        failing = self._stand_in("failing_python", """#!/usr/bin/python3
import os, runpy, sys
script = sys.argv[1]
sys.argv = sys.argv[1:]
sys.path.insert(0, os.path.dirname(script))
import _find_ehs  # the source tree's ehs, as the script finds it
from ehs.plot import figures
real = figures.estimates_figure
def estimates_figure(run, **kw):
    if os.path.basename(run.path) == "fig1_sine":
        raise RuntimeError("injected failure of one figure job")
    return real(run, **kw)
figures.estimates_figure = estimates_figure  # the workers fork from here: they inherit it
runpy.run_path(script, run_name="__main__")
""")
        scen = self._short_fig1("scen_failing")
        parent = os.path.join(self.tmp, "failing_parent")
        os.makedirs(parent, exist_ok=True)
        out = os.path.join(parent, "r")
        ehs("reproduce", "--scenarios", scen, "--out", out)
        before = {n: os.path.getmtime(os.path.join(out, n)) for n in os.listdir(out)}
        with open(os.path.join(out, "fig1_sine", "metrics.json")) as f:
            metrics = f.read()
        r = subprocess.run([EHS, "reproduce", "--scenarios", scen, "--out", out, "--python", failing],
                           capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("plotting 2 figures", r.stdout)
        self.assertIn("plotted 1 of 2 figures", r.stdout)  # the other figure was still drawn
        self.assertIn("ehs.plot: fig1_sine/estimates: failed:", r.stderr)
        self.assertIn("injected failure of one figure job", r.stderr)
        self.assertIn("plotting failed (exit status 1)", r.stderr)
        self.assertNotIn("wrote ", r.stdout)
        self.assertEqual({n: os.path.getmtime(os.path.join(out, n)) for n in os.listdir(out)}, before)
        with open(os.path.join(out, "fig1_sine", "metrics.json")) as f:
            self.assertEqual(f.read(), metrics)
        self.assertEqual(sorted(n for n in os.listdir(parent) if n != ".r.lock"), ["r"])
        self.assertEqual(processes_naming(parent), [])

    def test_no_plotting_process_survives_the_run(self):
        """A plotting process that exits while a worker of its group still writes into the staging
        directory (a pool's worker left behind): ehs kills and reaps the whole group before it goes
        on, whether the plotting process succeeded (the result is published, and nothing writes into
        it afterwards) or failed (nothing is published). Also after a normal run of the real pool."""
        import time

        leaver = self._stand_in("leaver_python", """#!/usr/bin/python3
import os, sys, time
d = sys.argv[-1]  # the staging directory, as the plotting scripts get it
if os.fork() == 0:  # the worker: writes there until it is killed
    os.close(1)  # not holding the test's pipes open: a surviving worker fails the test, not hangs it
    os.close(2)
    n = 0
    while True:
        try:
            with open(os.path.join(d, "left-%d" % (n % 4)), "w") as f:
                f.write(str(n))
        except OSError:
            pass
        n += 1
        time.sleep(0.005)
time.sleep(0.3)  # the worker is writing
sys.exit(int(os.environ.get("LEAVER_EXIT", "0")))
""")
        scen = self._short_fig1("scen_leaver")
        for code in (0, 1):
            with self.subTest(leader_exit=code):
                parent = os.path.join(self.tmp, f"leaver_parent_{code}")
                os.makedirs(parent, exist_ok=True)
                out = os.path.join(parent, "r")
                r = subprocess.run([EHS, "reproduce", "--scenarios", scen, "--out", out, "--python", leaver],
                                   capture_output=True, text=True, timeout=120, env=dict(os.environ, LEAVER_EXIT=str(code)))
                left = processes_naming(leaver, parent)  # at once: ehs reaped them before it exited
                for pid in left:
                    os.kill(int(pid), 9)
                self.assertEqual(left, [], "a plotting process outlived ehs")
                self.assertEqual(r.returncode, code, r.stderr)
                if code == 0:
                    def written(out=out):
                        found = {}
                        for n in os.listdir(out):
                            if n.startswith("left-"):
                                with open(os.path.join(out, n)) as f:
                                    found[n] = f.read()
                        return found

                    snapshot = written()
                    self.assertTrue(snapshot, "the stand-in worker did not write")
                    time.sleep(0.2)
                    self.assertEqual(written(), snapshot)
                else:
                    self.assertEqual([n for n in os.listdir(parent) if not n.endswith(".lock")], [])
        # The real interpreter and pool: its workers are gone when ehs returns.
        parent = os.path.join(self.tmp, "real_pool_parent")
        os.makedirs(parent, exist_ok=True)
        ehs("reproduce", "--scenarios", scen, "--out", os.path.join(parent, "r"))
        self.assertEqual(processes_naming(parent), [])


def processes_naming(*needles):
    """The pids of the processes whose command line contains every one of `needles`."""
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read()
        except OSError:
            continue
        if all(n.encode() in cmd for n in needles):
            found.append(pid)
    return found

if __name__ == "__main__":
    EHS, SRC = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0], "-v"])
