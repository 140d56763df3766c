#!/usr/bin/env bash
# Occlusion culling against none along the occlusion sample's walk, in one run on
# the same machine: triangles, clusters and frame times, over the whole walk and
# inside the colonnade, and no CPU wait on a query.
#
#   tests/bench/occlusion_walk.sh [BUILD_DIR] [SIZE] [MESH]
#
# BUILD_DIR must be configured with -DICTINUS_BUILD_BENCHMARKS=ON and built. No
# capture (a read-back would synchronise the GPU and hide the query latency). On
# llvmpipe compare the ratios, not the absolute times.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build/release}"
size="${2:-1280x720}"
mesh=("${@:3}")  # optional: a mesh placed behind the walls
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

common=(--headless --size "$size" --camera-path "$root/samples/occlusion/walk.json")
"$build/bin/occlusion_sample" "${common[@]}" --no-occlusion --stats "$out/full.json" "${mesh[@]}"
"$build/bin/occlusion_sample" "${common[@]}" --stats "$out/culled.json" "${mesh[@]}"
echo "occlusion_sample along walk.json, $size${mesh:+, ${mesh[*]}}"
"$build/bin/occlusion_walk_summary" "$out/full.json" "$out/culled.json"
