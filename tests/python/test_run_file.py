#!/usr/bin/env python3
"""A run file opens with xarray (h5netcdf) and h5py, with named dimensions,
units, and the root attributes of schema torsim-run/1.

usage: test_run_file.py TORSIM CONFIG WORKDIR
"""
import json
import os
import subprocess
import sys

import h5py
import numpy as np
import xarray as xr


def main():
    torsim, config, work = sys.argv[1:4]
    out = os.path.join(work, "python_run_file.h5")
    subprocess.run([torsim, "run", config, "-o", out, "--set", "t_end=1.5", "-q"], check=True,
                   stdout=subprocess.DEVNULL)

    ds = xr.open_dataset(out, engine="h5netcdf")
    assert ds.attrs["schema"] == "torsim-run/1", ds.attrs["schema"]
    assert ds.attrs["status"] == "ok"
    assert dict(ds.sizes) == {"time": 1501, "finger": 2, "joint": 3, "xyz": 3, "quat": 4,
                              "dir": 2}, dict(ds.sizes)
    expect = {
        "q": ("time", "finger", "joint"), "qdot": ("time", "finger", "joint"),
        "u": ("time", "finger", "joint"), "tip_position": ("time", "finger", "xyz"),
        "object_position": ("time", "xyz"), "object_velocity": ("time", "xyz"),
        "object_omega": ("time", "xyz"), "object_quaternion": ("time", "quat"),
        "virtual_position": ("time", "xyz"), "virtual_attitude": ("time",),
        "setpoint_position": ("time", "xyz"), "setpoint_attitude": ("time",),
        "setpoint_torsion": ("time", "finger"), "penetration": ("time", "finger"),
        "normal_force": ("time", "finger"), "strain_potential": ("time", "finger"),
        "rolling_force": ("time", "finger", "dir"), "energy": ("time",),
        "dissipated": ("time",), "constraint_residual": ("time",),
    }
    for name, dims in expect.items():
        assert ds[name].dims == dims, (name, ds[name].dims)
        assert "units" in ds[name].attrs, name
    assert list(ds["xyz"].values) == ["x", "y", "z"], ds["xyz"].values
    assert list(ds["quat"].values) == ["w", "x", "y", "z"]
    assert list(ds["dir"].values) == ["Y", "Z"]
    # Label-based selection works: the cube's height stays near 0 while held.
    z = ds["object_position"].sel(xyz="z")
    assert abs(float(z.isel(time=-1))) < 1e-3
    # f_i after 1 s of holding, near f_d = 0.5 N.
    f = ds["normal_force"].sel(time=1.0, method="nearest")
    assert np.all(np.abs(f.values - 0.5) < 0.05), f.values
    plugins = json.loads(ds.attrs["plugins"])
    kinds = json.loads(subprocess.run([torsim, "plugins", "--json"], check=True, capture_output=True,
                                      text=True).stdout)["kinds"]
    assert [p["kind"] for p in plugins] == [k["name"] for k in kinds]  # one of each kind, in order
    assert all(p["file"] for p in plugins), plugins
    assert "contact:" in ds.attrs["config_yaml"]
    ds.close()

    with h5py.File(out, "r") as f:
        assert f["q"].shape == (1501, 2, 3)
        assert f["q"].attrs["units"] == "rad"
        assert f.attrs["status"] == "ok"
        dims = [f["q"].dims[k][0].name for k in range(3)]
        assert dims == ["/time", "/finger", "/joint"], dims
        assert f.attrs["integrator_steps"] > 0

    # An early stop is written too, with its status.
    out2 = os.path.join(work, "python_run_file_lost.h5")
    p = subprocess.run([torsim, "run", config, "-o", out2, "-q", "--set", "t_end=2",
                        "--set", "task.schedule=[{t: 0.2, grasp_force: 0}]"],
                       stdout=subprocess.DEVNULL)
    assert p.returncode == 3, p.returncode
    ds = xr.open_dataset(out2, engine="h5netcdf")
    assert ds.attrs["status"] == "contact_lost", ds.attrs["status"]
    assert 0.2 < ds.attrs["status_time"] < 2
    assert ds.sizes["time"] > 100
    ds.close()

    # A compressed float32 subset with CF attributes opens the same ways, and in netCDF-C.
    out3 = os.path.join(work, "python_run_file_small.h5")
    subprocess.run([torsim, "run", config, "-o", out3, "-q", "--set", "t_end=1.5",
                    "--set", "output={dt: 0.001, variables: standard, precision: single, "
                             "compression: 1}"], check=True, stdout=subprocess.DEVNULL)
    with h5py.File(out3) as f, h5py.File(out) as full:
        assert f["q"].dtype == np.float32 and f["q"].compression == "gzip" and f["q"].shuffle
        assert "qdot" not in f and "q" in f
        assert np.array_equal(f["q"][()], full["q"][()].astype(np.float32))
        for a in ("Conventions", "title", "source", "history", "references"):
            assert a in f.attrs, a
    ds = xr.open_dataset(out3, engine="h5netcdf")
    assert ds["q"].dims == ("time", "finger", "joint") and ds["time"].attrs["units"] == "s"
    ds.close()
    if subprocess.run(["which", "ncdump"], capture_output=True).returncode == 0:
        r = subprocess.run(["ncdump", "-h", out3], capture_output=True, text=True)
        assert r.returncode == 0 and "float q(time, finger, joint)" in r.stdout, r.stdout[-400:]
        assert ':Conventions = "CF-1.8"' in r.stdout
    check_docs(out, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(config))),
                                 "docs", "file-format.md"))
    print("run file opens with xarray and h5py: ok")


def check_docs(path, doc):
    """docs/file-format.md's generated variable and attribute tables are what the file holds."""
    text = open(doc, encoding="utf-8").read()
    section = text.split("<!-- BEGIN run_file_reference_markdown() -->")[1].split("<!-- END")[0]
    tables, current = {}, None
    for line in section.splitlines():
        if line.startswith("### "):
            current = line[4:].split(" (")[0]
            tables[current] = []
        elif line.startswith("| `") and current:
            cells = [c.strip() for c in line.strip("|").split(" | ")]
            tables[current].append(cells)
    with h5py.File(path, "r") as f:
        dims = {r[0].strip("`") for r in tables["Dimensions"]}
        variables = {r[0].strip("`"): r for r in tables["Variables"]}
        in_file = {k for k in f.keys() if k not in dims}
        assert in_file == set(variables), (in_file ^ set(variables))
        for name, (_, d, units, long_name) in variables.items():
            ds = f[name]
            got_units = ds.attrs["units"]
            got_units = got_units.decode() if isinstance(got_units, bytes) else got_units
            assert got_units == units, (name, got_units, units)
            got_dims = ds.attrs["dimensions"]
            got_dims = got_dims.decode() if isinstance(got_dims, bytes) else got_dims
            assert got_dims.split() == d.split(", "), (name, got_dims, d)
        attrs = [r[0].strip("`") for r in tables["Root attributes"]]
        assert sorted(attrs) == sorted(f.attrs.keys()), (set(attrs) ^ set(f.attrs.keys()))


if __name__ == "__main__":
    main()
