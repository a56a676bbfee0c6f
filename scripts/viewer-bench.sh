#!/usr/bin/env bash
# The viewer benchmark: the real window under Xvfb (1280x720 unless --width/--height say
# otherwise), presenting for about SECONDS (default 30) without vsync, then the viewer's own
# summary line: frames presented, median and worst frame time (from frame 10), resident memory.
# Usage: scripts/viewer-bench.sh [SECONDS] [vkhr arguments...]   (INPUT defaults to builtin:straight)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
shift || true
command -v Xvfb > /dev/null || { echo "viewer-bench: Xvfb is not installed (scripts/setup.sh installs it)" >&2; exit 2; }
cargo build --release --locked --quiet
display=":$((90 + RANDOM % 100))"
Xvfb "$display" -screen 0 1920x1080x24 -nolisten tcp > /dev/null 2>&1 &
xvfb=$!
trap 'kill "$xvfb" 2> /dev/null || true' EXIT
sleep 1
# A first short run measures the frame time, so the timed run presents about SECONDS of frames.
probe=$(DISPLAY="$display" ./target/release/vkhr --no-vsync --frames 3 "$@" 2>&1 | grep 'viewer presented' || true)
median=$(sed -n 's/.*median \([0-9.]*\) ms.*/\1/p' <<< "$probe")
frames=$(awk -v s="$seconds" -v m="${median:-1000}" 'BEGIN { n = int(s * 1000 / (m > 0 ? m : 1)); print (n < 20 ? 20 : n) }')
echo "viewer-bench: ${frames} frames (about ${seconds} s at the probe's median of ${median:-?} ms)"
DISPLAY="$display" ./target/release/vkhr --no-vsync --frames "$frames" "$@" 2>&1 | grep 'viewer presented'
