#!/usr/bin/env bash
# Progressive buffers against the full mesh along one camera path, in one run on
# the same machine: frame times, triangles, draw calls, and the PSNR of the PB
# images against the full mesh's.
#
#   tests/bench/pb_vs_full.sh [BUILD_DIR] [MESH] [SIZE]
#
# BUILD_DIR must be configured with -DICTINUS_BUILD_BENCHMARKS=ON and built.
# On llvmpipe compare the ratios, not the absolute times.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build/release}"
mesh="${2:-${ICTINUS_DATA_DIR:-$root/.cache/data}/meshes/bunny00.off}"
size="${3:-1280x720}"
path="$root/samples/pb_geometry/demo_path.json"  # the demo's spiral: far, near, far
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

common=(--headless --size "$size" --frames 120 --camera-path "$path")
"$build/bin/viewer" "${common[@]}" --capture "$out/full/" --stats "$out/full.json" "$mesh"
"$build/bin/pb_geometry_sample" "${common[@]}" --capture "$out/pb/" --stats "$out/pb.json" "$mesh" 2>/dev/null
echo "mesh: $mesh, $size, 120 frames along $(basename "$path")"
"$build/bin/compare_runs" "$out/full.json" "$out/full" "$out/pb.json" "$out/pb"
