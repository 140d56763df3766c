#!/usr/bin/env bash
# ictinus-pack --slurm gives the package the local out-of-core pack gives, byte for
# byte: a generated Parthenon (200k triangles, in cells of 50k) packed with --jobs 2
# and through a one-node Slurm cluster, its seams settled by array jobs.
#
#   tests/slurm/slurm_pack_test.sh ICTINUS-PACK ICTINUS-SCENE DIR
#
# Under ctest the cluster is the fixture's (SLURM_CONF set); run by hand without
# SLURM_CONF, it starts its own under DIR/cluster and stops it on every way out.
set -euo pipefail

[[ $# -eq 3 ]] || {
  echo "usage: $0 ICTINUS-PACK ICTINUS-SCENE DIR" >&2
  exit 2
}
pack=$1 scene=$2 dir=$3
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

rm -rf "$dir/mesh" "$dir/work" "$dir/A.ipb" "$dir/B.ipb" "$dir/slurm.log"
mkdir -p "$dir"
dir="$(cd "$dir" && pwd)" # absolute: the jobs run elsewhere (here, in WORK)

if [[ -z ${SLURM_CONF:-} ]]; then
  trap 'bash "$here/one_node_slurm.sh" stop "$dir/cluster"' EXIT
  eval "export $(bash "$here/one_node_slurm.sh" start "$dir/cluster")"
fi

"$scene" parthenon --triangles 200000 --quiet -o "$dir/mesh"
mesh="$dir/mesh/parthenon.ply"

start=$SECONDS
"$pack" "$mesh" -o "$dir/A.ipb" --max-memory 300 --cell-triangles 50000 --jobs 2
echo "local (--jobs 2): $((SECONDS - start)) s"

start=$SECONDS
"$pack" "$mesh" -o "$dir/B.ipb" --max-memory 300 --cell-triangles 50000 --slurm --work "$dir/work" 2>&1 |
  tee "$dir/slurm.log"
echo "slurm: $((SECONDS - start)) s"
# These cells' seams need settling (2 rounds): the cells must be built again as
# array jobs of their own, not by the merge's job.
grep -q "slurm: settling round 1: .* cells built again as job " "$dir/slurm.log" || {
  echo "slurm_pack_test: no settling round ran as an array job" >&2
  exit 1
}

cmp "$dir/A.ipb" "$dir/B.ipb"
echo "slurm_pack_test: A.ipb and B.ipb are identical ($(stat -c %s "$dir/A.ipb") bytes)"
