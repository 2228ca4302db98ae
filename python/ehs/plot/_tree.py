"""Every figure of a results tree, drawn by a pool of worker processes (one task per figure)."""
import argparse
import multiprocessing
import os
import sys
import time

from . import comparison, figures
from ._data import Run


KINDS = ("runs", "comparisons")


def tasks(root, only=None):
    """[(kind, directory, label)] for every figure under root: position (+ estimates for the
    proposed controller) per directory with a trace.csv ("runs"), comparison per comparison.json
    ("comparisons"); `only` picks one of the two."""
    out = []
    for d, dirs, files in os.walk(root):
        dirs.sort()
        parent = os.path.dirname(os.path.normpath(d))
        label = None
        if os.path.exists(os.path.join(parent, "comparison.json")):
            label = os.path.basename(parent) + " / " + os.path.basename(os.path.normpath(d))
        if "trace.csv" in files and only != "comparisons":
            kinds = ("position", "estimates") if Run.controller_of(d) == "proposed" else ("position",)
            out.append((kinds, d, label))
        if "comparison.json" in files and only != "runs":
            out.append((("comparison",), d, None))
    # Largest first, so that the pool's workers finish together.
    return sorted(out, key=lambda x: (-_cost(x[0]), x[1]))


def _cost(kinds):
    return sum({"comparison": 3, "estimates": 2, "position": 1}[k] for k in kinds)


def n_figures(todo):
    return sum(len(k) for k, _, _ in todo)


def draw(task):
    """Builds and saves the figures of one task (one directory); returns (task, paths, seconds)."""
    from . import save

    kinds, d, label = task
    t0 = time.perf_counter()
    paths = []
    if kinds == ("comparison",):
        paths += save(comparison.comparison_figure(d), os.path.join(d, "comparison"))
    else:
        run = Run(d)
        for kind in kinds:
            make = figures.position_figure if kind == "position" else figures.estimates_figure
            paths += save(make(run, label=label), os.path.join(d, kind))
    return task, paths, time.perf_counter() - t0


def warm_up():
    """Loads the PDF and SVG backends and the fonts once, before the workers fork, so that each
    of them does not."""
    import io

    import matplotlib.backends.backend_pdf  # noqa: F401
    import matplotlib.backends.backend_svg  # noqa: F401
    from matplotlib.figure import Figure

    from ._style import cache_pdf_glyphs, style

    cache_pdf_glyphs()
    with style():
        fig = Figure(figsize=(1, 1))
        ax = fig.add_subplot()
        ax.plot([0, 1], [0, 1])
        # The glyphs the figures use, so that their PDF glyph programs are cached before the fork.
        ax.set_title("µ ² ³ ₁₂₃₄ − ẑ ḋ ω₀ β π · |")
        ax.text(0, 0, "abcdefghijklmnopqrstuvwxyz ABCDEFGHIJKLMNOPQRSTUVWXYZ 0123456789 .,;:()[]%+-=/'_")
        ax.text(0, 1, "abcdefghijklmnopqrstuvwxyz", fontweight="bold")
        for ext in ("png", "pdf", "svg"):
            fig.savefig(io.BytesIO(), format=ext)


def plot_tree(root, jobs=None, progress=None, only=None):
    """Draws every figure under root with `jobs` worker processes (default: min(2, CPUs); 1 draws
    in this process). progress(done, total, task, seconds) is called after each figure."""
    todo = tasks(root, only)
    jobs = jobs or min(2, os.cpu_count() or 1)
    written = []
    if jobs <= 1 or len(todo) <= 1:
        results = map(draw, todo)
        pool = None
    else:
        warm_up()
        # fork: the workers inherit the imported matplotlib and numpy instead of importing them again.
        ctx = multiprocessing.get_context("fork")
        pool = ctx.Pool(min(jobs, len(todo)))
        results = pool.imap_unordered(draw, todo)
    try:
        for i, (task, paths, secs) in enumerate(results, 1):
            written += paths
            if progress:
                progress(i, len(todo), task, secs)
    finally:
        if pool is not None:
            pool.close()
            pool.join()
    return written


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m ehs.plot",
                                description="Figures (PNG, PDF, SVG) for every run directory (trace.csv) and "
                                            "comparison directory (comparison.json) at or below DIR.")
    p.add_argument("dir", metavar="DIR")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: min(2, CPUs))")
    p.add_argument("--only", choices=KINDS, help="only the run figures, or only the comparison figures")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    a = p.parse_args(argv)
    if not os.path.isdir(a.dir):
        print(f"ehs.plot: {a.dir}: not a directory", file=sys.stderr)
        return 2
    todo = tasks(a.dir, a.only)
    n = n_figures(todo)
    if n == 0:
        if a.only == "comparisons":
            return 0  # nothing to compare is not an error (`ehs compare` always asks)
        print(f"ehs.plot: no trace.csv or comparison.json at or below {a.dir}", file=sys.stderr)
        return 2
    jobs = a.jobs or min(2, os.cpu_count() or 1)
    t0 = time.perf_counter()
    if not a.quiet:
        print(f"plotting {n} figures (png, pdf, svg) of {len(todo)} directories with "
              f"{min(jobs, len(todo))} worker process(es)", flush=True)

    def progress(i, total, task, secs):
        if a.quiet:
            return
        kinds, d, _ = task
        rel = os.path.relpath(d, a.dir)
        where = ", ".join(k if rel == "." else os.path.join(rel, k) for k in kinds)
        print(f"  [{i:>2}/{total}] {where} ({secs:.2f} s)", flush=True)

    plot_tree(a.dir, jobs=jobs, progress=progress, only=a.only)
    if not a.quiet:
        print(f"plotted {n} figures in {time.perf_counter() - t0:.1f} s", flush=True)
    return 0
