"""torsim.Simulation: a run advanced in steps is the whole run, bit for bit;
changes between steps (setpoint, controller, state) equal the whole run that
makes them through its schedule, or keep the energy audit closed; the state
set is the state read; bad state, setpoints and steps are errors naming the
field."""
import threading
import time

import numpy as np
import pytest

import torsim
from conftest import PAPER, SRC

CONSISTENT = str(SRC / "configs" / "paper-consistent.yaml")
# rk4 at a step that divides the output grid: the state at an output time is a
# step's end, as at a breakpoint of the schedule (no dense-output interpolant).
RK4 = {"integrator": {"plugin": "rk4", "params": {"dt": 1e-4}}}


def stacked(samples, name):
    return np.stack([np.asarray(s[name]) for s in samples])


def assert_identical(samples, ds):
    names = [n for n in ds.data_vars if "time" in ds[n].dims]
    assert len(names) > 40
    for n in names:
        a, b = stacked(samples, n), ds[n].values
        assert a.shape == b.shape and np.array_equal(a, b, equal_nan=True), n


def test_stepping_at_the_output_times_is_the_whole_run_bit_for_bit():
    ds = torsim.run(PAPER)
    sim = torsim.Simulation(PAPER)
    assert sim.time == 0 and not sim.finished
    samples = [sim.sample]
    for t in ds.time.values[1:]:
        samples.append(sim.advance_to(t))
    assert sim.finished and sim.status == "ok" and sim.time == 10
    assert_identical(samples, ds)
    # and the stepper's own Dataset is the run's
    d2 = sim.dataset()
    for n in ds.data_vars:
        if "time" in ds[n].dims:
            assert np.array_equal(ds[n].values, d2[n].values, equal_nan=True), n


@pytest.mark.parametrize("shape", ["sphere", "cylinder"])
def test_stepping_on_a_curved_object_is_the_whole_run_bit_for_bit(shape):
    # the curved contact geometry (object.shape) steps as it runs
    config = str(SRC / "configs" / f"paper-{shape}.yaml")
    ds = torsim.run(config, set={"t_end": 2})
    sim = torsim.Simulation(config, set={"t_end": 2})
    samples = [sim.sample] + [sim.advance_to(t) for t in ds.time.values[1:]]
    assert sim.finished and sim.status == "ok"
    assert_identical(samples, ds)


def test_a_slipping_run_stepped_through_its_located_switches_is_the_whole_run_bit_for_bit():
    # radau5 ends steps at the sliders' switches and holds their branches
    # (integrator.hpp): stepping, and stepping again after reset(), is the run.
    ramps = str(SRC / "configs" / "paper-ramps.yaml")
    slip = {"contact.tangential.plugin": "elasto-plastic", "contact.friction.mu": 1, "t_end": 4,
            "integrator": {"plugin": "radau5", "params": {"rtol": 1e-6, "atol": 1e-9}}}
    ds = torsim.run(ramps, set=slip)
    assert ds.attrs["integrator_events"] > 10
    sim = torsim.Simulation(ramps, set=slip)
    for again in (False, True):
        if again:
            sim.reset()
        samples = [sim.sample]
        for t in ds.time.values[1:]:
            samples.append(sim.advance_to(t))
        assert sim.finished and sim.status == "ok"
        assert_identical(samples, ds)


def test_steps_of_10_ms_give_the_runs_samples_at_those_times():
    ds = torsim.run(PAPER, set={"t_end": 2})
    sim = torsim.Simulation(PAPER, set={"t_end": 2})
    got = [sim.sample]
    while not sim.finished:
        got.append(sim.step(0.01))
    times = np.array([0.0] + [0.01 * k for k in range(1, 201)])
    sel = ds.sel(time=times, method="nearest")
    assert np.allclose(sel.time.values, times, atol=1e-12)
    assert np.array_equal(stacked(got, "q"), sel.q.values)
    assert np.array_equal(stacked(got, "strain_potential"), sel.strain_potential.values)
    # reset: the same run again from t = 0
    sim.reset()
    assert sim.time == 0 and not sim.finished
    assert np.array_equal(sim.advance_to(0.5)["q"], ds.q.sel(time=0.5).values)


def test_a_setpoint_set_while_stepping_is_the_whole_run_with_that_schedule_step():
    base = {**RK4, "t_end": 2.5, "task.schedule": [{"t": 1.0, "position_offset": [0.005, 0.01, 0]}]}
    step = {"t": 1.5, "torsion": [0.3, -0.3], "ramp": 0.2, "shape": "min-jerk"}
    whole = torsim.run(PAPER, set={**base, "task.schedule": base["task.schedule"] + [step]})
    sim = torsim.Simulation(PAPER, set=base)
    samples = [sim.sample]
    for t in whole.time.values[1:]:
        if abs(t - 1.5) < 1e-12:
            samples.append(sim.advance_to(t))
            sim.set_setpoint(torsion=[0.3, -0.3], ramp=0.2, shape="min-jerk")
            samples[-1] = sim.sample  # taken again with the new setpoint, as the run takes it
            continue
        samples.append(sim.advance_to(t))
    assert_identical(samples, whole)
    assert sim.setpoint["torsion"] == (0.3, -0.3)


def test_the_same_controller_set_again_changes_nothing():
    ds = torsim.run(PAPER, set={**RK4, "t_end": 2})
    sim = torsim.Simulation(PAPER, set={**RK4, "t_end": 2})
    sim.advance_to(1.2)
    sim.set_controller({"plugin": "paper"})
    sim.advance_to(2)
    for n in ("q", "object_position", "strain_potential", "energy", "setpoint_work"):
        assert np.array_equal(np.asarray(sim.sample[n]), ds[n].values[-1]), n


def test_changes_keep_the_energy_audit_closed():
    # paper-consistent closes the audit; a push of the fingertips into the
    # cube (joint angles: the rolling constraint A v = 0 is on velocities, so
    # it still holds), a new controller and a setpoint step are each booked as
    # work. (A change of velocities that breaks A v = 0 is pulled back by the
    # constraint's stabilization, which dissipates off the books.)
    sim = torsim.Simulation(CONSISTENT, set={"t_end": 3})
    sim.advance_to(0.8)
    e0 = sim.sample["energy"]
    q = sim.state["q"]
    q[:, 1] += [-2e-3, 2e-3]
    sim.set_state(q=q)
    assert sim.sample["energy"] > e0 + 1e-6               # the push stored energy
    assert abs(sim.sample["audit_residual"]) < 1e-12      # booked as work
    sim.advance_to(1.5)
    sim.set_controller({"plugin": "paper", "params": {"kp_alpha": 0.3}})
    sim.advance_to(2.0)
    sim.set_setpoint(grasp_force=0.8)
    while not sim.finished:
        sim.step(0.05)
    ds = sim.dataset()
    assert sim.status == "ok"
    audit = np.abs(ds.audit_residual.values).max()
    assert audit < 1e-10 * ds.energy.values[0], audit  # as the whole run closes it


def test_a_state_set_then_read_back_is_the_same():
    sim = torsim.Simulation(PAPER, set={"t_end": 1})
    sim.advance_to(0.3)
    st = sim.state
    s = sim.sample
    assert set(st) == {"q", "object_position", "object_quaternion", "qdot", "object_velocity",
                       "object_omega", "torsion_state", "dissipated", "setpoint_work"}
    for k in ("q", "qdot", "object_position", "object_quaternion", "object_velocity", "object_omega"):
        assert np.array_equal(st[k], s[k]), k
    st["q"][0, 2] += 0.01
    st["object_position"][1] += 1e-5
    sim.set_state(st)
    back = sim.state
    for k in st:
        if k != "setpoint_work":  # the change of energy is booked there
            assert np.array_equal(np.asarray(back[k]), np.asarray(st[k])), k
    assert np.array_equal(sim.sample["q"], st["q"])
    sim.set_state(setpoint_work=0.25)
    assert sim.state["setpoint_work"] == 0.25
    assert sim.time == pytest.approx(0.3)


@pytest.mark.parametrize("fields, words", [
    ({"q": np.zeros(3)}, "set_state: q must have shape (2, 3), got (3,)"),
    ({"qq": 1.0}, "set_state: no state field 'qq' (the fields: q, object_position"),
    ({"object_quaternion": [1, 0, 0, 0.5]}, "object_quaternion must have norm 1"),
    ({"qdot": np.full((2, 3), np.inf)}, "set_state: qdot has a non-finite entry"),
    ({"torsion_state": "x"}, "set_state: torsion_state must be numbers"),
])
def test_an_invalid_state_names_the_field(fields, words):
    sim = torsim.Simulation(PAPER, set={"t_end": 1})
    sim.step(0.1)
    before = sim.state
    with pytest.raises(torsim.Error, match=words.replace("(", r"\(").replace(")", r"\)")):
        sim.set_state(fields)
    after = sim.state  # nothing changed
    assert all(np.array_equal(np.asarray(before[k]), np.asarray(after[k])) for k in before)
    sim.step(0.1)


@pytest.mark.parametrize("kwargs, words", [
    ({"torsion": [1.0]}, "set_setpoint: torsion must be 2 numbers"),
    ({"position": [0, 1]}, "set_setpoint: position must be 3 numbers"),
    ({"grasp_force": -1}, r"set_setpoint: grasp_force must be >= 0 \[N\]"),
    ({"attitude": float("nan")}, "set_setpoint: attitude must be finite"),
    ({"attitude": "x"}, "set_setpoint: attitude must be a number"),
    ({"ramp": -1}, r"set_setpoint: ramp must be in \[0, 1e6\] s"),
    ({"torsion": [0, 0], "shape": "cubic"}, "shape must be 'linear' or 'min-jerk'"),
])
def test_an_invalid_setpoint_names_the_field(kwargs, words):
    sim = torsim.Simulation(PAPER, set={"t_end": 1})
    with pytest.raises(torsim.Error, match=words):
        sim.set_setpoint(**kwargs)


def test_steps_past_the_end_and_bad_steps_are_errors():
    sim = torsim.Simulation(PAPER, set={"t_end": 0.05})
    with pytest.raises(ValueError, match="dt must be > 0"):
        sim.step(0)
    sim.advance_to(100)
    assert sim.finished and sim.time == pytest.approx(0.05)
    with pytest.raises(torsim.Error, match=r"the run has ended at t = 0.05.*reset\(\)"):
        sim.step(0.01)
    with pytest.raises(torsim.Error, match="the run has ended"):
        sim.set_setpoint(torsion=[0, 0])
    lost = torsim.Simulation(PAPER, set={"t_end": 1, "task.schedule": [{"t": 0.1, "grasp_force": 0}]})
    lost.advance_to(1)
    assert lost.finished and lost.status == "contact_lost" and lost.time < 1
    with pytest.raises(torsim.ConfigError):
        torsim.Simulation(PAPER, set={"t_end": -1})
    sim.reset()
    with pytest.raises(torsim.Error):
        sim.set_controller({"plugin": "no-such-controller"})
    sim.step(0.01)  # still running as before


def test_a_python_controller_between_steps_and_its_traceback():
    sim = torsim.Simulation(PAPER, set={"t_end": 1})
    sim.advance_to(0.2)
    calls = []

    def damped(fingers, sp, obj):
        calls.append(1)
        return np.array([-0.05 * f.qdot for f in fingers])

    sim.set_controller(damped)
    sim.advance_to(0.25)
    assert calls and sim.status == "ok"
    sim.set_controller(None)  # the config's own again

    def broken(fingers, sp, obj):
        return fingers.nope

    with pytest.raises(AttributeError, match="nope") as e:
        torsim.Simulation(PAPER, set={"t_end": 1}, controller=broken)
    assert "broken" in "".join(__import__("traceback").format_tb(e.tb))


def test_python_keeps_running_while_it_steps():
    sim = torsim.Simulation(PAPER)
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.002)

    th = threading.Thread(target=tick)
    th.start()
    t0 = time.perf_counter()
    sim.advance_to(10)
    wall = time.perf_counter() - t0
    done.set()
    th.join()
    assert sim.finished
    inside = [t for t in ticks if t0 <= t <= t0 + wall]
    assert len(inside) >= 0.3 * wall / 0.002, (len(inside), wall)
