# SPDX-License-Identifier: BSD-3-Clause
"""The figures of one run directory: position (Figs. 1, 3, 4, 7, 8) and estimates (Figs. 2, 5, 9).

Both show the start-up transient in panels of their own (left column, full range) beside the rest
of the run (autoscaled), so neither is clipped. docs/figures.md describes every panel.
"""
import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from ._data import Run, startup_window_s, title_segments
from ._reuse import figure_and_axes
from ._style import ONE_COLUMN_IN, TWO_COLUMN_IN, fixed_grid, line, set_labels, style, title_block

# What a rig measures (grey): dash-dot, so that it stays apart from the true value (solid) in grey print.
RIG_STYLE = "-."

STARTUP_RATIO = (1.0, 2.4)
SMOOTH_S = 0.02  # moving-average window of the sampled runs' estimate column


def _locators(ax, nx=4, ny=3):
    ax.xaxis.set_major_locator(MaxNLocator(nx))
    ax.yaxis.set_major_locator(MaxNLocator(ny))


def _set_ylim(ax, ys, pad=0.08, top=0.0):
    """y limits from the given series only (so that a noisy extra series cannot swamp the axes);
    `top` adds room above (a fraction of the span) for a legend or a note."""
    lo = min(float(np.min(y)) for y in ys)
    hi = max(float(np.max(y)) for y in ys)
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return
    span = hi - lo if hi > lo else max(abs(hi), 1e-12)
    ax.set_ylim(lo - pad * span, hi + (pad + top) * span)


def _note(ax, text):
    ax.text(0.02, 0.96, text, transform=ax.transAxes, va="top", ha="left")


def position_figure(run, width_in=ONE_COLUMN_IN, label=None, cache=None):
    """Position and reference, tracking error and valve current; start-up in its own column.
    `cache` (a _reuse.FigureCache): draw into the kept figure of this size instead of a new one."""
    run = Run.as_run(run)  # a run directory, an ehs.run Result or a Run
    d = run.trace
    t = d["t"]
    err_um = (d["x1"] - d["x1d"]) * 1e6
    ts = startup_window_s(t, err_um)
    m0 = t <= t[0] + ts
    m1 = t >= t[0] + ts
    met = run.metrics
    title, th, caption = title_block(title_segments(run, label), width_in, 0.04)
    pos_h, row_h, mid = 1.15, 1.05, 0.56
    height = th + pos_h + mid + 2 * row_h + 0.1 + 0.36

    def build():
        fig = Figure(figsize=(width_in, height))
        top = fixed_grid(fig, 1, 1, left=0.52, right=0.2, top=th, bottom=height - th - pos_h, wgap=0, hgap=0)
        gs = fixed_grid(fig, 2, 2, left=0.52, right=0.2, top=th + pos_h + mid, bottom=0.36, wgap=0.42, hgap=0.1,
                        width_ratios=STARTUP_RATIO)
        ax = fig.add_subplot(top[0, 0])
        e0 = fig.add_subplot(gs[0, 0])
        e1 = fig.add_subplot(gs[0, 1])
        u0 = fig.add_subplot(gs[1, 0], sharex=e0)
        u1 = fig.add_subplot(gs[1, 1], sharex=e1)
        for a in (e0, e1):
            a.axhline(0.0, color="0.6", lw=0.4, zorder=0)
            a.tick_params(labelbottom=False)
        return fig, (ax, e0, e1, u0, u1)

    with style():
        fig, (ax, e0, e1, u0, u1) = figure_and_axes(cache, ("position", width_in, height), build)
        line(ax, t, d["x1d"] * 1e3, "k--", lw=1.0, label="desired x₁d")
        line(ax, t, d["x1"] * 1e3, "C0", lw=0.8, label="actual x₁")
        ax.axvspan(t[0], t[0] + ts, color="0.88", lw=0, zorder=0)
        set_labels(ax, ylabel="position [mm]")
        _set_ylim(ax, [d["x1d"] * 1e3, d["x1"] * 1e3], top=0.35)
        _note(ax, "dashed: desired x₁d; solid: actual x₁")
        ax.set_xlim(t[0], t[-1])
        set_labels(ax, xlabel="time [s] (grey: start-up, left column below)")
        _locators(ax, 6, 3)
        line(e0, t[m0], err_um[m0], "C3")
        line(e1, t[m1], err_um[m1], "C3")
        line(u0, t[m0], d["u"][m0], "C2")
        line(u1, t[m1], d["u"][m1], "C2")
        _set_ylim(e1, [err_um[m1]], top=0.3)
        _set_ylim(u1, [d["u"][m1]], top=0.3)
        e0.set_title("start-up", loc="left")
        e1.set_title("after start-up")
        steady = met.get("steady_peak_error_m")
        if steady is not None:
            _note(e1, f"steady peak {steady * 1e6:.3g} µm")
        umax = met.get("max_abs_current_mA", float(np.max(np.abs(d["u"]))))
        _note(u1, f"max |u| {umax:.3g} mA (whole run)")
        set_labels(e0, ylabel="error x₁ − x₁d [µm]")
        set_labels(u0, ylabel="current u [mA]")
        for a in (e0, u0, e1, u1):
            _locators(a, 2 if a in (e0, u0) else 4, 3)
        e0.set_xlim(t[0], t[0] + ts)
        e1.set_xlim(t[0] + ts, t[-1])
        set_labels(u0, xlabel="time [s]")
        set_labels(u1, xlabel="time [s]")
        _title(fig, title, height, caption + " Top: desired (dashed) and actual (solid) position [mm]; "
               "middle: tracking error x₁ − x₁d [µm]; bottom: valve current u [mA]; left column the "
               "start-up (grey band at the top), right column after it.")
    return fig


def rig_signals(d):
    """What a test rig records: the sampled position y, its forward-Euler difference (velocity),
    and that differenced again (acceleration), as the paper's experiment does (Section VI.B)."""
    t, y = d["t"], d["y"]
    dt = np.diff(t)
    v = np.empty_like(y)
    v[:-1] = np.diff(y) / dt
    v[-1] = v[-2] if len(v) > 1 else 0.0
    a = np.empty_like(y)
    a[:-1] = np.diff(v) / dt
    a[-1] = a[-2] if len(a) > 1 else 0.0
    return {"z1": y, "z2": v, "z3": a}


def lag_prediction(run, d):
    """z3_hat - z3 predicted by the observer's finite bandwidth, -(L2/L4) dd/dt = -6 dd/dt / w^2 for
    the continuous HGESO with all poles at -w (docs/figures.md). None if not applicable."""
    w = run.observer_bandwidth_rad_s
    if run.sampled or not w or "z4" not in d:
        return None
    return -6.0 / float(w) ** 2 * np.gradient(d["z4"], d["t"])


def moving_average(t, y, n):
    """Centred n-sample moving average (and its times), for n > 1; else (t, y)."""
    if n <= 1 or len(y) <= n:
        return t, y
    c = np.cumsum(np.concatenate([[0.0], y]))
    return t[n // 2: n // 2 + len(y) - n + 1], (c[n:] - c[:-n]) / n


_STATES = [("z1", "z₁ [mm]", 1e3), ("z2", "z₂ [mm/s]", 1e3), ("z3", "z₃ [m/s²]", 1.0),
           ("z4", "z₄ = d [m/s³]", 1.0)]


def estimates_figure(run, width_in=TWO_COLUMN_IN, label=None, cache=None):
    """z1..z4: true and HGESO estimate at start-up, after start-up, and the error z_hat - z; for a
    sampled run also what a rig measures (y and its forward differences), and the middle column
    as a 20 ms moving average (at 1 kHz the current's quantisation noise moves every z_i)."""
    run = Run.as_run(run)  # a run directory, an ehs.run Result or a Run
    d = run.trace
    t = d["t"]
    ts = startup_window_s(t, d["x1"] - d["x1d"])
    rig = rig_signals(d) if run.sampled and "y" in d else None
    lag = lag_prediction(run, d)
    n_avg = 1
    if run.sampled and len(t) > 2:
        n_avg = max(1, int(round(SMOOTH_S / float(np.median(np.diff(t))))))
    m0 = t <= t[0] + ts
    m1 = t >= t[0] + ts
    segs = title_segments(run, label)
    segs[0] += ": HGESO estimates"
    if run.observer_bandwidth_rad_s:
        segs.append(f"observer bandwidth {run.observer_bandwidth_rad_s:g} rad/s")
    key = "black: true; orange dashed: HGESO estimate"
    if rig is not None:
        key += "; grey: rig (y and its forward differences, as in the paper's experiment)"
    segs.append((key,))
    title, th, caption = title_block(segs, width_in, 0.2)
    row_h, gap = 1.3, 0.16
    height = th + 4 * row_h + 3 * gap + 0.36

    def build():
        fig = Figure(figsize=(width_in, height))
        gs = fixed_grid(fig, 4, 3, left=0.55, right=0.2, top=th, bottom=0.36, wgap=0.5, hgap=gap,
                        width_ratios=(1.0, 2.2, 2.2))
        first = [None, None, None]
        axes = []
        for row in range(len(_STATES)):
            a0 = fig.add_subplot(gs[row, 0], sharex=first[0])
            a1 = fig.add_subplot(gs[row, 1], sharex=first[1])
            a2 = fig.add_subplot(gs[row, 2], sharex=first[2])
            if row == 0:
                first = [a0, a1, a2]
            axes.append((a0, a1, a2))
            a2.axhline(0.0, color="0.6", lw=0.4, zorder=0)
            if row < len(_STATES) - 1:
                for a in (a0, a1, a2):
                    a.tick_params(labelbottom=False)
        return fig, axes

    with style():
        fig, axes = figure_and_axes(cache, ("estimates", width_in, height), build)
        for row, (n, ylabel, k) in enumerate(_STATES):
            a0, a1, a2 = axes[row]
            z, zh = d[n] * k, d[n + "_hat"] * k
            line(a0, t[m0], z[m0], "k", lw=1.0)
            line(a0, t[m0], zh[m0], "C1--", lw=0.8)
            shown = []
            if rig is not None and n in rig:
                tr, r = moving_average(t[m1], rig[n][m1] * k, n_avg)
                line(a1, tr, r, color="0.6", lw=0.6, zorder=1, linestyle=RIG_STYLE)
            for y, style_, lw, zo in ((z, "k", 1.0, 3), (zh, "C1--", 0.8, 4)):
                tt, yy = moving_average(t[m1], y[m1], n_avg)
                line(a1, tt, yy, style_, lw=lw, zorder=zo)
                shown.append(yy)
            _set_ylim(a1, shown)
            e = zh - z
            rms = float(np.sqrt(np.mean(e[m1] ** 2)))
            line(a2, t[m1], e[m1], "C3", lw=0.6, zorder=3)
            lims = [e[m1]]
            unit = ylabel[ylabel.index("[") + 1:ylabel.index("]")]
            note = f"rms: HGESO {rms:.2g} {unit}"
            if rig is not None and n in ("z2", "z3"):
                re = (rig[n] * k - z)[m1]
                note += f", rig {float(np.sqrt(np.mean(re**2))):.2g} {unit}"
                line(a2, t[m1], re, color="0.6", lw=0.5, zorder=1, linestyle=RIG_STYLE)
            if lag is not None and n == "z3":
                line(a2, t[m1], lag[m1], "k:", lw=1.0, zorder=4)
                lims.append(lag[m1])
                note += "\ndotted: −6ḋ/ω₀², the observer's lag"
            _set_ylim(a2, lims, top=0.3)
            _note(a2, note)
            set_labels(a0, ylabel=ylabel, ylabel_in=0.45)
            for a in (a0, a1, a2):
                _locators(a, 2 if a is a0 else 4, 3)
        axes[0][0].set_title("start-up", loc="left")
        # Centred, so that an axis offset text (e.g. "1e-7", top left) cannot run into them.
        axes[0][1].set_title("after start-up" + (f", {SMOOTH_S * 1e3:g} ms moving average" if n_avg > 1 else ""))
        axes[0][2].set_title("error ẑ − z (solid), after start-up", loc="right")
        axes[0][0].set_xlim(t[0], t[0] + ts)
        axes[0][1].set_xlim(t[0] + ts, t[-1])
        axes[0][2].set_xlim(t[0] + ts, t[-1])
        for a in axes[-1]:
            set_labels(a, xlabel="time [s]")
        what = ("Rows z₁..z₄ (units on the axes): true value solid, HGESO estimate ẑ dashed"
                + ("; grey dash-dot: what a rig measures (y and its differences)" if rig is not None else "")
                + "; left the start-up, middle after it, right the estimation error ẑ − z (solid)"
                + (", dotted the observer's predicted lag" if lag is not None else "") + ".")
        factor = float(run.get("controller.input_gain_factor", default=1.0))
        if factor != 1.0:
            # z4 of the trace is defined with the nominal model (beta of (9) with plant.kv); the
            # observer's model assumes factor x kv, so its d is that model's: d_model = d - (factor - 1) beta u.
            what += (f" The controller's model assumes {factor:g} × plant.kv (controller.input_gain_factor), so ẑ₄ "
                     f"estimates that model's disturbance, which differs from the true z₄ (defined with the "
                     f"nominal model) by −{factor - 1:g} β u: most of the z₄ row's error is that difference, not an "
                     f"observer error.")
        _title(fig, title, height, caption + " " + what)
    return fig


def _title(fig, title, height, caption):
    """The title (if titles are on) and the caption (fig.ehs_caption, for captions.md)."""
    if title:
        fig.suptitle(title, y=1 - 0.03 / height, va="top")
    elif fig._suptitle is not None:  # a reused figure drawn with a title before
        fig._suptitle.set_text("")
    fig.ehs_caption = caption
