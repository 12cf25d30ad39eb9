"""The estimator lever (issue 12): delay compensation and the velocity filters."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import jax.numpy as jnp
import numpy as np
import pytest

from vimppi_controller import model as m
from vimppi_controller.config import ConfigError, load_config
from vimppi_controller.estimation import StateEstimator, TorqueHistory, noise_gain
from vimppi_controller.harness.conditions import Conditions
from vimppi_controller.harness.simulator import Simulator

DT = 0.002
#: float32 delay prediction against the float64 plant: 4.3e-6 measured (the largest over
#: 0.002-0.04 s delays of a 1 s run at up to 9 rad/s), bound with a 2x margin
F32_TOL = 1e-5


def torque(t: float) -> tuple[float, float]:
    """An open-loop test torque on the pendubot's motor [Nm]."""
    return (1.5 * math.sin(3.0 * t) + 0.5 * math.cos(11.0 * t), 0.0)


class Recorder:
    """Applies ``torque(t)``; records the estimate made from each (delayed) measurement.

    ``joint``: the motor the torque drives (1 for the acrobot's elbow).
    """

    def __init__(self, estimator: StateEstimator, joint: int = 0) -> None:
        self.estimator = estimator
        self.joint = joint
        self.T: list[float] = []
        self.X: list[np.ndarray] = []

    def get_control_output(self, x: np.ndarray, t: float) -> np.ndarray:
        self.T.append(t)
        self.X.append(self.estimator.estimate(x, t))
        u = np.array(torque(t))[:: 1 - 2 * self.joint]
        self.estimator.record(t, u)
        return u


def _plant_and_model() -> tuple[Simulator, m.ModelParams]:
    params = m.make_params("pendubot")
    return Simulator(m.plant_params()), params


@pytest.mark.parametrize("delay", [0.002, 0.01, 0.02, 0.04])
@pytest.mark.parametrize(("dtype", "tol"), [(jnp.float64, 1e-9), (jnp.float32, F32_TOL)])
def test_delay_compensation_recovers_the_undelayed_state_on_the_model(
    delay: float, dtype: Any, tol: float
) -> None:
    """In the harness with a posvel delay, the estimate equals the plant's present state."""
    sim, params = _plant_and_model()
    rec = Recorder(StateEstimator(params, delay=delay, dtype=dtype))
    x0 = (0.3, -0.2, 0.0, 0.0)  # not at rest: early on the harness shows x0 itself
    cond = Conditions(delay=delay, delay_mode="posvel")
    res = sim.simulate(rec, t_final=1.0, x0=x0, conditions=cond)
    lag = cond.delay_steps(DT)
    assert lag == round(delay / DT)
    X = np.asarray(rec.X)
    true = res.X[: len(X)]
    err = np.abs(X[lag:] - true[lag:]).max()
    assert err < tol, err
    # without compensation the measurement is off by the motion over the delay
    assert np.abs(res.X_meas[lag:] - true[lag:]).max() > 1e3 * max(err, 1e-12)


def test_torque_history_pieces_follow_the_zero_order_hold() -> None:
    h = TorqueHistory(window=0.1)
    for k, u in enumerate([1.0, 2.0, 3.0]):
        h.record(0.01 * k, (u, 0.0))
    pieces = h.pieces(-0.005, 0.025)
    assert [u[0] for u, _ in pieces] == [0.0, 1.0, 2.0, 3.0]  # 0 before the first call
    np.testing.assert_allclose([d for _, d in pieces], [0.005, 0.01, 0.01, 0.005], atol=1e-15)
    assert h.pieces(0.005, 0.005) == []
    # old calls drop out of the window, the one acting at its start stays
    for k in range(3, 40):
        h.record(0.01 * k, (float(k), 0.0))
    assert h.pieces(0.391 - 0.1, 0.391)[0][0][0] == 29.0
    at = h.torques_at(np.array([0.29, 0.3, 0.315, 1.0]))
    np.testing.assert_array_equal(at[:, 0], [29, 30, 31, 39])
    assert TorqueHistory(0.1).torques_at(np.array([0.0, 1.0])).tolist() == [[0.0, 0.0]] * 2


def _filtered_velocity(kind: str, gain: float, v_meas: np.ndarray) -> np.ndarray:
    """Filter a measured dq1 sequence of a pendulum held at the top (no torque)."""
    params = m.make_params("pendubot")
    est = StateEstimator(params, velocity_filter=kind, velocity_gain=gain)
    out = []
    for k, v in enumerate(v_meas):
        t = DT * k
        out.append(est.estimate([math.pi, 0.0, float(v), 0.0], t)[2])
        est.record(t, (0.0, 0.0))
    return np.asarray(out)


@pytest.mark.parametrize("kind", ["lowpass", "observer"])
def test_velocity_filter_step_response(kind: str) -> None:
    """A step in the measured velocity is approached as ``1 - (1 - g)^k`` (lowpass exactly)."""
    g = 0.2
    v = np.r_[np.zeros(5), np.full(30, 0.5)]
    out = _filtered_velocity(kind, g, v)
    np.testing.assert_allclose(out[:5], 0.0, atol=1e-12)
    expected = 0.5 * (1.0 - (1.0 - g) ** np.arange(1, 31))
    if kind == "lowpass":
        np.testing.assert_allclose(out[5:], expected, rtol=1e-12)
    else:  # the model's own motion from the upright over 30 calls is small
        np.testing.assert_allclose(out[5:], expected, atol=5e-3)
        assert out[-1] > 0.49


@pytest.mark.parametrize("kind", ["lowpass", "observer"])
@pytest.mark.parametrize("gain", [0.1, 0.3])
def test_velocity_filter_noise_gain(kind: str, gain: float) -> None:
    """White noise on the velocity comes out reduced by ``sqrt(g / (2 - g))``."""
    rng = np.random.default_rng(0)
    noise = 0.2 * rng.standard_normal(6000)
    out = _filtered_velocity(kind, gain, noise)
    if kind == "observer":  # remove the upright's (unstable) drift fitted by the model
        out = out - np.polyval(np.polyfit(np.arange(out.size), out, 3), np.arange(out.size))
    ratio = out[200:].std() / 0.2
    assert ratio == pytest.approx(noise_gain(gain), rel=0.05)


def test_observer_has_no_lag_on_the_model() -> None:
    """Noise-free measurements of the model itself pass the observer unchanged."""
    sim, params = _plant_and_model()
    rec = Recorder(StateEstimator(params, velocity_filter="observer", velocity_gain=0.1))
    res = sim.simulate(rec, t_final=0.5, x0=(0.5, 0.3, 1.0, -2.0))
    X = np.asarray(rec.X)
    np.testing.assert_allclose(X, res.X[: len(X)], atol=1e-9)
    low = Recorder(StateEstimator(params, velocity_filter="lowpass", velocity_gain=0.1))
    res = sim.simulate(low, t_final=0.5, x0=(0.5, 0.3, 1.0, -2.0))
    assert np.abs(np.asarray(low.X)[:, 2:] - res.X[: len(low.X), 2:]).max() > 0.1


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_position_gain_reads_the_velocity_off_noise_free_positions(robot: str) -> None:
    """Velocity noise of 0.5 rad/s, exact positions: ``k = 1`` leaves about ``g`` of it.

    The observer alone (``g = 0.05``) leaves ``sqrt(g / (2 - g))`` = 0.16 of the noise; with
    the position correction the prior is exact to ``h / 2`` times the acceleration error
    (none here: the model is the plant), so what is left is ``g`` times the noise.
    """
    params = m.make_params(robot)
    sim = Simulator(m.plant_params())
    cond = Conditions(meas_noise_sigmas=(0.0, 0.0, 0.5, 0.5), noise_seed=4)
    x0 = (0.4, -0.3, 1.0, -2.0)
    errs = {}
    for k in (0.0, 1.0):
        est = StateEstimator(
            params, velocity_filter="observer", velocity_gain=0.05, position_gain=k
        )
        rec = Recorder(est, joint=int(robot == "acrobot"))
        res = sim.simulate(rec, t_final=1.0, x0=x0, conditions=cond)
        X = np.asarray(rec.X)
        errs[k] = (X[50:, 2:] - res.X[50 : len(X), 2:]).std()
    assert errs[0.0] / 0.5 == pytest.approx(noise_gain(0.05), rel=0.25)
    assert errs[1.0] / 0.5 == pytest.approx(0.05, rel=0.25)


def test_position_gain_has_no_lag_and_corrects_a_wrong_model() -> None:
    """Noise-free: on the model the estimate is the state; on a plant with m2 x 1.25 the
    position correction keeps the velocity within ``h / 2`` times the acceleration error,
    where the plain observer at the same ``g`` drifts away."""
    sim, params = _plant_and_model()
    x0 = (0.5, 0.3, 1.0, -2.0)
    est = StateEstimator(params, velocity_filter="observer", velocity_gain=0.05, position_gain=1.0)
    rec = Recorder(est)
    res = sim.simulate(rec, t_final=0.5, x0=x0)
    np.testing.assert_allclose(np.asarray(rec.X), res.X[: len(rec.X)], atol=1e-9)
    wrong = Simulator(m.plant_params({"m2": 1.25 * m.COMPETITION_MODEL["m2"]}))
    err = {}
    for k in (0.0, 1.0):
        est = StateEstimator(
            params, velocity_filter="observer", velocity_gain=0.05, position_gain=k
        )
        rec = Recorder(est)
        res = wrong.simulate(rec, t_final=0.5, x0=x0)
        err[k] = np.abs(np.asarray(rec.X)[:, 2:] - res.X[: len(rec.X), 2:]).max()
    assert err[1.0] < 0.02 < 10 * err[1.0] < err[0.0]


def test_position_correction_skips_an_interval_whose_delay_changed() -> None:
    """A jump of the compensated delay must not read its time shift as a velocity."""
    params = m.make_params("pendubot")
    est = StateEstimator(
        params, delay=DT, velocity_filter="observer", velocity_gain=0.05, position_gain=1.0
    )
    est.estimate([math.pi, 0.0, 0.0, 0.0], 0.0)
    est.record(0.0, (0.0, 0.0))
    est.delay = 2 * DT  # as the delay estimate does between two calls
    out = est.estimate([math.pi + 0.01, 0.0, 0.0, 0.0], DT)
    assert abs(out[2]) < 0.01  # not 0.01 / h = 5 rad/s
    est.record(DT, (0.0, 0.0))  # the next interval's delay is unchanged: corrected again
    out = est.estimate([math.pi + 0.02, 0.0, 0.0, 0.0], 2 * DT)
    assert out[2] > 1.0


def test_a_call_gap_restarts_the_estimator() -> None:
    params = m.make_params("pendubot")
    est = StateEstimator(params, velocity_filter="lowpass", velocity_gain=0.1, reset_gap=0.02)
    est.estimate([0.0, 0.0, 0.0, 0.0], 0.0)
    est.record(0.0, (1.0, 0.0))
    out = est.estimate([1.0, 2.0, 3.0, 4.0], 0.5)  # a reset of the perturbation wrapper
    np.testing.assert_array_equal(out, [1.0, 2.0, 3.0, 4.0])
    out = est.estimate([1.0, 2.0, 3.0, 4.0], 0.4)  # time ran backwards: a new episode
    np.testing.assert_array_equal(out, [1.0, 2.0, 3.0, 4.0])


def test_estimator_config_defaults_are_off_and_left_out_of_the_dict() -> None:
    cfg = load_config(robot="pendubot")
    assert "estimator" not in cfg.to_dict()
    on = load_config(robot="pendubot", overrides=["estimator.delay=0.02"])
    assert on.to_dict()["estimator"]["delay"] == 0.02


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("estimator.delay=-0.01", "non-negative"),
        ("velocity_filter=kalman", "choose one of none, lowpass, observer"),
        ("velocity_gain=0", r"\(0, 1\]"),
        ("estimator.reset_gap=0", "positive"),
        ("estimator.position_gain=1.5", r"\[0, 1\]"),
        ("estimator.position_gain=1", "set estimator.velocity_filter to observer"),
        ("estimator.lag=0.01", "unknown key"),
    ],
)
def test_bad_estimator_settings_are_clear_errors(override: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        load_config(robot="pendubot", overrides=[override])


class SquareRecorder(Recorder):
    """A torque with jumps (as MPPI's are): a sine plus a square wave."""

    def get_control_output(self, x: np.ndarray, t: float) -> np.ndarray:
        self.X.append(self.estimator.estimate(x, t))
        u = np.array((1.5 * math.sin(3.0 * t) + math.copysign(1.0, math.sin(17.0 * t)), 0.0))
        self.estimator.record(t, u)
        return u


@pytest.mark.parametrize("delay", [0.0, 0.01, 0.024, 0.04])
@pytest.mark.parametrize(("noise", "tol_steps"), [(0.0, 0), (0.05, 0), (0.2, 2)])
def test_delay_estimate_finds_the_harness_delay(delay: float, noise: float, tol_steps: int) -> None:
    """From rest, under a torque with jumps, the estimate is the harness's delay after 2 s.

    Exact without noise and at the hardware run's 0.05 rad/s; within two steps at 0.2.
    """
    sim, params = _plant_and_model()
    est = StateEstimator(params, delay_estimate=True, delay_max=0.05, delay_memory=1.0)
    cond = Conditions(
        delay=delay, delay_mode="posvel" if delay else "None",
        meas_noise_sigmas=(0.0, 0.0, noise, noise), noise_seed=3 if noise else None,
    )  # fmt: skip
    sim.simulate(SquareRecorder(est), t_final=2.0, x0=(0.0, 0.0, 0.0, 0.0), conditions=cond)
    assert abs(est.delay - cond.delay_steps(DT) * DT) <= tol_steps * DT + 1e-9
    assert est.initial_delay == 0.0


def test_delay_estimate_compensates_the_delay_it_found() -> None:
    """Once the delay is found, the estimate is the plant's present state again."""
    sim, params = _plant_and_model()
    est = StateEstimator(params, delay_estimate=True, delay_max=0.05, dtype=jnp.float64)
    rec = SquareRecorder(est)
    cond = Conditions(delay=0.02, delay_mode="posvel")
    res = sim.simulate(rec, t_final=1.0, x0=(0.0, 0.0, 0.0, 0.0), conditions=cond)
    X = np.asarray(rec.X)
    np.testing.assert_allclose(X[-100:], res.X[len(X) - 100 : len(X)], atol=1e-9)


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_vimppi_robust_selects_the_robust_config(robot: str) -> None:
    """``vimppi-robust`` is ``configs/<robot>_robust.yaml``: LQR, observer, delay estimate."""
    from vimppi_controller import registry

    ctrl = registry.make_controller("vimppi-robust", robot, overrides=["samples=16"])
    cfg = ctrl.config
    assert cfg == load_config(f"{robot}_robust", robot=robot, overrides=["samples=16"])
    assert cfg.stabilizer.name == "lqr" and cfg.estimator.delay_estimate
    assert ctrl.estimator is not None and ctrl.stabilizer is not None
    assert cfg.mppi.samples == 16


def test_delay_estimate_survives_gaps_and_steady_torque_but_not_a_reset() -> None:
    """A perturbation reset (a call gap) and a long noisy balance keep the estimate."""
    sim, params = _plant_and_model()
    est = StateEstimator(params, delay_estimate=True, delay_max=0.05, delay_memory=1.0)
    cond = Conditions(
        delay=0.02, delay_mode="posvel", meas_noise_sigmas=(0, 0, 0.05, 0.05), noise_seed=1
    )
    sim.simulate(SquareRecorder(est), t_final=2.0, x0=(0.0, 0.0, 0.0, 0.0), conditions=cond)
    assert est.delay == pytest.approx(0.02)
    rng = np.random.default_rng(0)
    for k in range(5000):  # 10 s held at the top, a steady torque, noisy velocities
        t = 5.0 + DT * k
        est.estimate([math.pi, 0.0, *(0.05 * rng.standard_normal(2))], t)
        est.record(t, (0.0, 0.0))
    assert est.delay == pytest.approx(0.02)
    est.reset()
    assert est.delay == 0.0 and est.delay_estimator.updates == 0


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_robust_hardware_config_plans_with_the_identified_model(robot: str) -> None:
    """``<robot>_robust_hardware.yaml``: the robust config on the identified hardware model."""
    from vimppi_controller.harness.stage import HARDWARE_MODEL

    cfg = load_config(f"{robot}_robust_hardware", robot=robot)
    base = load_config(f"{robot}_robust", robot=robot)
    planned = {**m.COMPETITION_MODEL, **cfg.model}
    assert {k: planned[k] for k in HARDWARE_MODEL} == pytest.approx(HARDWARE_MODEL, abs=1e-15)
    assert cfg.controller_dt == 0.005
    assert cfg.stabilizer == base.stabilizer
    # the robust config's estimator and online identification, on the hardware model's prior
    assert cfg.estimator == base.estimator and cfg.estimator.position_gain == 1.0
    assert cfg.identification == base.identification and cfg.identification.enabled
    sigma = {"pendubot": 0.2, "acrobot": 0.8}[robot]  # the acrobot's passive friction
    horizon = {"pendubot": 30, "acrobot": base.mppi.horizon}[robot]
    assert cfg.mppi == dataclasses.replace(base.mppi, sigma=(sigma, sigma), horizon=horizon)
