"""torsim.run gives what `torsim run` writes: the same variables, coordinates,
dimensions, attributes and bits; its errors are the CLI's, typed."""
import json
import os
import subprocess
import sys
import textwrap

import h5py
import numpy as np
import pytest
import xarray as xr

import torsim
from conftest import PAPER, SRC, TIMING_ATTRS, assert_same_dataset, cli, cli_error, same_value


def test_run_equals_the_cli_file(work):
    out = work / "cli.h5"
    cli("run", PAPER, "-o", str(out), "-q")
    ds = torsim.run(PAPER)
    with xr.open_dataset(out, engine="h5netcdf") as ref:
        assert_same_dataset(ds, ref)
    assert ds.attrs["status"] == "ok"


def test_output_writes_the_cli_file(work):
    """output= writes the file the CLI writes: the same attributes in the same
    order and types, the same datasets and dimension scales."""
    cli("run", PAPER, "-o", str(work / "cli.h5"), "-q", "--set", "t_end=2")
    ds = torsim.run(PAPER, set={"t_end": 2}, output=work / "py.h5")
    with h5py.File(work / "cli.h5") as a, h5py.File(work / "py.h5") as b:
        assert list(a.attrs) == list(b.attrs)
        for k in a.attrs:
            if k not in TIMING_ATTRS:
                assert same_value(a.attrs[k], b.attrs[k]), k  # NaN (not settled) equals NaN
        assert list(a) == list(b)
        for n in a:
            assert a[n].dtype == b[n].dtype and a[n][()].tobytes() == b[n][()].tobytes(), n
            assert [d[0].name for d in a[n].dims if len(d)] == \
                   [d[0].name for d in b[n].dims if len(d)], n
    with torsim.open(work / "py.h5") as f:
        assert_same_dataset(ds, f)


def test_single_precision_subset_equals_the_cli(work):
    out = {"dt": 0.002, "variables": "standard", "precision": "single", "compression": 4}
    sets = {"t_end": 1.5, "output": out}
    cli("run", PAPER, "-o", str(work / "cli.h5"), "-q", "--set", "t_end=1.5",
        "--set", "output=" + json.dumps(out))
    ds = torsim.run(PAPER, set=sets)
    with xr.open_dataset(work / "cli.h5", engine="h5netcdf") as ref:
        assert_same_dataset(ds, ref)
    assert set(ds.data_vars) == set(torsim.standard_variables())
    assert ds["q"].dtype == np.float32


def test_a_run_that_loses_contact_is_returned_with_its_status(work):
    sets = ["t_end=2", "task.schedule=[{t: 0.2, grasp_force: 0}]"]
    p = cli("run", PAPER, "-o", str(work / "cli.h5"), "-q", *[a for s in sets for a in ("--set", s)],
            check=False)
    assert p.returncode == 3
    ds = torsim.run(PAPER, set=sets)
    assert ds.attrs["status"] == "contact_lost"
    with xr.open_dataset(work / "cli.h5", engine="h5netcdf") as ref:
        assert_same_dataset(ds, ref)


def test_config_as_text_or_mapping_is_the_same_run():
    by_path = torsim.run(PAPER, set={"t_end": 1})
    text = f"base: {PAPER}\nset: {{t_end: 1}}\n"
    by_text = torsim.run(text)
    resolved = torsim.load_config(PAPER, set={"t_end": 1})
    by_mapping = torsim.run(resolved)
    for other in (by_text, by_mapping):
        assert_same_dataset(by_path, other, skip_attrs=TIMING_ATTRS)


def test_load_config_is_the_resolved_config_with_its_types():
    c = torsim.load_config(PAPER, set=["contact.torsion.params.k_omega=0.02", "seed=7"])
    assert c["contact"]["torsion"]["plugin"] == "paper"
    assert c["contact"]["torsion"]["params"]["k_omega"] == 0.02
    assert type(c["seed"]) is int and c["seed"] == 7
    assert c["t_end"] == 10 and type(c["max_steps"]) is int
    # plugin parameters have their declared types, whatever the YAML looks like
    assert all(type(v) is float for v in c["controller"]["params"].values()), c["controller"]
    assert type(c["contact"]["torsion"]["params"]["b_omega"]) is float
    assert c["integrator"]["plugin"] == torsim.run(PAPER, set={"t_end": 0.01}).pipe(
        lambda ds: {p["kind"]: p["name"] for p in json.loads(ds.attrs["plugins"])})["integrator"]


def test_plugins_are_the_clis_with_plain_values():
    listed = json.loads(cli("plugins", "--json").stdout)["plugins"]
    mine = torsim.plugins()
    assert [(p["kind"], p["name"], p["file"]) for p in mine] == \
           [(p["kind"], p["name"], p["file"]) for p in listed]
    torsion = {p["name"]: p for p in torsim.plugins(kind="torsion")}
    assert all(p["kind"] == "torsion" for p in torsion.values())
    k = {q["name"]: q for q in torsion["paper"]["params"]}["k_omega"]
    lo, hi = k["range"]
    assert type(k["default"]) is float and k["unit"] and lo <= k["default"] <= hi
    with pytest.raises(torsim.Error, match="unknown plugin kind 'wheel'"):
        torsim.plugins(kind="wheel")
    # the kinds, as the CLI lists them; a run records one plugin of each, in that order
    kinds = torsim.plugin_kinds()
    assert kinds == json.loads(cli("plugins", "--json").stdout)["kinds"]
    ran = json.loads(torsim.run(PAPER, set={"t_end": 0.01}).attrs["plugins"])
    assert [p["kind"] for p in ran] == [k["name"] for k in kinds]
    cfg = torsim.load_config(PAPER)
    for k in kinds:  # each is chosen by its config key, the table's default where none is given
        node = cfg
        for part in k["config_key"].split("."):
            node = node[part]
        assert node["plugin"], k


def test_a_config_error_is_a_ConfigError_with_the_clis_message(work):
    bad = work / "bad.yaml"
    bad.write_text(textwrap.dedent("""\
        hand:
          fingertip_radius: 0.01
          fingertip_raduis: 0.01
        """))
    expected = cli_error("run", str(bad), "-o", str(work / "x.h5"))
    with pytest.raises(torsim.ConfigError) as e:
        torsim.run(str(bad))
    assert str(e.value) == expected
    assert "bad.yaml:3:" in expected and "hand.fingertip_raduis" in expected  # file, line, key
    expected = cli_error("run", PAPER, "--set", "t_end=-1", "-o", str(work / "x.h5"))
    with pytest.raises(torsim.ConfigError) as e:
        torsim.run(PAPER, set={"t_end": -1})
    assert str(e.value) == expected
    with pytest.raises(torsim.ConfigError, match="samples: unknown key"):
        torsim.run(PAPER, set={"samples": 3})


def test_a_plugin_error_is_a_PluginError_with_the_clis_message(work):
    env = {"TORSIM_PLUGIN_PATH": os.environ["TORSIM_BAD_PLUGIN_DIR"]}
    sets = ("--set", "contact.torsion={plugin: throwing-factory}")
    expected = cli_error("run", PAPER, *sets, "-o", str(work / "x.h5"), env=env)
    old = os.environ.get("TORSIM_PLUGIN_PATH")
    os.environ.update(env)
    try:
        with pytest.raises(torsim.PluginError) as e:
            torsim.run(PAPER, set=[sets[1]])
    finally:
        if old is None:
            del os.environ["TORSIM_PLUGIN_PATH"]
        else:
            os.environ["TORSIM_PLUGIN_PATH"] = old
    assert str(e.value) == expected
    assert "throwing-factory" in expected


def test_a_model_error_is_a_torsim_Error_with_the_clis_message(work):
    sets = ("--set", "scenario.object_position=[5, 5, 0]")
    expected = cli_error("run", PAPER, *sets, "-o", str(work / "x.h5"))
    with pytest.raises(torsim.Error) as e:
        torsim.run(PAPER, set=[sets[1]])
    assert type(e.value) is torsim.Error and str(e.value) == expected
    assert "cannot reach its face" in expected


def test_error_classes_are_typed():
    assert issubclass(torsim.ConfigError, torsim.Error)
    assert issubclass(torsim.PluginError, torsim.Error)
    assert issubclass(torsim.OutOfMemoryError, torsim.Error)
    assert issubclass(torsim.OutOfMemoryError, MemoryError)
    assert issubclass(torsim.Error, RuntimeError)
    with pytest.raises(TypeError):
        torsim.run(3.0)


def test_a_plugin_out_of_memory_is_the_runs_status_as_in_the_cli(work):
    """A plugin that allocates without bound under a memory limit: the run stops
    with status out_of_memory and the plugin named, in Python as in the CLI."""
    env = {**os.environ, "TORSIM_PLUGIN_PATH": os.environ["TORSIM_CRASHING_PLUGIN_DIR"]}
    sets = ["t_end=3", "contact.torsion={plugin: faulty, params: {fault: allocate}}"]
    limit = 1 << 30  # 1 GiB of address space above what the process holds at the start
    script = textwrap.dedent(f"""
        import resource, sys, torsim, xarray as xr
        def vm():
            return int(open("/proc/self/status").read().split("VmSize:")[1].split()[0]) * 1024
        resource.setrlimit(resource.RLIMIT_AS, (vm() + {limit}, resource.RLIM_INFINITY))
        ds = torsim.run({PAPER!r}, set={sets!r})
        print(ds.attrs["status"]); print(ds.attrs["status_message"])
        """)
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    status, message = p.stdout.strip().splitlines()
    assert status == "out_of_memory", (status, message)
    assert "torsion plugin 'faulty'" in message
    cli_script = textwrap.dedent(f"""
        import resource, subprocess, sys
        def vm():
            return int(open("/proc/self/status").read().split("VmSize:")[1].split()[0]) * 1024
        resource.setrlimit(resource.RLIMIT_AS, (vm() + {limit}, resource.RLIM_INFINITY))
        sys.exit(subprocess.run({[os.environ["TORSIM"], "run", PAPER, "-q", "-o", str(work / "oom.h5")]
                                 + [a for s in sets for a in ("--set", s)]!r}).returncode)
        """)
    subprocess.run([sys.executable, "-c", cli_script], env=env, stdout=subprocess.DEVNULL)
    with h5py.File(work / "oom.h5") as f:
        assert f.attrs["status"] == status and f.attrs["status_message"] == message


def test_the_time_series_are_the_runs_buffers_not_copies():
    ds = torsim.run(PAPER, set={"t_end": 1})
    for name in ("q", "normal_force", "energy"):
        a = ds[name].values
        assert not a.flags.owndata and type(a.base).__name__ == "PyCapsule", name
        assert np.shares_memory(a, ds[name].values)  # the Dataset holds that array itself


def test_peak_memory_holds_one_copy_of_the_series():
    """In a fresh process: the peak grows by the samples the run records plus
    the variables built from them, not by a second copy of the variables."""
    script = textwrap.dedent(f"""
        import torsim
        def hwm():
            return int(open("/proc/self/status").read().split("VmHWM:")[1].split()[0]) * 1024
        torsim.run({PAPER!r}, set={{"t_end": 0.01}})
        before = hwm()
        ds = torsim.run({PAPER!r})
        grown = hwm() - before
        series = sum(v.nbytes for v in ds.data_vars.values())
        samples = ds.sizes["time"] * torsim._torsim.sample_bytes
        print(grown, series, samples)
        """)
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    grown, series, samples = map(int, p.stdout.split())
    # one copy: samples + series (+ slack for the allocator and the integrator);
    # a copy into the Dataset would add another `series`.
    assert grown < samples + series + 0.5 * series, (grown, series, samples)
    print(f"peak grew {grown / 1e6:.1f} MB: samples {samples / 1e6:.1f} MB + series "
          f"{series / 1e6:.1f} MB")


def test_view_films_as_the_cli_does(work):
    # torsim.view(..., frames=, video=) is `torsim view --frames/--video`: the
    # same frame count (t = 0 .. last sample at 30/s) and a .mp4 refused otherwise.
    out = str(work / "lost.h5")
    torsim.run(PAPER, output=out, set={"t_end": 0.2, "task.schedule": [{"t": 0.05, "grasp_force": 0}]})
    t_last = float(h5py.File(out)["time"][-1])
    frames = work / "frames"
    page = torsim.view(out, frames=frames, size=(320, 240))
    assert page == str(work / "lost.html")
    n = int(np.floor(t_last * 30 + 1e-9)) + 1
    n += 1 if (n - 1) / 30 < t_last - 1e-9 else 0
    assert len([f for f in os.listdir(frames) if f.endswith(".png")]) == n
    with pytest.raises(torsim.Error, match="give a .mp4 file"):
        torsim.view(out, video=work / "lost.avi")


def test_the_convergence_record_is_the_series_recomputed():
    # settling_time_* and converged_* of the paper run, recomputed from the
    # file's own series (x~, theta~, q_i3 against their setpoints) with the
    # config's tolerances: the first sample after which the error stays in
    # its band, from the setpoint's last change
    ds = torsim.run(PAPER)
    t = ds.time.values
    tol = {"position": 5e-4, "attitude": 5e-3, "torsion": 0.05}
    err = {"position": np.linalg.norm(ds.virtual_position.values - ds.setpoint_position.values, axis=1),
           "attitude": np.abs(ds.virtual_attitude.values - ds.setpoint_attitude.values)}
    sp = {"position": ds.setpoint_position.values, "attitude": ds.setpoint_attitude.values}
    for i in (1, 2):
        err[f"torsion_{i}"] = np.abs(ds.q.sel(finger=i, joint=3).values - ds.setpoint_torsion.sel(finger=i).values)
        sp[f"torsion_{i}"] = ds.setpoint_torsion.sel(finger=i).values
    for name, e in err.items():
        band = tol[name.split("_")[0]]
        s = sp[name].reshape(len(t), -1)
        changed = np.nonzero(np.any(s[1:] != s[:-1], axis=1))[0]
        t_change = t[changed[-1] + 1] if len(changed) else 0.0
        after = t >= t_change
        out = np.nonzero(after & ~(e <= band))[0]
        settled = t[out[-1] + 1] - t_change if len(out) else 0.0
        assert ds.attrs[f"converged_{name}"] == 1, name
        assert ds.attrs[f"settling_time_{name}"] == settled, (name, ds.attrs[f"settling_time_{name}"], settled)
        assert ds.attrs[f"final_error_{name}"] == e[-1]
    assert ds.attrs["settling_time_position"] > 3    # x~ after the 1 s step: slow in y
    # the law as printed adds energy while the setpoints hold; paper-consistent does not
    assert ds.attrs["energy_decreasing"] == 0 and ds.attrs["energy_increase_max"] > 1e-7
    c = torsim.run(str(SRC / "configs" / "paper-consistent.yaml"), set={"t_end": 4})
    assert c.attrs["energy_decreasing"] == 1 and c.attrs["energy_increase_max"] == 0
    # tolerances from the config
    tight = torsim.run(PAPER, set={"t_end": 4, "convergence.position_tolerance": 1e-6})
    assert tight.attrs["converged_position"] == 0 and np.isnan(tight.attrs["settling_time_position"])
