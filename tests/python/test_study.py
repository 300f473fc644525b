#!/usr/bin/env python3
"""Study runner tests against the torsim binary, checked with h5py/xarray.

usage: test_study.py MODE TORSIM SOURCE_DIR WORK_DIR
MODE: jobs | resume | interrupt | terminate | shards | merge_checks | set | output | cache | failing | opens | identity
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
        for bad in ("1/2x", "1/", "0/2", "3/2", "1/2/3"):  # refused whole, not read as far as it parses
            r = subprocess.run([torsim, "study", smoke, "-o", f"{work}/bad.h5", "--shard", bad],
                               capture_output=True, text=True)
            assert r.returncode == 2 and f"--shard expects K/N" in r.stderr, (bad, r.returncode, r.stderr)
            assert not os.path.exists(f"{work}/bad.h5"), bad
        # status: a split asked for that is not there names the one that is; a
        # shard count beyond the runs is refused at once (it used to loop).
        os.makedirs(f"{work}/st")
        study(torsim, smoke, f"{work}/st/smoke-shard1of2.h5", "--shard", "1/2")
        r = subprocess.run([torsim, "status", smoke, "--dir", f"{work}/st", "--shards", "3"],
                           capture_output=True, text=True)
        assert r.returncode == 3 and "holds files of a 2-shard split" in r.stdout, r.stdout
        t0 = time.monotonic()
        r = subprocess.run([torsim, "status", smoke, "--dir", f"{work}/st", "--shards", "100000000000"],
                           capture_output=True, text=True, timeout=30)
        assert r.returncode != 0 and "has 8 runs, so at most 8 shards" in r.stderr, r.stderr
        assert time.monotonic() - t0 < 10
    elif mode == "resume":
        spec = f"{work}/long.yaml"
        write(spec, f"base: {src}/configs/paper-ramps.yaml\nset: {{t_end: 1.5, output.dt: 0.01, "
                    f"integrator: {{plugin: dopri5, params: {{rtol: 1.0e-8, atol: 1.0e-10}}}}}}\n"
                    "axes:\n  - {key: contact.torsion.params.k_omega, logspace: [1, 3, 12]}\n")
        study(torsim, spec, f"{work}/ref.h5", "--jobs", "2")
        # --resume of a finished study says so and runs nothing
        before = os.stat(f"{work}/ref.h5").st_mtime_ns
        r = subprocess.run([torsim, "study", spec, "-o", f"{work}/ref.h5", "--resume"],
                           capture_output=True, text=True)
        assert r.returncode == 0 and "nothing to resume" in r.stdout, r
        assert os.stat(f"{work}/ref.h5").st_mtime_ns == before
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
    elif mode in ("interrupt", "terminate"):
        # Ctrl-C, or SIGTERM (Slurm's cancel and time limit): the runs in progress finish, what
        # is done is kept, exit 130 (143), nothing half-written; --resume finishes.
        sig, code = (signal.SIGINT, 130) if mode == "interrupt" else (signal.SIGTERM, 143)
        spec = f"{work}/long.yaml"
        write(spec, f"base: {src}/configs/paper-ramps.yaml\nset: {{t_end: 5.0, output.dt: 0.01, "
                    f"integrator: {{plugin: dopri5, params: {{rtol: 1.0e-8, atol: 1.0e-10}}}}}}\n"
                    "axes:\n  - {key: contact.torsion.params.k_omega, logspace: [1, 3, 16]}\n")
        out = f"{work}/int.h5"
        p = subprocess.Popen([torsim, "study", spec, "-o", out, "--jobs", "1"],
                             stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        time.sleep(0.6)
        p.send_signal(sig)
        stdout, _ = p.communicate(timeout=60)
        assert p.returncode == code, (p.returncode, stdout)
        assert "interrupted" in stdout and "--resume" in stdout, stdout
        assert not os.path.exists(out + ".tmp") and not os.path.exists(out), os.listdir(work)
        parts = sorted(os.listdir(out + ".parts"))
        done = len(parts)
        assert 0 < done < 16, done
        runs = [q for q in parts if q.endswith(".part")]  # (study.key is there too)
        assert runs, parts
        # A part of an earlier torsim's format (1: values, not chunks) is named as such.
        old = os.path.join(out + ".parts", runs[0])
        with open(old, "rb") as f:
            saved = f.read()
        assert saved[:8] == b"TSIMPRT2", saved[:8]
        with open(old, "wb") as f:
            f.write(b"TSIMPRT1" + saved[8:])
        r = subprocess.run([torsim, "study", spec, "-o", out, "-q", "--resume"],
                           capture_output=True, text=True)
        assert r.returncode != 0 and "earlier torsim (part format 1)" in r.stderr \
            and runs[0] in r.stderr, r.stderr
        with open(old, "wb") as f:
            f.write(saved)
        # A damaged part stops the resume with a message naming it; the other parts survive.
        victim = os.path.join(out + ".parts", runs[0])
        with open(victim, "r+b") as f:
            f.truncate(os.path.getsize(victim) // 2)
        r = subprocess.run([torsim, "study", spec, "-o", out, "-q", "--resume"],
                           capture_output=True, text=True)
        assert r.returncode != 0 and "damaged" in r.stderr and runs[0] in r.stderr, r.stderr
        assert sorted(os.listdir(out + ".parts")) == parts
        os.remove(victim)
        study(torsim, spec, out, "--resume")
        study(torsim, spec, f"{work}/ref.h5")
        assert_same(f"{work}/ref.h5", out)
        print(f"interrupted with {done} of 16 runs done, resumed to an identical file")
    elif mode == "merge_checks":
        # A merge is complete or says what is missing; it never mixes studies or builds.
        for k in (1, 2, 3):
            study(torsim, smoke, f"{work}/s{k}.h5", "--shard", f"{k}/3")
        study(torsim, smoke, f"{work}/all.h5")
        r = subprocess.run([torsim, "merge", f"{work}/s1.h5", f"{work}/s3.h5", "-o",
                            f"{work}/m.h5"], capture_output=True, text=True)
        assert r.returncode != 0, r
        assert "missing: 1, 4, 7" in r.stderr and "shard 2/3: 3 runs" in r.stderr, r.stderr
        assert not os.path.exists(f"{work}/m.h5") and not os.path.exists(f"{work}/m.h5.tmp")
        # An input that is no study file, or is damaged, is named (not only the output).
        write(f"{work}/junk.h5", "junk\n")
        with open(f"{work}/s2.h5", "rb") as f, open(f"{work}/cut.h5", "wb") as g:
            g.write(f.read(20000))
        for bad, words in (("junk.h5", "is not an HDF5 file"), ("cut.h5", "damaged or truncated")):
            r = subprocess.run([torsim, "merge", f"{work}/s1.h5", f"{work}/{bad}", f"{work}/s3.h5",
                                "-o", f"{work}/m.h5"], capture_output=True, text=True)
            assert r.returncode != 0 and f"{work}/{bad}" in r.stderr and words in r.stderr, r.stderr
            assert not os.path.exists(f"{work}/m.h5") and not os.path.exists(f"{work}/m.h5.tmp")
        subprocess.run([torsim, "merge", f"{work}/s1.h5", f"{work}/s3.h5", "-o", f"{work}/p.h5",
                        "--partial"], check=True, stdout=subprocess.DEVNULL)
        with h5py.File(f"{work}/p.h5") as f:
            assert list(f["run"][:]) == list(range(8)), f["run"][:]
            st = f["status"]
            meanings = st.attrs["flag_meanings"]
            meanings = meanings.decode() if isinstance(meanings, bytes) else meanings
            assert meanings.split()[4] == "missing", meanings
            assert [int(c) for c in st[:][[1, 4, 7]]] == [4, 4, 4], st[:]
            assert all(int(c) != 4 for i, c in enumerate(st[:]) if i not in (1, 4, 7))
            assert np.isnan(f["strain_max_1"][1]) and f.attrs["total_runs"] == 8
        # the partial merge and the missing shard complete the study, bit for bit
        subprocess.run([torsim, "merge", f"{work}/p.h5", f"{work}/s2.h5", "-o", f"{work}/m.h5"],
                       check=True, stdout=subprocess.DEVNULL)
        assert_same(f"{work}/all.h5", f"{work}/m.h5")
        with h5py.File(f"{work}/m.h5") as f:
            assert f.attrs["total_runs"] == 8 and f.attrs["study_runs"] == 8
        r = subprocess.run([torsim, "merge", f"{work}/s1.h5", f"{work}/all.h5", "-o",
                            f"{work}/d.h5"], capture_output=True, text=True)
        assert r.returncode != 0 and "is in both" in r.stderr, r.stderr
        other = f"{work}/other.yaml"
        write(other, open(smoke).read().replace("../configs/", f"{src}/configs/")
              .replace("t_end: 1.0", "t_end: 0.5"))
        study(torsim, other, f"{work}/o2.h5", "--shard", "2/3")
        r = subprocess.run([torsim, "merge", f"{work}/s1.h5", f"{work}/o2.h5", f"{work}/s3.h5",
                            "-o", f"{work}/x.h5"], capture_output=True, text=True)
        assert r.returncode != 0 and "another study" in r.stderr, r.stderr
        # a damaged status code is refused with its file and run, never read out of bounds
        shutil.copy(f"{work}/s2.h5", f"{work}/bad2.h5")
        with h5py.File(f"{work}/bad2.h5", "r+") as f:
            st = f["status"][:]
            st[0] = 9
            f["status"][:] = st
        r = subprocess.run([torsim, "merge", f"{work}/s1.h5", f"{work}/bad2.h5", f"{work}/s3.h5",
                            "-o", f"{work}/b.h5"], capture_output=True, text=True)
        assert r.returncode == 1 and "bad2.h5: run 1 has status code 9" in r.stderr, r
        print("merge: incomplete refused with the missing runs and shard, partial marked, "
              "duplicates and other studies refused")
    elif mode == "set":
        # --set applies to every run, is recorded, and may not touch a swept key.
        study(torsim, smoke, f"{work}/short.h5", "--set", "t_end=0.25")
        with h5py.File(f"{work}/short.h5") as f:
            assert abs(f["time"][-1] - 0.25) < 1e-12, f["time"][-1]
            yaml_text = f.attrs["study_yaml"]
            yaml_text = yaml_text.decode() if isinstance(yaml_text, bytes) else yaml_text
            assert "t_end=0.25" in yaml_text, yaml_text
            cfgs = [c.decode() if isinstance(c, bytes) else c for c in f["config_yaml"][:]]
            assert all("t_end: 0.25" in c for c in cfgs), cfgs[0]
        r = subprocess.run([torsim, "study", smoke, "-o", f"{work}/bad.h5", "-q", "--set",
                            "contact.torsion.params.k_omega=5"], capture_output=True, text=True)
        assert r.returncode != 0 and "sweeps contact.torsion.params.k_omega" in r.stderr, r.stderr
        print("study --set: applied to every run and recorded; a swept key refused")
    elif mode == "output":
        # What a study records: a subset, full precision, or the summaries only.
        study(torsim, smoke, f"{work}/sub.h5", "--set", "output.variables=[q, strain_potential]",
              "--set", "output.precision=double", "--set", "output.compression=0")
        with h5py.File(f"{work}/sub.h5") as f:
            series = sorted(k for k in f if f[k].ndim >= 2)  # per-run numbers are 1-D
            assert series == ["q", "strain_potential"], series
            assert f["q"].dtype == np.float64 and f["q"].compression is None
        study(torsim, smoke, f"{work}/sum.h5", "--set", "output.series=false")
        study(torsim, smoke, f"{work}/full.h5")
        with h5py.File(f"{work}/sum.h5") as f, h5py.File(f"{work}/full.h5") as g:
            assert "q" not in f and "strain_max_1" in f
            assert all(f[k].ndim == 1 for k in f), [k for k in f if f[k].ndim > 1]
            assert np.array_equal(f["strain_max_1"][:], g["strain_max_1"][:])  # same runs
        assert os.path.getsize(f"{work}/sum.h5") < os.path.getsize(f"{work}/full.h5")
        r = subprocess.run([torsim, "study", smoke, "-o", f"{work}/bad.h5", "-q", "--set",
                            "output.variables=[q, nonsense]"], capture_output=True, text=True)
        assert r.returncode == 1 and "'nonsense' is not a variable" in r.stderr, r.stderr
        print("study output: subset, double precision, summaries only")
    elif mode == "cache":
        # --cache: a run computed before is reused, bit for bit; a damaged entry is recomputed;
        # two studies can share a cache at once; an unusable folder is an error up front.
        cache = f"{work}/cache"
        # A cache that cannot be opened is an error that leaves nothing behind: the next
        # attempt (without it) runs (an empty FILE.parts used to block it).
        write(f"{work}/notadir", "")
        r = subprocess.run([torsim, "study", smoke, "-o", f"{work}/c0.h5", "-q", "--cache",
                            f"{work}/notadir/x"], capture_output=True, text=True)
        assert r.returncode != 0 and "cannot create the cache folder" in r.stderr, r.stderr
        assert not os.path.exists(f"{work}/c0.h5.parts"), os.listdir(work)
        study(torsim, smoke, f"{work}/c0.h5")

        def cached(out, *extra):
            r = subprocess.run([torsim, "study", smoke, "-o", out, "-q", "--cache", cache, *extra],
                               capture_output=True, text=True, check=True)
            line = next(l for l in r.stdout.splitlines() if "run cache" in l)
            return int(line.split()[2]), line

        n, _ = cached(f"{work}/a.h5")
        assert n == 0, n
        n, line = cached(f"{work}/b.h5")
        assert n == 8, line
        assert_same(f"{work}/a.h5", f"{work}/b.h5")
        entries = sorted(os.path.join(d, e) for d, _, es in os.walk(cache) for e in es)
        assert len(entries) == 8, entries
        with open(entries[0], "r+b") as f:  # flip a byte in the middle of an entry
            f.seek(os.path.getsize(entries[0]) // 2)
            b = f.read(1)
            f.seek(-1, 1)
            f.write(bytes([b[0] ^ 0xFF]))
        n, line = cached(f"{work}/c.h5")
        assert n == 7 and "1 damaged entries recomputed" in line, line
        assert_same(f"{work}/a.h5", f"{work}/c.h5")
        # extending the study by one axis value computes only the new runs
        ext = f"{work}/ext.yaml"
        write(ext, open(smoke).read().replace("../configs/", f"{src}/configs/")
              .replace("[[0.474, 0.474], [0.40, 0.55]]", "[[0.474, 0.474], [0.40, 0.55], [0.45, 0.5]]"))
        r = subprocess.run([torsim, "study", ext, "-o", f"{work}/ext.h5", "-q", "--cache", cache],
                           capture_output=True, text=True, check=True)
        assert "run cache            8 of the 12" in r.stdout, r.stdout
        study(torsim, ext, f"{work}/ext-fresh.h5")
        assert_same(f"{work}/ext-fresh.h5", f"{work}/ext.h5")  # reused runs are the same runs
        # two array tasks sharing one cache
        shutil.rmtree(cache)
        procs = [subprocess.Popen([torsim, "study", smoke, "-o", f"{work}/p{i}.h5", "-q", "--cache",
                                   cache], stdout=subprocess.DEVNULL) for i in (1, 2)]
        assert [p.wait() for p in procs] == [0, 0]
        n, line = cached(f"{work}/d.h5")
        assert n == 8, line
        assert_same(f"{work}/a.h5", f"{work}/d.h5")
        write(f"{work}/not-a-folder", "x")
        r = subprocess.run([torsim, "study", smoke, "-o", f"{work}/e.h5", "-q", "--cache",
                            f"{work}/not-a-folder/cache"], capture_output=True, text=True)
        assert r.returncode == 1 and "--cache" in r.stderr and not os.path.exists(f"{work}/e.h5"), r
        print("run cache: reused bit for bit, damaged entry recomputed, extension computes only "
              "the new runs, shared by two studies, bad folder refused")
    elif mode == "failing":
        spec = f"{work}/failing.yaml"
        write(spec, f"base: {src}/configs/paper-ramps.yaml\nset: {{t_end: 1.5, output.dt: 0.01, "
                    f"integrator: {{plugin: dopri5, params: {{rtol: 1.0e-8, atol: 1.0e-10}}}}}}\n"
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
            # The default study output: the standard variables as float32, shuffled and deflated
            # rows; each row is float32 of what `torsim run` writes for that run's config.
            assert f["q"].dtype == np.float32 and f["q"].compression == "gzip" and f["q"].shuffle
            assert f["q"].chunks == (1, 101, 2, 3), f["q"].chunks
            assert "qdot" not in f and f.attrs["Conventions"] in ("CF-1.8", b"CF-1.8")
            cfg = f["config_yaml"][3]
            cfg = cfg.decode() if isinstance(cfg, bytes) else cfg
            write(f"{work}/run3.yaml", cfg)
            subprocess.run([torsim, "run", f"{work}/run3.yaml", "-o", f"{work}/run3.h5", "-q"],
                           check=True, stdout=subprocess.DEVNULL)
            with h5py.File(f"{work}/run3.h5") as g:
                for name in ("q", "strain_potential", "contact_locus", "friction_utilization"):
                    assert np.array_equal(f[name][3], g[name][()].astype(np.float32)), name
        # ncdump (netCDF-C) reads the study file
        if shutil.which("ncdump"):
            r = subprocess.run(["ncdump", "-h", out], capture_output=True, text=True)
            assert r.returncode == 0 and "float q(run, time, finger, joint)" in r.stdout, r.stdout[-500:]
            # and decodes its deflated rows (torsim's own level-1 encoder) to h5py's values
            r = subprocess.run(["ncdump", "-v", "strain_potential", out], capture_output=True, text=True)
            assert r.returncode == 0, r.stderr[-500:]
            body = r.stdout.split("strain_potential =", 1)[1].split(";", 1)[0]
            values = np.array([float(x) for x in body.replace("\n", " ").replace(",", " ").split()])
            with h5py.File(out) as f:
                expected = f["strain_potential"][()].astype(np.float64).ravel()
            assert values.shape == expected.shape, (values.shape, expected.shape)
            assert np.allclose(values, expected, rtol=1e-6, atol=0), np.abs(values - expected).max()
        # The smoke study's analysis script runs on it and draws its plot.
        subprocess.run([sys.executable, os.path.join(src, "studies", "analyze_smoke.py"), out, "-o", work],
                       check=True, stdout=subprocess.DEVNULL)
        assert os.path.getsize(os.path.join(work, "smoke.png")) > 10000
    elif mode == "identity":
        # --resume continues only the study that wrote -o (issue 35): another
        # study's file, a run file, a text file, another --set or another base,
        # and a part set of another study are refused with both named, and
        # nothing is changed.
        def refused(spec, out, needle, *extra):
            before = open(out, "rb").read() if os.path.isfile(out) else None
            r = subprocess.run([torsim, "study", spec, "-o", out, "--resume", "-q", *extra],
                               capture_output=True, text=True)
            assert r.returncode != 0 and needle in r.stderr, (spec, out, r.returncode, r.stderr)
            if before is not None:
                assert open(out, "rb").read() == before, out + " was changed"
            return r.stderr

        models = os.path.join(src, "studies", "models.yaml")
        study(torsim, smoke, f"{work}/x.h5")
        e = refused(models, f"{work}/x.h5", "belongs to another study")
        assert "smoke.yaml" in e and "models.yaml" in e, e
        refused(smoke, f"{work}/x.h5", "belongs to another study", "--set", "output.dt=0.02")
        subprocess.run([torsim, "run", os.path.join(src, "configs", "paper.yaml"), "-o", f"{work}/r.h5",
                        "-q", "--set", "t_end=0.05"], check=True, stdout=subprocess.DEVNULL)
        refused(smoke, f"{work}/r.h5", "is not a study file")
        write(f"{work}/t.h5", "not a study\n")
        refused(smoke, f"{work}/t.h5", "not an HDF5 file")
        # the same study file over another base
        shutil.copytree(os.path.join(src, "configs"), f"{work}/configs")
        write(f"{work}/s.yaml", open(smoke).read().replace("../configs/", "configs/"))
        study(torsim, f"{work}/s.yaml", f"{work}/s.h5")
        subprocess.run([torsim, "study", f"{work}/s.yaml", "-o", f"{work}/s.h5", "--resume", "-q"],
                       check=True, stdout=subprocess.DEVNULL)  # its own: nothing to resume
        root = f"{work}/configs/paper.yaml"  # the end of the base chain (paper-ramps -> paper)
        write(root, open(root).read().replace("grasp_force: 0.5", "grasp_force: 0.6"))
        refused(f"{work}/s.yaml", f"{work}/s.h5", "belongs to another study")
        # a part set of another study
        os.makedirs(f"{work}/p.h5.parts")
        write(f"{work}/p.h5.parts/study.key", "0123456789abcdef\n")
        refused(smoke, f"{work}/p.h5", "belongs to another study (study_key 0123456789abcdef")
        assert sorted(os.listdir(f"{work}/p.h5.parts")) == ["study.key"]
        # torsim status checks the same identity: another study's file or
        # parts under the study's name are not counted as its runs.
        def status(spec, folder, *extra):
            return subprocess.run([torsim, "status", spec, "--dir", folder, *extra],
                                  capture_output=True, text=True)
        os.makedirs(f"{work}/st_id")
        shutil.copy(f"{work}/x.h5", f"{work}/st_id/models.h5")  # smoke's file named as models'
        r = status(models, f"{work}/st_id")
        assert r.returncode == 3 and "ANOTHER STUDY'S" in r.stdout and "belongs to another study" \
            in r.stdout and "0 of" in r.stdout, r.stdout
        shutil.copy(f"{work}/x.h5", f"{work}/st_id/smoke.h5")
        r = status(smoke, f"{work}/st_id")
        assert r.returncode == 0 and "done (smoke.h5)" in r.stdout, r.stdout
        r = status(smoke, f"{work}/st_id", "--set", "output.dt=0.02")  # x.h5 was run without it
        assert r.returncode == 3 and "ANOTHER STUDY'S" in r.stdout, r.stdout
        os.remove(f"{work}/st_id/smoke.h5")
        shutil.copytree(f"{work}/p.h5.parts", f"{work}/st_id/smoke.h5.parts")
        r = status(smoke, f"{work}/st_id")
        assert r.returncode == 3 and "smoke.h5.parts belongs to another study (study_key " \
            "0123456789abcdef" in r.stdout, r.stdout
    else:
        raise SystemExit("unknown mode " + mode)
    print(mode + ": ok")


if __name__ == "__main__":
    main()
