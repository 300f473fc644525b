"""`torsim run` stopped by SIGINT or SIGTERM (Slurm's cancel and time limit):
exit 130 / 143, a message, and nothing at -o (no file, no FILE.tmp).

usage: test_run_signals.py TORSIM SOURCE_DIR WORK_DIR"""
import os
import signal
import subprocess
import sys
import time

torsim, src, work = sys.argv[1:4]
work = os.path.join(work, "run_signals")
os.makedirs(work, exist_ok=True)
for sig, code in ((signal.SIGTERM, 143), (signal.SIGINT, 130)):
    out = os.path.join(work, f"run-{code}.h5")
    for p in (out, out + ".tmp"):
        if os.path.exists(p):
            os.remove(p)
    # a long run (100 s simulated), stopped early
    p = subprocess.Popen([torsim, "run", os.path.join(src, "configs/paper-reference.yaml"), "-o", out, "-q",
                          "--set", "t_end=100"], stderr=subprocess.PIPE, text=True)
    time.sleep(0.5)
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == code, (p.returncode, err)
    assert "interrupted" in err and "nothing written" in err, err
    assert not os.path.exists(out) and not os.path.exists(out + ".tmp"), os.listdir(work)
print("torsim run: SIGTERM -> 143, SIGINT -> 130, nothing written")
