#!/usr/bin/env bash
# Study throughput: 64 paper runs (10 s each, output every 10 ms) with 1 and
# 2 workers; parallel efficiency, the share of HDF5 writing, and what crash
# containment costs: 2 worker processes (the default) against 2 worker threads
# (--isolation thread), three times each, interleaved.
#   bench/study_bench.sh build/bin/torsim
set -euo pipefail
torsim=${1:-build/bin/torsim}
src=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/bench.yaml" <<YAML
base: $src/configs/paper.yaml
set: {output.dt: 0.01}
axes:
  - {key: contact.torsion.params.k_omega, logspace: [1, 3, 64]}
YAML
run() {
  local jobs=$1
  shift
  local t0 t1
  t0=$(date +%s.%N)
  rm -f "$work/j$jobs.h5"
  "$torsim" study "$work/bench.yaml" -o "$work/j$jobs.h5" --jobs "$jobs" -q "$@" > "$work/j$jobs.txt"
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }'
}
w1=$(run 1)
w2=$(run 2)
h1=$(grep -o 'HDF5 writing [0-9.]* s' "$work/j1.txt" | awk '{print $3}')
h2=$(grep -o 'HDF5 writing [0-9.]* s' "$work/j2.txt" | awk '{print $3}')
awk -v w1="$w1" -v w2="$w2" -v h1="$h1" -v h2="$h2" 'BEGIN {
  printf "64 paper runs, 1 job : %.2f s (%.2f runs/s), HDF5 writing %.3f s CPU\n", w1, 64 / w1, h1
  printf "64 paper runs, 2 jobs: %.2f s (%.2f runs/s), HDF5 writing %.3f s CPU\n", w2, 64 / w2, h2
  printf "parallel efficiency  : %.1f %%\n", 100 * w1 / (2 * w2)
  printf "HDF5 share (2 jobs)  : %.1f %% of the wall time\n", 100 * h2 / w2 }'
p=() t=()
for i in 1 2 3; do
  p+=("$(run 2)")
  t+=("$(run 2 --isolation thread)")
done
printf '%s\n' "${p[@]}" > "$work/p.txt"
printf '%s\n' "${t[@]}" > "$work/t.txt"
best() { sort -g "$1" | head -1; }
awk -v p="$(best "$work/p.txt")" -v t="$(best "$work/t.txt")" -v pa="${p[*]}" -v ta="${t[*]}" 'BEGIN {
  printf "2 jobs, processes    : %s s (best %.2f s)\n", pa, p
  printf "2 jobs, threads      : %s s (best %.2f s)\n", ta, t
  printf "containment cost     : %+.1f %% of the throughput (best against best)\n", 100 * (p - t) / t }'
