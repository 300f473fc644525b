#!/usr/bin/env bash
# Runs each libFuzzer target of a TORSIM_FUZZ build for SECONDS (default 60),
# seeded with the shipped configs and studies (and the regression seeds in
# tests/fuzz/seeds/) and with parts written by
# fuzz_part_seed (the deflate target too); fails on the first crash, hang, leak or property violation
# (the reproducer is kept in ARTIFACTS, default the build's fuzz-artifacts/).
#   tests/fuzz/run.sh BUILD_DIR [SECONDS]
set -euo pipefail
build=$(cd "$1" && pwd)
seconds=${2:-60}
src=$(cd "$(dirname "$0")/../.." && pwd)
artifacts=${ARTIFACTS:-$build/fuzz-artifacts}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$artifacts" "$work/config" "$work/study" "$work/part" "$work/deflate"
cp "$src"/configs/*.yaml "$work/config/"
cp "$src"/studies/*.yaml "$work/study/"
cp "$src"/tests/fuzz/seeds/study/*.yaml "$work/study/"  # regression seeds of faults found
"$build/bin/fuzz_part_seed" "$work/part"
cp "$work"/part/* "$work/deflate/"  # parts hold shuffled, deflated study rows
status=0
for target in config study part deflate; do
  echo "fuzz: ${target}_fuzz for ${seconds} s, $(ls "$work/$target" | wc -l) seeds"
  # The shipped configs name their base by a relative path: run from configs/.
  if ! (cd "$src/configs" && "$build/bin/${target}_fuzz" "$work/$target" \
          -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
          -artifact_prefix="$artifacts/${target}-" -print_final_stats=1 \
          > "$work/$target.log" 2>&1); then
    echo "fuzz: ${target}_fuzz FOUND A FAULT (reproducer in $artifacts):"
    tail -60 "$work/$target.log"
    status=1
  else
    grep -E "stat::number_of_executed_units|cov:" "$work/$target.log" | tail -2
  fi
done
exit $status
