"""torsim.run releases the GIL while it computes, and Ctrl-C stops it."""
import signal
import subprocess
import sys
import textwrap
import threading
import time

import torsim
from conftest import PAPER

# A run long enough to measure (dopri5 at rtol 1e-8, paper-reference.yaml's
# integrator: the configs' radau5 takes ~40 ms, less than a Dataset's making): ~0.2 s.
LONG = {"t_end": 10, "integrator": {"plugin": "dopri5", "params": {"rtol": 1.0e-8, "atol": 1.0e-10}}}


def test_python_keeps_running_while_a_run_computes():
    """The calling thread's Python code runs during a run in another thread: with
    the GIL held for the run, the counter would not move until it ended."""
    done = threading.Event()
    t = threading.Thread(target=lambda: (torsim.run(PAPER, set=LONG), done.set()))
    t0 = time.perf_counter()
    t.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    seconds = time.perf_counter() - t0
    assert ticks >= 0.25 * seconds / 0.001, (ticks, seconds)  # held: a handful


def test_two_runs_in_two_threads_overlap():
    """Each run's own compute time (its wall_time attribute) against the time the
    pair took: run one after the other (the GIL held) the pair takes at least
    the sum; overlapping, less. This holds however busy the machine is."""
    torsim.run(PAPER, set={"t_end": 0.1})  # registry and first-touch costs out of the way
    walls = []

    def job():
        walls.append(float(torsim.run(PAPER, set=LONG).attrs["wall_time"]))

    threads = [threading.Thread(target=job) for _ in range(2)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    both = time.perf_counter() - t0
    assert both < 0.8 * sum(walls), (both, walls)
    print(f"two runs of {walls[0]:.3f} s and {walls[1]:.3f} s in two threads took {both:.3f} s")


def test_ctrl_c_stops_a_run_with_KeyboardInterrupt(tmp_path):
    script = textwrap.dedent(f"""
        import sys, time, torsim
        print("started", flush=True)
        t0 = time.perf_counter()
        try:
            torsim.run({PAPER!r}, set={{"t_end": 1000}})
        except KeyboardInterrupt:
            print("KeyboardInterrupt after", time.perf_counter() - t0, flush=True)
            sys.exit(42)
        print("finished?!")
        """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.5)
    sent = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=30)
    stopped = time.perf_counter() - sent
    assert p.returncode == 42, out
    assert "KeyboardInterrupt after" in out
    assert stopped < 2.0, f"the run took {stopped:.2f} s to stop"
