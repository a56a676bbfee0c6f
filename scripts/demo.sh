#!/usr/bin/env bash
# Installs what is missing and builds vkhr, then opens the built-in default hair in the viewer
# when a display exists (Wayland's $WAYLAND_DISPLAY or X11's $DISPLAY), else renders it
# headless to vkhr.png. Extra arguments go to vkhr.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
cargo build --release --locked
if [ -n "${WAYLAND_DISPLAY:-}" ] || [ -n "${DISPLAY:-}" ]; then
  exec ./target/release/vkhr "$@"
fi
./target/release/vkhr --headless --screenshot vkhr.png "$@"
echo "demo: wrote $(pwd)/vkhr.png"
