#!/usr/bin/env python3
"""`torsim plugins --json` parses with Python's json: every in-tree plugin with
its parameters, numbers as numbers, ranges as [min, max] pairs; a tab and a
newline in a path round-trip, there and in a run file's `plugins` attribute.

usage: test_plugins_json.py TORSIM SOURCE_DIR WORK_DIR PLUGIN_DIR (a folder holding the faulty plugin)"""
import glob
import json
import os
import shutil
import subprocess
import sys

import h5py

torsim, src, work, plugin_dir = sys.argv[1:5]


def plugins_json(*args, env=None):
    out = subprocess.run([torsim, "plugins", "--json", *args], check=True, capture_output=True,
                         text=True, env=env).stdout
    return json.loads(out)


d = plugins_json()
found = {(p["kind"], p["name"]): p for p in d["plugins"]}
expected = {("normal", "lumped-quadratic"), ("torsion", "paper"), ("torsion", "paper-consistent"),
            ("controller", "paper"), ("integrator", "euler"), ("integrator", "rk4"),
            ("integrator", "dopri5")}
assert expected <= set(found), sorted(set(found))
assert d["failures"] == [], d["failures"]
kf = {p["name"]: p for p in found[("normal", "lumped-quadratic")]["params"]}["k_f"]
assert kf["type"] == "real" and kf["unit"] == "N/m^2" and kf["default"] == 2e5, kf
assert type(kf["default"]) is float and kf["range"] == [0, 1e12], kf
for p in found.values():
    for q in p["params"]:
        assert {"name", "type", "unit", "default", "doc"} <= set(q), q
        if q["type"] == "choice":
            assert q["default"] in q["choices"], q
        elif q["type"] in ("real", "integer"):
            lo, hi = q["range"]
            assert (lo is None or lo <= q["default"]) and (hi is None or q["default"] <= hi), q
            if q["type"] == "integer":
                assert type(q["default"]) is int, q
        else:
            assert type(q["default"]) is bool, q
only = plugins_json("--kind", "integrator")
assert {p["kind"] for p in only["plugins"]} == {"integrator"}

# A tab and a newline in a folder's name: the search path, the plugin's file and
# the run file's plugins attribute all keep them.
odd = os.path.join(work, "plugins_json", "tab\there\nnewline")
shutil.rmtree(os.path.dirname(odd), ignore_errors=True)
os.makedirs(odd)
(faulty,) = glob.glob(os.path.join(plugin_dir, "torsim-plugin-torsion-faulty.so"))
shutil.copy(faulty, odd)
env = {**os.environ, "TORSIM_PLUGIN_PATH": odd}
d = plugins_json(env=env)
assert odd in d["search_path"], d["search_path"]
mine = {p["name"]: p for p in d["plugins"]}["faulty"]
assert mine["file"] == os.path.join(odd, "torsim-plugin-torsion-faulty.so"), mine["file"]
out = os.path.join(work, "plugins_json", "run.h5")
subprocess.run([torsim, "run", os.path.join(src, "configs", "paper-ramps.yaml"), "-q", "-o", out,
                "--set", "t_end=0.01", "--set", "contact.torsion={plugin: faulty}"],
               check=True, env=env, stdout=subprocess.DEVNULL)
with h5py.File(out) as f:
    attr = f.attrs["plugins"]
    listed = json.loads(attr.decode() if isinstance(attr, bytes) else attr)
assert {p["kind"]: p for p in listed}["torsion"]["file"] == mine["file"], listed
print("plugins --json: ok (numbers, ranges, a tab and a newline round-trip)")
