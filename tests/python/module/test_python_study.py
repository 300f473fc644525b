"""torsim.study gives the CLI's study file, with its options."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import h5py
import numpy as np
import pytest
import xarray as xr

import torsim
from conftest import SMOKE, TIMING_ATTRS, assert_same_attrs, cli

# Timing, not physics: the only variables allowed to differ between two studies.
TIMING_VARS = {"wall_time", "run_seconds"}


def assert_same_study(a, b):
    assert set(a.variables) == set(b.variables), sorted(set(a.variables) ^ set(b.variables))
    for n in a.variables:
        x, y = a.variables[n], b.variables[n]
        assert x.dims == y.dims and x.dtype == y.dtype, n
        assert_same_attrs(x.attrs, y.attrs, where=n)
        if n in TIMING_VARS:
            continue
        if x.dtype.kind in "fc":
            assert x.values.tobytes() == y.values.tobytes(), f"{n} differs bitwise"
        else:
            assert np.array_equal(x.values, y.values), n
    assert_same_attrs(a.attrs, b.attrs, skip=TIMING_ATTRS | {"study_history"}, where="root")


def test_study_equals_the_cli_study_file(work):
    cli("study", SMOKE, "-o", str(work / "cli.h5"), "-q")
    ds = torsim.study(SMOKE)                 # no output: read into memory, temporary file gone
    with xr.open_dataset(work / "cli.h5", engine="h5netcdf") as ref:
        assert_same_study(ds, ref)
    assert ds.attrs["schema"] == "torsim-study/1"
    assert ds.sizes["run"] == 8 and list(ds["status"].values) == [0] * 8


def test_a_study_given_as_text_or_a_mapping_is_the_same_study(work, monkeypatch):
    # torsim.study takes a path, YAML text or a mapping, as torsim.run does (issue 36);
    # a relative base: of text or a mapping is taken from the working directory.
    monkeypatch.chdir(os.path.dirname(SMOKE))
    text = open(SMOKE).read()
    spec = {"base": "../configs/paper-ramps.yaml", "set": {"t_end": 0.2, "output.dt": 0.01},
            "axes": [{"key": "contact.torsion.params.k_omega", "values": [10, 100]}]}
    import yaml
    a = torsim.study(SMOKE)
    b = torsim.study(text)
    for n in a.data_vars:
        if n in TIMING_VARS:
            continue
        x, y = a[n].values, b[n].values
        assert (x.tolist() == y.tolist()) if x.dtype.kind == "O" else x.tobytes() == y.tobytes(), n
    c = torsim.study(spec)
    d = torsim.study(yaml.safe_dump(spec))
    assert c.sizes["run"] == 2 and c["strain_potential"].values.tobytes() == \
        d["strain_potential"].values.tobytes()
    with pytest.raises(torsim.ConfigError, match=r"<study>: axes.0 \(t_endd=1\): t_endd: unknown key"):
        torsim.study({"base": "../configs/paper.yaml", "axes": [{"key": "t_endd", "values": [1]}]})


def test_indices_are_integers(work):
    # coordinates that count (run, finger, joint) and the counts among the
    # attributes are integers in the file, so in h5py and xarray (issue 36)
    ds = torsim.study(SMOKE, output=work / "s.h5")
    for name in ("run", "finger", "joint"):
        assert ds[name].dtype == np.int64, (name, ds[name].dtype)
    assert list(ds["finger"].values) == [1, 2] and list(ds["run"].values) == list(range(8))
    for name in ("study_runs", "total_runs", "output_compression"):
        assert isinstance(ds.attrs[name], np.integer), (name, type(ds.attrs[name]))
    ds.close()
    with h5py.File(work / "s.h5") as f:
        assert f["run"].dtype == np.int64 and f.attrs["study_runs"] == 8
    r = torsim.run(SMOKE.replace("studies/smoke.yaml", "configs/paper.yaml"), set={"t_end": 0.01},
                   output=work / "r.h5")
    assert r["finger"].dtype == np.int64 and r["joint"].dtype == np.int64
    with h5py.File(work / "r.h5") as f:
        assert f["finger"].dtype == np.int64 and list(f["joint"][()]) == [1, 2, 3]


def test_output_shards_and_set_are_the_clis(work):
    for k in (1, 2):
        cli("study", SMOKE, "-o", str(work / f"cli{k}.h5"), "-q", "--shard", f"{k}/2",
            "--set", "task.grasp_force=0.6")
        ds = torsim.study(SMOKE, output=work / f"py{k}.h5", shard=(k, 2), jobs=1,
                          set={"task.grasp_force": 0.6})
        assert os.path.isfile(work / f"py{k}.h5")
        with xr.open_dataset(work / f"cli{k}.h5", engine="h5netcdf") as ref:
            assert_same_study(ds, ref)
        ds.close()
    with pytest.raises(torsim.ConfigError, match="the study sweeps"):
        torsim.study(SMOKE, set={"contact.torsion.params.k_omega": 1})
    with pytest.raises(torsim.Error, match="shard expects"):
        torsim.study(SMOKE, shard="3/2")


def test_ctrl_c_keeps_what_is_done_and_resume_finishes_it(work):
    """KeyboardInterrupt after the runs in progress; resume=True gives the whole study."""
    spec = work / "slow.yaml"
    spec.write_text(textwrap.dedent(f"""\
        base: {os.path.dirname(SMOKE)}/../configs/paper.yaml
        set: {{t_end: 2.0, output.dt: 0.01}}
        axes:
          - {{key: contact.torsion.params.k_omega, linspace: [0.01, 0.02, 12]}}
        """))
    out = work / "slow.h5"
    script = textwrap.dedent(f"""
        import sys, torsim
        print("started", flush=True)
        try:
            torsim.study({str(spec)!r}, output={str(out)!r}, jobs=2)
        except KeyboardInterrupt as e:
            print("KeyboardInterrupt:", e, flush=True)
            sys.exit(42)
        """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    deadline = time.time() + 60
    parts = str(out) + ".parts"
    while time.time() < deadline and not (os.path.isdir(parts) and len(os.listdir(parts)) >= 2):
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    text, _ = p.communicate(timeout=120)
    assert p.returncode == 42, text
    assert "resume=True) finishes it" in text, text
    assert not out.exists()
    ds = torsim.study(spec, output=out, resume=True)
    assert ds.sizes["run"] == 12 and (ds["status"].values == 0).all()
    ds.close()
    cli("study", str(spec), "-o", str(work / "cli.h5"), "-q")
    with torsim.open(out) as a, xr.open_dataset(work / "cli.h5", engine="h5netcdf") as b:
        assert_same_study(a, b)


def test_open_reads_run_and_study_files_and_refuses_others(work):
    torsim.run(os.path.join(os.path.dirname(SMOKE), "..", "configs", "paper.yaml"),
               set={"t_end": 0.05}, output=work / "run.h5")
    with torsim.open(work / "run.h5") as ds:
        assert ds.attrs["schema"] == "torsim-run/1"
    with h5py.File(work / "other.h5", "w") as f:
        f["x"] = np.arange(3.0)
    with pytest.raises(torsim.Error, match="not a torsim file"):
        torsim.open(work / "other.h5")
    (work / "text.h5").write_text("hello")
    with pytest.raises(torsim.Error, match="not a torsim file"):
        torsim.open(work / "text.h5")
    with pytest.raises(FileNotFoundError):
        torsim.open(work / "missing.h5")
