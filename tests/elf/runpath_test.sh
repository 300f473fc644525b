#!/usr/bin/env bash
# No binary torsim builds or installs loads libraries from the working
# directory: every RUNPATH/RPATH entry of every ELF file in the build tree and
# in a fresh install is absolute or $ORIGIN-relative, and none is empty.
#   runpath_test.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$1 work=$2/runpath
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
bad=0 n=0
while IFS= read -r f; do
  head -c 4 "$f" 2>/dev/null | grep -q $'\x7fELF' || continue
  n=$((n + 1))
  paths=$(readelf -d "$f" 2>/dev/null | sed -n 's/.*(\(RUNPATH\|RPATH\)).*\[\(.*\)\]/\2/p')
  [ -z "$paths" ] && continue
  IFS=: read -r -a entries <<< "$paths:"   # a trailing ':' shows as an empty last entry
  if [[ "$paths" == *: ]] || [[ "$paths" == :* ]] || [[ "$paths" == *::* ]]; then
    echo "EMPTY entry in $f: [$paths]"; bad=1; continue
  fi
  for e in "${entries[@]}"; do
    [ -z "$e" ] && continue
    case $e in /*|'$ORIGIN'*) ;; *) echo "RELATIVE entry '$e' in $f: [$paths]"; bad=1 ;; esac
  done
done < <(find "$build" "$work/prefix" -type f \( -perm -u+x -o -name '*.so*' \) \
           -not -path '*/CMakeFiles/*' -not -path '*/cmake_export/*')
# (tests/cmake_export is an out-of-tree consumer, built by its own CMake project)
echo "$n ELF files checked"
[ "$n" -gt 20 ] || { echo "too few ELF files found ($n)"; exit 1; }
exit $bad
