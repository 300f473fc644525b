#!/usr/bin/env bash
# The 1,000-run study of issue 10: 10 s runs of the paper scenario with ramps
# (studies/drift.yaml's kind) at a 10 ms grid, radau5 at rtol 1e-6, with 1 and
# 2 workers (parallel efficiency, HDF5 share) and the file sizes of the default
# output (standard variables, float32, deflated), all variables in double, and
# summaries only.
#   bench/study_bench_1000.sh build/bin/torsim
set -euo pipefail
torsim=${1:-build/bin/torsim}
src=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/s1000.yaml" <<YAML
base: $src/configs/paper-ramps.yaml
set:
  output.dt: 0.01
  integrator: {plugin: radau5, params: {rtol: 1.0e-6, atol: 1.0e-9}}
axes:
  - {key: contact.torsion.params.k_omega, logspace: [1, 3, 1000]}
YAML
run() {  # jobs out extra... -> wall seconds
  local jobs=$1 out=$2
  shift 2
  local t0 t1
  t0=$(date +%s.%N)
  "$torsim" study "$work/s1000.yaml" -o "$work/$out" --jobs "$jobs" -q "$@" > "$work/$out.txt"
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }'
}
hdf5() { grep -o 'HDF5 writing [0-9.]* s' "$work/$1.txt" | awk '{print $3}'; }
runs() { grep -o '(runs [0-9.]* s' "$work/$1.txt" | awk '{print $2}'; }  # Σ of the runs' run_seconds
size() { stat -c %s "$work/$1"; }
w2=$(run 2 j2.h5)
w1=$(run 1 j1.h5)
ws=$(run 2 sum.h5 --set output.series=false)
wa=$(run 2 all.h5 --set output.variables=all --set output.precision=double --set output.compression=0)
awk -v w1="$w1" -v w2="$w2" -v ws="$ws" -v wa="$wa" -v h2="$(hdf5 j2.h5)" -v s2="$(size j2.h5)" \
    -v r2="$(runs j2.h5)" -v rs="$(runs sum.h5)" \
    -v ss="$(size sum.h5)" -v sa="$(size all.h5)" 'BEGIN {
  printf "1000 runs, 2 jobs      : %.2f s, HDF5 writing %.3f s CPU = %.1f %% of the wall\n", w2, h2, 100 * h2 / w2
  printf "1000 runs, 1 job       : %.2f s\n", w1
  printf "parallel efficiency    : %.1f %% (1 job against 2)\n", 100 * w1 / (2 * w2)
  printf "runs / (2 x wall)      : %.1f %% (issue 38: the runs %.2f s; summaries only %.1f %%)\n", 100 * r2 / (2 * w2), r2, 100 * rs / (2 * ws)
  printf "file, default output   : %.1f MB (standard variables, float32, deflated)\n", s2 / 1e6
  printf "file, summaries only   : %.2f MB (%.2f s)\n", ss / 1e6, ws
  printf "file, all in double    : %.1f MB uncompressed (%.2f s): %.1fx the default\n", sa / 1e6, wa, sa / s2 }'
