#!/usr/bin/env python3
"""Study runner tests against the torsim binary, checked with h5py/xarray.

usage: test_study.py MODE TORSIM SOURCE_DIR WORK_DIR
MODE: jobs | resume | interrupt | shards | failing | opens
"""
import os
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

# Timing, not physics: the only variables allowed to differ between two runs.
NONDETERMINISTIC = {"wall_time", "run_seconds"}


def study(torsim, spec, out, *extra):
    subprocess.run([torsim, "study", spec, "-o", out, "-q", *extra], check=True,
                   stdout=subprocess.DEVNULL)


def assert_same(a, b):
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        names = sorted(k for k in fa.keys())
        assert names == sorted(fb.keys()), (names, sorted(fb.keys()))
        for n in names:
            if n in NONDETERMINISTIC:
                continue
            x, y = fa[n][()], fb[n][()]
            if x.dtype.kind in "fc":
                assert x.shape == y.shape and np.array_equal(x, y, equal_nan=True), n
                assert x.tobytes() == y.tobytes(), n + " differs bitwise"
            else:
                assert np.array_equal(x, y), n


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def main():
    mode, torsim, src, work = sys.argv[1:5]
    work = os.path.join(work, "study_" + mode)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    smoke = os.path.join(src, "studies", "smoke.yaml")

    if mode == "jobs":
        study(torsim, smoke, f"{work}/j1.h5", "--jobs", "1")
        study(torsim, smoke, f"{work}/j2.h5", "--jobs", "2")
        assert_same(f"{work}/j1.h5", f"{work}/j2.h5")
    elif mode == "shards":
        study(torsim, smoke, f"{work}/all.h5")
        study(torsim, smoke, f"{work}/s1.h5", "--shard", "1/2")
        study(torsim, smoke, f"{work}/s2.h5", "--shard", "2/2")
        with h5py.File(f"{work}/s1.h5") as f:
            assert list(f["run"][:]) == [0, 2, 4, 6], f["run"][:]
        subprocess.run([torsim, "merge", f"{work}/s2.h5", f"{work}/s1.h5", "-o", f"{work}/m.h5"],
                       check=True, stdout=subprocess.DEVNULL)
        assert_same(f"{work}/all.h5", f"{work}/m.h5")
    elif mode == "resume":
        spec = f"{work}/long.yaml"
        write(spec, f"base: {src}/configs/paper-ramps.yaml\nset: {{t_end: 1.5, output.dt: 0.01}}\n"
                    "axes:\n  - {key: contact.torsion.params.k_omega, logspace: [1, 3, 12]}\n")
        study(torsim, spec, f"{work}/ref.h5", "--jobs", "2")
        for delay in (0.15, 0.4, 0.8):
            out = f"{work}/killed.h5"
            shutil.rmtree(out + ".parts", ignore_errors=True)
            if os.path.exists(out):
                os.remove(out)
            p = subprocess.Popen([torsim, "study", spec, "-o", out, "-q", "--jobs", "2"],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            time.sleep(delay)
            p.send_signal(signal.SIGKILL)
            p.wait()
            parts = os.path.join(out + ".parts")
            n = len([f for f in os.listdir(parts) if f.endswith(".part")]) if os.path.isdir(parts) else -1
            # Rerunning without --resume refuses to overwrite the parts.
            if os.path.isdir(parts):
                r = subprocess.run([torsim, "study", spec, "-o", out, "-q"], capture_output=True,
                                   text=True)
                assert r.returncode != 0 and "--resume" in r.stderr, r.stderr
            study(torsim, spec, out, "--resume", "--jobs", "2")
            assert_same(f"{work}/ref.h5", out)
            with h5py.File(out) as f:
                runs = list(f["run"][:])
                assert runs == list(range(12)), runs  # none lost, none duplicated
            print(f"killed after {delay} s with {n} parts done: resumed to an identical file")
    elif mode == "interrupt":
        # Ctrl-C: the runs in progress finish, what is done is kept, exit 130; --resume finishes.
        spec = f"{work}/long.yaml"
        write(spec, f"base: {src}/configs/paper-ramps.yaml\nset: {{t_end: 5.0, output.dt: 0.01}}\n"
                    "axes:\n  - {key: contact.torsion.params.k_omega, logspace: [1, 3, 16]}\n")
        out = f"{work}/int.h5"
        p = subprocess.Popen([torsim, "study", spec, "-o", out, "--jobs", "1"],
                             stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        time.sleep(0.6)
        p.send_signal(signal.SIGINT)
        stdout, _ = p.communicate(timeout=60)
        assert p.returncode == 130, (p.returncode, stdout)
        assert "interrupted" in stdout and "--resume" in stdout, stdout
        parts = sorted(os.listdir(out + ".parts"))
        done = len(parts)
        assert 0 < done < 16, done
        # A damaged part stops the resume with a message naming it; the other parts survive.
        victim = os.path.join(out + ".parts", parts[0])
        with open(victim, "r+b") as f:
            f.truncate(os.path.getsize(victim) // 2)
        r = subprocess.run([torsim, "study", spec, "-o", out, "-q", "--resume"],
                           capture_output=True, text=True)
        assert r.returncode != 0 and "damaged" in r.stderr and parts[0] in r.stderr, r.stderr
        assert sorted(os.listdir(out + ".parts")) == parts
        os.remove(victim)
        study(torsim, spec, out, "--resume")
        study(torsim, spec, f"{work}/ref.h5")
        assert_same(f"{work}/ref.h5", out)
        print(f"interrupted with {done} of 16 runs done, resumed to an identical file")
    elif mode == "failing":
        spec = f"{work}/failing.yaml"
        write(spec, f"base: {src}/configs/paper-ramps.yaml\nset: {{t_end: 1.5, output.dt: 0.01}}\n"
                    "axes:\n  - {key: task.grasp_force, values: [0.5, 0.0]}\n"
                    "  - {key: scenario.approach_angle, values: [[0.474, 0.474], [0.1, 0.474]]}\n")
        study(torsim, spec, f"{work}/f.h5")
        with h5py.File(f"{work}/f.h5") as f:
            st = list(f["status"][:])
            meanings = f["status"].attrs["flag_meanings"].split()
            names = [meanings[s] for s in st]
            msgs = [m.decode() if isinstance(m, bytes) else m for m in f["status_message"][:]]
            assert names[0] == "ok", names
            assert names[1] == "failed" and "approach_angle" in msgs[1], (names, msgs)
            assert names[2] == "contact_lost", names   # f_d = 0 lets the cube fall
            assert names[3] == "failed", names
            nt = f["n_time"][:]
            assert nt[0] == 151 and nt[1] == 0 and 0 < nt[2] < 151, nt
            assert np.isnan(f["normal_force"][2, -1, 0])  # NaN after the run stopped
    elif mode == "opens":
        import xarray as xr
        out = f"{work}/smoke.h5"
        study(torsim, smoke, out)
        ds = xr.open_dataset(out, engine="h5netcdf")
        assert ds.attrs["schema"] == "torsim-study/1"
        assert ds.sizes["run"] == 8 and ds.sizes["time"] == 101
        assert "contact.torsion.params.k_omega" in ds.coords
        assert ds["q"].dims == ("run", "time", "finger", "joint")
        df = ds.drop_dims(["time", "finger", "joint", "xyz", "quat", "dir"]).to_dataframe()
        assert len(df) == 8 and "strain_max_1" in df and "status" in df
        sel = ds.where(ds["contact.torsion.params.k_omega"] > 500, drop=True)
        assert sel.sizes["run"] == 2
        with h5py.File(out) as f:
            assert f["normal_force"].shape == (8, 101, 2)
        # The smoke study's analysis script runs on it and draws its plot.
        subprocess.run([sys.executable, os.path.join(src, "studies", "analyze_smoke.py"), out, "-o", work],
                       check=True, stdout=subprocess.DEVNULL)
        assert os.path.getsize(os.path.join(work, "smoke.png")) > 10000
    else:
        raise SystemExit("unknown mode " + mode)
    print(mode + ": ok")


if __name__ == "__main__":
    main()
