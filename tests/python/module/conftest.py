"""Shared by the tests of the Python module (run from ctest: see tests/CMakeLists.txt,
which sets PYTHONPATH to the build tree's package and passes the paths below)."""
import os
import pathlib
import subprocess

import numpy as np
import pytest

TORSIM = os.environ["TORSIM"]                      # the CLI of the same build
SRC = pathlib.Path(os.environ["TORSIM_SOURCE_DIR"])
PAPER = str(SRC / "configs" / "paper.yaml")
SMOKE = str(SRC / "studies" / "smoke.yaml")
# What differs between two runs of the same config: when it ran and how long it took.
TIMING_ATTRS = {"wall_time", "history"}


@pytest.fixture
def work(tmp_path):
    return tmp_path


def cli(*args, env=None, check=True):
    """Runs the torsim CLI; returns the CompletedProcess (text)."""
    return subprocess.run([TORSIM, *args], capture_output=True, text=True, check=check,
                          env=None if env is None else {**os.environ, **env})


def cli_error(*args, env=None):
    """The message of a failing CLI command, without its 'torsim CMD: error: ' prefix."""
    p = cli(*args, env=env, check=False)
    assert p.returncode != 0, p.stdout
    line = p.stderr.strip().splitlines()[-1]
    prefix = f"torsim {args[0]}: error: "
    assert line.startswith(prefix), p.stderr
    return line[len(prefix):]


def same_value(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b))
    return type(a) is type(b) and (a == b or (a != a and b != b))


def assert_same_attrs(a, b, skip=(), where=""):
    assert set(a) == set(b), (where, sorted(set(a) ^ set(b)))
    for k in a:
        if k not in skip:
            assert same_value(a[k], b[k]), (where, k, a[k], b[k])


def assert_same_dataset(a, b, skip_attrs=TIMING_ATTRS, skip_vars=()):
    """The same variables, coordinates, dimensions, dtypes, attributes and bits."""
    assert set(a.variables) == set(b.variables), sorted(set(a.variables) ^ set(b.variables))
    assert set(a.coords) == set(b.coords)
    assert dict(a.sizes) == dict(b.sizes)
    for n in a.variables:
        x, y = a.variables[n], b.variables[n]
        assert x.dims == y.dims, (n, x.dims, y.dims)
        assert x.dtype == y.dtype, (n, x.dtype, y.dtype)
        assert_same_attrs(x.attrs, y.attrs, where=n)
        if n in skip_vars:
            continue
        xv, yv = x.values, y.values
        if xv.dtype.kind in "fc":
            assert xv.tobytes() == yv.tobytes(), f"{n} differs bitwise"
        else:
            assert np.array_equal(xv, yv), n
    assert_same_attrs(a.attrs, b.attrs, skip=skip_attrs, where="root")
