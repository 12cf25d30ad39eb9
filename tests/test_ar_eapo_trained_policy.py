"""The project's own JAX-trained pendubot policy (results/ar_eapo_training/pendubot_jax/):
it loads through the same loader as the official policies and does what a balancing
policy does in the project's simulator (SB3 zip + VecNormalize, the official format)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

from ar_eapo_policy.controller import make_ar_eapo_controller
from vimppi_controller.harness.simulator import Simulator
from vimppi_controller.model import ee_height_terms, make_params

POLICY = ROOT / "results" / "ar_eapo_training" / "pendubot_jax" / "model.zip"


@pytest.mark.parametrize("x0", [(np.pi - 0.05, 0.05, 0.0, 0.0), (np.pi + 0.08, -0.1, 0.3, -0.3)])
def test_trained_policy_holds_the_pendubot_upright(x0):
    controller = make_ar_eapo_controller("pendubot", policy=POLICY)
    controller.init()
    res = Simulator().simulate(controller, t_final=3.0, x0=x0)
    p = make_params("pendubot").as_floats()
    height = ee_height_terms(p, res.X[:, 0], res.X[:, 1], np)
    # tip above the leaderboard's 0.45 m the whole time, and at rest at the end with link 2
    # upright (it may hold link 1 tilted: the pendubot balances link 2 on any link-1 angle
    # its motor can hold, and the tip stays above 0.45 m within about 0.5 rad of tilt)
    assert height.min() > 0.45
    link2 = np.abs(np.mod(res.X[-1, 0] + res.X[-1, 1], 2 * np.pi) - np.pi)
    assert link2 < 0.05 and np.abs(res.X[-1, 2:]).max() < 0.5


def test_trained_policy_swings_up_from_rest():
    controller = make_ar_eapo_controller("pendubot", policy=POLICY)
    controller.init()
    res = Simulator().simulate(controller, t_final=4.0, x0=(0.0, 0.0, 0.0, 0.0))
    p = make_params("pendubot").as_floats()
    height = ee_height_terms(p, res.X[:, 0], res.X[:, 1], np)
    up = np.flatnonzero(height > 0.45)
    assert up.size and height[-500:].min() > 0.45  # up within 4 s and still up for the last 1 s
