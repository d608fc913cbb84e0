#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The device link's target: 60 s of 1 kHz native frames through a pseudo-terminal, nothing lost
# or corrupted (docs/protocol.md). Prints record's JSON and the board's report.
# usage: bench/device_link_60s.sh [PROTOCOL] [RATE_HZ] [SECONDS]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cli="$root/build/bin/imu-workbench-cli"
protocol="${1:-native}" rate="${2:-1000}" seconds="${3:-60}"
work="$(mktemp -d)"
trap 'kill "$board_pid" 2>/dev/null || true; rm -rf "$work"' EXIT
"$cli" board --protocol "$protocol" --rate "$rate" --duration "$((seconds + 5))" \
  --wait-for-reader >"$work/board.out" 2>"$work/board.err" &
board_pid=$!
for _ in $(seq 50); do [ -s "$work/board.out" ] && break; sleep 0.1; done
port="$(head -1 "$work/board.out")"
"$cli" record --port "$port" --seconds "$seconds" -o "$work/rec" --json
kill -TERM "$board_pid"; wait "$board_pid" || true
cat "$work/board.err"
