#!/usr/bin/python3
"""Comparison figure of `ehs compare` (and of comparisons inside `ehs reproduce`).

usage: plot_compare.py RESULTS_DIR

For every directory at or below RESULTS_DIR holding a comparison.json, writes comparison.png:
tracking error and valve current of every controller over the run, on shared axes (the paper's
Figs. 7 and 8 side by side), with the steady part (second half) of the error scaled to be readable.
Needs Debian's python3-matplotlib and python3-numpy (/usr/bin/python3). Does nothing (exit 0) if
there is no comparison.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from plot_paper import load  # noqa: E402


def plot_comparison(d):
    with open(os.path.join(d, "comparison.json")) as f:
        comp = json.load(f)
    fig, ax = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    runs = [c for c in comp["controllers"] if os.path.exists(os.path.join(d, c["controller"], "trace.csv"))]
    best = min((c.get("steady_peak_error_m", float("inf")) for c in runs), default=float("inf"))
    zoomed = []
    n = len(runs)
    for i, c in enumerate(runs):
        name = c["controller"]
        data = load(os.path.join(d, name, "trace.csv"))
        t = data["t"]
        err = (data["x1"] - data["x1d"]) * 1e3
        label = name + ("" if c.get("completed", True) else " (stopped)")
        z = n - i  # the first controller listed (the method) drawn on top
        ax[0].plot(t, err, f"C{i}", lw=0.8, label=label, zorder=z)
        # Zoom: the steady part of the controllers within 5x of the best steady peak error.
        if c.get("steady_peak_error_m", float("inf")) <= 5.0 * best:
            steady = t >= t[0] + 0.5 * (t[-1] - t[0])
            ax[1].plot(t[steady], err[steady] * 1e3, f"C{i}", lw=0.8, label=label, zorder=z)
            zoomed.append(name)
        ax[2].plot(t, data["u"], f"C{i}", lw=0.6, alpha=0.8, label=label, zorder=z)
    ax[1].set_title("steady part, zoomed: " + ", ".join(zoomed) + " (within 5x of the best steady peak error)",
                    fontsize=8)
    ax[1].legend(loc="upper right", fontsize=8)
    ax[0].set_ylabel("error $x_1 - x_{1d}$ [mm]")
    ax[1].set_ylabel("steady error [µm]")
    ax[2].set_ylabel("current $u$ [mA]")
    ax[2].set_xlabel("time [s]")
    ax[0].legend(loc="upper right", fontsize=8)
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.suptitle(f"{comp['scenario']}: controller comparison (Ts = {comp['sample_time_s'] * 1e3:g} ms)")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "comparison.png"), dpi=130)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    for d, _, files in sorted(os.walk(sys.argv[1])):
        if "comparison.json" in files:
            plot_comparison(d)
    return 0


if __name__ == "__main__":
    sys.exit(main())
