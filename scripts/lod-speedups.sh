#!/usr/bin/env bash
# The strand level of detail's speed-ups, as issue 12 states them: each case rendered with
# `strand_lod=off` and `on` (warm frames: `--frames 3`, the last frame's GPU time from
# `--stats`), every binary given in turn for each case and setting, so that the builds
# compared share the machine's state. Prints one row per case and binary: off ms, on ms, ratio.
# With ROUNDS=N (default 1) each case runs N alternated rounds and the row gives the medians
# (the ratio is of the medians): a CPU driver's VM drifts up to 2x between single frames.
# Usage: [ROUNDS=N] scripts/lod-speedups.sh [BINARY...]   (default: ./target/release/vkhr, built first)
# The TressFX assets come from $VKHR_ASSETS, else ../shared/assets/tressfx.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -eq 0 ]; then
  cargo build --release --locked --quiet
  set -- ./target/release/vkhr
fi
bins=("$@")
assets="${VKHR_ASSETS:-../shared/assets/tressfx}"
[ -d "$assets/ponytail" ] || { echo "lod-speedups: no TressFX assets at $assets (set VKHR_ASSETS)" >&2; exit 2; }
stats=$(mktemp -d)
trap 'rm -rf "$stats"' EXIT
cases=(
  "straight, default view|builtin:straight|"
  "ponytail, 2 radii|$assets/ponytail/ponytail.tfxproj|--camera-distance 2"
  "ponytail, 8 radii|$assets/ponytail/ponytail.tfxproj|--camera-distance 8"
  "bear, 8 radii|$assets/bear/bear.tfxproj|--camera-distance 8"
  "crowd.ron|assets/scenes/crowd.ron|"
  "64 ponytails|$assets/ponytail/ponytail.tfxproj|--set instances=64"
)
# The GPU time of the frame a --stats file reports.
frame_ms() { sed -n 's/^  "frame_ms": \([0-9.]*\),$/\1/p' "$1"; }
# The median of the numbers on standard input, one per line.
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
rounds="${ROUNDS:-1}"
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "lod-speedups: ROUNDS must be a positive whole number, not '$rounds'" >&2; exit 2; }
printf '%-24s %-32s %10s %10s %7s\n' case binary "off ms" "on ms" ratio
for entry in "${cases[@]}"; do
  IFS='|' read -r name input extra <<< "$entry"
  rm -f "$stats"/*.ms
  for _ in $(seq "$rounds"); do
    for lod in off on; do
      for i in "${!bins[@]}"; do
        # shellcheck disable=SC2086 # $extra holds separate arguments
        "${bins[$i]}" "$input" --headless --frames 3 $extra --set strand_lod=$lod --stats "$stats/$i-$lod.json" > /dev/null
        frame_ms "$stats/$i-$lod.json" >> "$stats/$i-$lod.ms"
      done
    done
  done
  for i in "${!bins[@]}"; do
    off=$(median < "$stats/$i-off.ms")
    on=$(median < "$stats/$i-on.ms")
    printf '%-24s %-32s %10.1f %10.1f %6.2fx\n' "$name" "${bins[$i]}" "$off" "$on" "$(awk -v a="$off" -v b="$on" 'BEGIN { print a / b }')"
  done
done
