"""A full disk is a message and an exit code, never a signal, and nothing
partial at the target; freeing space and --resume finishes the study, equal
to an uninterrupted one. The test mounts a small tmpfs of its own and
unmounts it (skipped, exit 77, where it cannot mount).

usage: test_full_disk.py TORSIM SOURCE_DIR WORK_DIR"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

torsim, src, work = sys.argv[1:4]
work = os.path.join(work, "full_disk")
mnt = os.path.join(work, "mnt")
if os.path.ismount(mnt):
    subprocess.run(["umount", mnt])
shutil.rmtree(work, ignore_errors=True)
os.makedirs(mnt)
if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", mnt],
                  capture_output=True).returncode != 0:
    print("SKIP: cannot mount a tmpfs here (needs root and mount rights)")
    sys.exit(77)
try:
    smoke = os.path.join(src, "studies/smoke.yaml")
    big = ["--set", "output.variables=all", "--set", "output.precision=double",
           "--set", "output.compression=0"]
    with open(os.path.join(mnt, "filler"), "wb") as f:
        f.write(b"\0" * 1_200_000)
    out = os.path.join(mnt, "s.h5")
    r = subprocess.run([torsim, "study", smoke, "-o", out, "-q", *big], capture_output=True,
                       text=True)
    assert r.returncode == 1, (r.returncode, r.stderr)  # not a signal
    assert "is full" in r.stderr, r.stderr
    assert not os.path.exists(out) and not os.path.exists(out + ".tmp"), os.listdir(mnt)
    r = subprocess.run([torsim, "run", os.path.join(src, "configs/paper.yaml"), "-q",
                        "-o", os.path.join(mnt, "r.h5")], capture_output=True, text=True)
    assert r.returncode == 1 and "is full" in r.stderr, (r.returncode, r.stderr)
    # one line, torsim's own: not HDF5's destructors ("H5File::~H5File - H5Fclose failed")
    assert r.stderr.strip().count("\n") == 0 and r.stderr.startswith("torsim run: error:"), r.stderr
    assert not os.path.exists(os.path.join(mnt, "r.h5"))
    assert not os.path.exists(os.path.join(mnt, "r.h5.tmp"))
    # A merge onto the full disk: its message, and no OUT.tmp left (an empty one was).
    subprocess.run([torsim, "study", smoke, "-o", os.path.join(work, "whole.h5"), "-q"], check=True,
                   stdout=subprocess.DEVNULL)
    fd = os.open(os.path.join(mnt, "filler2"), os.O_WRONLY | os.O_CREAT)  # the rest of the disk
    try:
        while os.write(fd, b"\0" * 4096) > 0:
            pass
    except OSError:
        pass
    os.close(fd)
    r = subprocess.run([torsim, "merge", os.path.join(work, "whole.h5"), "-o", os.path.join(mnt, "m.h5")],
                       capture_output=True, text=True)
    assert r.returncode == 1, (r.returncode, r.stderr)
    assert not os.path.exists(os.path.join(mnt, "m.h5")), os.listdir(mnt)
    assert not os.path.exists(os.path.join(mnt, "m.h5.tmp")), os.listdir(mnt)
    os.remove(os.path.join(mnt, "filler2"))
    os.remove(os.path.join(mnt, "filler"))
    subprocess.run([torsim, "study", smoke, "-o", out, "-q", "--resume", *big], check=True,
                   stdout=subprocess.DEVNULL)
    ref = os.path.join(work, "ref.h5")
    subprocess.run([torsim, "study", smoke, "-o", ref, "-q", *big], check=True,
                   stdout=subprocess.DEVNULL)
    with h5py.File(out) as a, h5py.File(ref) as b:
        assert sorted(a) == sorted(b)
        for n in a:
            if n in ("wall_time", "run_seconds"):
                continue
            x, y = a[n][()], b[n][()]
            if x.dtype.kind == "f":
                assert x.tobytes() == y.tobytes(), n
            else:
                assert np.array_equal(x, y), n
    print("full disk: message and exit 1, nothing partial; resumed to an identical study")
finally:
    subprocess.run(["umount", mnt])
