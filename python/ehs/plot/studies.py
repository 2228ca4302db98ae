# SPDX-License-Identifier: BSD-3-Clause
"""Figures of `ehs montecarlo` and `ehs sweep` directories, in the style of the run figures: one
column (3.5 in) or two columns (7.16 in) wide, 8 pt text, PNG + PDF (TrueType fonts) + SVG, the
caption in captions.md (scripts/plot_montecarlo.py, scripts/plot_sweep.py; docs/figures.md)."""
import csv
import json
import math
import os

from matplotlib.figure import Figure

from . import save
from ._style import ONE_COLUMN_IN, TWO_COLUMN_IN, style, titles_on

# The unit suffixes of the key names (units in names, docs/scenario-keys.md).
_SUFFIX_UNITS = [("_rad_s", "rad/s"), ("_m_s3", "m/s³"), ("_m_s2", "m/s²"), ("_m_s", "m/s"), ("_mA", "mA"),
                 ("_Hz", "Hz"), ("_Pa", "Pa"), ("_N", "N"), ("_s", "s"), ("_m", "m"), ("_kg", "kg")]
# Markers and line styles per group of a sweep: apart in grey print too.
_MARKERS = ["o", "s", "^", "D", "v", "x", "+", "*"]
_LINES = ["-", "--", "-.", ":"]


def key_label(key):
    """'reference.frequency_Hz' -> 'reference.frequency [Hz]'; 'uncertainty.Ap' -> 'Ap, relative
    deviation [-]'; a key without a unit suffix as it is, with [-]."""
    if key.startswith("uncertainty."):
        return f"{key.split('.', 1)[1]}, relative deviation [-]"
    for suffix, unit in _SUFFIX_UNITS:
        if key.endswith(suffix):
            return f"{key[:-len(suffix)]} [{unit}]"
    return f"{key} [-]"


def _f(v):
    return float(v) if v not in ("", None) else math.nan


def _axes(width_in, height_in, ncols=1):
    fig = Figure(figsize=(width_in, height_in), layout="constrained")
    axes = [fig.add_subplot(1, ncols, i + 1) for i in range(ncols)]
    return fig, axes


def _finish(fig, base, title, caption):
    if title and titles_on():
        fig.suptitle(title)
    fig.ehs_caption = caption
    return save(fig, base)


def montecarlo_figures(d):
    """steady_peak_histogram and influence of an `ehs montecarlo` directory; returns the paths."""
    with open(os.path.join(d, "summary.json")) as fh:
        summary = json.load(fh)
    with open(os.path.join(d, "runs.csv")) as fh:
        rows = list(csv.DictReader(fh))
    ok = [r for r in rows if r["outcome"] == "ok"]
    peaks = [float(r["steady_peak_error_m"]) * 1e6 for r in ok]
    o = summary["outcomes"]
    counts = f"{len(rows)} draws: {o['diverged']} diverged, {o['refused']} refused"
    written = []
    with style():
        fig, (ax,) = _axes(ONE_COLUMN_IN, 2.4)
        if peaks:
            lo, hi = max(min(peaks), 1e-3), max(peaks)
            bins = [lo * (hi / lo) ** (i / 30) for i in range(31)] if hi > lo else 10
            ax.hist(peaks, bins=bins, color="0.55", edgecolor="k", linewidth=0.3)
            ax.set_xscale("log")
        nominal = summary["nominal"]["steady_peak_error_m"]
        if nominal is not None:
            ax.axvline(nominal * 1e6, color="k", ls="--", lw=0.8, label="nominal plant")
            ax.legend()
        ax.set_xlabel("steady peak error [µm]")
        ax.set_ylabel("draws [-]")
        written += _finish(fig, os.path.join(d, "steady_peak_histogram"), counts,
                           f"Monte Carlo: histogram of the steady peak error over {counts} "
                           "(log scale); dashed: the nominal plant.")
        top = [i["key"] for i in summary["influence"][:3]]
        if top and ok:
            fig, axes = _axes(TWO_COLUMN_IN, 2.2, ncols=len(top))
            bad = [r for r in rows if r["outcome"] == "diverged"]
            for ax, key in zip(axes, top):
                ax.scatter([float(r[key]) for r in ok], peaks, s=4, marker="o", color="0.3", label="completed")
                if bad:
                    ax.scatter([float(r[key]) for r in bad], [max(peaks)] * len(bad), marker="x", color="k",
                               s=12, label="diverged (drawn at the top)")
                    ax.legend()
                ax.set_yscale("log")
                ax.set_xlabel(key_label(key))
                ax.set_ylabel("steady peak error [µm]")
            written += _finish(fig, os.path.join(d, "influence"), None,
                               "Monte Carlo: the steady peak error of each draw against the three parameters "
                               f"that influence it most ({', '.join(top)}); {counts}.")
    return written


def sweep_figures(d):
    """sweep (and, for reference.frequency_Hz, frequency_response) of an `ehs sweep` directory."""
    with open(os.path.join(d, "sweep.csv")) as fh:
        reader = csv.DictReader(fh)
        rows = list(reader)
        cols = reader.fieldnames
    key = cols[0]
    key2 = cols[1] if cols[1] != "steady_peak_error_m" else None
    groups = {}
    for r in rows:
        groups.setdefault(r[key2] if key2 else "", []).append(r)
    written = []
    with style():
        fig, axes = _axes(TWO_COLUMN_IN, 2.3, ncols=2)
        for i, (g, rs) in enumerate(groups.items()):
            x = [_f(r[key]) for r in rs]
            fmt = dict(marker=_MARKERS[i % len(_MARKERS)], linestyle=_LINES[i % len(_LINES)], color="k",
                       markersize=3, lw=0.8, label=f"{key_label(key2)} = {g}" if key2 else None)
            axes[0].plot(x, [_f(r["steady_peak_error_m"]) * 1e6 for r in rs], **fmt)
            axes[1].plot(x, [_f(r["max_abs_current_mA"]) for r in rs], **fmt)
        axes[0].set_ylabel("steady peak error [µm]")
        axes[0].set_yscale("log")
        axes[1].set_ylabel("max |u| [mA]")
        for ax in axes:
            ax.set_xlabel(key_label(key))
            if key2:
                ax.legend()
        written += _finish(fig, os.path.join(d, "sweep"), None,
                           f"Sweep of {key}" + (f" and {key2}" if key2 else "") + ": steady peak error (left, log "
                           "scale) and the largest valve current (right)"
                           + (", one line style and marker per value of the second key" if key2 else "") + ".")
        if key == "reference.frequency_Hz":
            fig = Figure(figsize=(ONE_COLUMN_IN, 3.6), layout="constrained")
            a1 = fig.add_subplot(2, 1, 1)
            a2 = fig.add_subplot(2, 1, 2, sharex=a1)
            for g, rs in groups.items():
                x = [_f(r[key]) for r in rs]
                a1.loglog(x, [_f(r["error_to_amplitude"]) for r in rs], "ko-", markersize=3, lw=0.8,
                          label="steady peak error / amplitude")
                a1.loglog(x, [_f(r["sensitivity_27_normalised"]) for r in rs], "k--", lw=0.8,
                          label="k1 k2 |E1/E3| of (27)")
                a2.semilogx(x, [_f(r["phase_lag_deg"]) for r in rs], "ks-", markersize=3, lw=0.8)
            a1.set_ylabel("ratio [-]")
            a1.legend()
            a2.set_ylabel("phase lag [deg]")
            a2.set_xlabel("reference frequency [Hz]")
            written += _finish(fig, os.path.join(d, "frequency_response"), None,
                               "Frequency response of the tracking: steady peak error over amplitude (solid, "
                               "circles) beside the normalised sensitivity (27) (dashed), and the phase lag "
                               "(squares).")
    return written
