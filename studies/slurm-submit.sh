#!/usr/bin/env bash
# Runs a torsim study on a Slurm cluster: one job array of N shards, and a
# merge job that runs when every shard has finished.
#
#   studies/slurm-submit.sh STUDY.yaml --shards N [options] [-- sbatch options]
#
#   --shards N       the study's runs are split into N shards (run index % N == K-1),
#                    one array task each (tasks 1..N)
#   --out DIR        shard files, the merged file and logs (default: results)
#   --torsim PATH    the torsim binary (default: $TORSIM, else `torsim` on PATH); an
#                    installed prefix (cmake --install build --prefix P: P/bin/torsim),
#                    or a build tree on a file system every node sees (its RUNPATH is absolute)
#   --cpus C         CPUs per task (default: min(4, the largest node's CPUs)); refused if no
#                    node has C
#   --time T         time limit per task (default 02:00:00); 60 s before it Slurm sends
#                    SIGTERM and the task stops cleanly (its finished runs are kept)
#   --driver-time T  combine: refine only: the time limit of the refinement's driver job
#                    (default 1-00:00:00)
#   --dry-run        print the sbatch commands instead of submitting
# Anything after `--` goes to every sbatch call (e.g. --partition, --account).
#
# Run the same command again to resume: finished shards are skipped, an
# interrupted shard resumes from its parts (DIR/NAME-shardKofN.h5.parts), and
# a new merge job is queued. `torsim status STUDY.yaml --shards N --dir DIR`
# tells what is done, failed and missing per shard.
#
# A combine: refine study runs round by round: one driver job (1 CPU,
# studies/slurm-refine.sh) runs the refinement, and each round's runs as an
# array of N shard tasks (studies/slurm-round.sh), which share the run cache
# DIR/NAME.cache; the driver takes the rounds from it and writes DIR/NAME.h5.
# Run the same command again to resume it (the cache keeps every finished run).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
usage() { sed -n '2,33p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 2; }
[ $# -ge 1 ] || usage
study=$1; shift
shards="" out=results torsim=${TORSIM:-} cpus="" limit=02:00:00 driver_limit=1-00:00:00 dry=0 extra=()
while [ $# -gt 0 ]; do
  case $1 in
    --shards) shards=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --torsim) torsim=$2; shift 2 ;;
    --cpus) cpus=$2; shift 2 ;;
    --time) limit=$2; shift 2 ;;
    --driver-time) driver_limit=$2; shift 2 ;;
    --dry-run) dry=1; shift ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) usage ;;
    *) echo "slurm-submit.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
die() { echo "slurm-submit.sh: $*" >&2; exit 1; }
# Slurm's time formats (M, M:S, H:M:S, D-H, D-H:M, D-H:M:S) in seconds, or "" if none.
seconds_of() {
  local t=$1 d=0 rest
  if [[ "$t" =~ ^([0-9]+)-(.+)$ ]]; then
    d=${BASH_REMATCH[1]}; rest=${BASH_REMATCH[2]}
    if [[ "$rest" =~ ^([0-9]+)$ ]]; then echo $(( (d * 24 + 10#${BASH_REMATCH[1]}) * 3600 )); return; fi
    if [[ "$rest" =~ ^([0-9]+):([0-9]+)$ ]]; then
      echo $(( d * 86400 + 10#${BASH_REMATCH[1]} * 3600 + 10#${BASH_REMATCH[2]} * 60 )); return; fi
    if [[ "$rest" =~ ^([0-9]+):([0-9]+):([0-9]+)$ ]]; then
      echo $(( d * 86400 + 10#${BASH_REMATCH[1]} * 3600 + 10#${BASH_REMATCH[2]} * 60 + 10#${BASH_REMATCH[3]} )); return; fi
    return
  fi
  if [[ "$t" =~ ^([0-9]+)$ ]]; then echo $(( 10#${BASH_REMATCH[1]} * 60 )); return; fi
  if [[ "$t" =~ ^([0-9]+):([0-9]+)$ ]]; then echo $(( 10#${BASH_REMATCH[1]} * 60 + 10#${BASH_REMATCH[2]} )); return; fi
  if [[ "$t" =~ ^([0-9]+):([0-9]+):([0-9]+)$ ]]; then
    echo $(( 10#${BASH_REMATCH[1]} * 3600 + 10#${BASH_REMATCH[2]} * 60 + 10#${BASH_REMATCH[3]} )); return; fi
}
limit_s=$(seconds_of "$limit")
[ -n "$limit_s" ] || die "--time '$limit': expected Slurm's M, M:S, H:M:S, D-H, D-H:M or D-H:M:S"
# The tasks are told to stop 60 s before the limit (--signal=B:TERM@60): a limit of 60 s or
# less would stop them at once.
[ "$limit_s" -gt 60 ] || die "--time '$limit' is $limit_s s: more than 60 s are needed (the stop signal comes 60 s before the limit)"
[ -f "$study" ] || die "no study file '$study'"
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || die "--shards N is required (a positive integer)"
[ -n "$torsim" ] || torsim=$(command -v torsim || true)
[ -n "$torsim" ] || die "no torsim: pass --torsim PATH, set TORSIM, or put an installed torsim on PATH"
torsim=$(cd "$(dirname "$torsim")" && pwd)/$(basename "$torsim")
[ -x "$torsim" ] || die "'$torsim' is not an executable"
"$torsim" --version >/dev/null || die "'$torsim' does not run here"
command -v sbatch >/dev/null || die "sbatch not found: is this a Slurm login node?"

# Every task needs its CPUs on one node: a request no node has stays PENDING forever.
max_cpus=$(sinfo -h -o '%c' 2>/dev/null | tr -d '+' | sort -n | tail -1)
[ -n "$max_cpus" ] || die "sinfo shows no nodes"
if [ -z "$cpus" ]; then cpus=$(( max_cpus < 4 ? max_cpus : 4 )); fi
[ "$cpus" -le "$max_cpus" ] || die "--cpus $cpus: the largest node has $max_cpus CPUs"

study=$(cd "$(dirname "$study")" && pwd)/$(basename "$study")
mkdir -p "$out/logs"
out=$(cd "$out" && pwd)
name=$(basename "$study" .yaml)
final="$out/$name.h5"

# A dry run prints each sbatch command (to stdout) and stands a placeholder in for its job id.
exec 3>&1
run() { if [ $dry = 1 ]; then echo "$*" >&3; echo "JOBID"; else "$@"; fi; }
what() { if [ $dry = 1 ]; then echo "would be submitted (dry run) as"; else echo "submitted as"; fi; }
common=(--export=ALL,TORSIM="$torsim",TORSIM_STUDY="$study",TORSIM_OUT="$out",TORSIM_SHARDS="$shards")

plan=$("$torsim" study "$study" --plan) || die "cannot read the study $study"
if [[ "$plan" == "combine: refine"* ]]; then
  # The refinement's driver: one job that submits each round as an array (and waits for it).
  [ -n "$(seconds_of "$driver_limit")" ] || die "--driver-time '$driver_limit': expected a Slurm time"
  [ -f "$final" ] && [ ! -d "$final.refine" ] && { echo "slurm-submit.sh: $final is complete"; exit 0; }
  # What the driver's rounds need, in its environment (--export=ALL; a value may hold commas).
  export TORSIM_SCRIPTS=$here TORSIM_CPUS=$cpus TORSIM_TIME=$limit TORSIM_SBATCH_EXTRA=""
  [ ${#extra[@]} -eq 0 ] || TORSIM_SBATCH_EXTRA=$(printf '%q ' "${extra[@]}")
  driver=$(run sbatch --parsable --job-name="torsim-$name-refine" --cpus-per-task=1 \
           --time="$driver_limit" --signal=B:TERM@60 --output="$out/logs/%x-%j.out" \
           "${common[@]}" "${extra[@]}" "$here/slurm-refine.sh")
  echo "slurm-submit.sh: the refinement of $name ($plan) into $final, its rounds as arrays of $shards shards, $(what) job ${driver%%;*}"
  exit 0
fi

# Shards already finished (their file exists, no parts left) are not resubmitted.
todo=()
for k in $(seq 1 "$shards"); do
  f="$out/$name-shard${k}of${shards}.h5"
  if [ -f "$f" ] && [ ! -d "$f.parts" ]; then continue; fi
  todo+=("$k")
done
array=$(IFS=,; echo "${todo[*]:-}")
dep=()
if [ -n "$array" ]; then
  job=$(run sbatch --parsable --job-name="torsim-$name" --array="$array" --cpus-per-task="$cpus" \
        --time="$limit" --signal=B:TERM@60 --output="$out/logs/%x-%A_%a.out" \
        "${common[@]}" "${extra[@]}" "$here/slurm-task.sh")
  echo "slurm-submit.sh: shards ${array} of $shards $(what) job ${job%%;*}"
  dep=(--dependency=afterok:"${job%%;*}" --kill-on-invalid-dep=yes)
else
  echo "slurm-submit.sh: every shard of $shards is done"
fi
merge=$(run sbatch --parsable --job-name="torsim-$name-merge" --cpus-per-task=1 --time=00:30:00 \
        --output="$out/logs/%x-%j.out" "${dep[@]}" "${common[@]}" "${extra[@]}" \
        "$here/slurm-merge.sh")
echo "slurm-submit.sh: merge into $final $(what) job ${merge%%;*}"
