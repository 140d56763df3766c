#!/usr/bin/env bash
# Out-of-core packing against in-core packing of the procedural Parthenon, in one
# run on the same machine: wall time, peak resident memory (VmHWM, as ictinus-pack
# reports it), package size and triangles per LOD. Exits 1 when an out-of-core
# run's peak exceeds its --max-memory budget: the bound is the claim measured here.
#
#   tests/bench/streaming/out_of_core_peak.sh [BUILD_DIR] [TRIANGLES] [BUDGET_MB...]
#
# Defaults: build-dir build/release, 1'000'000 triangles, budgets 150 and 300 MB.
# The scene and the packages go to a temporary directory (never the repository).
# ICTINUS_PACK_THREADS (default 2) is passed to --threads; ICTINUS_SKIP_IN_CORE=1
# skips the in-core run (for inputs that do not fit).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
build="${1:-$root/build/release}"
triangles="${2:-1000000}"
shift $(($# > 2 ? 2 : $#))
budgets=("$@")
[ ${#budgets[@]} -gt 0 ] || budgets=(150 300)
threads="${ICTINUS_PACK_THREADS:-2}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

"$build/bin/ictinus-scene" parthenon -o "$out/scene" --triangles "$triangles" >/dev/null 2>&1
mesh="$out/scene/parthenon.ply"
echo "input: procedural Parthenon, $(head -c 4096 "$mesh" | grep -a -m1 'element face' | cut -d' ' -f3) triangles, $(du -h "$mesh" | cut -f1)"
printf '%-22s %10s %10s %12s  %s\n' run seconds peak_MB package_B lod_triangles

field() { grep -o "\"$2\": [0-9.e+-]*" "$1" | head -1 | sed 's/.*: //'; }
run() {  # name, extra ictinus-pack arguments...
  local name="$1"
  shift
  local start end
  start=$(date +%s.%N)
  "$build/bin/ictinus-pack" "$mesh" -o "$out/$name.ipb" --threads "$threads" --report "$out/$name.json" "$@" \
    2>"$out/$name.log" || { cat "$out/$name.log"; exit 1; }
  end=$(date +%s.%N)
  local lods
  peak=$(field "$out/$name.json" peak_memory_bytes)
  if grep -q '"lod_triangles"' "$out/$name.json"; then
    lods=$(tr -d ' \n' <"$out/$name.json" | grep -o '"lod_triangles":\[[0-9,]*\]' | sed 's/.*://')
  else
    lods="(per cluster in the report)"
  fi
  printf '%-22s %10.1f %10.0f %12s  %s\n' "$name" "$(echo "$end - $start" | bc)" "$(echo "$peak / 1048576" | bc -l)" \
    "$(field "$out/$name.json" file_bytes)" "$lods"
}

status=0
peak=0
[ "${ICTINUS_SKIP_IN_CORE:-0}" = 1 ] || run in-core
for budget in "${budgets[@]}"; do
  run "max-memory-$budget" --max-memory "$budget"
  if [ "$peak" -gt $((budget * 1048576)) ]; then
    echo "  over budget: peak $((peak / 1048576)) MB > $budget MB"
    status=1
  fi
done
exit $status
