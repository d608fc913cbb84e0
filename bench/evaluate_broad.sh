#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Scores filters on the BROAD trials in ../shared/datasets/broad and prints a Markdown table
# with the per-trial RMSE and the means (docs/estimator.md).
# usage: bench/evaluate_broad.sh [FILTER...]     (default: paper paper-naive robust gyro)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cli="$root/build/bin/imu-workbench-cli"
data="${IMUWB_BROAD_DIR:-$root/../shared/datasets/broad}"
filters=("$@")
[ ${#filters[@]} -gt 0 ] || filters=(paper paper-naive robust gyro)
for f in "${filters[@]}"; do
  echo "### $f"
  echo
  echo "| trial | total | heading | inclination | incl. p99 | incl. max |"
  echo "|---|---|---|---|---|---|"
  for m in "$data"/*.mat; do
    "$cli" evaluate "$m" --filter "$f" --json | TRIAL="$(basename "$m" .mat)" awk -v trial="$(basename "$m" .mat)" '
      { match($0, /"total_rmse_deg":[^,]*/); t = substr($0, RSTART + 17, RLENGTH - 17)
        match($0, /"heading_rmse_deg":[^,]*/); h = substr($0, RSTART + 19, RLENGTH - 19)
        match($0, /"inclination_rmse_deg":[^,]*/); i = substr($0, RSTART + 23, RLENGTH - 23)
        match($0, /"inclination_p99_deg":[^,]*/); p = substr($0, RSTART + 22, RLENGTH - 22)
        match($0, /"inclination_max_deg":[^,]*/); x = substr($0, RSTART + 22, RLENGTH - 22)
        printf "| %s | %.2f | %.2f | %.2f | %.2f | %.2f |\n", trial, t, h, i, p, x }'
  done | tee /tmp/imuwb_broad_$$.md
  awk -F'|' '{ t += $3; h += $4; i += $5; n++ } END { printf "| **mean** | **%.2f** | **%.2f** | **%.2f** | | |\n", t / n, h / n, i / n }' /tmp/imuwb_broad_$$.md
  rm -f /tmp/imuwb_broad_$$.md
  echo
done
