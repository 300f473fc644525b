#!/usr/bin/env bash
# One array task of studies/slurm-submit.sh: shard K = SLURM_ARRAY_TASK_ID of
# TORSIM_SHARDS (with TORSIM_REFINE_ROUND: of that round of a refinement,
# studies/slurm-round.sh). Not submitted by hand (slurm-submit.sh passes TORSIM,
# TORSIM_STUDY, TORSIM_OUT, TORSIM_SHARDS). SIGTERM (scancel, the time limit's
# --signal) stops the study after the runs in progress; the task then fails
# with a message saying how to resume.
set -uo pipefail
: "${TORSIM:?} ${TORSIM_STUDY:?} ${TORSIM_OUT:?} ${TORSIM_SHARDS:?}"
k=${SLURM_ARRAY_TASK_ID:?run as a Slurm array task}
n=$TORSIM_SHARDS
if ! [[ "$k" =~ ^[0-9]+$ ]] || [ "$k" -lt 1 ] || [ "$k" -gt "$n" ]; then
  echo "torsim task: array index $k is not a shard of 1..$n (submit with slurm-submit.sh)" >&2
  exit 2
fi
name=$(basename "$TORSIM_STUDY" .yaml)
out="$TORSIM_OUT/$name-shard${k}of${n}.h5"
round=()
if [ -n "${TORSIM_REFINE_ROUND:-}" ]; then  # a shard of a refinement's round (slurm-round.sh)
  out="$TORSIM_OUT/$name.rounds/$name-round${TORSIM_REFINE_ROUND}-shard${k}of${n}.h5"
  round=(--refine-round "$TORSIM_REFINE_ROUND" --cache "${TORSIM_REFINE_CACHE:?}")
fi
if [ -f "$out" ] && [ ! -d "$out.parts" ]; then
  echo "torsim task: shard $k/$n is already done ($out)"
  exit 0
fi
resume=()
[ -d "$out.parts" ] && resume=(--resume)
echo "torsim task: shard $k/$n of $TORSIM_STUDY -> $out on $(hostname) with ${SLURM_CPUS_PER_TASK:-1} CPUs ${resume[*]}"
"$TORSIM" study "$TORSIM_STUDY" --shard "$k/$n" --jobs "${SLURM_CPUS_PER_TASK:-1}" -q \
    -o "$out" "${round[@]}" "${resume[@]}" &
child=$!
trap 'kill -TERM $child 2>/dev/null' TERM INT
wait $child; rc=$?
if [ $rc -gt 128 ]; then wait $child; rc=$?; fi  # the trap interrupted the first wait
case $rc in
  0) echo "torsim task: shard $k/$n done" ;;
  130|143) echo "torsim task: shard $k/$n interrupted (signal $((rc - 128))); its finished runs are kept in $out.parts: run slurm-submit.sh again to resume" >&2 ;;
  *) echo "torsim task: shard $k/$n failed (exit $rc)" >&2 ;;
esac
exit $rc
