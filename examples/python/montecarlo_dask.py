# SPDX-License-Identifier: BSD-3-Clause
"""Monte Carlo on a Dask cluster: 20 draws of the +-20 % uncertainty box (docs/design-tools.md) of
scenarios/paper/experiment_1khz_fast.toml on a LocalCluster of two worker processes, checked row for
row against the same study on local threads, with a histogram of the steady peak error.

usage: PYTHONPATH=build/python /usr/bin/python3 examples/python/montecarlo_dask.py [OUT_DIR]
OUT_DIR (default: a new temp dir) receives runs.csv, summary.json and montecarlo.png. For a real
cluster replace the LocalCluster by Client("tcp://scheduler:8786") (docs/python.md).
"""
import json
import os
import sys
import tempfile

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from distributed import Client, LocalCluster

import ehs

SCENARIO = ehs.data_path("paper", "experiment_1khz_fast.toml")


def main(out, runs=20, seed=1):
    os.makedirs(out, exist_ok=True)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      host="127.0.0.1") as cluster, Client(cluster) as client:
        df, summary = ehs.montecarlo(SCENARIO, runs=runs, seed=seed, client=client)
    threaded, _ = ehs.montecarlo(SCENARIO, runs=runs, seed=seed, threads=2)
    same = df.drop(columns="message").equals(threaded.drop(columns="message")) and \
        list(df["message"]) == list(threaded["message"])
    print(f"{runs} draws on the cluster == on threads, row for row: {same}")
    if not same:
        raise SystemExit("the cluster's draws differ from the threaded ones")
    df.to_csv(os.path.join(out, "runs.csv"), index=False)
    with open(os.path.join(out, "summary.json"), "w") as fh:
        json.dump(summary, fh, indent=2)
    ok = df[df["outcome"] == "ok"]
    print(f"outcomes {summary['outcomes']}; steady peak error p50 {summary['steady_peak_error_m']['p50'] * 1e6:.4g} um,"
          f" max {summary['steady_peak_error_m']['max'] * 1e6:.4g} um "
          f"(nominal {summary['nominal']['steady_peak_error_m'] * 1e6:.4g} um)")
    print("most influential:", ", ".join(f"{i['key']} {i['correlation_with_log_steady_peak']:+.2f}"
                                         for i in summary["influence"][:3]))
    fig, ax = plt.subplots(figsize=(5, 3.2))
    ax.hist(ok["steady_peak_error_m"] * 1e6, bins=10)
    ax.axvline(summary["nominal"]["steady_peak_error_m"] * 1e6, color="k", ls="--", label="nominal")
    ax.set(xlabel="steady peak error [$\\mu$m]", ylabel="draws", title=f"{len(ok)} draws, +-20 % box")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "montecarlo.png"), dpi=150)
    print(f"-> {out}/runs.csv, summary.json, montecarlo.png")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="ehs-montecarlo-"))
