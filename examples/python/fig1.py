# SPDX-License-Identifier: BSD-3-Clause
"""Fig. 1 from Python: the proposed method tracking 0.02 sin(pi t) (scenarios/paper/fig1_sine.toml).
usage: PYTHONPATH=build/python /usr/bin/python3 examples/python/fig1.py [OUT_DIR]  (default: a new temp dir)"""
import os
import sys
import tempfile

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

import ehs

out = sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="ehs-fig1-")
os.makedirs(out, exist_ok=True)
r = ehs.run(ehs.data_path("paper", "fig1_sine.toml"))
t, x1d, x1 = r.trace["t"], r.trace["x1d"], r.trace["x1"]
fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(6.5, 4.5))
top.plot(t, x1d * 1e3, "k--", lw=1.2, label="desired $x_{1d}$")
top.plot(t, x1 * 1e3, lw=1.0, label="position $x_1$")
top.set(ylabel="position [mm]", title="Fig. 1: position tracking, $x_{1d} = 0.02 \\sin(\\pi t)$")
top.legend(loc="upper right")
bottom.plot(t, (x1 - x1d) * 1e6, lw=1.0)
bottom.set(xlabel="time [s]", ylabel="error [$\\mu$m]")
fig.tight_layout()
fig.savefig(os.path.join(out, "fig1.png"), dpi=150)
print(f"steady peak error {r.metrics['steady_peak_error_m'] * 1e6:.3f} um -> {os.path.join(out, 'fig1.png')}")
