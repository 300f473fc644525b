#!/usr/bin/env bash
# slurm-submit.sh checks its arguments before it submits anything (issue 35):
# a --time of 60 s or less (the tasks' stop signal comes 60 s before the limit)
# or in no Slurm format is refused; --dry-run prints each sbatch command and a
# placeholder job id, and calls no sbatch; a combine: refine study is one
# driver job. sinfo and sbatch are stand-ins here
# (sbatch fails if called): no cluster is needed.
# usage: submit_checks.sh TORSIM SOURCE_DIR WORK_DIR
set -euo pipefail
torsim=$1 src=$2 work=$3/slurm_submit_checks
rm -rf "$work" && mkdir -p "$work/bin"
printf '#!/bin/sh\necho 8\n' > "$work/bin/sinfo"
printf '#!/bin/sh\necho "sbatch called: $*" >&2\nexit 99\n' > "$work/bin/sbatch"
chmod +x "$work/bin/sinfo" "$work/bin/sbatch"
export PATH="$work/bin:$PATH"
submit=("$src/studies/slurm-submit.sh" "$src/studies/smoke.yaml" --shards 2 --out "$work/out" --torsim "$torsim")
fail() { echo "FAIL: $*" >&2; exit 1; }

for t in 1 1:00 0:59 00:01:00 abc 1:2:3:4 ""; do  # (Slurm: "1" is a minute)
  if "${submit[@]}" --time "$t" --dry-run > "$work/o.txt" 2> "$work/e.txt"; then
    fail "--time '$t' was accepted: $(cat "$work/o.txt")"
  fi
  grep -q -- "--time '$t'" "$work/e.txt" || fail "--time '$t': $(cat "$work/e.txt")"
done
for t in 2 1:01 02:00:00 1-0 1-2:03 1-02:03:04; do
  "${submit[@]}" --time "$t" --dry-run > "$work/o.txt" 2> "$work/e.txt" || fail "--time '$t' refused: $(cat "$work/e.txt")"
done
grep -q "^sbatch --parsable --job-name=torsim-smoke --array=1,2 " "$work/o.txt" || fail "no array command: $(cat "$work/o.txt")"
grep -q "^sbatch --parsable --job-name=torsim-smoke-merge .*--dependency=afterok:JOBID " "$work/o.txt" \
  || fail "the merge's dependency: $(cat "$work/o.txt")"
grep -q "shards 1,2 of 2 would be submitted (dry run) as job JOBID$" "$work/o.txt" || fail "$(cat "$work/o.txt")"
grep -q "would be submitted (dry run) as job JOBID$" "$work/o.txt" || fail "$(cat "$work/o.txt")"
! grep -q "sbatch called" "$work/e.txt" || fail "a dry run called sbatch"
# combine: refine: one driver job (slurm-refine.sh), no array and no merge.
"$src/studies/slurm-submit.sh" "$src/studies/grasp_loss.yaml" --shards 3 --out "$work/out" \
  --torsim "$torsim" --dry-run > "$work/o.txt" 2> "$work/e.txt" || fail "refine: $(cat "$work/e.txt")"
grep -q "^sbatch --parsable --job-name=torsim-grasp_loss-refine --cpus-per-task=1 .*slurm-refine.sh$" \
  "$work/o.txt" || fail "refine: no driver job: $(cat "$work/o.txt")"
! grep -q -- "--array\|merge" "$work/o.txt" || fail "refine: an array or a merge: $(cat "$work/o.txt")"
grep -q "its rounds as arrays of 3 shards, would be submitted (dry run) as job JOBID$" "$work/o.txt" \
  || fail "refine: $(cat "$work/o.txt")"
! grep -q "sbatch called" "$work/e.txt" || fail "a dry run called sbatch"
echo "slurm-submit.sh: --time, --dry-run and a refinement's driver checked"
