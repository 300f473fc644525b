#!/usr/bin/env bash
# ctest driver: install torsim into a fresh prefix, copy the plugin template as
# a researcher would, build it and a consumer program against the installed
# SDK, run the template's test-kit tests (the guide's two examples,
# template-spin and dahl-spin, and template-slip), then run the paper scenario with the
# new plugin through the installed torsim (with the smooth schedule: a spin-only
# model lets the cube roll freely, and a 0.1 rad step of theta_d throws it out).
#   run.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
build=$1 src=$2 work=$3/cmake_export
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cp -r "$src/plugins/template" "$work/my-plugin"
cmake -S "$src/tests/cmake_export" -B "$work/consumer" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$work/prefix" -DTEMPLATE_DIR="$work/my-plugin" >/dev/null
cmake --build "$work/consumer" -j2 >/dev/null
# A plugin built against the installed torsim::sdk alone needs the SDK
# library and the C++ runtime: no HDF5, no yaml-cpp, no engine.
for so in "$work"/consumer/template/torsim-plugin-*.so; do
  needed=$(readelf -d "$so" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
  echo "$needed" | grep -q '^libtorsim_sdk\.so' || { echo "$so does not link libtorsim_sdk: $needed"; exit 1; }
  if echo "$needed" | grep -E -q 'hdf5|yaml|torsim_core'; then
    echo "$so links more than the SDK: $needed"; exit 1
  fi
done
"$work/consumer/template/template_spin_test"
"$work/consumer/template/template_slip_test"
"$work/consumer/template/dahl_spin_test"
export TORSIM_PLUGIN_PATH="$work/consumer/template"
"$work/prefix/bin/torsim" plugins --kind torsion | grep -q "template-spin"
"$work/prefix/bin/torsim" run "$src/configs/paper-ramps.yaml" -q -o "$work/template.h5" \
    --set 'contact.torsion={plugin: template-spin}' --set t_end=10
"$work/prefix/bin/torsim" plugins --kind tangential | grep -q "template-slip"
"$work/prefix/bin/torsim" run "$src/configs/paper-ramps.yaml" -q -o "$work/template-slip.h5" \
    --set contact.tangential.plugin=template-slip --set contact.friction.mu=2 --set t_end=4
"$work/consumer/consumer_run" "$src/configs/paper.yaml" 't_end=2'
# The installed paper configs run with the installed torsim and the guide's
# two examples (the spin-only models let the cube roll: paper.yaml up to its
# attitude step at 3 s, paper-ramps.yaml to the end).
"$work/prefix/bin/torsim" plugins --kind torsion | grep -q "dahl-spin"
for model in template-spin dahl-spin; do
  "$work/prefix/bin/torsim" run "$work/prefix/share/torsim/configs/paper.yaml" -q \
      -o "$work/installed-paper-$model.h5" --set "contact.torsion={plugin: $model}" --set t_end=2.9
  "$work/prefix/bin/torsim" run "$work/prefix/share/torsim/configs/paper-ramps.yaml" -q \
      -o "$work/installed-ramps-$model.h5" --set "contact.torsion={plugin: $model}"
done
test -f "$work/prefix/share/torsim/studies/smoke.yaml"
# The installed Python package, with the installed plugins and the new one.
if grep -q '^TORSIM_PYTHON:BOOL=ON' "$build/CMakeCache.txt"; then
  libdir=$(sed -n 's/^CMAKE_INSTALL_LIBDIR:PATH=//p' "$build/CMakeCache.txt")
  PYTHONPATH="$work/prefix/${libdir:-lib}/python3/dist-packages" /usr/bin/python3 - "$work/prefix" "$src" <<'PY'
import json, os, sys
prefix, src = sys.argv[1:3]
import torsim
assert os.path.realpath(torsim.__file__).startswith(os.path.realpath(prefix)), torsim.__file__
ds = torsim.run(os.path.join(src, "configs", "paper-ramps.yaml"),
                set={"contact.torsion": {"plugin": "template-spin"}, "t_end": 1})
files = {p["kind"]: p["file"] for p in json.loads(ds.attrs["plugins"])}
assert ds.attrs["status"] == "ok", ds.attrs["status_message"]
assert os.path.realpath(files["normal"]).startswith(os.path.realpath(prefix)), files
assert "template" in files["torsion"], files
print("the installed Python package runs the installed and the out-of-tree plugins: ok")
PY
fi
# A plugin project installs into the torsim it was built against (its default
# prefix): found there with no TORSIM_PLUGIN_PATH (issue 36).
unset TORSIM_PLUGIN_PATH
cmake --install "$work/consumer" >/dev/null
test -f "$work/prefix/lib/torsim/plugins/torsim-plugin-torsion-template-spin.so" ||
  { echo "cmake --install of the plugin project did not install into torsim's prefix"; exit 1; }
"$work/prefix/bin/torsim" plugins --kind torsion | grep -q "template-spin"
"$work/prefix/bin/torsim" run "$work/prefix/share/torsim/configs/paper-ramps.yaml" -q \
    -o "$work/installed-template.h5" --set 'contact.torsion={plugin: template-spin}' --set t_end=1
echo "out-of-tree plugin built and run against the installed SDK, then installed into it: ok"
