"""The project's own JAX-trained policies (results/ar_eapo_training/<robot>_jax/): they load
through the same loader as the official policies and do what a balancing policy does in
the project's simulator (SB3 zip + VecNormalize, the official format)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

from ar_eapo_policy.controller import make_ar_eapo_controller
from vimppi_controller.harness.simulator import Simulator
from vimppi_controller.model import ee_height_terms, make_params


def _policy(robot: str):
    return ROOT / "results" / "ar_eapo_training" / f"{robot}_jax" / "model.zip"


def _run(robot: str, x0, t_final: float):
    controller = make_ar_eapo_controller(robot, policy=_policy(robot))
    controller.init()
    res = Simulator().simulate(controller, t_final=t_final, x0=x0)
    p = make_params(robot).as_floats()
    return res, ee_height_terms(p, res.X[:, 0], res.X[:, 1], np)


@pytest.mark.parametrize("x0", [(np.pi - 0.05, 0.05, 0.0, 0.0), (np.pi + 0.08, -0.1, 0.3, -0.3)])
def test_trained_policy_holds_the_pendubot_upright(x0):
    res, height = _run("pendubot", x0, 3.0)
    # tip above the leaderboard's 0.45 m the whole time, and at rest at the end with link 2
    # upright (it may hold link 1 tilted: the pendubot balances link 2 on any link-1 angle
    # its motor can hold, and the tip stays above 0.45 m within about 0.5 rad of tilt)
    assert height.min() > 0.45
    link2 = np.abs(np.mod(res.X[-1, 0] + res.X[-1, 1], 2 * np.pi) - np.pi)
    assert link2 < 0.05 and np.abs(res.X[-1, 2:]).max() < 0.5


def test_trained_policy_holds_the_acrobot_upright():
    res, height = _run("acrobot", (np.pi - 0.05, 0.05, 0.0, 0.0), 3.0)
    # the acrobot holds the top with its elbow alone: the tip never leaves the top band,
    # ends within a few centimetres of the full 0.5 m, nearly still, the shoulder unpowered
    assert height.min() > 0.45 and height[-500:].min() > 0.49
    assert np.abs(res.X[-1, 2:]).max() < 0.5
    assert np.all(res.U[:, 0] == 0.0)


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_trained_policy_swings_up_from_rest(robot):
    _, height = _run(robot, (0.0, 0.0, 0.0, 0.0), 4.0)
    up = np.flatnonzero(height > 0.45)
    assert up.size and height[-500:].min() > 0.45  # up within 4 s and still up for the last 1 s
