#!/usr/bin/env bash
# Runs a torsim study as a Slurm job array: one shard per array task, then a
# final job merges the shards.
#
#   sbatch --array=1-8 studies/slurm-array.sh studies/drift.yaml
#   # when all tasks are done:
#   torsim merge results/drift-shard*of8.h5 -o results/drift.h5
#
# Each task runs the deterministic slice of runs with index % N == K-1 on the
# cores Slurm gives it; a task that is killed (time limit, preemption) is
# finished by resubmitting the same array index: --resume picks up its parts.
#SBATCH --job-name=torsim-study
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
set -euo pipefail
study=${1:?usage: sbatch --array=1-N slurm-array.sh STUDY.yaml}
n=${SLURM_ARRAY_TASK_COUNT:?run as a Slurm job array}
k=${SLURM_ARRAY_TASK_ID:?run as a Slurm job array}
name=$(basename "$study" .yaml)
out=results/${name}-shard${k}of${n}.h5
resume=""
[ -d "$out.parts" ] && resume=--resume
exec torsim study "$study" --shard "$k/$n" --jobs "${SLURM_CPUS_PER_TASK:-1}" -o "$out" $resume
