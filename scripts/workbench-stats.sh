#!/bin/bash
# Drives the workbench as a user would and writes its `--stats` record: under a private Xvfb
# display, drag across the viewport for 8 s, then save (in a copy of shaders/) a code edit of
# one pass shader, a comment in it and a comment in a module every pass imports (the comments
# leave every pipeline's code as it was), then SIGTERM. `edit_to_pixels_ms` lists them in
# that order.
# Needs Xvfb and xdotool (Debian: xvfb xdotool). Usage, from the repository root:
#   scripts/workbench-stats.sh scenes/lakeside.ron captures/out/ui-stats.json [target/release/pavilion]
set -eu
PRESET=${1:?preset}
STATS=${2:?stats file}
BIN=${3:-target/debug/pavilion}
WORK=$(mktemp -d)
cp -r shaders "$WORK/shaders"
cp "$PRESET" "$WORK/preset.ron"
sed -i "s|\.\./assets|$(cd "$(dirname "$PRESET")" && pwd)/../assets|; s|\"assets/|\"$(cd "$(dirname "$PRESET")" && pwd)/assets/|" "$WORK/preset.ron"
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$WORK}
Xvfb :87 -screen 0 1600x1000x24 >/dev/null 2>&1 &
XVFB=$!
trap 'kill $XVFB 2>/dev/null; rm -rf "$WORK"' EXIT
sleep 1
export DISPLAY=:87
"$BIN" --shaders "$WORK/shaders" open "$WORK/preset.ron" --stats "$STATS" &
APP=$!
sleep 25
xdotool mousemove 750 450 mousedown 1
for _ in $(seq 1 80); do xdotool mousemove_relative -- 3 0; sleep 0.1; done
xdotool mouseup 1
sleep 6
sed -i 's/return vec4<f32>(m, 1.0);/return vec4<f32>(m * 0.999, 1.0);/' "$WORK/shaders/passes/tonemap.wgsl"
sleep 6
echo "// edit" >> "$WORK/shaders/passes/tonemap.wgsl"
sleep 6
echo "// edit" >> "$WORK/shaders/lib/math.wgsl"
sleep 8
kill -TERM $APP
wait $APP || true
