#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Issue 16, point 6: several simulated boards at once, each on its own pty, recorded by one
# multi-device `record` (each device in its own link thread). Prints each device's samples and
# losses and the total (docs/protocol.md, "Several boards at once").
# usage: bench/boards_at_once.sh [BOARDS] [RATE_HZ] [SECONDS]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cli="$root/build/bin/imu-workbench-cli"
boards="${1:-4}" rate="${2:-1000}" seconds="${3:-30}"
work="$(mktemp -d)"
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$work"' EXIT
ports=()
for i in $(seq "$boards"); do
  "$cli" board --protocol native --rate "$rate" --duration "$((seconds + 10))" --seed "$i" \
    --wait-for-reader >"$work/board$i.out" 2>"$work/board$i.err" &
  pids+=($!)
  for _ in $(seq 100); do [ -s "$work/board$i.out" ] && break; sleep 0.1; done
  ports+=(--port "b$i=$(head -1 "$work/board$i.out")")
done
"$cli" record "${ports[@]}" --seconds "$seconds" -o "$work/bench" --json >"$work/record.json"
python3 - "$work/record.json" "$rate" "$seconds" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
rate, seconds = float(sys.argv[2]), float(sys.argv[3])
total = lost = 0
for d in r["recorded"]:
    total += d["samples"]; lost += d["lost"]
    print(f'{d["name"]}: {d["samples"]} samples, {d["lost"]} lost, {d["rejected_frames"]} rejected')
print(f'{len(r["recorded"])} boards at {rate:g} Hz for {seconds:g} s: {total} samples, {lost} lost')
PY
