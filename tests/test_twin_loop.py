"""The twin's hardware loop and the hardware-stage protocols (issue 30, section 1)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from vimppi_controller import model as m
from vimppi_controller.config import ConfigError
from vimppi_controller.harness.simulator import FloatParams, rk4_step
from vimppi_controller.twin.loop import HardwareLoop, LoopSettings
from vimppi_controller.twin.model import (
    POSITION_QUANTUM,
    VELOCITY_QUANTUM,
    Actuation,
    Sensing,
    Timing,
    TwinModel,
    lagged_rk4_step,
    quantise,
    twin_from_dict,
)
from vimppi_controller.twin.protocols import (
    ResetSettings,
    icra2025_hardware,
    iros2024_hardware,
)


class Recorder:
    """Returns a fixed torque and records every call's (t, x)."""

    def __init__(self, u=(0.0, 0.0)):
        self.u = np.asarray(u, dtype=float)
        self.calls: list[tuple[float, np.ndarray]] = []

    def get_control_output(self, x, t=None):
        self.calls.append((float(t), np.array(x)))
        return self.u.copy()

    get_control_output_ = get_control_output


def exact_twin(**actuation) -> TwinModel:
    """model_1.0, exact sensing, no bus time: only what a test sets."""
    return TwinModel(
        name="exact",
        actuation=Actuation(**actuation),
        sensing=Sensing(position_quantum=0.0, velocity="exact"),
        timing=Timing(comm_time=0.0),
    )


# -- the twin's description ------------------------------------------------------------
def test_twin_yaml_round_trip_and_errors(tmp_path):
    twin = TwinModel(
        name="t",
        plant={"cf1": 0.05},
        actuation=Actuation(transport_delay=0.001, lag=0.004),
        uncertainty={"plant.cf1": 0.01, "actuation.lag": 0.001},
    )
    path = twin.save(tmp_path / "t.yaml")
    with pytest.raises(FileExistsError, match="--force"):
        twin.save(path)
    from vimppi_controller.twin.model import load_twin

    back = load_twin(path)
    assert back == twin
    assert back.plant["cf1"] == 0.05 and back.plant["m1"] == TwinModel().plant["m1"]
    with pytest.raises(ConfigError, match=r"unknown key.*valid keys"):
        twin_from_dict({"plant": {"cf3": 1.0}})
    with pytest.raises(ConfigError, match="sensing: unknown key"):
        twin_from_dict({"sensing": {"noise": 1.0}})
    with pytest.raises(ConfigError, match="velocity 'kalman' is unknown"):
        twin_from_dict({"sensing": {"velocity": "kalman"}})
    with pytest.raises(ConfigError, match="unknown twin parameter"):
        twin_from_dict({"uncertainty": {"plant.mass": 0.1}})
    with pytest.raises(ConfigError, match="neither a file nor a shipped twin"):
        load_twin("no_such_twin")


def test_draws_follow_the_uncertainty():
    twin = TwinModel(uncertainty={"plant.cf1": 0.02, "actuation.lag": 0.001})
    draws = [twin.draw(i) for i in range(400)]
    cf = np.array([d.plant["cf1"] for d in draws])
    lag = np.array([d.actuation.lag for d in draws])
    assert abs(cf.mean() - 0.16) < 0.004 and abs(cf.std() - 0.02) < 0.003
    assert np.all(lag >= 0.0)  # clipped at zero from below
    assert draws[3] == twin.draw(3)  # same seed, same robot
    assert all(d.plant["m1"] == twin.plant["m1"] for d in draws)  # the rest is unchanged


def test_quantise_uses_the_driver_grid():
    # a resting joint reads +-q/2, as every IROS 2024 record starts
    assert quantise(0.0, POSITION_QUANTUM) == pytest.approx(-POSITION_QUANTUM / 2)
    assert quantise(1e-5, POSITION_QUANTUM) == pytest.approx(-POSITION_QUANTUM / 2)
    assert quantise(POSITION_QUANTUM * 0.6, POSITION_QUANTUM) == pytest.approx(POSITION_QUANTUM / 2)
    assert quantise(0.1, VELOCITY_QUANTUM) == pytest.approx(0.0934066, abs=1e-6)
    assert quantise(0.123, 0.0) == 0.123


def test_lagged_step_is_rk4_without_lag_and_exponential_with_it():
    p = FloatParams(m.plant_params(dict(TwinModel().plant)))
    x = (0.3, -0.2, 1.0, -2.0)
    x1, tau1 = lagged_rk4_step(p, x, (0.0, 0.0), (1.0, -0.5), 0.0, 1e-3)
    assert x1 == rk4_step(p, x, 1.0, -0.5, 1e-3)
    assert tau1 == (1.0, -0.5)
    _, tau2 = lagged_rk4_step(p, x, (0.0, 0.0), (1.0, -0.5), 0.005, 1e-3)
    assert tau2[0] == pytest.approx(1.0 - math.exp(-0.2))
    assert tau2[1] == pytest.approx(-0.5 * (1.0 - math.exp(-0.2)))


# -- the loop's timing -----------------------------------------------------------------
@pytest.mark.parametrize("period", [0.002, 0.005])
def test_the_controller_runs_at_its_period(period):
    rec = Recorder()
    res = HardwareLoop(exact_twin(), LoopSettings(period=period, t_final=0.1, latency=0.0003)).run(
        rec
    )
    t = np.array([c[0] for c in rec.calls])
    assert np.allclose(np.diff(t), period)
    assert len(t) == math.ceil(0.1 / period - 1e-9)
    assert res.late_steps == 0
    # the file layout: one row per call, T the calls' times
    assert np.allclose(res.T, t) and len(res.U_con) == len(res.T) == len(res.X_meas)


def test_a_slow_controller_makes_the_loop_late():
    rec = Recorder()
    twin = TwinModel(sensing=Sensing(velocity="exact"), timing=Timing(comm_time=0.0002))
    res = HardwareLoop(twin, LoopSettings(period=0.005, t_final=0.1, latency=0.007)).run(rec)
    t = np.array([c[0] for c in rec.calls])
    assert np.allclose(np.diff(t), 0.007 + 2 * 0.0002)
    assert res.late_steps == len(t)


def test_the_controller_sees_the_previous_steps_replies():
    rec = Recorder(u=(2.0, 0.0))
    twin = exact_twin()
    res = HardwareLoop(twin, LoopSettings(period=0.002, t_final=0.05, latency=0.0)).run(rec)
    for k, (_, x) in enumerate(rec.calls):
        assert np.array_equal(x, res.X_meas[k])
    # with no latency, no bus time and exact sensing a reply holds the state at the send
    # of its step, which is the state at the start of the step
    assert np.allclose(res.X_meas[1:], res.X_true[:-1], atol=1e-12)


def test_the_command_acts_after_latency_and_transport_delay():
    """A torque step from rest: the joint stays put until latency + transport has passed."""
    dt, latency, transport = 0.002, 0.0008, 0.0005
    rec = Recorder(u=(3.0, 0.0))
    # frictionless, so that the 0.5 ms RK4 sub-steps are exact to 1e-9 (the timing is tested)
    twin = dataclasses.replace(
        exact_twin(transport_delay=transport),
        plant={**TwinModel().plant, "cf1": 0.0, "cf2": 0.0},
    )
    loop = HardwareLoop(twin, LoopSettings(period=dt, t_final=0.02, latency=latency))
    res = loop.run(rec)
    # replay: the same plant, torque 0 until latency + transport, then 3 N m
    p = twin.float_params()
    x, t, h = (0.0, 0.0, 0.0, 0.0), 0.0, 1e-5
    onset = latency + transport
    while t < res.T[5] - 1e-12:
        step = min(h, res.T[5] - t)
        u = 3.0 if t >= onset - 1e-12 else 0.0
        if t < onset < t + step:
            step = onset - t
        x = rk4_step(p, x, u, 0.0, step)
        t += step
    assert np.allclose(res.X_true[5], x, rtol=0, atol=1e-9)
    # and the same run with the command at once moves further
    res0 = HardwareLoop(exact_twin(), LoopSettings(period=dt, t_final=0.02, latency=0.0)).run(
        Recorder(u=(3.0, 0.0))
    )
    assert res0.X_true[5][0] > res.X_true[5][0] > 0.0


def test_measured_latency_is_charged():
    class Slow(Recorder):
        def get_control_output(self, x, t=None):
            end = __import__("time").perf_counter() + 0.003
            while __import__("time").perf_counter() < end:
                pass
            return super().get_control_output(x, t)

    res = HardwareLoop(exact_twin(), LoopSettings(period=0.002, t_final=0.05)).run(Slow())
    assert np.all(res.latencies_s >= 0.003)
    assert res.late_steps == len(res.latencies_s)
    assert np.all(np.diff(res.T) >= 0.003)


# -- sensing ---------------------------------------------------------------------------
def test_backward_difference_velocities_of_quantised_angles():
    twin = TwinModel(sensing=Sensing(velocity="backward_difference"))
    res = HardwareLoop(twin, LoopSettings(period=0.002, t_final=0.3, latency=0.0001)).run(
        Recorder(u=(1.5, 0.3))
    )
    q = res.X_meas[:, :2]
    # every angle on the driver's grid
    k = q / POSITION_QUANTUM + 0.5
    assert np.allclose(k, np.round(k), atol=1e-6)
    v = np.diff(q, axis=0) / np.diff(res.T)[:, None]
    assert np.allclose(res.X_meas[1:, 2:], v, rtol=0, atol=1e-12)
    # quantised, not white: the velocities take few distinct values per step size
    assert len(np.unique(np.round(res.X_meas[1:20, 2], 9))) < 20


def test_motor_estimate_is_quantised_and_saturates():
    twin = TwinModel(plant={"cf1": 0.0, "cf2": 0.0, "b1": 0.0, "b2": 0.0})
    res = HardwareLoop(
        twin,
        LoopSettings(period=0.002, t_final=3.0, latency=0.0001, safety_position_limit=math.inf),
    ).run(Recorder(u=(6.0, 6.0)))
    v = res.X_meas[:, 2:]
    k = v / VELOCITY_QUANTUM + 0.5
    assert np.allclose(k, np.round(k), atol=1e-6)
    assert np.max(np.abs(v)) <= 22.5 + VELOCITY_QUANTUM
    assert np.max(np.abs(res.X_true[:, 2:])) > 25.0  # the truth spins faster than it reads


def test_safety_stop_on_the_measured_angle():
    res = HardwareLoop(TwinModel(), LoopSettings(period=0.002, t_final=10.0, latency=0.0001)).run(
        Recorder(u=(6.0, 6.0))
    )
    assert res.safety_stop is not None and res.safety_stop < 10.0
    assert res.T[-1] < res.safety_stop
    # the motor estimate saturates at 22.5 rad/s, so it is the angle that stops the run
    assert np.max(np.abs(res.X_meas[:, :2])) <= 4 * math.pi


# -- the protocols ---------------------------------------------------------------------
def reset_rows(run) -> np.ndarray:
    """Rows of a run's record whose command came from the reset PID."""
    T = run.loop.T
    rows = np.zeros(len(T), bool)
    for a, b in run.wrapper.disturbance_intervals:
        rows |= np.greater_equal(T, a) & np.less(T, math.inf if b is None else b)
    return rows


def test_icra_schedule_is_the_official_draw():
    proto = icra2025_hardware(exact_twin(), period=0.002, latency=1e-4, t_final=60.0)
    run = proto.run(Recorder(), "pendubot", 3)
    rng = np.random.RandomState(3)
    states = rng.uniform(0.0, 2.0 * np.pi, (101, 4)) - np.pi
    times = np.linspace(60 / 11, 60 - 60 / 11, 10) + 2.0 * (rng.rand(10) - 0.5)
    sched = run.wrapper.schedule
    assert np.array_equal(sched.reset_times, times)
    assert np.array_equal(sched.reset_states[:, :2], states[:, :2])
    assert np.all(sched.reset_states[:, 2:] == 0)
    w = run.wrapper
    scheduled = [iv for iv, c in zip(w.disturbance_intervals, w.reset_causes, strict=True)]
    scheduled = [iv for iv, c in zip(scheduled, w.reset_causes, strict=True) if c == "schedule"]
    starts = [iv[0] for iv in scheduled]
    assert len(starts) == 10
    if "limit" in w.reset_causes:  # the later ones are pushed back: compare the earlier ones
        n = sum(1 for c in w.reset_causes[: w.reset_causes.index("limit")] if c == "schedule")
        starts, times, scheduled = starts[:n], times[:n], scheduled[:n]
    assert np.allclose(starts, times, atol=0.0021)  # the first call at or after each time
    ends = [iv[1] for iv in scheduled]
    assert np.allclose(np.subtract(ends, starts), 1.0, atol=0.0041)  # resets of 1.0 s


def test_icra_reset_pid_gains_cap_and_gravity():
    proto = icra2025_hardware(exact_twin(), period=0.002, latency=1e-4)
    rec = Recorder()
    run = proto.run(rec, "pendubot", 0)
    w = run.wrapper
    r = ResetSettings()
    assert (w.pid_controller.kp, w.pid_controller.ki, w.pid_controller.kd) == (2.0, 0.0, 0.3)
    assert w.pid_controller.pos_contribution_limit == (3.0, 3.0)
    assert w.reset_length == r.reset_length == 1.0
    # during a reset both motors act, beyond the rules' 0.5 N m on the passive joint
    L = run.loop
    in_reset = reset_rows(run)
    assert np.max(np.abs(L.U_con[in_reset, 1])) > 0.5
    assert np.all(L.U_con[~in_reset] == 0.0)  # the recorder's zero torque outside
    # the first reset call: no D term yet (the PID needs three errors), the P term
    # 2 (goal - q) capped at 3 N m per joint, plus the gravity compensation of model_1.0
    start = w.disturbance_intervals[0][0]
    k = int(np.flatnonzero(np.equal(L.T, start))[0])
    q = L.X_meas[k, :2]
    goal = w.schedule.reset_states[0, :2]
    grav = np.asarray(m.gravity_vector(m.plant_params(dict(TwinModel().plant)), L.X_meas[k]))
    expected = np.clip(np.clip(2.0 * (goal - q), -3.0, 3.0) - grav, -6.0, 6.0)
    assert np.allclose(L.U_con[k], expected, atol=1e-12)


def test_limit_resets_push_the_later_resets_back():
    twin = TwinModel(plant={"cf1": 0.0, "cf2": 0.0, "b1": 0.0, "b2": 0.0})
    proto = icra2025_hardware(twin, period=0.002, latency=1e-4, t_final=20.0)
    run = proto.run(Recorder(u=(6.0, 0.0)), "pendubot", 1)
    w = run.wrapper
    assert "limit" in w.reset_causes
    first_limit = w.reset_causes.index("limit")
    n_limit_before = {i: w.reset_causes[:i].count("limit") for i, c in enumerate(w.reset_causes)}
    scheduled = [iv for iv, c in zip(w.disturbance_intervals, w.reset_causes, strict=True)]
    k = 0
    for i, cause in enumerate(w.reset_causes):
        if cause != "schedule":
            continue
        if i > first_limit:
            shift = 1.0 * n_limit_before[i]
            assert scheduled[i][0] >= w.schedule.reset_times[k] + shift - 1e-9
            assert scheduled[i][0] < w.schedule.reset_times[k] + shift + 0.0021
        k += 1
    assert run.events()["limit_resets"] == w.reset_causes.count("limit")


def test_the_passive_joint_is_held_to_half_a_newton_metre():
    proto = icra2025_hardware(exact_twin(), period=0.002, latency=1e-4, t_final=3.0)
    run = proto.run(Recorder(u=(4.0, 2.0)), "pendubot", 0)
    L = run.loop
    free = ~reset_rows(run)
    assert np.max(np.abs(L.U_con[free, 1])) == pytest.approx(0.5)
    assert np.max(np.abs(L.U_con[free, 0])) == pytest.approx(4.0)
    ev = run.events()
    assert ev["rules_clipped_calls"] == np.count_nonzero(free)
    assert ev["passive_torque_max_nm"] == pytest.approx(0.5)
    run = iros2024_hardware(exact_twin(), period=0.002, latency=1e-4, t_final=1.0).run(
        Recorder(u=(0.3, -9.0)), "acrobot", 0
    )
    assert np.max(np.abs(run.loop.U_con[:, 0])) == pytest.approx(0.3)  # passive within 0.5
    assert np.max(np.abs(run.loop.U_con[:, 1])) == pytest.approx(6.0)  # active clipped at 6


def test_iros_pulses_are_added_to_the_sent_command():
    proto = iros2024_hardware(exact_twin(), period=0.002, latency=1e-4)
    run = proto.run(Recorder(), "acrobot", 4)
    P = run.loop.U_pert
    info = run.pulses
    assert np.array(info["mu"]).shape == (2, 2)
    amp = np.abs(np.array(info["amplitude"]))
    assert np.all((amp >= 0.5) & (amp <= 0.75))
    assert 0.45 < np.max(np.abs(P)) <= 0.75
    # the plant moved although the controller commanded nothing
    assert np.max(np.abs(run.loop.X_true[:, 0])) > 1e-3
    scores = run.scores()
    assert scores["swingup_success"] == 0 and scores["realai_score_v2"] == 0.0


def test_loop_settings_reject_bad_values():
    with pytest.raises(ValueError, match="period"):
        LoopSettings(period=0.0)
    with pytest.raises(ValueError, match="latency"):
        LoopSettings(period=0.002, latency=-1.0)
