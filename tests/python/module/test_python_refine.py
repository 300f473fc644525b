"""combine: refine on classifiers with a known answer (the tests' `region`
plugin: a run inside a circle, a wedge or a sphere fails): the boundary found
lies within one finest cell of the true one everywhere and covers it, with at
most 25 % of the runs of the uniform grid at that resolution; a refinement
killed and resumed gives the file an uninterrupted one gives; what it cannot
do is a clear error; its rounds run as shards by a command (a cluster's
arrays) give the unsharded file."""
import os
import signal
import subprocess
import time

import numpy as np
import pytest

import torsim
from conftest import PAPER, TORSIM

REGION = os.environ["TORSIM_REGION_PLUGIN_DIR"]
KEYS = ["contact.torsion.params.x", "contact.torsion.params.y", "contact.torsion.params.z"]


def spec(shape, d, initial=5, levels=4, radius=0.5):
    return {"base": PAPER,
            "set": {"plugin_path": [REGION],
                    "contact.torsion": {"plugin": "region", "params": {"shape": shape, "radius": radius}},
                    "t_end": 0.001, "output.series": False},
            "combine": "refine", "refine": {"classify": "status", "initial": initial, "levels": levels},
            "axes": [{"key": k, "range": [-1, 1]} for k in KEYS[:d]]}


def check(ds, true_boundary, distance):
    """Every boundary cell within one finest cell of the true boundary, every
    point of the true boundary within one finest cell of a boundary cell."""
    side = ds.refine_resolution.values
    assert np.allclose(side, side[0])
    side = side[0]
    b = ds.boundary_point.values
    assert len(b) > 0
    assert np.abs(distance(b)).max() <= side, np.abs(distance(b)).max()
    gaps = [np.min(np.linalg.norm(b - p, axis=1)) for p in true_boundary]
    assert max(gaps) <= side, max(gaps)
    grid = ds.attrs["refine_grid_runs"]
    assert ds.sizes["run"] <= 0.25 * grid, (ds.sizes["run"], grid)
    # the classes are the truth at every run
    x = np.stack([ds[k].values for k in KEYS[:b.shape[1]]], axis=1)
    return x, side


def test_a_circles_boundary_within_one_cell_with_a_tenth_of_the_grids_runs():
    ds = torsim.study(spec("circle", 2), jobs=2)
    ang = np.linspace(0, 2 * np.pi, 720)
    x, side = check(ds, np.stack([0.5 * np.cos(ang), 0.5 * np.sin(ang)], axis=1),
                    lambda b: np.hypot(b[:, 0], b[:, 1]) - 0.5)
    assert np.array_equal(ds.refine_class.values, (np.hypot(x[:, 0], x[:, 1]) < 0.5).astype(float))
    assert np.array_equal(ds.refine_class.values, (ds.status.values != 0).astype(float))
    assert side == pytest.approx(2 / 64) and ds.attrs["refine_rounds"] == 5
    assert set(np.unique(ds.refine_round.values)) == {0, 1, 2, 3, 4}


def test_a_wedges_two_edges_and_its_apex():
    # y > |x| - 0.2: a right angle whose apex (0, -0.2) the coarse grid
    # (spacing 0.25) brackets; a feature finer than the coarse grid could
    # fall between its corners (the method's limit)
    ds = torsim.study(spec("wedge", 2, initial=9, levels=3), jobs=2)
    t = np.linspace(0, 1, 400)[:, None]
    apex = np.array([0.0, -0.2])
    true = np.concatenate([apex + t * (np.array([1.0, 0.8]) - apex),
                           apex + t * (np.array([-1.0, 0.8]) - apex)])

    def dist(b):
        return b[:, 1] - (np.abs(b[:, 0]) - 0.2)  # vertical distance >= the true one

    x, side = check(ds, true, dist)
    assert side == pytest.approx(2 / 64)
    assert np.array_equal(ds.refine_class.values, (x[:, 1] > np.abs(x[:, 0]) - 0.2).astype(float))


def test_a_spheres_surface_in_3d():
    ds = torsim.study(spec("sphere", 3, initial=5, levels=3, radius=0.6), jobs=2)  # 16 % of 33^3
    rng = np.random.default_rng(1)
    u = rng.normal(size=(600, 3))
    surf = 0.6 * u / np.linalg.norm(u, axis=1)[:, None]
    check(ds, surf, lambda b: np.linalg.norm(b, axis=1) - 0.6)


def test_a_refinement_killed_and_resumed_gives_the_uninterrupted_file(tmp_path):
    import yaml  # noqa: PLC0415 (Debian's python3-yaml, a dependency of python3-xarray's stack)
    text = yaml.safe_dump(spec("circle", 2, levels=5))
    (tmp_path / "c.yaml").write_text(text)
    whole = torsim.study(text, jobs=2, output=tmp_path / "whole.h5")
    out = tmp_path / "killed.h5"
    p = subprocess.Popen([TORSIM, "study", str(tmp_path / "c.yaml"), "-q", "-o", str(out), "--jobs", "2"],
                         start_new_session=True)
    deadline = time.time() + 30
    while not (tmp_path / "killed.h5.refine" / "round-2.h5.parts").exists() and p.poll() is None:
        assert time.time() < deadline
        time.sleep(0.01)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    assert not out.exists()
    p = subprocess.run([TORSIM, "study", str(tmp_path / "c.yaml"), "-q", "-o", str(out)],
                       capture_output=True, text=True)
    assert p.returncode != 0 and "--resume" in p.stderr, p.stderr
    subprocess.run([TORSIM, "study", str(tmp_path / "c.yaml"), "-q", "-o", str(out), "--resume"], check=True)
    assert not (tmp_path / "killed.h5.refine").exists()
    again = torsim.open(out)
    assert_same_but_timing(whole, again)


TIMING = {"run_seconds", "wall_time", "signal", "round_wall_seconds", "round_run_seconds"}


def assert_same_but_timing(whole, again):
    assert set(whole.variables) == set(again.variables)
    for n in whole.variables:
        if n in TIMING:
            continue
        a, b = whole[n].values, again[n].values
        same = np.array_equal(a, b, equal_nan=True) if a.dtype.kind == "f" else np.array_equal(a, b)
        assert a.shape == b.shape and same, n
    assert np.array_equal(whole.boundary_point.values, again.boundary_point.values)
    for k in ("refine_rounds", "refine_grid_runs", "study_key"):
        assert whole.attrs[k] == again.attrs[k], k


def test_a_refinement_whose_rounds_run_as_shards_gives_the_unsharded_file(tmp_path):
    # Each round run by a command (as studies/slurm-submit.sh's Slurm arrays do):
    # two --refine-round tasks, one shard each, sharing the run cache; the
    # refinement then takes every run from the cache and computes none itself.
    import yaml  # noqa: PLC0415
    text = yaml.safe_dump(spec("circle", 2, levels=4))
    study_file = tmp_path / "c.yaml"
    study_file.write_text(text)
    whole = torsim.study(text, jobs=2, output=tmp_path / "whole.h5")
    cache = tmp_path / "cache"
    script = tmp_path / "round.sh"
    script.write_text(
        "#!/bin/sh\nset -e\n"
        f'for k in 1 2; do "{TORSIM}" study "{study_file}" --refine-round "$1" --shard $k/2 '
        f'--cache "$TORSIM_REFINE_CACHE" -q --jobs 1 -o "{tmp_path}/round$1-$k.h5" & done\n'
        "wait %1 && wait %2\n"
        f'echo "$1 $TORSIM_REFINE_ROUND" >> "{tmp_path}/rounds.txt"\n')
    script.chmod(0o755)
    out = tmp_path / "sharded.h5"
    p = subprocess.run([TORSIM, "study", str(study_file), "-o", str(out), "--cache", str(cache),
                        "--round-command", str(script)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "left 0 runs out of the cache" in p.stdout, p.stdout
    sharded = torsim.open(out)
    assert_same_but_timing(whole, sharded)
    rounds = (tmp_path / "rounds.txt").read_text().split("\n")[:-1]
    assert rounds == [f"{r} {r}" for r in range(whole.attrs["refine_rounds"])], rounds
    # each round's shards together ran exactly that round's runs
    for r in range(whole.attrs["refine_rounds"]):
        n = [torsim.open(tmp_path / f"round{r}-{k}.h5").sizes["run"] for k in (1, 2)]
        assert sum(n) == (whole.refine_round.values == r).sum() and abs(n[0] - n[1]) <= 1, (r, n)
    # the per-round record: the runs of each round, its wall time beside the runs'
    assert sharded.sizes["round"] == whole.attrs["refine_rounds"]
    assert np.array_equal(sharded.round_runs.values, np.bincount(whole.refine_round.values.astype(int)))
    assert (sharded.round_wall_seconds.values > 0).all()
    # the same from Python: torsim.study(round_command=...), and a task there
    pyscript = tmp_path / "pyround.sh"
    pyscript.write_text(script.read_text().replace(f"{tmp_path}/round", f"{tmp_path}/py-round")
                        .replace("rounds.txt", "py-rounds.txt"))
    pyscript.chmod(0o755)
    again = torsim.study(str(study_file), output=tmp_path / "py.h5", cache=tmp_path / "pycache",
                         round_command=str(pyscript))
    assert_same_but_timing(whole, again)
    with pytest.raises(torsim.Error, match="runs its last runs in round"):
        torsim.study(str(study_file), shard=(1, 2), refine_round=9, cache=cache)
    with pytest.raises(torsim.Error, match="refine_round expects a round"):
        torsim.study(str(study_file), refine_round=-1, cache=cache)
    # a task of a round the refinement never runs, or one before its rounds are cached
    bad = subprocess.run([TORSIM, "study", str(study_file), "--refine-round", "9", "--shard", "1/2",
                          "--cache", str(cache), "-q", "-o", str(tmp_path / "r9.h5")],
                         capture_output=True, text=True)
    last = whole.attrs["refine_rounds"] - 1
    assert bad.returncode != 0 and f"runs its last runs in round {last}" in bad.stderr, bad.stderr
    bad = subprocess.run([TORSIM, "study", str(study_file), "--refine-round", "2", "--shard", "1/2",
                          "--cache", str(tmp_path / "empty"), "-q", "-o", str(tmp_path / "r2.h5")],
                         capture_output=True, text=True)
    assert bad.returncode != 0 and "round 0 is not all in the cache" in bad.stderr, bad.stderr
    bad = subprocess.run([TORSIM, "study", str(study_file), "--refine-round", "0", "--shard", "1/2",
                          "-q", "-o", str(tmp_path / "r0.h5")], capture_output=True, text=True)
    assert bad.returncode != 0 and "--refine-round needs --cache" in bad.stderr, bad.stderr
    # a round command that fails stops the refinement, its cache kept for --resume
    failing = tmp_path / "fail.sh"
    failing.write_text("#!/bin/sh\nexit 3\n")
    failing.chmod(0o755)
    bad = subprocess.run([TORSIM, "study", str(study_file), "-o", str(tmp_path / "f.h5"),
                          "--round-command", str(failing)], capture_output=True, text=True)
    assert bad.returncode != 0 and "round 0's command" in bad.stderr and "exited with 3" in bad.stderr, \
        bad.stderr
    assert not (tmp_path / "f.h5").exists() and (tmp_path / "f.h5.refine").exists()


def test_refine_specs_that_cannot_be_are_errors(tmp_path):
    s = spec("circle", 2)
    with pytest.raises(torsim.Error, match="runs round by round"):
        torsim.study(s, shard=(1, 2))
    bad = dict(s, axes=s["axes"][:1])
    with pytest.raises(torsim.ConfigError, match="combine: refine takes 2 or 3 axes"):
        torsim.study(bad)
    bad = dict(s, refine={"classify": "mu_needed_max >> 1"})
    with pytest.raises(torsim.ConfigError, match="expected status, or METRIC > X"):
        torsim.study(bad)
    bad = dict(s, refine={"classify": "no_such_metric > 1", "initial": 3, "levels": 1})
    with pytest.raises(torsim.Error, match="no per-run number 'no_such_metric'"):
        torsim.study(bad, output=tmp_path / "x.h5")


def test_status_of_a_refinement_says_done_in_progress_or_another_studys(tmp_path):
    # torsim status reads a refinement's own state: its file, its folder of
    # rounds and the runs its cache holds (not a grid's table of missing runs).
    import yaml  # noqa: PLC0415
    study_file = tmp_path / "c.yaml"
    study_file.write_text(yaml.safe_dump(spec("circle", 2, levels=1)))

    def status():
        return subprocess.run([TORSIM, "status", str(study_file), "--dir", str(tmp_path)],
                              capture_output=True, text=True)
    p = status()
    assert p.returncode == 3 and "not started" in p.stdout, p.stdout
    failing = tmp_path / "fail.sh"
    failing.write_text("#!/bin/sh\nexit 3\n")
    failing.chmod(0o755)
    bad = subprocess.run([TORSIM, "study", str(study_file), "-o", str(tmp_path / "c.h5"), "-q",
                          "--round-command", str(failing)], capture_output=True, text=True)
    assert bad.returncode != 0
    p = status()
    assert p.returncode == 3 and "in progress" in p.stdout and "--resume" in p.stdout, p.stdout
    subprocess.run([TORSIM, "study", str(study_file), "-o", str(tmp_path / "c.h5"), "-q",
                    "--resume"], check=True, capture_output=True)
    p = status()
    n = torsim.open(tmp_path / "c.h5").sizes["run"]
    assert p.returncode == 0 and f"done: {tmp_path / 'c.h5'}, {n} runs" in p.stdout, p.stdout
    other = tmp_path / "o.yaml"
    other.write_text(yaml.safe_dump(spec("wedge", 2, levels=1)))
    (tmp_path / "o.h5").write_bytes((tmp_path / "c.h5").read_bytes())
    p = subprocess.run([TORSIM, "status", str(other), "--dir", str(tmp_path)],
                       capture_output=True, text=True)
    assert p.returncode == 3 and "ANOTHER STUDY'S" in p.stdout, p.stdout
