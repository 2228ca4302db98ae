# SPDX-License-Identifier: BSD-3-Clause
"""ehs.plot: figures of `ehs run`, `ehs compare` and `ehs reproduce` result directories.

    python3 -m ehs.plot DIR [--jobs N]     # every run / comparison directory at or below DIR (_tree)

From Python, the figures before they are saved (matplotlib Figure objects, Agg, no pyplot):

    from ehs import plot
    figs = plot.run_figures("out/fig1")          # {"position": Figure, "estimates": Figure}
    figs = plot.run_figures(ehs.run(ehs.data_path("paper", "fig1_sine.toml")))   # from a Result
    fig = plot.comparison_figure("out/table2")   # needs comparison.json + one run dir per controller
    plot.save(fig, "out/table2/comparison")      # .png (150 dpi), .pdf, .svg

Sizes: position figures one column wide (3.5 in), estimates and comparisons two columns
(7.16 in); no text smaller than 8 pt at that size. Panels: docs/figures.md.
"""
import os
import re

from ._data import Run, load_trace
from ._style import FORMATS, MIN_FONT_PT, ONE_COLUMN_IN, TWO_COLUMN_IN, cache_pdf_glyphs, style, titles_on
from .comparison import comparison_figure
from .figures import estimates_figure, position_figure

__all__ = ["Run", "load_trace", "position_figure", "estimates_figure", "comparison_figure", "run_figures",
           "save", "plot_tree", "FORMATS", "MIN_FONT_PT", "ONE_COLUMN_IN", "TWO_COLUMN_IN"]


def run_figures(run, label=None):
    """The figures of one run: position, and (proposed controller only: a baseline's z_hat is not
    an HGESO estimate of z1..z4, docs/baselines.md) estimates.

    Parameters
    ----------
    run : str, os.PathLike, ehs.Result or Run
        A run directory of ``ehs run`` (trace.csv, scenario.toml, metrics.json), or the Result of
        ``ehs.run`` (no files needed).
    label : str, optional
        The name to show instead of the scenario's.

    Returns
    -------
    dict of matplotlib.figure.Figure
        ``{"position": ..., "estimates": ...}``; ``save(fig, base)`` writes each.

    Examples
    --------
    >>> import ehs
    >>> r = ehs.run(ehs.data_path("paper", "fig1_sine.toml"))
    >>> figs = ehs.plot.run_figures(r)
    >>> paths = ehs.plot.save(figs["position"], "fig1_position")     # doctest: +SKIP
    """
    run = Run.as_run(run)
    figs = {"position": position_figure(run, label=label)}
    if run.controller == "proposed":
        figs["estimates"] = estimates_figure(run, label=label)
    return figs


def save(fig, base, formats=FORMATS):
    """Writes the figure in each format, and its caption into captions.md beside it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        A figure of this package (``run_figures``, ``comparison_figure``) or any other.
    base : str
        The path without extension: ``base.png`` (preview, 150 dpi), ``base.pdf`` (TrueType
        fonts), ``base.svg``.
    formats : sequence of str
        The extensions to write.

    Returns
    -------
    list of str
        The paths written (captions.md not included).

    Examples
    --------
    >>> import ehs
    >>> fig = ehs.plot.run_figures(ehs.run(ehs.data_path("paper", "fig1_sine.toml")))["position"]
    >>> ehs.plot.save(fig, "fig1_position", formats=("pdf",))      # doctest: +SKIP
    ['fig1_position.pdf']
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    paths = []
    cache_pdf_glyphs()
    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)  # savefig then draws the PNG on this canvas, not a new one per call
    with style():
        # Lay the figure out once if it has a layout engine (constrained layout measures every
        # text), and fix the ticks, instead of doing both again for each format.
        engine = fig.get_layout_engine()
        if engine is not None:
            engine.execute(fig)
            fig.set_layout_engine(None)  # not "none": a placeholder engine makes savefig draw twice
        _freeze_ticks(fig)
        _merge_tick_marks(fig)
        for ext in formats:
            path = f"{base}.{ext}"
            # PNG: zlib level 1; the default (6) spends as long compressing as drawing.
            extra = {"pil_kwargs": {"compress_level": 1}} if ext == "png" else {}
            fig.savefig(path, format=ext, **extra)
            paths.append(path)
    caption = getattr(fig, "ehs_caption", None)
    if caption:
        write_caption(base, caption)
    return paths


CAPTIONS_FILE = "captions.md"
_CAPTION_LINE = re.compile(r"^\*\*(?P<name>[^*]+)\*\*: (?P<text>.*)$")


def write_caption(base, caption):
    """Sets the caption of the figure `base` (path without extension) in captions.md of its
    directory: one line per figure, sorted by name, the file replaced atomically under a lock on
    the directory (two workers may draw two figures of one directory at once)."""
    import fcntl

    d, name = os.path.split(os.path.abspath(base))
    path = os.path.join(d, CAPTIONS_FILE)
    fd = os.open(d, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        entries = {}
        if os.path.exists(path):
            with open(path, encoding="utf-8") as fh:
                for line in fh:
                    m = _CAPTION_LINE.match(line.rstrip("\n"))
                    if m:
                        entries[m["name"]] = m["text"]
        entries[name] = " ".join(caption.split())
        text = ("# Figure captions\n\n"
                "The captions of the figures in this directory (ehs.plot draws them without titles; "
                "`python3 -m ehs.plot --titles` keeps the titles in the figures, docs/figures.md).\n\n"
                + "".join(f"**{k}**: {v}\n\n" for k, v in sorted(entries.items())))
        tmp = f"{path}.tmp-{os.getpid()}"
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text.rstrip("\n") + "\n")
        os.replace(tmp, path)
    finally:
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)


def _freeze_ticks(fig):
    """Replaces every axis's locator and formatter by the ticks and labels they chose in the
    layout pass: the same figure, without recomputing ticks for each output format (a third of
    the drawing time)."""
    from matplotlib.ticker import FixedFormatter, FixedLocator, NullLocator

    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            if isinstance(axis.get_major_locator(), FixedLocator):
                continue
            locs = axis.get_majorticklocs()
            fmt = axis.get_major_formatter()
            labels = fmt.format_ticks(locs) if len(locs) else []
            offset = fmt.get_offset() if hasattr(fmt, "get_offset") else ""
            fixed = FixedFormatter(labels)
            fixed.set_offset_string(offset)
            axis.set_major_locator(FixedLocator(locs))
            axis.set_major_formatter(fixed)
            axis.set_minor_locator(NullLocator())


_TICKS_GID = "ehs-tick-marks"


def _merge_tick_marks(fig):
    """Draws each axis's major tick marks as one marker line (the same marker, size, width,
    colour and positions: the same pixels) instead of one line per tick, and lets the ticks draw
    only their labels: a tenth of the drawing time. Also fixes the position of empty axis labels,
    which matplotlib otherwise places on every draw by measuring the tick labels of the axes and
    its siblings. Run after _freeze_ticks (the tick positions are final); again on a second save."""
    import numpy as np
    from matplotlib.lines import Line2D

    for ax in fig.axes:
        for a in [a for a in ax.artists if a.get_gid() == _TICKS_GID]:
            a.remove()
        for axis, xaxis in ((ax.xaxis, True), (ax.yaxis, False)):
            if not axis.label.get_text():
                axis.set_label_coords(0.5, 0.5)  # draws nothing: only skips the measuring
            ticks = axis.get_major_ticks()
            if not ticks or not axis.get_visible():
                continue
            mark = ticks[0].tick1line
            if not ticks[0].tick1line.get_visible() and not getattr(axis, "_ehs_ticks_merged", False):
                continue  # tick marks switched off by the figure itself
            locs = np.asarray(axis.get_majorticklocs(), dtype=float)
            lo, hi = sorted(axis.get_view_interval())
            eps = 1e-10 * max(1.0, abs(hi - lo))
            locs = locs[(locs >= lo - eps) & (locs <= hi + eps)]
            zeros = np.zeros_like(locs)
            line = Line2D(*((locs, zeros) if xaxis else (zeros, locs)),
                          transform=ax.get_xaxis_transform() if xaxis else ax.get_yaxis_transform(),
                          marker=mark.get_marker(), markersize=mark.get_markersize(),
                          markeredgewidth=mark.get_markeredgewidth(), markeredgecolor=mark.get_markeredgecolor(),
                          linestyle="none", clip_on=False, zorder=axis.get_zorder(), gid=_TICKS_GID)
            ax.add_artist(line)  # not add_line: no effect on the data limits
            axis.set_tick_params(which="major", **({"bottom": False} if xaxis else {"left": False}))
            axis._ehs_ticks_merged = True


def plot_tree(root, jobs=None, progress=None, only=None):
    """Draws every figure under root (see _tree.plot_tree); returns the files written. Raises
    RuntimeError naming the figures that failed (after drawing all the others)."""
    from ._tree import plot_tree as _plot_tree

    written, failed = _plot_tree(root, jobs=jobs, progress=progress, only=only)
    if failed:
        raise RuntimeError("figures failed: " + "; ".join(f"{d}/{k}: {e.strip().splitlines()[-1]}"
                                                          for (k, d, _), e in failed))
    return written
