#!/usr/bin/python3
"""Figures like the paper's from the run directories of `ehs reproduce` (or one `ehs run`).

usage: plot_paper.py RESULTS_DIR

For every directory at or below RESULTS_DIR holding a trace.csv, writes
  position.png  - position and reference, tracking error, valve current (Figs. 1, 3, 4, 7, 8)
  estimates.png - estimated against true z1..z4 (Figs. 2, 5, 9); runs of the proposed controller only
Needs Debian's python3-matplotlib and python3-numpy (/usr/bin/python3).
"""
import os
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, i] for i, name in enumerate(header)}


def clip_startup(ax, t, ys, frac=0.05):
    """Scale the y axis to the run after its start-up transient (the first `frac` of the run)
    and say so on the axes, so that the steady behaviour is readable."""
    keep = t >= t[0] + frac * (t[-1] - t[0])
    if keep.sum() < 2:
        return
    lo = min(float(np.min(y[keep])) for y in ys)
    hi = max(float(np.max(y[keep])) for y in ys)
    full_lo = min(float(np.min(y)) for y in ys)
    full_hi = max(float(np.max(y)) for y in ys)
    pad = 0.15 * (hi - lo if hi > lo else abs(hi) + 1e-12)
    if full_lo < lo - pad or full_hi > hi + pad:
        ax.set_ylim(lo - pad, hi + pad)
        ax.text(0.01, 0.03, f"start-up transient clipped (range {full_lo:.3g} to {full_hi:.3g})",
                transform=ax.transAxes, fontsize=7, color="0.35")


def plot_position(d, title, out):
    t = d["t"]
    fig, ax = plt.subplots(3, 1, figsize=(7, 7.5), sharex=True)
    ax[0].plot(t, d["x1d"] * 1e3, "k--", lw=1.2, label="desired $x_{1d}$")
    ax[0].plot(t, d["x1"] * 1e3, "C0", lw=1.0, label="actual $x_1$")
    ax[0].set_ylabel("position [mm]")
    ax[0].legend(loc="upper right")
    err = (d["x1"] - d["x1d"]) * 1e6
    ax[1].plot(t, err, "C3", lw=0.8)
    clip_startup(ax[1], t, [err])
    ax[1].set_ylabel("error $x_1 - x_{1d}$ [µm]")
    ax[2].plot(t, d["u"], "C2", lw=0.8)
    ax[2].set_ylabel("current $u$ [mA]")
    ax[2].set_xlabel("time [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def plot_estimates(d, title, out):
    t = d["t"]
    names = [("z1", "$z_1$ [mm]", 1e3), ("z2", "$z_2$ [mm/s]", 1e3), ("z3", "$z_3$ [m/s²]", 1.0),
             ("z4", "$z_4 = d$ [m/s³]", 1.0)]
    fig, ax = plt.subplots(4, 1, figsize=(7, 9), sharex=True)
    for a, (n, label, scale) in zip(ax, names):
        a.plot(t, d[n] * scale, "k", lw=1.2, label="actual")
        a.plot(t, d[n + "_hat"] * scale, "C1--", lw=1.0, label="estimated")
        clip_startup(a, t, [d[n] * scale, d[n + "_hat"] * scale])
        a.set_ylabel(label)
        a.grid(True, alpha=0.3)
    ax[0].legend(loc="upper right")
    ax[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def controller_type(run_dir):
    """controller.type of the run's resolved scenario.toml ("proposed" if absent)."""
    path = os.path.join(run_dir, "scenario.toml")
    if not os.path.exists(path):
        return "proposed"
    with open(path, "rb") as f:
        return tomllib.load(f).get("controller", {}).get("type", "proposed")


def run_dirs(root):
    """Every directory at or below root that holds a trace.csv, sorted."""
    return sorted(d for d, _, files in os.walk(root) if "trace.csv" in files)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    root = sys.argv[1]
    dirs = run_dirs(root)
    if not dirs:
        print(f"plot_paper.py: no trace.csv under {root}", file=sys.stderr)
        return 2
    for d in dirs:
        rel = os.path.relpath(d, root)
        name = os.path.basename(os.path.normpath(root if rel == "." else d))
        if rel != "." and os.sep in rel:
            name = rel.replace(os.sep, " / ")
        data = load(os.path.join(d, "trace.csv"))
        ctrl = controller_type(d)
        title = name if ctrl == "proposed" or ctrl in name else f"{name} ({ctrl})"
        plot_position(data, title, os.path.join(d, "position.png"))
        # z_hat of a baseline is not an HGESO estimate of z1..z4 (docs/baselines.md): no Fig. 2/5 for it.
        if ctrl == "proposed":
            plot_estimates(data, title, os.path.join(d, "estimates.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
