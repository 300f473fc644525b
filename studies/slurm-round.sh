#!/usr/bin/env bash
# One round of a refinement on Slurm: `slurm-round.sh R`, the round command
# the driver (slurm-refine.sh) gives torsim. Submits round R's runs as an
# array of TORSIM_SHARDS tasks (slurm-task.sh with TORSIM_REFINE_ROUND=R, all
# sharing the run cache TORSIM_REFINE_CACHE) and waits for it; exits as the
# array did. An array of the same round still queued (a driver resumed while
# it ran) is waited for first; a round whose shards are all done is not
# submitted again, and tasks whose shard is done exit at once.
set -euo pipefail
: "${TORSIM_STUDY:?} ${TORSIM_OUT:?} ${TORSIM_SHARDS:?} ${TORSIM_SCRIPTS:?} ${TORSIM_REFINE_CACHE:?}"
r=${1:?round}
name=$(basename "$TORSIM_STUDY" .yaml)
job="torsim-$name-round$r"
while [ -n "$(squeue -h -n "$job" -o %A 2>/dev/null)" ]; do sleep 5; done
mkdir -p "$TORSIM_OUT/$name.rounds"
# A round whose shards are all done (a driver resumed after it) needs no array.
done_all=1
for k in $(seq 1 "$TORSIM_SHARDS"); do
  f="$TORSIM_OUT/$name.rounds/$name-round${r}-shard${k}of${TORSIM_SHARDS}.h5"
  { [ -f "$f" ] && [ ! -d "$f.parts" ]; } || { done_all=0; break; }
done
if [ $done_all = 1 ]; then
  echo "torsim refine: round $r: its $TORSIM_SHARDS shards are done"
  exit 0
fi
eval "extra=(${TORSIM_SBATCH_EXTRA:-})"
export TORSIM_REFINE_ROUND=$r
echo "torsim refine: round $r as an array of $TORSIM_SHARDS shards"
sbatch --wait --parsable --job-name="$job" --array=1-"$TORSIM_SHARDS" \
  --cpus-per-task="${TORSIM_CPUS:-1}" --time="${TORSIM_TIME:-02:00:00}" --signal=B:TERM@60 \
  --output="$TORSIM_OUT/logs/%x-%A_%a.out" --export=ALL "${extra[@]}" \
  "$TORSIM_SCRIPTS/slurm-task.sh" >/dev/null
