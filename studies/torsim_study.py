"""Shared helpers of the study analysis scripts: argument parsing and the
one-line pandas summary of a torsim-study/1 file."""
import argparse
import os

import xarray as xr

def arguments(doc):
    """STUDY.h5 [-o OUTDIR]; OUTDIR is created."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("study")
    ap.add_argument("-o", "--outdir", default="results")
    a = ap.parse_args()
    os.makedirs(a.outdir, exist_ok=True)
    return a


def open_study(path):
    """The dataset and its per-run summary as a pandas DataFrame (index: run)."""
    ds = xr.open_dataset(path, engine="h5netcdf")
    # Every dimension but "run" is a run file's (time, finger, ...): what is
    # left is one row per run.
    return ds, ds.drop_dims([d for d in ds.dims if d != "run"]).to_dataframe()
