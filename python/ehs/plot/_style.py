# SPDX-License-Identifier: BSD-3-Clause
"""Figure sizes and fonts for a two-column paper (IEEE: 3.5 in column, 7.16 in page width)."""
import os

import matplotlib
import numpy as np

ONE_COLUMN_IN = 3.5
TWO_COLUMN_IN = 7.16
MIN_FONT_PT = 8.0
FORMATS = ("png", "pdf", "svg")
PNG_DPI = 150  # PNG is the preview; the PDF and SVG are vector (docs/figures.md)

STYLE = {
    "font.size": 8,
    "axes.titlesize": 8,
    "axes.labelsize": 8,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "legend.fontsize": 8,
    "figure.titlesize": 8,
    "axes.titlepad": 3,
    "axes.titley": 1.0,  # a fixed title position: no tick-label bounding boxes measured per draw
    "axes.labelpad": 2,
    "axes.linewidth": 0.6,
    "lines.linewidth": 0.8,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "xtick.major.size": 2.5,
    "ytick.major.size": 2.5,
    "xtick.major.pad": 2,
    "ytick.major.pad": 2,
    "grid.linewidth": 0.4,
    "grid.alpha": 0.35,
    "axes.grid": False,  # grid lines are a tick each: a third of the drawing time
    "legend.frameon": False,
    "legend.handlelength": 1.6,
    "legend.borderaxespad": 0.2,
    "legend.labelspacing": 0.2,
    "axes.formatter.limits": (-3, 4),
    "mathtext.default": "regular",
    # TrueType (Type 42) fonts embedded in PDF and PostScript: journals' PDF checks (IEEE PDF
    # eXpress) refuse matplotlib's default Type 3. EHS_PLOT_PDF_FONTTYPE=3 gives Type 3 back
    # (smaller, ~0.2 s less per PDF: no font subsetting pass; docs/figures.md).
    "pdf.fonttype": int(os.environ.get("EHS_PLOT_PDF_FONTTYPE", "42")),
    "ps.fonttype": int(os.environ.get("EHS_PLOT_PDF_FONTTYPE", "42")),
    "pdf.compression": 1,  # zlib level 1: 12 % less time per PDF than the default 6, 14 % larger
    "svg.fonttype": "none",  # text stays text in the SVG
    "path.simplify": True,
    "savefig.dpi": PNG_DPI,
    "figure.dpi": PNG_DPI,  # lay out at the PNG resolution, so that the PNG matches the layout exactly
    "figure.constrained_layout.h_pad": 0.02,
    "figure.constrained_layout.w_pad": 0.02,
    "figure.constrained_layout.hspace": 0.02,
    "figure.constrained_layout.wspace": 0.02,
}


def style():
    """A matplotlib rc_context with the paper style (used around building and saving)."""
    return matplotlib.rc_context(STYLE)


def titles_on():
    """Titles inside the figures: off by default (a journal wants the caption under the figure,
    written to captions.md beside it); on with EHS_PLOT_TITLES=1 (``python3 -m ehs.plot --titles``)."""
    return os.environ.get("EHS_PLOT_TITLES", "0").strip() not in ("", "0")


def caption_text(segments):
    """The title segments as one caption sentence (what captions.md holds)."""
    parts = [seg[0] if isinstance(seg, tuple) else seg for seg in segments if seg]
    return "; ".join(p for p in parts if p) + "."


def title_block(segments, width_in, gap_in):
    """(title, height of the band above the axes [in], caption): the packed title and its band
    when titles are on, else no title and a band of ``gap_in`` (room for panel titles) plus a
    margin; the caption either way."""
    caption = caption_text(segments)
    if titles_on():
        title = pack_title(segments, width_in)
        return title, title_height_in(title) + gap_in, caption
    return "", gap_in + 0.08, caption


def pack_title(segments, width_in):
    """Joins title segments with '; ' into lines that fit `width_in` at 8 pt (about 16 chars/in);
    a segment given as a 1-tuple starts a new line."""
    max_chars = int(16.5 * width_in)
    lines, cur = [], ""
    for seg in segments:
        if not seg:
            continue
        if isinstance(seg, tuple):  # a forced line break before this segment
            seg = seg[0]
            if cur:
                lines.append(cur)
            cur = seg
            continue
        cand = seg if not cur else cur + "; " + seg
        if cur and len(cand) > max_chars:
            lines.append(cur)
            cur = seg
        else:
            cur = cand
    if cur:
        lines.append(cur)
    return "\n".join(lines)


def minmax_decimate(t, y, bins=600):
    """(t, y) reduced to each bin's minimum and maximum in time order: what a dense line looks
    like at the figure's resolution (a bin is about one PNG pixel column of a panel), with a
    fraction of the points to stroke. Shorter series are returned as they are."""

    n = len(t)
    if n <= 2 * bins:
        return t, y
    k = n // bins
    m = bins * k
    ty = y[:m].reshape(bins, k)
    imin = np.argmin(ty, axis=1)
    imax = np.argmax(ty, axis=1)
    first = np.minimum(imin, imax)
    second = np.maximum(imin, imax)
    base = np.arange(bins) * k
    idx = np.empty(2 * bins, dtype=np.intp)
    idx[0::2] = base + first
    idx[1::2] = base + second
    if m < n:  # the remainder, kept whole
        idx = np.concatenate([idx, np.arange(m, n)])
    return t[idx], y[idx]


def line(ax, t, y, fmt=None, bins=600, **kw):
    """ax.plot of a possibly dense series. A smooth one goes through minmax_decimate; a noisy one
    (within-bin spread above 3 % of its range, e.g. quantisation noise or a chattering current) is
    drawn as its min-max band, which looks the same as the dense line at the figure's resolution
    and costs a fraction to render (a solid line only; dashed ones stay lines)."""

    n = len(t)
    dashed = fmt is not None and ("--" in fmt or ":" in fmt or "-." in fmt)
    if n > 2 * bins and not dashed and kw.get("linestyle", "-") == "-":
        k = -(-n // bins)
        nb = -(-n // k)
        pad = nb * k - n
        ty = np.concatenate([y, np.full(pad, y[-1])]).reshape(nb, k)
        lo, hi = ty.min(axis=1), ty.max(axis=1)
        rng = float(np.max(hi) - np.min(lo))
        if rng > 0 and float(np.median(hi - lo)) > 0.03 * rng:
            tb = np.concatenate([t, np.full(pad, t[-1])]).reshape(nb, k)
            tt = tb[:, [0, -1]].ravel()
            lo2, hi2 = np.repeat(lo, 2), np.repeat(hi, 2)
            color = kw.pop("color", None) or (fmt if fmt and fmt.startswith("C") else "k")
            lw = kw.pop("lw", kw.pop("linewidth", 0.5))
            kw.pop("label", None)
            return ax.fill_between(tt, lo2, hi2, color=color, lw=0.3 * lw, **kw)
    tt, yy = minmax_decimate(t, y, bins)
    return ax.plot(tt, yy, *([fmt] if fmt else []), **kw)


LINE_IN = 8.0 * 1.25 / 72.0  # one 8 pt text line, in inches


def fixed_grid(fig, nrows, ncols, *, left, right, top, bottom, wgap, hgap, width_ratios=None, height_ratios=None):
    """A GridSpec with margins and gaps in inches (a fixed layout: no layout engine, whose text
    measuring costs as much as drawing the figure once)."""
    w, h = fig.get_size_inches()
    width_ratios = width_ratios or [1] * ncols
    height_ratios = height_ratios or [1] * nrows
    inner_w = w - left - right - wgap * (ncols - 1)
    inner_h = h - top - bottom - hgap * (nrows - 1)
    return fig.add_gridspec(nrows, ncols, left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h,
                            wspace=wgap / (inner_w / ncols), hspace=hgap / (inner_h / nrows),
                            width_ratios=width_ratios, height_ratios=height_ratios)


def title_height_in(title):
    return LINE_IN * (title.count("\n") + 1) + 0.06


def set_labels(ax, xlabel=None, ylabel=None, ylabel_in=0.42, xlabel_in=0.2):
    """Axis labels at fixed distances from the axes [in] (the y label's centre left of it, the
    x label's top below it), so that matplotlib does not measure every tick label of the axes and
    its siblings to place them on each draw."""
    fig = ax.get_figure()
    w_in, h_in = fig.get_size_inches()
    pos = ax.get_position()
    if ylabel is not None:
        ax.set_ylabel(ylabel, va="center")
        ax.yaxis.set_label_coords(-ylabel_in / (pos.width * w_in), 0.5)
    if xlabel is not None:
        ax.set_xlabel(xlabel, va="top")
        ax.xaxis.set_label_coords(0.5, -xlabel_in / (pos.height * h_in))


def cache_pdf_glyphs():
    """Memoises matplotlib's Type 3 glyph programs per (font, glyph), so that a process writing
    many PDFs converts each glyph outline once instead of once per PDF (about 0.1 s a PDF).
    The result is byte-for-byte what matplotlib writes; without that private function (another
    matplotlib version) nothing changes."""
    try:
        from matplotlib.backends import backend_pdf

        orig = backend_pdf._get_pdf_charprocs
    except (ImportError, AttributeError):
        return
    if getattr(orig, "_ehs_cached", False):
        return
    cache = {}

    def charprocs(font_path, glyph_ids):
        out = {}
        for g in glyph_ids:
            key = (font_path, g)
            if key not in cache:
                cache[key] = orig(font_path, [g])
            out.update(cache[key])
        return out

    charprocs._ehs_cached = True
    backend_pdf._get_pdf_charprocs = charprocs

