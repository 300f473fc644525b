#!/usr/bin/env bash
# The merge job of studies/slurm-submit.sh: runs after every shard finished
# (afterok) and joins them into TORSIM_OUT/NAME.h5; refuses an incomplete set.
set -euo pipefail
: "${TORSIM:?} ${TORSIM_STUDY:?} ${TORSIM_OUT:?} ${TORSIM_SHARDS:?}"
name=$(basename "$TORSIM_STUDY" .yaml)
files=()
for k in $(seq 1 "$TORSIM_SHARDS"); do files+=("$TORSIM_OUT/$name-shard${k}of${TORSIM_SHARDS}.h5"); done
exec "$TORSIM" merge "${files[@]}" -o "$TORSIM_OUT/$name.h5"
