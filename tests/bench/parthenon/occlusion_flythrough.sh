#!/usr/bin/env bash
# The demo's occlusion culling against none along its flythrough, in one run on the
# same machine: triangles drawn (all frames, and the best and worst frame), triangles
# per covered pixel, frame times, and the wrong pixels of the culled frames against the
# unculled ones (a hole would show there).
#
#   tests/bench/parthenon/occlusion_flythrough.sh [BUILD_DIR] [FRAMES] [SIZE] [TRIANGLES] [DEMO OPTIONS...]
#
# Defaults: build/release, 240 frames, 480x270, 15M triangles, --settle at 10:00.
# BUILD_DIR must be configured with -DICTINUS_BUILD_BENCHMARKS=ON and built (targets
# parthenon_demo compare_runs). The scene cache is ICTINUS_BENCH_CACHE (default: a
# temporary folder).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
build="${1:-$root/build/release}"
frames="${2:-240}"
size="${3:-480x270}"
triangles="${4:-15000000}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
cache="${ICTINUS_BENCH_CACHE:-$out/cache}"
demo="$build/bin/parthenon_demo"

common=(--headless --triangles "$triangles" --cache "$cache" --size "$size" --frames "$frames" --time-of-day 10:00
  --settle "${@:5}")
"$demo" "${common[@]}" --no-occlusion --capture "$out/all/" --stats "$out/all.json" 2>/dev/null
"$demo" "${common[@]}" --capture "$out/culled/" --stats "$out/culled.json" 2>/dev/null
echo "parthenon: $triangles triangles, $size, $frames frames along the flythrough (A: --no-occlusion, B: culled)"
"$build/bin/compare_runs" "$out/all.json" "$out/all" "$out/culled.json" "$out/culled"
# Per frame: A's triangles over B's.
python3 - "$out/all.json" "$out/culled.json" <<'PY'
import json, sys
a, b = (json.load(open(p))["frames"] for p in sys.argv[1:3])
ratios = sorted(x["triangles"] / max(y["triangles"], 1) for x, y in zip(a, b))
hidden = sum(y["occlusion_hidden"] for y in b) / sum(y["occlusion_candidates"] for y in b)
print(f"triangles A/B: all frames {sum(x['triangles'] for x in a) / sum(y['triangles'] for y in b):.3f}, "
      f"per frame min {ratios[0]:.3f}, median {ratios[len(ratios) // 2]:.3f}, max {ratios[-1]:.3f}; "
      f"{100 * hidden:.1f} % of the candidate parts hidden")
PY
