#!/usr/bin/env bash
# The main job: set up if needed, simulate the reference clutch cycle on M0, M1, M2
# (epc-sim) and print the deviation of M1 and M2 from M0 (eq. 33-34). Output in out/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
"$here/bootstrap.sh"
source "$here/env.sh"
cd "$here/.."
mkdir -p out
duty="$here/manoeuvres/reference_clutch_cycle.csv"
for m in M0 M1 M2; do
  start=$EPOCHREALTIME
  epc-sim --model "$m" --duty "$duty" --out "out/reference_clutch_cycle_$m.csv"
  awk -v m="$m" -v a="$start" -v b="$EPOCHREALTIME" \
    'BEGIN { printf "%s: 2.0 s simulated in %.2f s (process included) -> out/reference_clutch_cycle_%s.csv\n", m, b - a, m }'

done
for m in M1 M2; do
  printf 'deviation of %s from M0: ' "$m"
  epc-eval --reference out/reference_clutch_cycle_M0.csv --candidate "out/reference_clutch_cycle_$m.csv"
done
