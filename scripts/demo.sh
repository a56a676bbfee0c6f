#!/usr/bin/env bash
# Installs what is missing and builds vkhr, then opens the built-in default hair in the viewer
# when an X display exists ($DISPLAY; Wayland desktops provide one through XWayland, and the
# viewer is built for X11 only), else renders it headless to vkhr.png. Extra arguments go to vkhr.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
cargo build --release --locked
if [ -n "${DISPLAY:-}" ]; then
  exec ./target/release/vkhr "$@"
fi
./target/release/vkhr --headless --screenshot vkhr.png "$@"
echo "demo: wrote $(pwd)/vkhr.png"
