#!/usr/bin/env bash
# The driver job of a combine: refine study on Slurm (studies/slurm-submit.sh
# submits it; not by hand): runs the refinement into TORSIM_OUT/NAME.h5, each
# round's runs computed by an array of TORSIM_SHARDS tasks (slurm-round.sh)
# into the shared run cache TORSIM_OUT/NAME.cache, from which the driver takes
# them. SIGTERM (scancel, the time limit) stops it; slurm-submit.sh again
# resumes it (every finished run is in the cache).
set -uo pipefail
: "${TORSIM:?} ${TORSIM_STUDY:?} ${TORSIM_OUT:?} ${TORSIM_SHARDS:?} ${TORSIM_SCRIPTS:?}"
name=$(basename "$TORSIM_STUDY" .yaml)
final="$TORSIM_OUT/$name.h5"
resume=()
[ -d "$final.refine" ] && resume=(--resume)
echo "torsim refine: $TORSIM_STUDY -> $final, rounds as arrays of $TORSIM_SHARDS shards ${resume[*]}"
"$TORSIM" study "$TORSIM_STUDY" -o "$final" --cache "$TORSIM_OUT/$name.cache" --jobs 1 -q \
    --round-command "$TORSIM_SCRIPTS/slurm-round.sh" "${resume[@]}" &
child=$!
trap 'kill -TERM $child 2>/dev/null' TERM INT
wait $child; rc=$?
if [ $rc -gt 128 ]; then wait $child; rc=$?; fi  # the trap interrupted the first wait
case $rc in
  0) rm -rf "$TORSIM_OUT/$name.rounds"
     echo "torsim refine: done ($final; the runs stay in $TORSIM_OUT/$name.cache)" ;;
  130|143) echo "torsim refine: interrupted (signal $((rc - 128))): run slurm-submit.sh again to resume" >&2 ;;
  *) echo "torsim refine: failed (exit $rc)" >&2 ;;
esac
exit $rc
