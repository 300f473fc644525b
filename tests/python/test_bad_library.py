#!/usr/bin/env python3
"""One bad library on the search path stops nothing: a plugin whose static
initializer crashes, and a copy of a good plugin with its dynamic section
zeroed (same size), sit on TORSIM_PLUGIN_PATH. `torsim plugins` lists both as
FAILED with the signal and every good plugin; the paper config runs (its file
equals the one written without the bad folder) and a study runs.

The probe's cache never vouches for a library replaced in place.

usage: test_bad_library.py TORSIM SOURCE_DIR WORK_DIR CRASH_AT_LOAD_DIR PLUGIN_DIR"""
import os
import shutil
import struct
import subprocess
import sys

import h5py

torsim, src, work, crash_dir, plugin_dir = sys.argv[1:6]
work = os.path.join(work, "bad_library")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
bad = os.path.join(work, "bad")
os.makedirs(bad)
for f in os.listdir(crash_dir):
    shutil.copy(os.path.join(crash_dir, f), bad)

# A same-size copy of a real plugin with its .dynamic section zeroed.
good = os.path.join(plugin_dir, "torsim-plugin-torsion-viscous.so")
assert os.path.exists(good), os.listdir(plugin_dir)
data = bytearray(open(good, "rb").read())
shoff, = struct.unpack_from("<Q", data, 0x28)
shentsize, shnum, shstrndx = struct.unpack_from("<HHH", data, 0x3A)
def section(i):
    return struct.unpack_from("<IIQQQQIIQQ", data, shoff + i * shentsize)
strtab = section(shstrndx)
zeroed = False
for i in range(shnum):
    s = section(i)
    name_off = strtab[4] + s[0]
    name = bytes(data[name_off:data.index(0, name_off)]).decode()
    if name == ".dynamic":
        off, size = s[4], s[5]
        data[off:off + size] = bytes(size)
        zeroed = True
assert zeroed
damaged = os.path.join(bad, "torsim-plugin-torsion-zeroed.so")
open(damaged, "wb").write(data)
assert os.path.getsize(damaged) == os.path.getsize(good)

env = {**os.environ, "TORSIM_PLUGIN_PATH": bad}
r = subprocess.run([torsim, "plugins"], capture_output=True, text=True, env=env, timeout=60)
assert r.returncode == 0, (r.returncode, r.stderr)
out = r.stdout
crash = os.path.join(bad, "torsim-plugin-torsion-crash-at-load.so")
assert f"FAILED {crash}" in out and "crashed while loading (SIGSEGV" in out, out
assert f"FAILED {damaged}" in out, out
for name in ("paper", "viscous", "rk4", "dopri5", "radau5", "rolling"):
    assert name in out, (name, out)
print("torsim plugins: both bad libraries FAILED, with their reasons; the good ones listed")
print("\n".join(l for l in out.splitlines() if "FAILED" in l or "crashed" in l or "cannot" in l))

paper = os.path.join(src, "configs", "paper.yaml")
for name, e in (("with", env), ("without", {**os.environ, "TORSIM_PLUGIN_PATH": ""})):
    r = subprocess.run([torsim, "run", paper, "-q", "-o", os.path.join(work, name + ".h5"),
                        "--set", "t_end=1"], capture_output=True, text=True, env=e, timeout=120)
    assert r.returncode == 0, (name, r.returncode, r.stderr)
with h5py.File(os.path.join(work, "with.h5")) as a, h5py.File(os.path.join(work, "without.h5")) as b:
    for n in a.keys():
        if a[n].dtype.kind == "f":
            assert a[n][()].tobytes() == b[n][()].tobytes(), n
print("torsim run of the paper config: ok, the same numbers as without the bad folder")

r = subprocess.run([torsim, "study", os.path.join(src, "studies", "smoke.yaml"), "-q", "-o",
                    os.path.join(work, "smoke.h5")], capture_output=True, text=True, env=env,
                   timeout=300)
assert r.returncode == 0, (r.returncode, r.stderr)
print("torsim study: ok")

# The probe's cache: a library that passed is not probed again while unchanged,
# but one replaced in place (same name) is: a good plugin is listed and cached,
# then the crashing library takes its file name; torsim must still not load it.
cache = os.path.join(work, "cache")
swap = os.path.join(work, "swap")
os.makedirs(swap)
target = os.path.join(swap, "torsim-plugin-torsion-viscous.so")  # a second copy: a conflict, not a failure
shutil.copy(good, target)
env2 = {**os.environ, "TORSIM_PLUGIN_PATH": swap, "XDG_CACHE_HOME": cache}
r = subprocess.run([torsim, "plugins"], capture_output=True, text=True, env=env2, timeout=60)
assert r.returncode == 0 and "FAILED" not in r.stdout, (r.returncode, r.stdout, r.stderr)
probe_cache = [f for f in os.listdir(os.path.join(cache, "torsim")) if f.startswith("probed-v2")]
assert len(probe_cache) == 1, os.listdir(os.path.join(cache, "torsim"))
entries = open(os.path.join(cache, "torsim", probe_cache[0])).read()
assert target in entries, entries
os.remove(target)
shutil.copy(crash, target)
r = subprocess.run([torsim, "plugins"], capture_output=True, text=True, env=env2, timeout=60)
assert r.returncode == 0, ("a replaced library was loaded without a probe", r.returncode, r.stderr)
assert f"FAILED {target}" in r.stdout and "crashed while loading (SIGSEGV" in r.stdout, r.stdout
print("probe cache: an unchanged library is not probed again; one replaced in place is")

# A failure is remembered while the file is unchanged: no probe, the same verdict, said so.
r = subprocess.run([torsim, "plugins"], capture_output=True, text=True, env=env2, timeout=60)
assert f"FAILED {target}" in r.stdout and "remembered" in r.stdout, r.stdout
print("probe cache: a failure is remembered for an unchanged file")

# Rewritten in place with its size and modification time kept: the content decides.
os.remove(target)
shutil.copy(good, target)
st = os.stat(target)
r = subprocess.run([torsim, "plugins"], capture_output=True, text=True, env=env2, timeout=60)
assert r.returncode == 0 and "FAILED" not in r.stdout, r.stdout  # probed, passed, cached
with open(damaged, "rb") as f:
    bad_bytes = f.read()
assert len(bad_bytes) == st.st_size
with open(target, "r+b") as f:  # same inode, same size
    f.write(bad_bytes)
os.utime(target, ns=(st.st_atime_ns, st.st_mtime_ns))
assert os.stat(target).st_mtime_ns == st.st_mtime_ns and os.stat(target).st_size == st.st_size
r = subprocess.run([torsim, "plugins"], capture_output=True, text=True, env=env2, timeout=60)
assert r.returncode == 0, ("a library rewritten in place was loaded without a probe", r.returncode, r.stderr)
assert f"FAILED {target}" in r.stdout, r.stdout
print("probe cache: a library rewritten in place, size and mtime kept, is probed again")

# A FIFO named like a plugin: listed as what it is, at once (the loader would block on it).
fifo_dir = os.path.join(work, "fifo")
os.makedirs(fifo_dir)
os.mkfifo(os.path.join(fifo_dir, "torsim-plugin-torsion-fifo.so"))
import time
t0 = time.monotonic()
r = subprocess.run([torsim, "plugins"], capture_output=True, text=True, timeout=60,
                   env={**os.environ, "TORSIM_PLUGIN_PATH": fifo_dir, "XDG_CACHE_HOME": cache})
assert time.monotonic() - t0 < 5, time.monotonic() - t0
assert "torsim-plugin-torsion-fifo.so" in r.stdout and "not a regular file" in r.stdout, r.stdout
print("a FIFO named like a plugin: listed as not a regular file, at once")
