#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The fidelity study of docs/fidelity.md, one command: `ehs effects` on the shipped 1 kHz designs
# (experiment_1khz, experiment_1khz_fast) and the Table II phase-lag runs (a position-sensor
# filter, a fieldbus delay, a slow valve), into OUT (default results-fidelity/). Needs build/bin/ehs
# (scripts/reproduce.sh or scripts/test.sh builds it).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-results-fidelity}"
ehs="${EHS:-build/bin/ehs}"
mkdir -p "$out"
for s in experiment_1khz experiment_1khz_fast; do
  "$ehs" effects "scenarios/paper/$s.toml" --out "$out/effects_$s"
done
lag="$out/phase_lag.md"
{
  echo "# Table II phase lag: what each candidate gives (scripts/fidelity.sh)"
  echo
  echo "experiment_1khz on the two-chamber plant (true_plant.model = two_chamber); lag of x1 behind x1d"
  echo "[ms] (negative: x1 leads) and steady peak error of x1 against x1d [mm], from \`ehs compare\`."
  echo
  echo '| candidate | controller | steady peak [mm] | lag [ms] |'
  echo '|---|---|---|---|'
} > "$lag.tmp"
run_case() {
  local label="$1"; shift
  "$ehs" compare scenarios/paper/experiment_1khz.toml --controllers proposed,backstepping_1khz,ladrc \
    --set true_plant.model=two_chamber "$@" --out "$out/lag_tmp" --no-plots |
    awk -v l="$label" '$2 == "peak" { printf "| %s | %s | %s | %s |\n", l, $1, $7, $10 }' >> "$lag.tmp"
}
run_case "none"
for f in 10 2 1.2; do run_case "sensor filter $f Hz" --set sensors.position.filter_Hz=$f; done
for d in 5 20; do run_case "fieldbus delay $d samples" --set sim.delay_samples=$d; done
for v in 5 2; do run_case "valve of order 1 at $v Hz" --set actuator.spool.order=1 --set actuator.spool.bandwidth_Hz=$v; done
rm -rf "$out/lag_tmp"
mv "$lag.tmp" "$lag"
echo "wrote $out (effects_experiment_1khz/, effects_experiment_1khz_fast/, phase_lag.md)"
