#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Figure of an `ehs effects` directory: the steady peak error [um] (log scale) and the peak
current [mA] of each controller under each effect, as effects.png, effects.pdf (TrueType fonts)
and effects.svg. Nothing (exit 0) if DIR has no effects.json.

usage: plot_effects.py DIR
"""
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["pdf.fonttype"] = 42  # TrueType in PDF (journals refuse Type 3)
matplotlib.rcParams["ps.fonttype"] = 42
matplotlib.rcParams["font.size"] = 8
import matplotlib.pyplot as plt  # noqa: E402

HATCHES = ["", "//", "..", "xx", "\\\\", "++"]
GREYS = ["0.15", "0.55", "0.85", "0.35", "0.7", "0.95"]


def main(d: Path) -> int:
    p = d / "effects.json"
    if not p.exists():
        return 0
    r = json.loads(p.read_text())
    effects = [e["effect"] for e in r["effects"]]
    ctrls = r["controllers"]
    n = len(ctrls)
    width = 0.8 / max(n, 1)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.16, 4.6), sharex=True)
    for j, c in enumerate(ctrls):
        xs, peak, cur = [], [], []
        for i, e in enumerate(r["effects"]):
            run = e["runs"][j]
            v = run["steady_peak_error_m"]
            xs.append(i - 0.4 + width * (j + 0.5))
            peak.append(v * 1e6 if (v is not None and run["completed"]) else math.nan)
            cur.append(run["peak_current_mA"] if run["peak_current_mA"] is not None else math.nan)
        style = dict(width=width, color=GREYS[j % len(GREYS)], hatch=HATCHES[j % len(HATCHES)], edgecolor="black",
                     linewidth=0.5, label=c)
        a1.bar(xs, peak, **style)
        a2.bar(xs, cur, **style)
        for x, v in zip(xs, peak):
            if math.isnan(v):
                a1.annotate("stopped", (x, 1.0), rotation=90, ha="center", va="bottom", fontsize=7)
    a1.set_yscale("log")
    a1.set_ylabel("steady peak error [um]")
    a2.set_ylabel("peak current [mA]")
    a2.set_xticks(range(len(effects)))
    a2.set_xticklabels(effects, rotation=35, ha="right")
    a1.legend(ncol=n, frameon=False, loc="upper left")
    for a in (a1, a2):
        a.grid(axis="y", linewidth=0.3)
    fig.tight_layout()
    for ext in ("png", "pdf", "svg"):
        fig.savefig(d / f"effects.{ext}", dpi=200 if ext == "png" else None)
    plt.close(fig)
    caption = (f"Steady peak error (top, log scale) and peak current (bottom) of {', '.join(ctrls)} on "
               f"{r['scenario']} simulated on the two-chamber plant: the base is the limit of (6), each other "
               "group switches one effect on, the last all of them (effects.md lists the settings).\n")
    (d / "captions.md").write_text("# Captions\n\n**effects**: " + caption)
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1])))
