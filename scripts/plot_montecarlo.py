# SPDX-License-Identifier: BSD-3-Clause
"""Figures of an `ehs montecarlo` directory: histogram of the steady peak error, and the steady
peak error against the three most influential parameters (summary.json's "influence")."""
import csv
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(d: Path) -> None:
    summary = json.loads((d / "summary.json").read_text())
    rows = list(csv.DictReader((d / "runs.csv").open()))
    ok = [r for r in rows if r["outcome"] == "ok"]
    peaks = [float(r["steady_peak_error_m"]) * 1e6 for r in ok]
    fig, ax = plt.subplots(figsize=(6, 4))
    if peaks:
        lo, hi = max(min(peaks), 1e-3), max(peaks)
        bins = [lo * (hi / lo) ** (i / 30) for i in range(31)] if hi > lo else 10
        ax.hist(peaks, bins=bins)
        ax.set_xscale("log")
    nominal = summary["nominal"]["steady_peak_error_m"]
    if nominal is not None:
        ax.axvline(nominal * 1e6, color="k", ls="--", label="nominal")
        ax.legend()
    o = summary["outcomes"]
    ax.set_title(f"{len(rows)} draws: {o['diverged']} diverged, {o['refused']} refused")
    ax.set_xlabel("steady peak error [um]")
    ax.set_ylabel("draws")
    fig.tight_layout()
    fig.savefig(d / "steady_peak_histogram.png", dpi=120)
    plt.close(fig)

    top = [i["key"] for i in summary["influence"][:3]]
    if top and ok:
        fig, axes = plt.subplots(1, len(top), figsize=(4 * len(top), 3.6), squeeze=False)
        for ax, key in zip(axes[0], top):
            x = [float(r[key]) for r in ok]
            ax.scatter(x, peaks, s=6)
            bad = [r for r in rows if r["outcome"] == "diverged"]
            if bad:
                ax.scatter([float(r[key]) for r in bad], [max(peaks)] * len(bad), marker="x", color="r",
                           label="diverged")
                ax.legend()
            ax.set_yscale("log")
            ax.set_xlabel(key)
            ax.set_ylabel("steady peak error [um]")
        fig.tight_layout()
        fig.savefig(d / "influence.png", dpi=120)
        plt.close(fig)


if __name__ == "__main__":
    main(Path(sys.argv[1]))
