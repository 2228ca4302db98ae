#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Figures a journal accepts (docs/figures.md, "For a journal"), on small real runs of `ehs`.

usage: figures_journal_test.py EHS_BINARY SOURCE_DIR   (registered by tests/release/figures_journal.cmake)

Every PDF ehs writes (run, comparison, Monte Carlo and sweep figures) embeds only TrueType
(Type 42) or Type 1 fonts (pdffonts), and the check finds Type 3 when asked for it; no title in
the figures by default, the caption in captions.md beside them, titles with --titles; the data
lines of each panel have distinct line styles or markers (apart in grey print); every axis label
carries a unit; the Monte Carlo and sweep figures exist as PNG, PDF and SVG at one or two column
widths.
"""
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

EHS = SRC = None
ALLOWED_FONT_TYPES = {"TrueType", "CID TrueType", "Type 1", "Type 1C", "CID Type 0C"}


def ehs(*args, env=None):
    r = subprocess.run([EHS, *args], capture_output=True, text=True, timeout=600, env=env)
    if r.returncode != 0:
        raise RuntimeError(f"ehs {' '.join(args)}: exit {r.returncode}: {r.stderr}")
    return r


def scenario(name):
    return os.path.join(SRC, "scenarios", "paper", name + ".toml")


def font_types(pdf):
    """The 'type' column of pdffonts for a PDF (one entry per font)."""
    out = subprocess.run(["pdffonts", pdf], capture_output=True, text=True, check=True).stdout.splitlines()
    sep = next(i for i, line in enumerate(out) if line.startswith("---"))
    cols = [m.span() for m in re.finditer(r"-+", out[sep])]
    return [out[i][cols[1][0]:cols[1][1]].strip() for i in range(sep + 1, len(out)) if out[i].strip()]


def page_width_in(pdf):
    out = subprocess.run(["pdfinfo", pdf], capture_output=True, text=True, check=True).stdout
    return float(re.search(r"Page size:\s+([0-9.]+) x", out).group(1)) / 72.0


def plot_env(**extra):
    env = dict(os.environ, PYTHONPATH=os.path.join(SRC, "python"), MPLBACKEND="Agg")
    env.pop("EHS_PLOT_TITLES", None)
    env.pop("EHS_PLOT_PDF_FONTTYPE", None)
    env.update(extra)
    return env


class Journal(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="ehs-journal-")
        t = cls.tmp
        env = plot_env()
        ehs("run", scenario("fig1_sine"), "--set", "sim.duration_s=1", "--out", os.path.join(t, "runs", "fig1"))
        ehs("run", scenario("experiment_1khz"), "--set", "sim.duration_s=1", "--out", os.path.join(t, "runs", "exp"))
        ehs("compare", scenario("table2"), "--controllers", "proposed,backstepping_1khz", "--set", "sim.duration_s=1",
            "--no-plots", "--out", os.path.join(t, "runs", "comp"))
        ehs("montecarlo", scenario("experiment_1khz"), "--runs", "6", "--seed", "1", "--threads", "2",
            "--set", "sim.duration_s=0.5", "--out", os.path.join(t, "mc"), env=env)
        ehs("montecarlo", scenario("experiment_1khz"), "--runs", "3", "--seed", "1", "--threads", "2",
            "--set", "sim.duration_s=0.5", "--titles", "--out", os.path.join(t, "mc_titled"), env=env)
        ehs("sweep", scenario("experiment_1khz"), "--key", "reference.frequency_Hz", "--values", "0.5,1,2",
            "--set", "sim.duration_s=2", "--out", os.path.join(t, "sweep"), env=env)
        r = subprocess.run(["/usr/bin/python3", "-m", "ehs.plot", os.path.join(t, "runs"), "--jobs", "2", "--quiet"],
                           capture_output=True, text=True, env=env, timeout=600)
        assert r.returncode == 0, r.stderr
        sys.path.insert(0, os.path.join(SRC, "python"))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def pdfs(self):
        found = sorted(glob.glob(os.path.join(self.tmp, "**", "*.pdf"), recursive=True))
        names = {os.path.relpath(p, self.tmp) for p in found}
        for expected in ("runs/fig1/position.pdf", "runs/fig1/estimates.pdf", "runs/exp/estimates.pdf",
                         "runs/comp/comparison.pdf", "mc/steady_peak_histogram.pdf", "mc/influence.pdf",
                         "sweep/sweep.pdf", "sweep/frequency_response.pdf"):
            self.assertIn(expected, names)
        return found

    def test_every_pdf_has_only_truetype_or_type1_fonts(self):
        for pdf in self.pdfs():
            with self.subTest(pdf=os.path.relpath(pdf, self.tmp)):
                types = font_types(pdf)
                self.assertTrue(types, "no font listed")
                self.assertLessEqual(set(types), ALLOWED_FONT_TYPES, types)

    def test_the_font_check_finds_type3_when_asked_for(self):
        out = os.path.join(self.tmp, "type3")
        shutil.copytree(os.path.join(self.tmp, "runs", "fig1"), out)
        for f in glob.glob(os.path.join(out, "*.pdf")):
            os.remove(f)
        r = subprocess.run(["/usr/bin/python3", "-m", "ehs.plot", out, "--quiet"], capture_output=True, text=True,
                           env=plot_env(EHS_PLOT_PDF_FONTTYPE="3"), timeout=600)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("Type 3", font_types(os.path.join(out, "position.pdf")))

    def test_mc_and_sweep_figures_in_three_formats_at_column_widths(self):
        for base in ("mc/steady_peak_histogram", "mc/influence", "sweep/sweep", "sweep/frequency_response"):
            for ext in ("png", "pdf", "svg"):
                self.assertTrue(os.path.isfile(os.path.join(self.tmp, base + "." + ext)), base + "." + ext)
            w = page_width_in(os.path.join(self.tmp, base + ".pdf"))
            self.assertTrue(abs(w - 3.5) < 0.01 or abs(w - 7.16) < 0.01, (base, w))

    def test_no_titles_by_default_captions_beside_the_figures(self):
        for d, kinds in (("runs/fig1", ("estimates", "position")), ("runs/comp", ("comparison",)),
                         ("runs/comp/backstepping_1khz", ("position",)), ("mc", ("influence", "steady_peak_histogram")),
                         ("sweep", ("frequency_response", "sweep"))):
            with open(os.path.join(self.tmp, d, "captions.md")) as fh:
                text = fh.read()
            names = re.findall(r"^\*\*([^*]+)\*\*: (.+)$", text, re.M)
            self.assertEqual([n for n, _ in names], list(kinds), d)
            for _, caption in names:
                self.assertGreater(len(caption), 40)
        fig1 = open(os.path.join(self.tmp, "runs", "fig1", "captions.md")).read()
        for s in ("fig1_sine", "continuous time", "load 1000 N", "tracking error"):
            self.assertIn(s, fig1)
        # experiment_1khz's controller assumes 2.7 x plant.kv: the caption says what z4_hat estimates.
        exp = open(os.path.join(self.tmp, "runs", "exp", "captions.md")).read()
        self.assertIn("assumes 2.7 × plant.kv", exp)
        self.assertIn("ẑ₄ estimates that model's disturbance", exp)
        self.assertNotIn("ẑ₄ estimates that model", fig1)
        import importlib
        os.environ.pop("EHS_PLOT_TITLES", None)
        from ehs import plot
        figs = plot.run_figures(os.path.join(self.tmp, "runs", "fig1"))
        for f in figs.values():
            self.assertTrue(f._suptitle is None or not f._suptitle.get_text())
        os.environ["EHS_PLOT_TITLES"] = "1"  # what --titles sets
        try:
            importlib.reload(plot)
            f = plot.run_figures(os.path.join(self.tmp, "runs", "fig1"))["position"]
            self.assertIn("fig1_sine", f._suptitle.get_text())
        finally:
            del os.environ["EHS_PLOT_TITLES"]
        r = subprocess.run(["/usr/bin/python3", "-m", "ehs.plot", "--help"], capture_output=True, text=True,
                           env=plot_env())
        self.assertIn("--titles", r.stdout)

    def test_titles_option_of_the_ehs_commands(self):
        # SVG keeps text as text: the histogram's title ("N draws: ...") is there with --titles only.
        with open(os.path.join(self.tmp, "mc_titled", "steady_peak_histogram.svg")) as fh:
            self.assertIn("3 draws: 0 diverged", fh.read())
        with open(os.path.join(self.tmp, "mc", "steady_peak_histogram.svg")) as fh:
            self.assertNotIn("draws: 0 diverged", fh.read())

    def figures(self):
        from ehs import plot
        from ehs.plot import comparison
        figs = {}
        for name in ("fig1", "exp"):
            for kind, f in plot.run_figures(os.path.join(self.tmp, "runs", name)).items():
                figs[f"{name}/{kind}"] = f
        figs["comparison"] = comparison.comparison_figure(os.path.join(self.tmp, "runs", "comp"))
        return figs

    def test_lines_of_a_panel_differ_in_style_or_marker(self):
        from matplotlib.colors import to_rgba
        checked = 0
        for name, fig in self.figures().items():
            for i, ax in enumerate(fig.axes):
                lines = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2 and ln.get_gid() != "ehs-tick-marks"]
                # The drawn dash pattern (get_linestyle() calls every custom pattern "--").
                styles = [(str(ln.get_linestyle()), ln.get_marker() or "None",
                           str(getattr(ln, "_unscaled_dash_pattern", None))) for ln in lines]
                # Solid lines that are min-max bands count as solid lines.
                bands = [c for c in ax.collections if len(c.get_paths())]
                solids = sum(1 for s in styles if s[0] == "-" and s[1] in ("None", "none", "")) + len(bands)
                with self.subTest(figure=name, axes=i):
                    self.assertLessEqual(solids, 1, styles)
                    keyed = [(s[2], s[1]) for s in styles]
                    self.assertEqual(len(set(keyed)), len(keyed), styles)
                checked += len(lines) > 1
        self.assertGreater(checked, 5)  # panels with more than one line were seen

    def test_every_axis_label_has_a_unit(self):
        from matplotlib.figure import Figure  # noqa: F401
        for name, fig in self.figures().items():
            for ax in fig.axes:
                for label in (ax.get_xlabel(), ax.get_ylabel()):
                    if label:
                        with self.subTest(figure=name, label=label):
                            self.assertRegex(label, r"\[[^\]]+\]")


if __name__ == "__main__":
    EHS, SRC = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0], "-v"])
