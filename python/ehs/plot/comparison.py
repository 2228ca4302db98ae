# SPDX-License-Identifier: BSD-3-Clause
"""The comparison figure of a comparison directory (comparison.json + one run directory per
controller; `ehs compare`, Table II of `ehs reproduce`): one row per controller with its own
scales, so neither a large error nor a chattering current hides another controller's."""
import json
import os

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from ._data import Run, startup_window_s, title_segments
from ._style import TWO_COLUMN_IN, fixed_grid, line, set_labels, style, title_block


def _short(v):
    """3320 -> '3.3e3', 196.4 -> '196'."""
    return f"{v:.3g}" if abs(v) < 1e3 else f"{v:.2g}".replace("e+0", "e").replace("e+", "e")


def comparison_runs(comp_dir):
    """(comparison.json as a dict, [(entry, Run)]) for the controllers that have a run directory."""
    with open(os.path.join(comp_dir, "comparison.json")) as f:
        comp = json.load(f)
    runs = []
    for c in comp.get("controllers", []):
        d = os.path.join(comp_dir, c["controller"])
        if os.path.exists(os.path.join(d, "trace.csv")):
            runs.append((c, Run(d)))
    return comp, runs


def comparison_figure(comp_dir, width_in=TWO_COLUMN_IN):
    comp, runs = comparison_runs(comp_dir)
    if not runs:
        raise ValueError(f"{comp_dir}: comparison.json names no controller with a trace.csv")
    n = len(runs)
    # One start-up window for all rows (the longest), so that the columns share a time axis.
    ts = max(startup_window_s(r.trace["t"], r.trace["x1"] - r.trace["x1d"]) for _, r in runs)
    base = runs[0][1]
    segs = title_segments(base, comp.get("scenario", base.name))
    segs[0] = f"{comp.get('scenario', base.name)}: controller comparison, error x1 - x1d and current u"
    title, th, caption = title_block(segs, width_in, 0.2)
    row_h, gap = 0.78, 0.24
    height = th + n * row_h + (n - 1) * gap + 0.36
    with style():
        fig = Figure(figsize=(width_in, height))
        gs = fixed_grid(fig, n, 3, left=0.55, right=0.2, top=th, bottom=0.36, wgap=0.5, hgap=gap,
                        width_ratios=(1.0, 2.0, 2.0))
        first = [None, None, None]
        for i, (c, run) in enumerate(runs):
            d = run.trace
            t = d["t"]
            e = (d["x1"] - d["x1d"]) * 1e6
            m0 = t <= t[0] + ts
            m1 = t >= t[0] + ts
            a0 = fig.add_subplot(gs[i, 0], sharex=first[0])
            a1 = fig.add_subplot(gs[i, 1], sharex=first[1])
            a2 = fig.add_subplot(gs[i, 2], sharex=first[2])
            if i == 0:
                first = [a0, a1, a2]
            color = f"C{i % 10}"
            line(a0, t[m0], e[m0], color)
            line(a1, t[m1], e[m1], color)
            line(a2, t, d["u"], color, lw=0.5)
            # The registry's label (comparison.json's "label"), else the bare controller.type.
            name = c.get("label", c["controller"]) + ("" if c.get("completed", True) else " (stopped)")
            a0.set_title(name, loc="left", fontweight="bold")
            set_labels(a0, ylabel="error [µm]", ylabel_in=0.45)
            peak = c.get("peak_error_m", float("nan")) * 1e6
            steady = c.get("steady_peak_error_m", float("nan")) * 1e6
            a1.set_title(f"peak {peak:.3g} µm, steady peak {steady:.3g} µm", loc="left")
            umax = c.get("peak_current_mA", float(np.max(np.abs(d["u"]))))
            tv = c.get("steady_current_total_variation_mA")
            a2.set_title(f"max |u| {umax:.3g} mA" + (f", steady Σ|Δu| {_short(tv)} mA" if tv is not None else ""),
                         loc="left")
            set_labels(a2, ylabel="u [mA]", ylabel_in=0.36)
            for a in (a0, a1, a2):
                a.xaxis.set_major_locator(MaxNLocator(3 if a is a0 else 6))
                a.yaxis.set_major_locator(MaxNLocator(3))
                if i < n - 1:
                    a.tick_params(labelbottom=False)
                else:
                    set_labels(a, xlabel="time [s]")
        first[0].set_xlim(runs[0][1].trace["t"][0], runs[0][1].trace["t"][0] + ts)
        first[1].set_xlim(runs[0][1].trace["t"][0] + ts, max(r.trace["t"][-1] for _, r in runs))
        first[2].set_xlim(runs[0][1].trace["t"][0], max(r.trace["t"][-1] for _, r in runs))
        if title:
            fig.suptitle(title, y=1 - 0.03 / height, va="top")
        fig.ehs_caption = (caption + " One row per controller, each on its own scales: tracking error "
                           "x₁ − x₁d [µm] at start-up (left) and after it (middle), valve current u [mA] (right); "
                           "steady Σ|Δu|: the total variation of u over the second half, sum |u_k − u_(k−1)|.")
    return fig
