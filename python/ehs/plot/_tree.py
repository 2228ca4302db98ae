# SPDX-License-Identifier: BSD-3-Clause
"""Every figure of a results tree, drawn by Python's own process pool (concurrent.futures), one
task per figure.

    python3 -m ehs.plot DIR [--jobs N] [--only runs|comparisons] [--quiet] [--titles]

draws every figure at or below DIR: position (+ estimates for the proposed controller) for each
directory with a trace.csv, a comparison for each comparison.json. One line per figure as it is
done; a figure that fails is named with its traceback on stderr, the others are still drawn, and
the exit status is 1. `ehs reproduce`, `ehs compare` (scripts/plot_*.py) run this on their staging
directory once its files are written, in a process group of their own, and stop that group (this
process and its workers) before the staging directory is removed (docs/outputs.md).
"""
import argparse
import multiprocessing
import os
import sys
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed

from . import comparison, figures
from ._data import Run

KINDS = ("runs", "comparisons")
COST = {"comparison": 3, "estimates": 2, "position": 1}  # relative drawing time, for scheduling


def kinds_for(controller):
    """The figures of a run directory: position, and the estimates for the proposed controller
    only (a baseline's z_hat is not an HGESO estimate of z1..z4, docs/baselines.md)."""
    return ("position", "estimates") if controller == "proposed" else ("position",)


def tasks(root, only=None):
    """[(kind, directory, label)], one per figure under root: position (+ estimates for the
    proposed controller) per directory with a trace.csv ("runs"), comparison per comparison.json
    ("comparisons"); `only` picks one of the two. Largest first (the pool then finishes together)."""
    out = []
    for d, dirs, files in os.walk(root):
        dirs.sort()
        parent = os.path.dirname(os.path.normpath(d))
        label = None
        if os.path.exists(os.path.join(parent, "comparison.json")):
            label = os.path.basename(parent) + " / " + os.path.basename(os.path.normpath(d))
        if "trace.csv" in files and only != "comparisons":
            out += [(k, d, label) for k in kinds_for(Run.controller_of(d))]
        if "comparison.json" in files and only != "runs":
            out.append(("comparison", d, None))
    return sorted(out, key=lambda x: (-COST[x[0]], x[1]))


# --- in a worker process ---
_CACHE = None
_LAST_RUN = None


def draw(task):
    """Builds and saves one figure: returns (task, paths, (wall s, CPU s), error text or None). A worker
    keeps one figure per layout (_reuse.FigureCache) and the last run directory it read."""
    global _CACHE, _LAST_RUN
    from . import save
    from ._reuse import FigureCache

    kind, d, label = task
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        if _CACHE is None:
            _CACHE = FigureCache()
        if kind == "comparison":
            fig = comparison.comparison_figure(d)
        else:
            if _LAST_RUN is None or _LAST_RUN.path != d:
                _LAST_RUN = Run(d)
            make = figures.position_figure if kind == "position" else figures.estimates_figure
            fig = make(_LAST_RUN, label=label, cache=_CACHE)
        paths = save(fig, os.path.join(d, kind))
        return task, paths, (time.perf_counter() - t0, time.process_time() - c0), None
    except Exception:  # reported by the parent, which exits non-zero; the other figures go on
        return task, [], (time.perf_counter() - t0, time.process_time() - c0), traceback.format_exc()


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


def default_jobs():
    """Worker processes when none are asked for: min(2, CPUs)."""
    return min(2, os.cpu_count() or 1)


def drawn(todo, jobs):
    """Yields draw(task) for every task, as each figure is done: in this process for jobs <= 1,
    else on a concurrent.futures.ProcessPoolExecutor of `jobs` forked workers. The tasks are
    submitted largest first (tasks() sorts them) and the pool hands them out in that order, so the
    workers finish together. A worker that dies fails its figure and those still queued."""
    if jobs <= 1:
        yield from map(draw, todo)
        return
    warm_up()
    # fork: the workers inherit the imported matplotlib and numpy instead of importing them.
    with ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("fork")) as pool:
        futures = {pool.submit(draw, t): t for t in todo}
        for fut in as_completed(futures):
            try:
                yield fut.result()
            except Exception as e:  # BrokenProcessPool: a worker died (signal, out of memory)
                yield futures[fut], [], (0.0, 0.0), f"{type(e).__name__}: {e}"


def plot_tree(root, jobs=None, progress=None, only=None):
    """Draws every figure under root with `jobs` worker processes (default: min(2, CPUs); 1 draws
    in this process). progress(done, total, task, seconds, error) is called after each figure.
    Returns (files written, [(task, error text)] of the figures that failed)."""
    todo = tasks(root, only)
    written, failed = [], []
    for i, (task, paths, (secs, _cpu), err) in enumerate(drawn(todo, min(jobs or default_jobs(), max(1, len(todo)))), 1):
        written += paths
        if err:
            failed.append((task, err))
        if progress:
            progress(i, len(todo), task, secs, err)
    return written, failed


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m ehs.plot",
                                description="Figures (PNG, PDF, SVG) for every run directory (trace.csv) and "
                                            "comparison directory (comparison.json) at or below DIR.")
    p.add_argument("dir", metavar="DIR")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: min(2, CPUs))")
    p.add_argument("--only", choices=KINDS, help="only the run figures, or only the comparison figures")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--titles", action="store_true",
                   help="titles inside the figures (default: none; the captions go to captions.md beside them)")
    a = p.parse_args(argv)
    if a.titles:
        os.environ["EHS_PLOT_TITLES"] = "1"  # before the workers fork: they inherit it
    if not os.path.isdir(a.dir):
        print(f"ehs.plot: {a.dir}: not a directory", file=sys.stderr)
        return 2
    todo = tasks(a.dir, a.only)
    n = len(todo)
    if n == 0:
        if a.only == "comparisons":
            return 0  # nothing to compare is not an error (`ehs compare` always asks)
        print(f"ehs.plot: no trace.csv or comparison.json at or below {a.dir}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    jobs = min(a.jobs or default_jobs(), n)
    say = (lambda text: None) if a.quiet else (lambda text: print(text, flush=True))
    say(f"plotting {n} figures (png, pdf, svg) with {jobs} worker process(es)")
    failed, cpu_figures = 0, 0.0
    for i, (task, _, (secs, cpu), err) in enumerate(drawn(todo, jobs), 1):
        kind, d, _ = task
        rel = os.path.relpath(d, a.dir)
        rel = kind if rel == "." else os.path.join(rel, kind)
        cpu_figures += cpu
        if err:
            failed += 1
            print(f"ehs.plot: {rel}: failed:\n{err}", file=sys.stderr, flush=True)
        say(f"  [{i:>2}/{n}] {rel} ({secs:.2f} s, CPU {cpu:.2f} s)" + (" FAILED" if err else ""))
    say(f"plotted {n - failed} of {n} figures in {time.perf_counter() - t0:.1f} s (CPU: {cpu_figures:.1f} s "
        f"drawing and saving, {time.process_time():.1f} s importing and dispatching)")
    return 1 if failed else 0
