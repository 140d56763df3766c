#!/bin/sh
# A stand-in for ictinus-pack's `cell` and `merge` in tests of run_slurm_pack:
#   stand_in_pack.sh cell WORK I            writes WORK/cell-I.done; fails if WORK/fail-cell holds I
#   stand_in_pack.sh merge WORK -o OUT ...  fails unless every cell of WORK/cells (a count) is
#                                           done, or if WORK/fail-merge exists; else writes OUT
#                                           with its arguments
set -eu
case "$1" in
  cell)
    work=$2 i=$3
    if [ -f "$work/fail-cell" ] && [ "$(cat "$work/fail-cell")" = "$i" ]; then
      echo "stand-in: cell $i fails on purpose" >&2
      exit 3
    fi
    echo "stand-in: cell $i on $(hostname -s)"
    : > "$work/cell-$i.done"
    ;;
  merge)
    work=$2
    [ "$3" = -o ] || { echo "stand-in: merge: expected -o OUT, got '$3'" >&2; exit 2; }
    out=$4
    i=0
    while [ "$i" -lt "$(cat "$work/cells")" ]; do
      [ -f "$work/cell-$i.done" ] || { echo "stand-in: merge before cell $i is done" >&2; exit 4; }
      i=$((i + 1))
    done
    shift 4
    if [ -f "$work/fail-merge" ]; then
      echo "stand-in: merge fails on purpose" >&2
      exit 5
    fi
    echo "merged $(cat "$work/cells") cells; arguments: $*" > "$out"
    ;;
  *)
    echo "stand-in: unknown command '$1'" >&2
    exit 2
    ;;
esac
