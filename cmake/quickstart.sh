#!/usr/bin/env bash
# torsim quick start: installs what is missing (Debian 12), builds, then
#   paper  runs the paper scenario -> results/paper.h5 + results/paper_fig4.png, _fig5.png
#   test   runs the whole test suite (ctest)
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-}
case "$what" in paper|test) ;; *) echo "usage: $0 paper|test" >&2; exit 2 ;; esac

bash cmake/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$jobs"

if [ "$what" = paper ]; then
  mkdir -p results
  build/bin/torsim run configs/paper.yaml -o results/paper.h5
  /usr/bin/python3 studies/plot_run.py results/paper.h5 -o results
else
  ctest --test-dir build --output-on-failure -j"$jobs"
fi
