"""The simulator's imperfect conditions: delay, noise, motor response, pulses (official order)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vimppi_controller import model as m
from vimppi_controller.harness import DT, Simulator
from vimppi_controller.harness.conditions import Conditions, gaussian_pulses, random_pulses


class Recorder:
    """Returns a fixed torque sequence and records what it was shown."""

    def __init__(self, torques: list[tuple[float, float]] | None = None) -> None:
        self.seen: list[np.ndarray] = []
        self.torques = torques

    def get_control_output(self, x: np.ndarray, t: float) -> np.ndarray:
        self.seen.append(np.array(x))
        if self.torques is None:
            return np.array([0.3 * math.sin(7 * t), 0.0])
        return np.array(self.torques[len(self.seen) - 1])


def _sim(robot: str = "pendubot") -> Simulator:
    return Simulator(m.make_params(robot), DT)


def test_ideal_conditions_are_the_plain_loop_bit_for_bit() -> None:
    a = _sim().simulate(Recorder(), t_final=0.5)
    b = _sim().simulate(Recorder(), t_final=0.5, conditions=Conditions(u_responsiveness=1.0))
    assert np.array_equal(a.X, b.X) and np.array_equal(a.U, b.U)
    assert a.X_meas is None and a.U_con is None and len(a.U) == 250


@pytest.mark.parametrize("k", [1, 5, 20])
def test_posvel_delay_shows_the_state_k_steps_old(k: int) -> None:
    rec = Recorder()
    res = _sim().simulate(
        rec, t_final=0.2, conditions=Conditions(delay=k * DT, delay_mode="posvel")
    )
    seen = np.array(rec.seen)
    assert int(k * DT / DT) == k
    for i in range(len(seen)):
        assert np.array_equal(seen[i], res.X[max(0, i - k)])  # early on: the oldest state, x0
    assert np.array_equal(res.X_meas, seen)


def test_velocity_delay_keeps_the_current_positions() -> None:
    rec = Recorder()
    res = _sim().simulate(rec, t_final=0.1, conditions=Conditions(delay=3 * DT, delay_mode="vel"))
    seen = np.array(rec.seen)
    for i in range(len(seen)):
        assert np.array_equal(seen[i][:2], res.X[i][:2])
        assert np.array_equal(seen[i][2:], res.X[max(0, i - 3)][2:])


def test_delay_below_one_step_and_mode_none_are_no_delay() -> None:
    ref = _sim().simulate(Recorder(), t_final=0.1)
    for cond in (Conditions(delay=0.5 * DT, delay_mode="posvel"), Conditions(delay=0.01)):
        res = _sim().simulate(Recorder(), t_final=0.1, conditions=cond)
        assert np.array_equal(res.X, ref.X)


def test_motor_response_follows_the_last_applied_torque_then_the_clip() -> None:
    cmd = [(4.0, 0.0)] * 3 + [(-5.0, 0.0)] * 3
    res = _sim().simulate(
        Recorder(cmd), t_final=5.5 * DT, conditions=Conditions(u_responsiveness=1.9)
    )
    last = 0.0
    for i, (u, _) in enumerate(cmd):
        applied = min(max(last + 1.9 * (u - last), -6.0), 6.0)
        assert res.U[i, 0] == pytest.approx(applied, abs=1e-15)
        assert res.U_con[i, 0] == u
        last = res.U[i, 0]
    assert res.U[0, 0] == 6.0  # the overshoot 1.9 * 4 = 7.6 is clipped to the plant limit


def test_measurement_noise_is_seeded_and_has_the_sigma() -> None:
    cond = Conditions(meas_noise_sigmas=(0.0, 0.0, 0.2, 0.2), noise_seed=7)
    rec_a, rec_b = Recorder(), Recorder()
    a = _sim().simulate(rec_a, t_final=2.0, conditions=cond)
    b = _sim().simulate(rec_b, t_final=2.0, conditions=cond)
    assert np.array_equal(a.X, b.X)
    c = _sim().simulate(Recorder(), t_final=2.0, conditions=Conditions(
        meas_noise_sigmas=(0.0, 0.0, 0.2, 0.2), noise_seed=8))  # fmt: skip
    assert not np.array_equal(a.X_meas, c.X_meas)
    err = a.X_meas - a.X[:-1]
    assert np.all(err[:, :2] == 0.0)
    assert np.std(err[:, 2:]) == pytest.approx(0.2, rel=0.05)


def test_torque_noise_is_added_before_the_clip() -> None:
    cond = Conditions(u_noise_sigmas=(3.0, 0.0), noise_seed=1)
    res = _sim().simulate(Recorder([(5.0, 0.0)] * 2000), t_final=2.0, conditions=cond)
    assert np.max(res.U[:, 0]) == 6.0 and np.min(res.U[:, 0]) < 4.0
    assert np.all(res.U[:, 1] == 0.0)  # the pendubot plant's passive joint has limit 0


def test_pulses_are_added_after_the_clip_at_index_t_over_dt() -> None:
    pert = np.zeros((2, 100))
    pert[0, 10] = 2.5
    pert[1, 11] = 1.0
    res = _sim().simulate(Recorder([(6.0, 0.0)] * 100), t_final=50 * DT,
                          conditions=Conditions(perturbation=pert))  # fmt: skip
    assert res.U[10, 0] == 8.5  # beyond the 6 Nm limit: the pulse is not clipped
    assert res.U[11, 1] == 1.0
    assert res.U[12, 0] == 6.0


def test_random_pulses_follow_the_official_distribution() -> None:
    for seed in range(20):
        pulses, info = random_pulses(np.random.default_rng(seed), 10.0, DT)
        mu = np.sort(np.ravel(info["mu"]))
        assert pulses.shape == (2, 5000)
        assert mu[0] >= 1.0 and np.all(np.diff(mu) >= 1.0) and mu[-1] <= 10.0
        assert np.all((np.asarray(info["sigma"]) >= 0.05) & (np.asarray(info["sigma"]) <= 0.1))
        amp = np.abs(np.asarray(info["amplitude"]))
        assert np.all((amp >= 0.5) & (amp <= 5.0))
        again, _ = random_pulses(np.random.default_rng(seed), 10.0, DT)
        assert np.array_equal(pulses, again)
    one = gaussian_pulses(1.0, DT, [[0.5], [0.2]], [[0.1], [0.1]], [[2.0], [-1.0]])
    assert one[0, 250] == pytest.approx(2.0) and one[1, 100] == pytest.approx(-1.0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"delay_mode": "pos"}, "delay_mode"),
        ({"delay": -0.1}, "delay"),
        ({"meas_noise_sigmas": (0.0, 0.1)}, "4 values"),
        ({"u_noise_sigmas": (-1.0, 0.0), "noise_seed": 1}, "non-negative"),
        ({"u_noise_sigmas": (0.1, 0.0)}, "noise_seed"),
        ({"perturbation": np.zeros((3, 5))}, "perturbation"),
    ],
)
def test_bad_conditions_say_what_is_wrong(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        Conditions(**kwargs)
