"""A plugin that crashes (SIGSEGV in its evaluate) is named: `torsim run`
says which plugin was running when the signal came, then dies of the signal
(exit 139), writing nothing: the file it was streaming the samples to
(run.h5.tmp) is removed by the crash handler.

usage: test_crash_message.py TORSIM SOURCE_DIR WORK_DIR CRASHING_PLUGIN_DIR [SANITIZERS]"""
import os
import shutil
import subprocess
import sys

torsim, src, work, plugins = sys.argv[1:5]
if len(sys.argv) > 5 and sys.argv[5]:
    # UBSan reports the null load itself (and stops there): not the path this tests
    print(f"SKIP: a sanitizer build ({sys.argv[5]}) catches the crash before the signal")
    sys.exit(77)
work = os.path.join(work, "crash_message")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
sets = ["--set", "contact.torsion={plugin: segfault-evaluate}", "--set", f"plugin_path=[{plugins}]"]
r = subprocess.run([torsim, "run", os.path.join(src, "configs/paper-ramps.yaml"), "-q",
                    "-o", os.path.join(work, "run.h5"), *sets], capture_output=True, text=True)
assert r.returncode in (139, -11), (r.returncode, r.stderr)
assert "fatal signal SIGSEGV while running torsion plugin 'segfault-evaluate'" in r.stderr, r.stderr
assert not os.path.exists(os.path.join(work, "run.h5"))
assert os.listdir(work) == [], ("left behind", os.listdir(work))
print("a crashing plugin is named by torsim run (a study contains it: test_crash_containment.py)")
# A plugin that overflows the stack: the handler runs on its own stack, names it, leaves nothing.
r = subprocess.run([torsim, "run", os.path.join(src, "configs/paper-ramps.yaml"), "-q",
                    "-o", os.path.join(work, "run.h5"), "--set",
                    "contact.torsion={plugin: faulty, params: {fault: stack_overflow}}",
                    "--set", f"plugin_path=[{plugins}]"], capture_output=True, text=True)
assert r.returncode in (139, -11), (r.returncode, r.stderr)
assert "fatal signal SIGSEGV while running torsion plugin 'faulty'" in r.stderr, r.stderr
assert os.listdir(work) == [], ("left behind", os.listdir(work))
print("a plugin that overflows the stack is named too, nothing left behind")
