"""The project's own JAX-trained policies (results/ar_eapo_training/<robot>_jax/, and the
2-epoch runs' <robot>_fast/): they load
through the same loader as the official policies and do what a balancing policy does in
the project's simulator (SB3 zip + VecNormalize, the official format)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

from ar_eapo_policy.controller import make_ar_eapo_controller
from vimppi_controller.harness.simulator import Simulator
from vimppi_controller.model import ee_height_terms, make_params


def _policy(robot: str, run: str = "jax"):
    return ROOT / "results" / "ar_eapo_training" / f"{robot}_{run}" / "model.zip"


def _run(robot: str, x0, t_final: float, run: str = "jax"):
    controller = make_ar_eapo_controller(robot, policy=_policy(robot, run))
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


@pytest.mark.parametrize(
    ("robot", "run"), [("pendubot", "jax"), ("acrobot", "jax"), ("pendubot", "fast")]
)
def test_trained_policy_swings_up_from_rest(robot, run):
    _, height = _run(robot, (0.0, 0.0, 0.0, 0.0), 4.0, run)
    up = np.flatnonzero(height > 0.45)
    assert up.size and height[-500:].min() > 0.45  # up within 4 s and still up for the last 1 s


@pytest.mark.parametrize(
    ("robot", "policy"),
    [
        ("pendubot", "pendubot_twin"),  # shipped: ar_eapo_policy/models/pendubot_twin
        ("pendubot", str(ROOT / "results" / "ar_eapo_training" / "pendubot_twin")),
        ("acrobot", str(ROOT / "results" / "ar_eapo_training" / "acrobot_twin")),
    ],
)
def test_twin_trained_policy_keeps_the_top_in_the_twin(robot, policy):
    """The twin-trained 2-D policies, run as the hardware entry runs them, in a full 60 s
    run of the ICRA 2025 stage on the twin (seed 0): they swing up after every reset,
    never run into a limit reset and keep more than 40 s (the leaderboard rows: pendubot
    42.85 s at 14 M steps and 44.48 s at 50 M; acrobot 43.34 s after its fine-tune with
    the limit resets charged; the official hardware policies 42.66 and 34.29 s). A
    float32 actor, so bounded, not exact."""
    from ar_eapo_policy.controller import make_ar_eapo_hardware_controller
    from vimppi_controller.harness.scoring import number_of_swingups, uptime
    from vimppi_controller.twin.protocols import protocol_for

    ctrl = make_ar_eapo_hardware_controller(robot, policy=policy)
    assert ctrl.policy.passive_torque_limit == 0.5 and ctrl.controller_dt == 0.01
    ctrl.init()
    proto = protocol_for("icra2025_hardware", robot, latency=2e-4)
    res = proto.episode(ctrl, robot, 0, t_final=60.0)
    events = res.metadata["hardware_events"]
    assert events["limit_resets"] == 0 and events["rules_clipped_calls"] == 0
    assert uptime(res.T, res.X, robot) > 40.0
    assert number_of_swingups(res.T, res.X, robot) >= 11  # from rest and after 10 resets
