#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Throughput of two builds of imu-workbench-cli, measured in interleaved rounds (A B, B A, ...)
# so that the machine's drift over minutes falls on both alike; prints each filter's median over
# the rounds and the ratio B / A (docs/estimator.md, "Throughput"). On a shared VM back-to-back
# runs of one binary swing by +-15 %; put the gyro in FILTERS as the control (its code is the
# same in both builds, so its ratio shows what the machine did).
# usage: bench/interleaved_throughput.sh CLI_A CLI_B [FILTERS (paper,robust,gyro)] [ROUNDS (21)]
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 CLI_A CLI_B [FILTERS] [ROUNDS]" >&2; exit 2; }
a="$1" b="$2" filters="${3:-paper,robust,gyro}" rounds="${4:-21}"
for cli in "$a" "$b"; do [ -x "$cli" ] || { echo "$0: $cli is not an executable" >&2; exit 2; }; done
[[ "$rounds" =~ ^[1-9][0-9]{0,2}$ ]] || { echo "$0: ROUNDS must be 1..999, got '$rounds'" >&2; exit 2; }
out="$(mktemp)"
trap 'rm -f "$out"' EXIT
for ((r = 0; r < rounds; ++r)); do
  if ((r % 2 == 0)); then order=("A:$a" "B:$b"); else order=("B:$b" "A:$a"); fi
  for entry in "${order[@]}"; do
    "${entry#*:}" bench --filter "$filters" --repeats 5 --json |
      sed -n 's/.*"filter":"\([^"]*\)".*"samples_per_second":\([0-9.eE+-]*\).*/\1 \2/p' |
      sed "s/^/${entry%%:*} /" >> "$out"
  done
done
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
printf '%-12s %10s %10s %8s\n' filter "A [M/s]" "B [M/s]" "B / A"
IFS=',' read -ra names <<< "$filters"
for f in "${names[@]}"; do
  ma="$(awk -v f="$f" '$1 == "A" && $2 == f { print $3 }' "$out" | median)"
  mb="$(awk -v f="$f" '$1 == "B" && $2 == f { print $3 }' "$out" | median)"
  awk -v f="$f" -v a="$ma" -v b="$mb" 'BEGIN { printf "%-12s %10.3f %10.3f %8.3f\n", f, a / 1e6, b / 1e6, b / a }'
done
