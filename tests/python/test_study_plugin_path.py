#!/usr/bin/env python3
"""plugin_path counts wherever a study sets it (issue 35): in its set:, by
torsim study --set, or as an axis — a plugin found only there loads and the
study runs; without it the plugin is unknown (and says where it looked).

usage: test_study_plugin_path.py TORSIM SOURCE_DIR WORK_DIR PLUGIN_DIR"""
import os
import shutil
import subprocess
import sys

import h5py

torsim, src, work, plugins = sys.argv[1:5]
work = os.path.join(work, "study_plugin_path")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
env = {k: v for k, v in os.environ.items() if k != "TORSIM_PLUGIN_PATH"}
head = f"base: {src}/configs/paper-ramps.yaml\n"
axes = "axes:\n  - {key: contact.torsion, values: [{plugin: faulty, params: {fault: none}}]}\n"


def run(name, text, *extra, ok=True):
    spec = os.path.join(work, name + ".yaml")
    with open(spec, "w") as f:
        f.write(text)
    out = os.path.join(work, name + ".h5")
    r = subprocess.run([torsim, "study", spec, "-o", out, "-q", *extra], capture_output=True, text=True,
                       env=env)
    if ok:
        assert r.returncode == 0, (name, r.returncode, r.stderr)
        with h5py.File(out) as f:
            assert list(f["status"][()]) == [0] * len(f["status"]), (name, f["status"][()])
    return r


# Without plugin_path the plugin is unknown.
r = run("none", head + "set: {t_end: 0.2}\n" + axes, ok=False)
assert r.returncode != 0 and "faulty" in r.stderr, r.stderr
run("set", head + f"set: {{t_end: 0.2, plugin_path: [{plugins}]}}\n" + axes)
run("cli", head + "set: {t_end: 0.2}\n" + axes, "--set", f"plugin_path=[{plugins}]")
run("axis", head + "set: {t_end: 0.2}\naxes:\n"
    f"  - {{key: plugin_path, values: [[{plugins}]]}}\n"
    "  - {key: contact.torsion, values: [{plugin: faulty, params: {fault: none}}]}\n")
print("plugin_path counts in set:, --set and an axis")
