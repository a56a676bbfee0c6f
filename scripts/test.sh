#!/usr/bin/env bash
# Installs what is missing, then runs every test on Mesa's lavapipe with validation on.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
# Tests render on the CPU Vulkan driver so that results match on every machine.
export VK_DRIVER_FILES="${VK_DRIVER_FILES:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}"
export VKHR_VALIDATE=1
# A clean CI clone builds once: incremental caches would only take disk.
if [[ "${CI:-}" == "true" ]]; then export CARGO_INCREMENTAL=0; fi
cargo test --locked "$@"
