#!/usr/bin/env python3
"""`torsim plugins --json` parses and lists every in-tree plugin with its parameters."""
import json
import subprocess
import sys

out = subprocess.run([sys.argv[1], "plugins", "--json"], check=True, capture_output=True,
                     text=True).stdout
d = json.loads(out)
found = {(p["kind"], p["name"]): p for p in d["plugins"]}
expected = {("normal", "lumped-quadratic"), ("torsion", "paper"), ("torsion", "paper-consistent"),
            ("controller", "paper"), ("integrator", "euler"), ("integrator", "rk4"),
            ("integrator", "dopri5")}
assert expected <= set(found), sorted(set(found))
assert d["failures"] == [], d["failures"]
kf = {p["name"]: p for p in found[("normal", "lumped-quadratic")]["params"]}["k_f"]
assert kf["type"] == "real" and kf["unit"] == "N/m^2" and float(kf["default"]) == 2e5, kf
assert kf["range"] == "[0, 1e+12]", kf
for p in found.values():
    for q in p["params"]:
        assert {"name", "type", "unit", "default", "range", "doc"} <= set(q), q
only = json.loads(subprocess.run([sys.argv[1], "plugins", "--json", "--kind", "integrator"],
                                 check=True, capture_output=True, text=True).stdout)
assert {p["kind"] for p in only["plugins"]} == {"integrator"}
print("plugins --json: ok")
