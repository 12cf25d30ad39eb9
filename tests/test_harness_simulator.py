"""The RK4 simulator: fixture agreement, clipping, the official loop, energy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import shared_file

from vimppi_controller import model as m
from vimppi_controller.abstract_controller import AbstractController, ZeroController
from vimppi_controller.harness.simulator import DT, FloatParams, Simulator, rk4_step


@pytest.fixture(scope="module")
def plant_ref():
    return np.load(shared_file("reference", "plant_reference.npz"))


def test_one_step_matches_rk4_fixture(plant_ref):
    sim = Simulator()  # plant: both motors, limits [6, 6]
    x, u, ref = plant_ref["x"], plant_ref["u"], plant_ref["x_next_rk4_dt0002"]
    assert np.all(np.abs(u) <= 6.0)  # so the simulator's clipping is inactive here
    out = np.array([sim.step(xi, ui) for xi, ui in zip(x, u, strict=True)])
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-13)


def test_float_params_match_namedtuple():
    p = m.plant_params()
    fp = FloatParams(p)
    x = (0.3, -1.2, 2.0, -0.7)
    assert rk4_step(fp, x, 1.0, -2.0, DT) == rk4_step(p.as_floats(), x, 1.0, -2.0, DT)


def test_torque_is_clipped_to_plant_limits():
    sim = Simulator()
    x = np.array([0.4, -0.3, 1.0, 2.0])
    np.testing.assert_array_equal(sim.step(x, [50.0, -50.0]), sim.step(x, [6.0, -6.0]))

    class Big(AbstractController):
        def get_control_output_(self, x, t=None):
            return np.array([100.0, -7.5])

    big = Big()
    big.init()  # the official base class needs init() before get_control_output
    res = sim.simulate(big, t_final=0.02)
    np.testing.assert_array_equal(res.U, np.tile([6.0, -6.0], (len(res.U), 1)))


def test_loop_records_like_the_official_simulator():
    calls = []

    class Spy(AbstractController):
        def get_control_output(self, x, t=None):  # the harness-facing method
            calls.append((np.array(x), t, type(x)))
            return np.zeros(2)

        def get_control_output_(self, x, t=None):
            return np.zeros(2)

    res = Simulator().simulate(Spy(), t_final=1.0)
    assert len(res.T) == 501 and res.X.shape == (501, 4) and res.U.shape == (500, 2)
    assert len(calls) == 500
    # t accumulates t += dt in floats, as upstream (not i * dt)
    t, ts = 0.0, [0.0]
    for _ in range(500):
        t += DT
        ts.append(t)
    np.testing.assert_array_equal(res.T, ts)
    assert [c[1] for c in calls] == ts[:-1]
    assert all(c[2] is np.ndarray for c in calls)
    np.testing.assert_array_equal(calls[10][0], res.X[10])


def test_sixty_seconds_give_30001_samples():
    res = Simulator().simulate(None, t_final=60.0)
    assert len(res.T) == 30001 and len(res.U) == 30000
    assert res.T[-2] == pytest.approx(59.998, abs=1e-9) and res.T[-1] >= 60.0
    np.testing.assert_array_equal(res.X, 0.0)  # hanging at rest stays at rest


def test_bad_controller_output_is_rejected():
    class Wrong:
        def get_control_output(self, x, t=None):
            return np.zeros(3)

    with pytest.raises(ValueError, match=r"two torques"):
        Simulator().simulate(Wrong(), t_final=0.01)


def _energy_drift(dt: float, t_final: float = 20.0) -> float:
    p = m.plant_params()
    sim = Simulator(p, dt)
    x0 = (2.0, -1.0, 0.5, 1.5)
    res = sim.simulate(None, t_final=t_final, x0=x0)
    fp = p.as_floats()
    e = np.array(
        [
            m.kinetic_energy_terms(fp, x[1], x[2], x[3], math)
            + m.potential_energy_terms(fp, x[0], x[1], math)
            for x in res.X
        ]
    )
    return float(np.max(np.abs(e - e[0])))


def test_zero_torque_conserves_energy_to_rk4_accuracy():
    p = m.plant_params()
    assert p.b1 == p.b2 == p.cf1 == p.cf2 == 0.0  # the simulation stage has no friction
    drift = _energy_drift(DT)
    assert drift < 1e-6  # [J] over 20 s of chaotic motion (total energy about 3 J)
    # fourth order: halving dt cuts the drift by about 2^4
    assert _energy_drift(2 * DT, 10.0) / _energy_drift(DT, 10.0) > 10.0


def test_zero_controller_through_the_harness_interface():
    zero = ZeroController()
    zero.init()  # the official base class needs init() before get_control_output
    res = Simulator().simulate(zero, t_final=0.1, x0=(0.5, 0.0, 0.0, 0.0))
    assert np.all(res.U == 0.0)
    assert res.X[-1, 0] < 0.5  # falls back toward hanging
