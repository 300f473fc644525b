#!/usr/bin/env bash
# ctest driver (issue 36): `torsim new-plugin KIND NAME DIR` for every plugin
# kind, from an installed torsim; each project is built as written against
# the installed SDK, its kit test passes (and prints what it checked), and its
# config runs the paper scenario with the new plugin to status ok, the run
# file naming the plugin's file in the project's build folder. Bad input:
# clear errors, nothing written.
#   new_plugin.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
build=$1 src=$2 work=$3/new_plugin
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
torsim="$work/prefix/bin/torsim"
kinds=(normal torsion tangential controller integrator shape)
for kind in "${kinds[@]}"; do
  "$torsim" new-plugin "$kind" "lab-$kind" "$work/lab-$kind" >"$work/$kind.new.txt"
  grep -q -- "-DCMAKE_PREFIX_PATH=$work/prefix" "$work/$kind.new.txt" ||
    { cat "$work/$kind.new.txt"; echo "new-plugin did not name the installed prefix"; exit 1; }
  grep -q "^base: $work/prefix/share/torsim/configs/" "$work/lab-$kind/configs/lab_$kind.yaml" ||
    { cat "$work/lab-$kind/configs/lab_$kind.yaml"; echo "the config's base is not the installed one"; exit 1; }
done
# configure and build as the printed instructions say (two at a time)
build_one() {
  local kind=$1 d="$work/lab-$1"
  cmake -S "$d" -B "$d/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$work/prefix" \
      >"$work/$kind.cmake.txt" 2>&1 &&
  cmake --build "$d/build" >"$work/$kind.build.txt" 2>&1 ||
    { cat "$work/$kind.cmake.txt" "$work/$kind.build.txt" 2>/dev/null | tail -40; return 1; }
}
pids=()
for kind in "${kinds[@]}"; do
  build_one "$kind" & pids+=($!)
  if [ ${#pids[@]} -ge 2 ]; then wait "${pids[0]}" || exit 1; pids=("${pids[@]:1}"); fi
done
for p in "${pids[@]}"; do wait "$p" || exit 1; done
for kind in "${kinds[@]}"; do
  d="$work/lab-$kind"
  ctest --test-dir "$d/build" --output-on-failure -V >"$work/$kind.ctest.txt" 2>&1 ||
    { tail -40 "$work/$kind.ctest.txt"; echo "the scaffolded $kind plugin fails its kit test"; exit 1; }
  grep -q "100% tests passed" "$work/$kind.ctest.txt"
  # the kit says what it checked
  grep -E -q "\[ kit +\] .*passed; checks run: " "$work/$kind.ctest.txt" ||
    { tail -20 "$work/$kind.ctest.txt"; echo "the kit printed nothing on success"; exit 1; }
  so="$d/build/torsim-plugin-$kind-lab-$kind.so"
  test -f "$so" || { ls "$d/build"; echo "no $so"; exit 1; }
  "$torsim" run "$d/configs/lab_$kind.yaml" -q -o "$work/$kind.h5" >"$work/$kind.run.txt" 2>&1 ||
    { cat "$work/$kind.run.txt"; echo "the scaffolded $kind config does not run ok"; exit 1; }
  /usr/bin/python3 - "$work/$kind.h5" "$kind" "lab-$kind" "$so" <<'PY'
import json, os, sys
import h5py
path, kind, name, so = sys.argv[1:5]
with h5py.File(path) as f:
    status = f.attrs["status"]
    status = status.decode() if isinstance(status, bytes) else status
    plugins = json.loads(f.attrs["plugins"])
    t_end = float(f["time"][-1])
assert status == "ok", (kind, status)
mine = [p for p in plugins if p["kind"] == kind]
assert mine and mine[0]["name"] == name, (kind, plugins)
assert os.path.realpath(mine[0]["file"]) == os.path.realpath(so), (mine, so)
print(f"  {kind:11s} {name}: built, kit passed, paper scenario ok to t = {t_end:g} s")
PY
done
# bad input: clear errors, nothing written
fails() {
  local want=$1; shift
  if "$torsim" new-plugin "$@" >"$work/err.txt" 2>&1; then echo "new-plugin $* succeeded"; exit 1; fi
  grep -q -- "$want" "$work/err.txt" || { cat "$work/err.txt"; echo "expected: $want"; exit 1; }
  sed 's/^/  /' "$work/err.txt"
}
fails "unknown kind 'friction' (normal, torsion" friction x "$work/bad1"
fails "is not a plugin name" torsion My_Spin "$work/bad2"
fails "a torsion plugin named 'paper' exists already" torsion paper "$work/bad3"
fails "exists and is not an empty folder" torsion fresh-name "$work/lab-torsion"
fails "give KIND NAME" torsion
test ! -e "$work/bad1" && test ! -e "$work/bad2" && test ! -e "$work/bad3"
test ! -e "$work/lab-torsion/src/fresh_name.cpp"
echo "torsim new-plugin: a project of each kind built, kit-tested and run from an installed torsim: ok"
