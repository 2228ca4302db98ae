# SPDX-License-Identifier: BSD-3-Clause
"""Figures of an `ehs sweep` directory: the metrics against the swept value (one line per value of
the second key), and for reference.frequency_Hz the tracking error's frequency response beside
the sensitivity function (27)."""
import csv
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def f(v):
    return float(v) if v not in ("", None) else math.nan


def main(d: Path) -> None:
    with (d / "sweep.csv").open() as fh:
        reader = csv.DictReader(fh)
        rows = list(reader)
        cols = reader.fieldnames
    key = cols[0]
    key2 = cols[1] if cols[1] != "steady_peak_error_m" else None
    groups = {}
    for r in rows:
        groups.setdefault(r[key2] if key2 else "", []).append(r)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for g, rs in groups.items():
        x = [f(r[key]) for r in rs]
        label = f"{key2} = {g}" if key2 else None
        axes[0].plot(x, [f(r["steady_peak_error_m"]) * 1e6 for r in rs], "o-", label=label)
        axes[1].plot(x, [f(r["max_abs_current_mA"]) for r in rs], "o-", label=label)
    axes[0].set_ylabel("steady peak error [um]")
    axes[0].set_yscale("log")
    axes[1].set_ylabel("max |u| [mA]")
    for ax in axes:
        ax.set_xlabel(key)
        if key2:
            ax.legend()
    fig.tight_layout()
    fig.savefig(d / "sweep.png", dpi=120)
    plt.close(fig)
    if key == "reference.frequency_Hz":
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(6, 6), sharex=True)
        for g, rs in groups.items():
            x = [f(r[key]) for r in rs]
            a1.loglog(x, [f(r["error_to_amplitude"]) for r in rs], "o-", label="steady peak error / amplitude")
            a1.loglog(x, [f(r["sensitivity_27_normalised"]) for r in rs], "k--", label="k1 k2 |E1/E3| of (27)")
            a2.semilogx(x, [f(r["phase_lag_deg"]) for r in rs], "o-")
        a1.set_ylabel("ratio")
        a1.legend()
        a2.set_ylabel("phase lag [deg]")
        a2.set_xlabel("reference frequency [Hz]")
        fig.tight_layout()
        fig.savefig(d / "frequency_response.png", dpi=120)
        plt.close(fig)


if __name__ == "__main__":
    main(Path(sys.argv[1]))
