"""A controller written in Python drives the run as a plugin would: the Python
port of the `paper` controller reproduces the C++ plugin's run."""
import json

import numpy as np
import pytest

import torsim
from torsim.controllers import PaperController
from conftest import PAPER

SHORT = {"t_end": 1.5}


def test_the_python_port_reproduces_the_cpp_paper_controller():
    cpp = torsim.run(PAPER, set=SHORT)
    py = torsim.run(PAPER, set=SHORT, controller=PaperController())
    assert py.attrs["status"] == "ok"
    assert py.attrs["integrator_steps"] == cpp.attrs["integrator_steps"]
    for name in cpp.data_vars:
        x, y = cpp[name].values, py[name].values
        scale = max(np.max(np.abs(x)), 1e-300)
        # the same arithmetic in another language: equal to round-off
        assert np.max(np.abs(x - y)) <= 1e-12 * scale, (name, np.max(np.abs(x - y)), scale)
    # the energy audit closes the same way (potential, dissipation, potential_rate)
    assert abs(py.attrs["max_audit_residual"] - cpp.attrs["max_audit_residual"]) < 1e-12
    ctrl = {p["kind"]: p for p in json.loads(py.attrs["plugins"])}["controller"]
    assert ctrl["name"] == "python:PaperController" and ctrl["file"] == "python"
    assert "plugin: python:PaperController" in py.attrs["config_yaml"]


def test_a_callable_returning_torques_is_a_controller():
    law = PaperController()
    seen = []

    def torques_only(fingers, setpoint, obj):
        seen.append((fingers[0].q.shape, fingers[1].J0.shape, setpoint.grasp_force, obj))
        return law.evaluate(fingers, setpoint, obj).u

    ds = torsim.run(PAPER, set={"t_end": 0.2}, controller=torques_only)
    assert ds.attrs["status"] == "ok"
    assert seen[0] == ((3,), (3, 3), 0.5, None)
    # same torques without the potential: the motion is the paper's...
    ref = torsim.run(PAPER, set={"t_end": 0.2})
    np.testing.assert_allclose(ds["q"].values, ref["q"].values, rtol=0, atol=1e-12)
    # ...but the energy audit cannot close without the controller's potential
    assert ds.attrs["max_audit_residual"] > 20 * ref.attrs["max_audit_residual"]


def test_object_sensing_is_given_only_when_declared():
    got = []

    class Sensing(PaperController):
        uses_object_sensing = True

        def evaluate(self, fingers, sp, obj):
            got.append(obj)
            return super().evaluate(fingers, sp, obj)

    torsim.run(PAPER, set={"t_end": 0.01}, controller=Sensing())
    assert got and all(o is not None for o in got)
    assert got[0].position.shape == (3,) and got[0].R.shape == (3, 3)


def test_an_exception_in_the_controller_is_raised_as_it_was():
    class Boom(Exception):
        pass

    calls = []

    def bad(fingers, sp, obj):
        calls.append(1)
        if len(calls) > 5:
            raise Boom("my controller's bug")
        return np.zeros((2, 3))

    with pytest.raises(Boom, match="my controller's bug") as e:
        torsim.run(PAPER, set={"t_end": 1}, controller=bad)
    assert any(f.name == "bad" for f in e.traceback), "the traceback reaches the controller"


def test_an_exception_at_the_first_call_is_raised_as_it_was():
    # The first call (the initial sample, t = 0) is outside the integration:
    # its exception too keeps its type, message and traceback (issue 36).
    def typo(fingers, sp, obj):
        return fingers.no_such_attribute

    with pytest.raises(AttributeError, match="no_such_attribute") as e:
        torsim.run(PAPER, set={"t_end": 0.1}, controller=typo)
    assert any(f.name == "typo" for f in e.traceback), "the traceback reaches the controller"


def test_a_bad_return_value_is_a_PluginError_naming_the_controller():
    # a value that is not torques at all: the run cannot start
    with pytest.raises(torsim.PluginError, match="returned neither"):
        torsim.run(PAPER, set={"t_end": 0.1}, controller=lambda f, s, o: [1.0, 2.0])


def test_a_non_finite_output_is_status_failed_wherever_it_appears():
    # at t = 0 (the first sample), as a plugin's NaN in the CLI: status failed, named
    ds = torsim.run(PAPER, set={"t_end": 0.1}, controller=nan_torques)
    assert ds.attrs["status"] == "failed" and ds.attrs["status_time"] == 0
    assert "controller plugin 'python:nan_torques' returned u (finger 1's joint torques) = nan" \
        in ds.attrs["status_message"], ds.attrs["status_message"]
    # later, the same
    law, calls = PaperController(), []

    def nan_later(fingers, sp, obj):
        calls.append(1)
        r = law.evaluate(fingers, sp, obj)
        return np.full((2, 3), np.nan) if len(calls) > 100 else r

    ds = torsim.run(PAPER, set={"t_end": 0.5}, controller=nan_later)
    assert ds.attrs["status"] == "failed"
    assert "nan_later' returned u (finger 1's joint torques) = nan" \
        in ds.attrs["status_message"], ds.attrs["status_message"]
    assert 0 < ds.attrs["status_time"] < 0.5


def nan_torques(fingers, sp, obj):
    return np.full((2, 3), np.nan)
