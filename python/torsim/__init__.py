"""torsim from Python: runs and studies of the dual soft-fingered hand, into xarray.

    import torsim
    ds = torsim.run("configs/paper.yaml", set={"t_end": 2})
    ds["strain_potential"].plot.line(x="time")

Every function takes what the CLI takes and gives what its files hold:
``run`` returns the variables, coordinates and attributes of a torsim-run/1
file (the same C++ tables declare both), ``study`` those of a torsim-study/1
file. Errors are ``torsim.Error`` and its kinds (``ConfigError``,
``PluginError``, ``OutOfMemoryError``) with the CLI's messages. See
docs/python.md.
"""
import datetime as _dt
import json as _json
import numbers as _numbers
import os as _os
import shutil as _shutil
import sys as _sys
import tempfile as _tempfile
from collections.abc import Mapping as _Mapping

import numpy as _np
import xarray as _xr

from . import _torsim
from ._torsim import (ConfigError, ControllerResult, Error, FingerSense, ObjectSense,
                      OutOfMemoryError, PluginError, Setpoint)

__version__ = _torsim.version
git_commit = _torsim.git_commit

__all__ = ["run", "Simulation", "study", "expand_study", "sensitivity", "view", "plugins", "plugin_kinds", "plugin_failures", "load_config", "open", "Error",
           "ConfigError", "PluginError", "OutOfMemoryError", "FingerSense", "Setpoint",
           "ObjectSense", "ControllerResult", "run_variables", "standard_variables",
           "__version__"]


def _source(config):
    """(path, text, name) of a config given as a path, YAML text or a mapping."""
    if isinstance(config, _os.PathLike):
        return _os.fspath(config), None, _os.fspath(config)
    if isinstance(config, _Mapping):
        # JSON is YAML: the mapping goes through the same strict loader as a file.
        return None, _json.dumps(config, default=_plain), "<config>"
    if isinstance(config, str):
        looks_like_yaml = "\n" in config or ": " in config or config.lstrip().startswith("{")
        if looks_like_yaml and not _os.path.isfile(config):
            return None, config, "<config>"
        return config, None, config
    raise TypeError("config: expected a file path, YAML text or a mapping, got "
                    + type(config).__name__)


def _plain(v):
    """numpy scalars and arrays as plain JSON values."""
    if isinstance(v, _np.generic):
        return v.item()
    if isinstance(v, _np.ndarray):
        return v.tolist()
    raise TypeError(f"cannot give {type(v).__name__} {v!r} to a config")


def _sets(set):
    """--set key=value strings from a mapping, a string or a sequence of strings."""
    if set is None:
        return []
    if isinstance(set, str):
        return [set]
    if isinstance(set, _Mapping):
        return [f"{k}={v if isinstance(v, str) else _json.dumps(v, default=_plain)}"
                for k, v in set.items()]
    out = list(set)
    for s in out:
        if not isinstance(s, str):
            raise TypeError(f"set: expected 'key.path=value' strings, got {s!r}")
    return out


def _history(call, *args, **kwargs):
    when = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    parts = [repr(a) for a in args] + [f"{k}={v!r}" for k, v in kwargs.items() if v is not None]
    return f"{when} python torsim.{call}({', '.join(parts)})"


def _dataset(raw):
    coords = {}
    for name, values, attrs in raw["coords"]:
        data = _np.array(values, dtype=object) if isinstance(values, list) else values
        coords[name] = _xr.Variable((name,), data, attrs)
    data_vars = {name: _xr.Variable(dims, data, attrs)
                 for name, dims, data, attrs in raw["variables"]}
    return _xr.Dataset(data_vars, coords=coords, attrs=raw["attrs"])


def run(config, set=None, output=None, controller=None):
    """Runs one simulation and returns it as an xarray.Dataset.

    config      a config file path, YAML text, or a mapping (a relative
                ``base:`` or ``plugin_path`` of text or a mapping is relative
                to the working directory)
    set         overrides, as the CLI's --set: {"t_end": 2, "contact.torsion.params.k_omega": 100}
                or ["t_end=2", ...]
    output      also write the run file (torsim-run/1) there
    controller  a controller written in Python instead of the config's plugin:
                a callable ``f(fingers, setpoint, object)`` or an object with
                such an ``evaluate`` method (and ``uses_object_sensing = True``
                to receive the object's state), returning a
                torsim.ControllerResult or the joint torques as an array (2, 3)

    The Dataset holds exactly what the run file holds: its variables,
    dimensions, coordinates and attributes. The time series are the run's own
    buffers (no copy). A run that stops early (contact lost, diverged) is
    returned with its ``status`` attribute, as the CLI writes it; a bad config
    raises ConfigError, a plugin that fails to load PluginError. The GIL is
    released while the run computes; Ctrl-C stops it (KeyboardInterrupt).
    """
    path, text, name = _source(config)
    sets = _sets(set)
    ctrl, sensing, ctrl_name = None, False, ""
    if controller is not None:
        ctrl = getattr(controller, "evaluate", controller)
        if not callable(ctrl):
            raise TypeError("controller: expected a callable f(fingers, setpoint, object) or an "
                            "object with an evaluate(fingers, setpoint, object) method")
        sensing = getattr(controller, "uses_object_sensing", False)
        sensing = bool(sensing() if callable(sensing) else sensing)
        ctrl_name = getattr(controller, "__qualname__", type(controller).__qualname__)
    hist = _history("run", config if not isinstance(config, _Mapping) else "<mapping>",
                    set=set or None, output=output,
                    controller=ctrl_name or None)
    raw = _torsim.run(path, text, name, sets, None if output is None else _os.fspath(output),
                      ctrl, sensing, ctrl_name, hist)
    return _dataset(raw)


class Simulation:
    """A run you advance in steps, read and change between them.

    sim = torsim.Simulation("configs/paper.yaml", set={"t_end": 4})
    while not sim.finished:
        s = sim.step(0.01)               # advance 10 ms (on the output grid)
        if s["strain_potential"].max() > 2e-3:
            sim.set_setpoint(torsion=[0, 0], ramp=0.2)
    ds = sim.dataset()                   # the samples so far, as torsim.run's Dataset

    config, set, controller  as for torsim.run (a Python controller, or the
                             config's plugin)

    Time advances on the output grid (output.dt): advance_to(t) stops at the
    last output time <= t, step(dt) is advance_to(time + dt). Stepping along
    the output grid is the whole run bit for bit (the run is computed by the
    same code on a thread that pauses after the asked time; the GIL is
    released while it computes; Ctrl-C stops at the next output time). A
    change between steps continues the run from the current sample:
    set_setpoint() is a step (or a ramp) of the schedule at the current time,
    set_controller() replaces the controller, set_state() the state; each
    books the jump of the energy as setpoint work, so the energy audit stays
    closed (set_state(setpoint_work=...) sets the work integral instead).
    """

    def __init__(self, config, set=None, controller=None):
        path, text, name = _source(config)
        ctrl, sensing, ctrl_name = _controller(controller)
        self._c = _torsim.Stepper(path, text, name, _sets(set), ctrl, sensing, ctrl_name)

    # ---- time
    @property
    def time(self):
        """The current output time [s]."""
        return self._c.time

    @property
    def end_time(self):
        """The config's t_end [s]."""
        return self._c.end_time

    @property
    def finished(self):
        """True once the run ended: t_end reached, or stopped early (see status)."""
        return self._c.finished

    @property
    def status(self):
        """ok while it runs and at t_end; contact_lost, diverged, failed when it stopped."""
        return self._c.status

    @property
    def status_message(self):
        return self._c.status_message

    @property
    def status_time(self):
        return self._c.status_time

    def reset(self):
        """Back to t = 0 with the config's schedule (setpoint changes dropped)."""
        self._c.reset()

    def advance_to(self, t):
        """Advances to the last output time <= t (t_end at most); returns the sample there."""
        self._c.advance_to(float(t))
        return self.sample

    def step(self, dt):
        """advance_to(time + dt); dt below output.dt still moves one output step."""
        dt = float(dt)
        if not dt > 0:
            raise ValueError(f"step: dt must be > 0 s, got {dt}")
        target = self.time + max(dt, self._c.output_dt)
        self._c.advance_to(target + 1e-9 * max(1.0, abs(target)))
        return self.sample

    # ---- what it holds
    @property
    def sample(self):
        """Every run-file variable at the current time: {name: float or ndarray}."""
        return self._c.sample()

    @property
    def state(self):
        """The state by name (copies): q (2, 3), object_position (3,), object_quaternion
        (4,), qdot (2, 3), object_velocity (3,), object_omega (3,), each contact model's
        state (normal_state, torsion_state, tangential_state: (2, n), when it has one),
        dissipated, setpoint_work."""
        return self._c.state()

    def set_state(self, values=None, **fields):
        """Sets the named state fields (the others kept), e.g. set_state(qdot=np.zeros((2, 3)));
        a field unknown, of the wrong shape or non-finite is an error naming it."""
        values = dict(values or {}, **fields)
        self._c.set_state(values)

    @property
    def setpoint(self):
        """The setpoint in force: position (3,), attitude, torsion (2), grasp_force."""
        return self._c.setpoint()

    def set_setpoint(self, position=None, attitude=None, torsion=None, grasp_force=None,
                     ramp=0.0, shape="linear"):
        """From now on these values (the others kept): a step, or a ramp of `ramp` s
        ('linear' or 'min-jerk'); later entries of the config's schedule still apply."""
        self._c.set_setpoint(position, attitude, torsion, grasp_force, float(ramp), str(shape))

    def set_controller(self, controller):
        """A Python controller (as torsim.run's controller=), a plugin block
        {"plugin": name, "params": {...}}, or None for the config's own."""
        if isinstance(controller, _Mapping):
            # JSON is YAML: the block goes through the config's strict loader
            self._c.set_controller(None, False, "", _json.dumps(dict(controller), default=_plain))
            return
        ctrl, sensing, ctrl_name = _controller(controller)
        self._c.set_controller(ctrl, sensing, ctrl_name, None)

    def dataset(self):
        """The samples so far as an xarray.Dataset, as torsim.run returns a run."""
        return _dataset(self._c.result())


from torsim.sensitivity import sensitivity  # noqa: E402


def _controller(controller):
    if controller is None:
        return None, False, ""
    ctrl = getattr(controller, "evaluate", controller)
    if not callable(ctrl):
        raise TypeError("controller: expected a callable f(fingers, setpoint, object) or an "
                        "object with an evaluate(fingers, setpoint, object) method")
    sensing = getattr(controller, "uses_object_sensing", False)
    sensing = bool(sensing() if callable(sensing) else sensing)
    name = getattr(controller, "__qualname__", type(controller).__qualname__)
    return ctrl, sensing, name


def expand_study(spec):
    """The runs a study would run, without running them: an xarray.Dataset
    along `run` with each swept key's value, `point` and, for combine: sobol,
    `sobol_matrix` and `sobol_row`."""
    path, text, name = _source(spec)
    raw = _torsim.expand_study(path if path is not None else "<study>", text)
    data = {"point": ("run", raw["point"])}
    if raw["combine"] == "sobol":
        data["sobol_matrix"] = ("run", raw["sobol_matrix"])
        data["sobol_row"] = ("run", raw["sobol_row"])
    for key, v in zip(raw["keys"], raw["values"]):
        data[key] = ("run", _np.asarray(v))
    ds = _xr.Dataset(data, coords={"run": raw["run"]})
    ds.attrs["swept"] = "\n".join(raw["keys"])
    ds.attrs["combine"] = raw["combine"]
    return ds


def study(spec, jobs=None, set=None, output=None, resume=False, shard=None,
          isolation="process", cache=None, run_timeout=None, run_memory=None,
          retry_failed=False, progress=None, quiet=True, round_command=None,
          refine_round=None):
    """Runs (or resumes) a parameter study and returns its torsim-study/1 file as a Dataset.

    spec        the study file (YAML, e.g. studies/smoke.yaml), YAML text or a
                mapping (a relative ``base:`` of text or a mapping is relative
                to the working directory)
    jobs        parallel workers (None: all cores)
    set         overrides of every run's config (not a swept key)
    output      the study file; None: a temporary file, loaded into memory and removed
    resume      finish an interrupted study (its OUTPUT.parts folder)
    shard       (K, N) or "K/N": only the runs with index % N == K - 1
    isolation   "process" (a crash or hang costs one run) or "thread"
    cache       a run cache folder (runs computed before are reused)
    run_timeout, run_memory  per-run limits [s], [MB] (isolation="process")
    retry_failed  with resume: run failed, crashed, timed-out runs again
    progress    the CLI's progress bar on stderr (None: when stderr is a terminal)
    round_command  combine: refine: a shell command run as ``CMD R`` before each
                round R, which puts the round's runs into ``cache`` (e.g. sharded
                ``refine_round`` tasks on a cluster); the round is then read from it
    refine_round   combine: refine: run only ``shard`` of round R's runs (the
                rounds before replayed from ``cache``): one task of a sharded round

    With ``output`` the Dataset is opened from the file (lazily, as xarray
    does); without, it is read into memory. Ctrl-C (or SIGTERM) stops the
    study after the runs in progress and raises KeyboardInterrupt; what is
    done is kept and ``resume=True`` finishes it.
    """
    path, text, name = _source(spec)
    spec = path if path is not None else "<study>"
    if output is None and resume:
        raise Error("resume=True needs the output file of the interrupted study")
    k, n = 1, 1
    if shard is not None:
        try:
            k, n = (int(x) for x in (shard.split("/") if isinstance(shard, str) else shard))
        except (ValueError, TypeError):
            raise Error(f"shard expects (K, N) or 'K/N', got {shard!r}") from None
    if refine_round is not None and (not isinstance(refine_round, int) or refine_round < 0):
        raise Error(f"refine_round expects a round 0, 1, ..., got {refine_round!r}")
    if progress is None:
        progress = not quiet and _sys.stderr.isatty()
    tmp = None
    out = output
    if out is None:
        tmp = _tempfile.mkdtemp(prefix="torsim-study-")
        stem = _os.path.splitext(_os.path.basename(spec))[0] if path is not None else "study"
        out = _os.path.join(tmp, stem + ".h5")
    out = _os.fspath(out)
    try:
        rep = _torsim.study(spec, text, out, 0 if jobs is None else int(jobs), _sets(set), bool(resume),
                            k, n, isolation, "" if cache is None else _os.fspath(cache),
                            -1.0 if run_timeout is None else float(run_timeout),
                            -1.0 if run_memory is None else float(run_memory),
                            bool(retry_failed), bool(progress), bool(quiet),
                            _history("study", spec, jobs=jobs, set=set, output=output,
                                     shard=shard),
                            "" if round_command is None else str(round_command),
                            -1 if refine_round is None else int(refine_round))
        if rep["interrupted"]:
            sig = {2: "SIGINT", 15: "SIGTERM"}.get(rep["signal"], "a signal")
            done = rep["run"] + rep["skipped"]
            where = f"kept in {out}.parts; torsim.study(..., resume=True) finishes it" \
                if output is not None else "a study without output= cannot be resumed"
            raise KeyboardInterrupt(f"torsim study {spec}: interrupted ({sig}) with {done} of "
                                    f"{rep['total']} runs done ({where})")
        if tmp is None:
            return open(out)
        with open(out) as ds:
            return ds.load()
    finally:
        if tmp is not None:
            _shutil.rmtree(tmp, ignore_errors=True)


def plugins(kind=None):
    """The plugins torsim finds, as `torsim plugins --json` lists them: each a dict
    (name, kind, version, file, summary, conflicts, params: name, type, unit,
    default, range [min, max] with None unbounded, or choices, doc)."""
    return _json.loads(_torsim.plugins_json(kind))["plugins"]


def plugin_kinds():
    """The plugin kinds, in torsim's order: each a dict (name, config_key, default, summary)."""
    return _json.loads(_torsim.plugins_json(None))["kinds"]


def plugin_failures():
    """The libraries on the plugin search path that could not be used, with the reason."""
    return _json.loads(_torsim.plugins_json())["failures"]


def load_config(config, set=None):
    """The fully resolved config (every value, defaults included) as a dict."""
    path, text, name = _source(config)
    return _torsim.load_config(path, text, name, _sets(set))


def run_variables():
    """The names of every variable a run can hold."""
    return _torsim.run_variable_names()


def standard_variables():
    """The `standard` variables (what a study records by default)."""
    return _torsim.standard_variables()


def view(file, output=None, run=None, fps=30, video=None, frames=None, size=(1280, 720)):
    """Writes the self-contained HTML replay of a run file (or of run `run` of a
    study file), as `torsim view` does; returns the page's path. Default output:
    the file with .html. `run` may also be a list of runs or "all" (at most
    100): one page holding them, the run shown picked by its #run=K. With
    `video` (a .mp4) or `frames` (a folder), the page of one run is also filmed
    in headless Chromium, one frame per 1/fps simulated seconds, at `size`
    (width, height) pixels, as `torsim view --video`."""
    runs, all_runs, one = [], False, -1
    if isinstance(run, str):
        if run != "all":
            raise ValueError(f"run must be a run index, a list of them or 'all', got {run!r}")
        all_runs = True
    elif run is not None and not isinstance(run, (int, _numbers.Integral)):
        runs = [int(k) for k in run]
    elif run is not None:
        one = int(run)
    if (all_runs or runs) and (video is not None or frames is not None):
        raise Error("video= and frames= film one run: give run=K")
    r = _torsim.view(_os.fspath(file), "" if output is None else _os.fspath(output), one,
                     float(fps), runs, all_runs)
    if video is not None or frames is not None:
        w, h = size
        _torsim.film(r["output"], "" if video is None else _os.fspath(video),
                     "" if frames is None else _os.fspath(frames), int(w), int(h), float(fps))
    return r["output"]


_SCHEMAS = ("torsim-run/1", "torsim-study/1")


def open(file):  # noqa: A001 (torsim.open, like xarray.open_dataset)
    """Opens a torsim run or study file as an xarray.Dataset (h5netcdf)."""
    file = _os.fspath(file)
    if not _os.path.isfile(file):
        raise FileNotFoundError(f"{file}: no such file")
    try:
        ds = _xr.open_dataset(file, engine="h5netcdf")
    except Exception as e:  # not HDF5, or not netCDF-like
        raise Error(f"{file} is not a torsim file ({type(e).__name__}: {e})") from None
    schema = ds.attrs.get("schema")
    if schema not in _SCHEMAS:
        ds.close()
        raise Error(f"{file} is not a torsim file (its schema attribute is {schema!r}, "
                    f"expected one of {', '.join(_SCHEMAS)})")
    return ds
