#!/usr/bin/env bash
# ctest driver (issue 36): the Debian package, made and used as a new machine
# would. `cmake --build BUILD --target package` makes build/torsim_*.deb; it is
# unpacked into a temporary root (dpkg-deb -x) and from there: the paper config
# runs (the installed CLI, libraries, plugins, configs), Python imports torsim
# and runs it, the installed plugin template builds against the unpacked SDK
# and passes its kit tests, its plugin runs in the paper scenario; the Slurm
# scripts are there; lintian (when installed) reports no error.
#   run.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$1 work=$2/package
rm -rf "$work" && mkdir -p "$work"
cmake --build "$build" --target package >"$work/cpack.log" 2>&1 || { cat "$work/cpack.log"; exit 1; }
deb=$(ls "$build"/torsim_*.deb)
root="$work/root"
dpkg-deb -x "$deb" "$root"
usr="$root/usr"
for f in bin/torsim lib/libtorsim_sdk.so lib/torsim/plugins/torsim-plugin-integrator-radau5.so \
         share/torsim/configs/paper.yaml share/torsim/studies/smoke.yaml \
         share/torsim/studies/slurm-submit.sh share/torsim/studies/slurm-task.sh \
         share/torsim/studies/slurm-merge.sh share/torsim/plugin-template/CMakeLists.txt \
         lib/python3/dist-packages/torsim/__init__.py lib/cmake/torsim/torsimConfig.cmake \
         include/torsim/plugin.hpp share/doc/torsim/copyright; do
  test -e "$usr/$f" || { echo "the package lacks /usr/$f"; exit 1; }
done
test -x "$usr/share/torsim/studies/slurm-submit.sh"
# The paper scenario from the unpacked root: its CLI, libraries, plugins, configs.
"$usr/bin/torsim" run "$usr/share/torsim/configs/paper.yaml" -q -o "$work/paper.h5" --set t_end=1
"$usr/bin/torsim" plugins --json | /usr/bin/python3 -c "
import json, os, sys
files = [p['file'] for p in json.load(sys.stdin)['plugins']]
assert files and all(os.path.realpath(f).startswith(os.path.realpath('$root')) for f in files), files"
# Python: the module is where Debian's python3 looks (/usr/lib/python3/dist-packages);
# here, unpacked, that folder under the root.
PYTHONPATH="$usr/lib/python3/dist-packages" /usr/bin/python3 - "$root" "$usr" <<'PY'
import os, sys
root, usr = sys.argv[1:3]
import torsim
assert os.path.realpath(torsim.__file__).startswith(os.path.realpath(root)), torsim.__file__
ds = torsim.run(os.path.join(usr, "share/torsim/configs/paper.yaml"), set={"t_end": 0.5})
assert ds.attrs["status"] == "ok", ds.attrs["status_message"]
import site
assert "/usr/lib/python3/dist-packages" in sys.path, sys.path  # where the package installs it
print("python: torsim.run from the package:", ds.sizes["time"], "samples")
PY
# The plugin template, built against the unpacked SDK, passes its kit tests and runs.
cp -r "$usr/share/torsim/plugin-template" "$work/my-plugin"
cmake -S "$work/my-plugin" -B "$work/my-plugin/build" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$usr" >"$work/plugin-configure.log" 2>&1 || { cat "$work/plugin-configure.log"; exit 1; }
cmake --build "$work/my-plugin/build" -j2 >"$work/plugin-build.log" 2>&1 || { cat "$work/plugin-build.log"; exit 1; }
for t in template_spin_test template_slip_test dahl_spin_test; do
  "$work/my-plugin/build/$t" >"$work/$t.log" 2>&1 || { cat "$work/$t.log"; exit 1; }
done
TORSIM_PLUGIN_PATH="$work/my-plugin/build" "$usr/bin/torsim" run \
    "$usr/share/torsim/configs/paper-ramps.yaml" -q -o "$work/template.h5" \
    --set 'contact.torsion={plugin: template-spin}' --set t_end=2
# lintian: no errors (warnings are listed).
if command -v lintian >/dev/null; then
  lintian --allow-root "$deb" >"$work/lintian.txt" 2>&1 || true
  if grep -q '^E: ' "$work/lintian.txt"; then cat "$work/lintian.txt"; exit 1; fi
  echo "lintian: no errors ($(grep -c '^W: ' "$work/lintian.txt" || true) warnings)"
else
  echo "lintian: not installed (cmake/install-deps.sh installs it)"
fi
echo "package $(basename "$deb"): unpacked, the paper run, Python, the template plugin built and kit-tested"
