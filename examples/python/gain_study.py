# SPDX-License-Identifier: BSD-3-Clause
"""How the nonlinear gain k4 of (13) changes tracking: ehs.sweep of controller.k4 over five values on
scenarios/paper/fig1_sine.toml (what `ehs sweep --key controller.k4` does), as a table and a figure.

usage: PYTHONPATH=build/python /usr/bin/python3 examples/python/gain_study.py [OUT_DIR]
OUT_DIR (default: a new temp dir) receives gain_study.csv, gain_study.md and gain_study.png.
"""
import os
import sys
import tempfile

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

import ehs

SCENARIO = ehs.data_path("paper", "fig1_sine.toml")
K4 = [0.0, 0.5, 1.0, 2.0, 5.0]  # Table I's k4 = 1 in the middle (docs/paper-deviations.md item 1)


def main(out):
    os.makedirs(out, exist_ok=True)
    df = ehs.sweep(SCENARIO, "controller.k4", K4)
    assert (df["outcome"] == "ok").all(), df[["controller.k4", "outcome", "message"]]
    table = df[["controller.k4"]].copy()
    table["steady peak error [um]"] = df["steady_peak_error_m"] * 1e6
    table["steady RMS error [um]"] = df["steady_rms_error_m"] * 1e6
    table["peak error [um]"] = df["peak_error_m"] * 1e6
    table["max |u| [mA]"] = df["max_abs_current_mA"]
    df.to_csv(os.path.join(out, "gain_study.csv"), index=False)
    with open(os.path.join(out, "gain_study.md"), "w") as fh:
        fh.write(f"# k4 of (13) on {os.path.basename(SCENARIO)}\n\n")
        fh.write(table.to_markdown(index=False, floatfmt=".4g") if _has_tabulate() else table.to_string(index=False))
        fh.write("\n")
    print(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))

    fig, (a, b) = plt.subplots(1, 2, figsize=(8, 3.2))
    a.plot(df["controller.k4"], df["steady_peak_error_m"] * 1e6, "o-", label="steady peak")
    a.plot(df["controller.k4"], df["steady_rms_error_m"] * 1e6, "s--", label="steady RMS")
    a.set(xlabel="$k_4$", ylabel="tracking error [$\\mu$m]", title="error (second half)")
    a.legend()
    b.plot(df["controller.k4"], df["max_abs_current_mA"], "o-")
    b.set(xlabel="$k_4$", ylabel="max $|u|$ [mA]", title="control effort")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "gain_study.png"), dpi=150)
    print(f"-> {out}/gain_study.csv, gain_study.md, gain_study.png")
    return df


def _has_tabulate():
    try:
        import tabulate  # noqa: F401  (pandas' to_markdown needs it)
        return True
    except ImportError:
        return False


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="ehs-gain-study-"))
