#!/usr/bin/env bash
# Sets up, builds and runs the most complete sample, progressive buffers, on its
# default scene (the Stanford bunny from shared/DATA.md): in a window when a
# display is present, otherwise headless along a camera path with LODs coloured
# red (finest) to green, writing a video and saying where.
# (samples/parthenon takes over this script when it exists.)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

bash scripts/setup.sh
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build/release -j "$(nproc)" --target pb_geometry_sample

scene="${ICTINUS_DATA_DIR:-$root/.cache/data}/meshes/bunny00.off"
if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]]; then
  exec build/release/bin/pb_geometry_sample --cluster-triangles 512 "$scene" "$@"
fi
mkdir -p out
build/release/bin/pb_geometry_sample --headless --cluster-triangles 512 --debug-view lod --frames 180 \
  --camera-path samples/pb_geometry/demo_path.json --capture out/demo.mp4 --stats out/demo_stats.json "$scene" "$@"
echo "demo: no display, rendered headless: video in $root/out/demo.mp4, frame statistics in $root/out/demo_stats.json"
