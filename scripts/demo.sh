#!/usr/bin/env bash
# Sets up, builds and runs the most complete sample on its default scene (the
# Stanford bunny from shared/DATA.md): in a window when a display is present,
# otherwise headless, writing a video and saying where.
# (samples/parthenon takes over this script when it exists.)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

bash scripts/setup.sh
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build/release -j "$(nproc)" --target viewer

scene="${ICTINUS_DATA_DIR:-$root/.cache/data}/meshes/bunny00.off"
if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]]; then
  exec build/release/bin/viewer "$scene" "$@"
fi
mkdir -p out
build/release/bin/viewer --headless --frames 180 --capture out/demo.mp4 --stats out/demo_stats.json "$scene" "$@"
echo "demo: no display, rendered headless: video in $root/out/demo.mp4, frame statistics in $root/out/demo_stats.json"
