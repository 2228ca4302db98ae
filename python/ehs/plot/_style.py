"""Figure sizes and fonts for a two-column paper (IEEE: 3.5 in column, 7.16 in page width)."""
import os

import matplotlib

ONE_COLUMN_IN = 3.5
TWO_COLUMN_IN = 7.16
MIN_FONT_PT = 8.0
FORMATS = ("png", "pdf", "svg")
PNG_DPI = 200

STYLE = {
    "font.size": 8,
    "axes.titlesize": 8,
    "axes.labelsize": 8,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "legend.fontsize": 8,
    "figure.titlesize": 8,
    "axes.titlepad": 3,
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
    # Type 3 (matplotlib's default): embedding TrueType (42) costs a font subsetting pass of
    # ~0.2 s per PDF; set EHS_PLOT_PDF_FONTTYPE=42 for a journal's PDF check (docs/figures.md).
    "pdf.fonttype": int(os.environ.get("EHS_PLOT_PDF_FONTTYPE", "3")),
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


def pack_title(segments, width_in):
    """Joins title segments with ', ' into lines that fit `width_in` at 8 pt (about 16 chars/in)."""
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
    import numpy as np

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


def line(ax, t, y, *args, bins=600, **kw):
    """ax.plot of a possibly dense series through minmax_decimate."""
    tt, yy = minmax_decimate(t, y, bins)
    return ax.plot(tt, yy, *args, **kw)
