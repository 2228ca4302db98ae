# SPDX-License-Identifier: BSD-3-Clause
"""Every figure of a results tree, drawn by a pool of worker processes (one task per figure).

Two ways in:
  python3 -m ehs.plot DIR        every figure at or below DIR (the directories exist already);
  python3 -m ehs.plot --stream DIR
                                 what `ehs reproduce` runs *before* its simulations: the process
                                 imports matplotlib and starts its workers while they run, and
                                 draws each scenario's figures as soon as its files are written.
                                 It reads lines on stdin (the protocol below) and exits 0 only if
                                 every figure was drawn.

Stream protocol, one line each (paths relative to DIR, without spaces or newlines):
  expect <rel> <controller>     a run directory that will come (its figures are counted from the
                                controller: kinds_for), or `expect <rel> comparison`
  ready <rel>                   <rel> and everything below it is written: draw its figures
  end                           nothing more comes; finish and exit
End of input without `end` means the caller gave up (a run failed, or it was interrupted): the
workers are stopped, nothing more is drawn, exit 1.
"""
import argparse
import multiprocessing
import os
import queue
import signal
import sys
import threading
import time
import traceback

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


class Scheduler:
    """Runs figure tasks on `jobs` forked workers (or in this process for jobs <= 1), at most one
    outstanding per worker, the largest pending first: tasks that arrive while the workers are
    busy are sorted before they start (longest-processing-time-first scheduling)."""

    def __init__(self, jobs):
        self.jobs = max(1, jobs)
        self.events = queue.Queue()  # ("done", result) and, in stream mode, ("line", text)
        self.pending = []
        self.running = 0
        self.pool = None
        if self.jobs > 1:
            warm_up()
            # fork: the workers inherit the imported matplotlib and numpy instead of importing them.
            self.pool = multiprocessing.get_context("fork").Pool(self.jobs)

    def add(self, new_tasks):
        self.pending += new_tasks
        self.pending.sort(key=lambda x: (-COST[x[0]], x[1]))  # the largest first, then by name
        self._dispatch()

    def _dispatch(self):
        if self.pool is None:
            while self.pending:
                self.events.put(("done", draw(self.pending.pop(0))))
            return
        while self.pending and self.running < self.jobs:
            task = self.pending.pop(0)
            self.running += 1
            self.pool.apply_async(draw, (task,), callback=lambda r: self.events.put(("done", r)),
                                  error_callback=lambda e, t=task: self.events.put(("done", (t, [], (0.0, 0.0), repr(e)))))

    def finished(self, _result):
        if self.pool is not None:
            self.running -= 1
        self._dispatch()

    @property
    def idle(self):
        return not self.pending and self.running == 0

    def close(self, abort=False):
        if self.pool is None:
            return
        if abort:
            self.pool.terminate()
        else:
            self.pool.close()
        self.pool.join()


def plot_tree(root, jobs=None, progress=None, only=None):
    """Draws every figure under root with `jobs` worker processes (default: min(2, CPUs); 1 draws
    in this process). progress(done, total, task, seconds, error) is called after each figure.
    Returns (files written, [(task, error text)] of the figures that failed)."""
    todo = tasks(root, only)
    sched = Scheduler(min(jobs or min(2, os.cpu_count() or 1), max(1, len(todo))))
    written, failed = [], []
    try:
        sched.add(todo)
        for i in range(1, len(todo) + 1):
            _, (task, paths, (secs, _cpu), err) = sched.events.get()
            sched.finished(None)
            written += paths
            if err:
                failed.append((task, err))
            if progress:
                progress(i, len(todo), task, secs, err)
    finally:
        sched.close()
    return written, failed


def _process_start():
    """perf_counter() at this process's start (Linux: /proc/self/stat), else at the first call."""
    try:
        with open("/proc/self/stat") as f:
            start_ticks = int(f.read().rsplit(")", 1)[1].split()[19])
        age = time.clock_gettime(time.CLOCK_BOOTTIME) - start_ticks / os.sysconf("SC_CLK_TCK")
        return time.perf_counter() - age
    except (OSError, ValueError, IndexError, AttributeError):
        return time.perf_counter()


def _reader(stream, events):
    for text in stream:
        events.put(("line", text.rstrip("\n")))
    events.put(("line", None))  # end of input


def stream(root, jobs, infile, out):
    """The --stream mode (module docstring). Returns the exit code: 0 every figure drawn, 1 a
    figure failed or the input ended without `end`, 2 a malformed line."""
    t0 = time.perf_counter()
    sched = Scheduler(jobs)
    started = time.perf_counter()
    threading.Thread(target=_reader, args=(infile, sched.events), daemon=True).start()
    expected, done, failed = {}, 0, []
    total = None  # fixed at the first `ready`: every `expect` comes before it
    cpu_figures = 0.0
    ended = False

    def say(text):
        print(text, file=out, flush=True)

    try:
        while not (ended and sched.idle):
            what, payload = sched.events.get()
            if what == "done":
                sched.finished(payload)
                task, _, (secs, cpu), err = payload
                done += 1
                cpu_figures += cpu
                rel = os.path.relpath(os.path.join(task[1], task[0]), root)
                if err and not os.path.isdir(root):  # the caller gave up and removed it: stop quietly
                    sched.close(abort=True)
                    sched = None
                    return 1
                if err:
                    failed.append((task, err))
                    print(f"ehs.plot: {rel}: failed:\n{err}", file=sys.stderr, flush=True)
                say(f"  [{done:>2}/{total if total is not None else '?'}] {rel} ({secs:.2f} s, CPU {cpu:.2f} s)"
                    + (" FAILED" if err else ""))
                continue
            if payload is None:
                if not ended:  # the caller gave up: stop at once, draw nothing more
                    sched.close(abort=True)
                    sched = None
                    return 1
                continue
            words = payload.split()
            if words[:1] == ["expect"] and len(words) == 3:
                expected[words[1]] = words[2]
            elif words[:1] == ["ready"] and len(words) == 2 and not ended:
                if total is None:
                    total = sum(1 if c == "comparison" else len(kinds_for(c)) for c in expected.values())
                    say(f"plotting {total} figures (png, pdf, svg) with {sched.jobs} worker process(es), "
                        f"each as its run is written (Python started, imported matplotlib and "
                        f"forked them in {started - _process_start():.2f} s)")
                sched.add(tasks(os.path.join(root, words[1])))
            elif words == ["end"]:
                ended = True
            else:
                print(f"ehs.plot --stream: malformed line {payload!r} (expect REL CONTROLLER | ready REL | end)",
                      file=sys.stderr, flush=True)
                sched.close(abort=True)
                sched = None
                return 2
    finally:
        if sched is not None:
            sched.close()
    if total is None:
        total = sum(1 if c == "comparison" else len(kinds_for(c)) for c in expected.values())
    if done != total:
        print(f"ehs.plot: {total} figures expected, {done} drawn", file=sys.stderr, flush=True)
        failed.append(None)
    say(f"plotted {done - len([f for f in failed if f])} of {total} figures in {time.perf_counter() - t0:.1f} s "
        f"(CPU: {cpu_figures:.1f} s drawing and saving, {time.process_time():.1f} s importing and dispatching)")
    return 1 if failed else 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m ehs.plot",
                                description="Figures (PNG, PDF, SVG) for every run directory (trace.csv) and "
                                            "comparison directory (comparison.json) at or below DIR.")
    p.add_argument("dir", metavar="DIR")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: min(2, CPUs))")
    p.add_argument("--only", choices=KINDS, help="only the run figures, or only the comparison figures")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--stream", action="store_true",
                   help="draw directories as stdin announces them (what `ehs reproduce` does; docs/figures.md)")
    p.add_argument("--titles", action="store_true",
                   help="titles inside the figures (default: none; the captions go to captions.md beside them)")
    a = p.parse_args(argv)
    if a.titles:
        os.environ["EHS_PLOT_TITLES"] = "1"  # before the workers fork: they inherit it
    if not os.path.isdir(a.dir):
        print(f"ehs.plot: {a.dir}: not a directory", file=sys.stderr)
        return 2
    jobs = a.jobs or min(2, os.cpu_count() or 1)
    if a.stream:
        # Stopped by the caller (ehs starts this process in a process group of its own and, on
        # Ctrl-C or SIGTERM, stops the group before it removes what was staged): die quietly.
        # Set before the workers fork, so they inherit it.
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        return stream(a.dir, jobs, sys.stdin, open(os.devnull, "w") if a.quiet else sys.stdout)
    todo = tasks(a.dir, a.only)
    n = len(todo)
    if n == 0:
        if a.only == "comparisons":
            return 0  # nothing to compare is not an error (`ehs compare` always asks)
        print(f"ehs.plot: no trace.csv or comparison.json at or below {a.dir}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    if not a.quiet:
        print(f"plotting {n} figures (png, pdf, svg) with {min(jobs, n)} worker process(es)", flush=True)

    def progress(i, total, task, secs, err):
        if err:
            print(f"ehs.plot: {os.path.relpath(task[1], a.dir)}/{task[0]}: failed:\n{err}", file=sys.stderr, flush=True)
        if a.quiet:
            return
        kind, d, _ = task
        rel = os.path.relpath(d, a.dir)
        print(f"  [{i:>2}/{total}] {kind if rel == '.' else os.path.join(rel, kind)} ({secs:.2f} s)"
              + (" FAILED" if err else ""), flush=True)

    _, failed = plot_tree(a.dir, jobs=jobs, progress=progress, only=a.only)
    if not a.quiet:
        print(f"plotted {n - len(failed)} of {n} figures in {time.perf_counter() - t0:.1f} s", flush=True)
    return 1 if failed else 0
