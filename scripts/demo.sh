#!/usr/bin/env bash
# Installs what is missing, builds vkhr and renders the built-in default hair to vkhr.png
# (headless; the interactive viewer comes with a later release). Extra arguments go to vkhr.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
cargo build --release --locked
./target/release/vkhr --headless --screenshot vkhr.png "$@"
echo "demo: wrote $(pwd)/vkhr.png"
