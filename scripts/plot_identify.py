# SPDX-License-Identifier: BSD-3-Clause
"""Figures of an `ehs identify` directory (docs/identification.md): measured vs simulated position
and load pressure (fit.csv: the identified model run over each segment from the smoothed measured
state at its start), and the residuals. Usage: plot_identify.py DIR."""
import csv
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(d: Path) -> None:
    rows = list(csv.DictReader((d / "fit.csv").open()))
    fit = json.loads((d / "fit.json").read_text())
    t = [float(r["time_s"]) for r in rows]
    pressure = "load_pressure_Pa" in rows[0]
    n = 2 if pressure else 1
    fig, axes = plt.subplots(2, n, figsize=(6 * n, 6), sharex=True, squeeze=False)
    y = [float(r["position_m"]) * 1e3 for r in rows]
    ys = [float(r["simulated_position_m"]) * 1e3 for r in rows]
    axes[0][0].plot(t, y, lw=0.6, label="measured")
    axes[0][0].plot(t, ys, lw=0.6, label="identified model")
    axes[0][0].set_ylabel("position [mm]")
    axes[0][0].legend(loc="upper right")
    axes[1][0].plot(t, [(a - b) * 1e3 for a, b in zip(ys, y)], lw=0.5)
    axes[1][0].set_ylabel("simulated - measured [um]")
    axes[1][0].set_xlabel("t [s]")
    if pressure:
        p = [float(r["load_pressure_Pa"]) * 1e-6 for r in rows]
        ps = [float(r["simulated_load_pressure_Pa"]) * 1e-6 for r in rows]
        axes[0][1].plot(t, p, lw=0.6, label="measured")
        axes[0][1].plot(t, ps, lw=0.6, label="identified model")
        axes[0][1].set_ylabel("load pressure [MPa]")
        axes[1][1].plot(t, [(a - b) * 1e3 for a, b in zip(ps, p)], lw=0.5)
        axes[1][1].set_ylabel("simulated - measured [kPa]")
        axes[1][1].set_xlabel("t [s]")
    res = fit["residuals"]["position"]
    fig.suptitle(f"ehs identify: {fit['log']} (fit position residual rms {res['rms'] * 1e6:.3g} um)", fontsize=9)
    fig.tight_layout()
    fig.savefig(d / "fit.png", dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main(Path(sys.argv[1]))
