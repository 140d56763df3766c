#!/usr/bin/env bash
# Sets up, builds and runs the full demo, samples/parthenon, on its built-in default
# scene: the procedural Parthenon (15M triangles; generated, baked and packed on the
# first run, about 5 to 10 minutes on 2 cores, then cached), streamed as progressive
# buffers under a video sky over a summer day. In a window when a display is present;
# otherwise headless along the flythrough, writing a video and a stats file and saying
# where. Extra arguments go to parthenon_demo (see `parthenon_demo --help`).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

bash scripts/setup.sh
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build/release -j "$(nproc)" --target parthenon_demo

if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]]; then
  exec build/release/bin/parthenon_demo "$@"
fi
mkdir -p out
build/release/bin/parthenon_demo --headless --settle --frames 240 --capture out/parthenon.mp4 --stats out/parthenon_stats.json "$@"
echo "demo: no display, rendered headless: video in $root/out/parthenon.mp4, frame statistics in $root/out/parthenon_stats.json"
