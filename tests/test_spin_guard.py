"""The spin guard: energy scale, hysteresis, dissipating torque, and the controller's wiring."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vimppi_controller import model as m
from vimppi_controller.config import ConfigError, load_config
from vimppi_controller.controller import VIMPPIController
from vimppi_controller.harness.simulator import Simulator
from vimppi_controller.spin_guard import SpinGuard, energy_scale

ROBOTS = ("pendubot", "acrobot")
#: the spin of results/leaderboard_paper's tuned acrobot run, seed 3 (a reset state there)
SPIN = np.array([-1.52 + math.pi, -3.07, -154.21, 259.06])


def _guard(robot: str, energy: float = 8.0, release: float = 4.0, damping: float = 1.0):
    return SpinGuard(m.make_params(robot), energy=energy, release=release, damping=damping)


@pytest.mark.parametrize("robot", ROBOTS)
def test_energy_is_0_hanging_and_1_upright_at_rest(robot: str) -> None:
    g = _guard(robot)
    down, up = energy_scale(m.make_params(robot))
    assert up == pytest.approx(-down) and up > 0.0  # zero potential at the shoulder's height
    assert g.normalized_energy([0.0, 0.0, 0.0, 0.0]) == pytest.approx(0.0, abs=1e-12)
    assert g.normalized_energy([math.pi, 0.0, 0.0, 0.0]) == pytest.approx(1.0)
    # a full turn of both joints changes nothing; speed only adds energy
    assert g.normalized_energy([3 * math.pi, -2 * math.pi, 0.0, 0.0]) == pytest.approx(1.0)
    assert g.normalized_energy([math.pi, 0.0, 1.0, -1.0]) > 1.0


def test_hysteresis_engages_above_energy_and_lets_go_below_release() -> None:
    g = _guard("acrobot")
    upright_at_rest = [math.pi, 0.0, 0.0, 0.0]
    assert not g.update(upright_at_rest)
    assert g.update(SPIN) and g.normalized_energy(SPIN) > 8.0
    # between release and energy: it keeps holding
    mid = np.array([math.pi, 0.0, 0.0, 0.0])
    while not 4.0 < g.normalized_energy(mid) < 8.0:
        mid[3] += 1.0
    assert g.update(mid)
    assert not g.update([0.0, 0.0, 0.0, 0.0])
    assert not g.update(mid)  # and from below it waits for energy again
    g.update(SPIN)
    g.reset()
    assert not g.active


@pytest.mark.parametrize("robot", ROBOTS)
def test_the_torque_opposes_the_actuated_joint_within_the_limit(robot: str) -> None:
    g = _guard(robot, damping=0.5)
    joint = 0 if robot == "pendubot" else 1
    for dq in (-300.0, -3.0, 0.0, 2.0, 40.0):
        x = np.array([1.0, -2.0, 0.0, 0.0])
        x[2 + joint] = dq
        x[3 - joint] = 50.0  # the passive joint's speed does not enter
        u = g.torque(x)
        assert u[1 - joint] == 0.0
        assert u[joint] == pytest.approx(float(np.clip(-0.5 * dq, -6.0, 6.0)))
        assert u[joint] * dq <= 0.0  # power on the pendulum: never positive


@pytest.mark.parametrize(
    "bad", [{"energy": 1.0}, {"release": 0.5}, {"release": 8.0}, {"damping": 0.0}]
)
def test_bad_settings_are_refused(bad: dict[str, float]) -> None:
    args = {"energy": 8.0, "release": 4.0, "damping": 1.0} | bad
    with pytest.raises(ValueError):
        SpinGuard(m.make_params("acrobot"), **args)
    key = next(iter(bad))
    overrides = [f"spin_guard.{k}={v}" for k, v in args.items()]
    with pytest.raises(ConfigError, match=f"spin_guard.{key}"):
        load_config(robot="acrobot", overrides=overrides)


def test_damping_brings_the_spin_down_to_a_swing_up_energy() -> None:
    """On the frictionless competition model, the guard's torque alone ends the spin."""
    params = m.make_params("acrobot")
    g = _guard("acrobot")
    sim = Simulator(params, 0.0005)
    x = SPIN.copy()
    energies = [g.normalized_energy(x)]
    steps = 0
    while g.update(x):
        x = sim.step(x, g.torque(x))
        energies.append(g.normalized_energy(x))
        steps += 1
        assert steps < 20000, "the guard did not let go within 10 s"
    e = np.asarray(energies)
    assert e[0] > 150.0 and e[-1] < 4.0
    # the energy only falls (up to the integrator's error, far below one step's loss here)
    assert np.all(np.diff(e) <= 1e-6 * e[:-1])
    assert steps * 0.0005 < 2.0  # from 193 to below 4 in 1.4 s
    assert max(abs(x[2]), abs(x[3])) < 60.0  # handed back at the speeds of a reset


def _controller(*extra: str) -> VIMPPIController:
    cfg = load_config(robot="acrobot", overrides=["samples=32", "horizon=5", *extra])
    c = VIMPPIController(cfg)
    c.init()
    return c


def test_the_controller_damps_while_spinning_and_replans_afresh_after() -> None:
    c = _controller("spin_guard.energy=8")
    assert "spin_guard" in c.config.to_dict()
    calm = np.array([0.3, 0.1, 0.0, 0.0])
    c.get_control_output(calm, 0.0)
    assert c.stats()["spin_guard_calls"] == 0
    u = c.get_control_output(SPIN, 0.002)
    np.testing.assert_array_equal(u, c.spin_guard.torque(SPIN))
    assert u[1] == -6.0 and u[0] == 0.0
    c.get_control_output(SPIN, 0.5)
    s = c.stats()
    assert (s["spin_guard_calls"], s["spin_guard_entries"], s["calls"]) == (2, 1, 3)
    # let go: MPPI plans again from a fresh plan, as at a first call, so the 0.5 s since
    # its last call (above the call-gap detector's 0.02 s) is not counted as a disturbance
    u1 = c.get_control_output(calm, 0.502)
    s = c.stats()
    assert (s["spin_guard_calls"], s["calls"], s["detections"]) == (2, 4, 0)
    assert np.all(np.abs(u1) <= 6.0) and u1[0] == 0.0
    c.reset()
    assert c.stats()["spin_guard_calls"] == 0 and not c.spin_guard.active


def test_without_the_guard_the_same_calls_count_the_gap_as_a_disturbance() -> None:
    """The control for the test above: MPPI planning through the spin sees no gap, and
    one that skips 0.5 s of calls counts one."""
    c = _controller()
    calm = np.array([0.3, 0.1, 0.0, 0.0])
    c.get_control_output(calm, 0.0)
    c.get_control_output(calm, 0.502)
    assert c.stats()["detections"] == 1


def test_off_by_default_and_absent_from_the_fingerprinted_config() -> None:
    cfg = load_config(robot="acrobot")
    assert not cfg.spin_guard.enabled and "spin_guard" not in cfg.to_dict()
    c = VIMPPIController(load_config(robot="acrobot", overrides=["samples=32", "horizon=5"]))
    assert c.spin_guard is None
