"""The rolling contact is the paper's, bit for bit: every variable the paper
run wrote before tangential models existed is unchanged (SHA-256 of its
float64 data against tests/data/paper_rolling_sha256.json) since the last
change meant to change it, which the file's "source" names (since issue 33:
the kinematics' sin and cos from glibc again). With a
FINGERPRINTS file, the same for the run it names: its "config" (default
configs/paper.yaml; paper_rolling_sha256.json: configs/paper-reference.yaml,
the dopri5 run that was paper.yaml's before issue 36) with the file's "args" (tests/data/paper_radau5_sha256.json: the stiff fast
path, radau5 at rtol 1e-3, every variable of its file).

A fingerprint file may name the compiler whose arithmetic it holds
("compiler_id", CMake's CMAKE_CXX_COMPILER_ID): radau5's LU and complex
arithmetic round differently under clang (the sanitizer builds), where the
dopri5 run happens not to.

usage: test_rolling_unchanged.py TORSIM SOURCE_DIR WORK_DIR BUILD_TYPE [FINGERPRINTS [COMPILER_ID]]"""
import hashlib
import json
import pathlib
import subprocess
import sys

import h5py
import numpy as np

torsim, src, work, build_type = sys.argv[1:5]
if build_type != "Release":
    # The fingerprints are of the Release build's arithmetic; other flags
    # (Debug, sanitizers) round differently.
    print(f"SKIP: fingerprints are for the Release build, this is '{build_type}'")
    sys.exit(77)
fingerprints = sys.argv[5] if len(sys.argv) > 5 else "paper_rolling_sha256.json"
ref = json.loads((pathlib.Path(src) / "tests/data" / fingerprints).read_text())
compiler = sys.argv[6] if len(sys.argv) > 6 else None
if "compiler_id" in ref and compiler != ref["compiler_id"]:
    print(f"SKIP: {fingerprints} is {ref['compiler_id']}'s arithmetic, this build is {compiler}'s")
    sys.exit(77)
out = pathlib.Path(work) / ("unchanged_" + pathlib.Path(fingerprints).stem + ".h5")
config = ref.get("config", "configs/paper.yaml")
subprocess.run([torsim, "run", str(pathlib.Path(src) / config), "-o", str(out), "-q"] +
               ref.get("args", []), check=True)
bad = []
with h5py.File(out, "r") as f:
    assert f["rolling_force"].attrs["units"] in (b"N", "N")
    for name, digest in ref["sha256_of_float64_le"].items():
        data = np.ascontiguousarray(f[name][()]).astype("<f8").tobytes()
        if hashlib.sha256(data).hexdigest() != digest:
            bad.append(name)
    # the friction demand is new and consistent with the rolling force
    lam = f["rolling_force"][()]
    assert np.array_equal(f["tangential_force"][()], lam)
if bad:
    print("changed since", ref["source"], ":", ", ".join(bad))
    sys.exit(1)
print(f"{len(ref['sha256_of_float64_le'])} variables bit-identical to {ref['source']}")
