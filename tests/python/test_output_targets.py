"""-o never replaces what it must not: a device node (made by the test in its
own folder, never the machine's /dev), a folder, or a symlink (written
through: the link stays, its target gets the file); and a bad --jobs.

usage: test_output_targets.py TORSIM SOURCE_DIR WORK_DIR"""
import os
import shutil
import stat
import subprocess
import sys

torsim, src, work = sys.argv[1:4]
work = os.path.join(work, "output_targets")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
paper = os.path.join(src, "configs/paper.yaml")
smoke = os.path.join(src, "studies/smoke.yaml")


def run(*args):
    return subprocess.run([torsim, *args], capture_output=True, text=True)


# a character device like /dev/null, in this test's folder
dev = os.path.join(work, "null")
can_mknod = True
try:
    os.mknod(dev, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
except PermissionError:
    can_mknod = False
if can_mknod:
    for cmd in (["run", paper, "--set", "t_end=0.1"], ["study", smoke, "--set", "t_end=0.1"]):
        r = run(*cmd, "-o", dev, "-q")
        assert r.returncode == 1 and "not a regular file" in r.stderr, (cmd, r.returncode, r.stderr)
        assert stat.S_ISCHR(os.stat(dev).st_mode), "the device node was replaced"
        assert not os.path.exists(dev + ".tmp") and not os.path.exists(dev + ".parts")
folder = os.path.join(work, "folder")
os.makedirs(folder)
r = run("run", paper, "--set", "t_end=0.1", "-o", folder, "-q")
assert r.returncode == 1 and "is a folder" in r.stderr, r.stderr
assert os.path.isdir(folder) and not os.path.exists(folder + ".tmp")
target = os.path.join(work, "target.h5")
link = os.path.join(work, "link.h5")
os.symlink("target.h5", link)
r = run("run", paper, "--set", "t_end=0.1", "-o", link, "-q")
assert r.returncode == 0, r.stderr
assert os.path.islink(link) and os.path.isfile(target) and os.path.getsize(target) > 1000
assert not os.path.exists(target + ".tmp") and not os.path.exists(link + ".tmp")
r = run("study", smoke, "--jobs", "-1", "-o", os.path.join(work, "j.h5"))
assert r.returncode == 2 and "--jobs must be at least 1" in r.stderr, r.stderr
# a study too large is refused with its count before anything is expanded
big = os.path.join(work, "big.yaml")
with open(big, "w") as f:
    f.write(f"base: {paper}\naxes:\n"
            "  - {key: contact.torsion.params.k_omega, logspace: [1, 3, 1000]}\n"
            "  - {key: contact.friction.mu, logspace: [-1, 1, 1000]}\n"
            "  - {key: t_end, values: [1, 2, 3]}\n")
r = run("study", big, "-o", os.path.join(work, "big.h5"))
assert r.returncode == 1 and "3e+06 runs, more than 1e+06" in r.stderr, r.stderr
print("-o: device" + ("" if can_mknod else " (skipped: no mknod)") +
      ", folder refused; symlink written through; --jobs -1 refused")
