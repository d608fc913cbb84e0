#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The GUI at 1 kHz (docs/gui.md): the demo on the simulated board at RATE Hz for SECONDS under
# xvfb-run (Mesa llvmpipe), printing frame times of the 3-D view, how long the GUI thread was
# busy (lateness of a 10 ms timer), and whether samples were lost.
# usage: bench/gui_1khz.sh [RATE_HZ] [SECONDS] [more imu-workbench options, e.g. --plots sensors]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
rate="${1:-1000}" seconds="${2:-30}"
out="$(mktemp)"
trap 'rm -f "$out"' EXIT
# At the default 1200 x 800 whatever size the window was last left at.
xvfb-run -a -s "-screen 0 1280x1024x24" "$root/build/bin/imu-workbench" --demo --rate "$rate" \
  --window-size 1200x800 --quit-after "$seconds" --measure "$out" "${@:3}" 2>&1 |
  grep -v XDG_RUNTIME_DIR || true
cat "$out"
