"""Scoring: the official fixtures' numbers and the definitions on small cases."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import shared_file

from vimppi_controller import model as m
from vimppi_controller.harness import scoring
from vimppi_controller.harness.trajectory import read_csv

FIXTURES = [
    ("pendubot", "ar_eapo"),
    ("acrobot", "ar_eapo"),
    ("pendubot", "upstream_vimppi"),
    ("acrobot", "upstream_vimppi"),
]


@pytest.mark.parametrize(("robot", "name"), FIXTURES)
def test_fixture_scores_reproduce_the_official_scorer(robot, name):
    ref = json.loads(shared_file("reference", f"{robot}_{name}_seed0_scores.json").read_text())
    d = read_csv(shared_file("reference", f"{robot}_{name}_seed0_sim_swingup.csv.gz"))
    assert len(d.T) == 30000
    s = scoring.score_trajectory(d.T, d.X, d.U, robot)
    assert abs(s["uptime_s"] - ref["uptime_s"]) < 1e-6
    assert s["n_swingups"] == ref["n_swingups"]
    assert s["t_final"] == 60.0
    assert s["realai_score"] == pytest.approx(ref["uptime_s"] / 60.0, abs=1e-8)
    if "realai_score_v3" in ref:
        assert s["realai_score"] == pytest.approx(ref["realai_score_v3"], abs=1e-8)
    assert s["max_torque_nm"] <= 6.0
    assert 0 < s["first_up_time_s"] <= s["swingup_time_s"] < 60.0


def _line(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    return np.stack([q1, q2, np.zeros_like(q1), np.zeros_like(q1)], -1)


def test_up_uses_the_model_end_effector_height():
    p = m.make_params("pendubot")
    X = _line(np.linspace(0, 2 * np.pi, 1001), np.linspace(-1.0, 1.0, 1001))
    h = np.asarray(m.ee_height(p, X))
    np.testing.assert_array_equal(scoring.up_mask(X, p), h > 0.45)
    assert scoring.up_mask(_line(np.array([np.pi]), np.array([0.0])), p)[0]
    assert not scoring.up_mask(_line(np.array([0.0]), np.array([0.0])), p)[0]


def test_uptime_sums_time_steps_of_up_samples():
    T = np.arange(0, 10, 0.5)
    up = (T >= 2.0) & (T < 4.0)
    X = _line(np.where(up, np.pi, 0.0), np.zeros_like(T))
    # diff(T, prepend=0) is 0.5 everywhere except at T[0]
    assert scoring.uptime(T, X) == pytest.approx(2.0)


def test_swingups_respect_the_one_second_deadtime():
    T = np.round(np.arange(0, 10, 0.1), 10)
    up = np.zeros_like(T, bool)
    for a, b in [(1.0, 1.3), (1.6, 2.5), (2.8, 3.0), (5.0, 6.0), (6.2, 6.4)]:
        up |= (a <= T) & (b > T)
    X = _line(np.where(up, np.pi, 0.0), np.zeros_like(T))
    # edges at 1.0 (counted), 1.6 (0.6 s after it: no), 2.8 (1.8 s after 1.0: yes),
    # 5.0 (yes), 6.2 (1.2 s after 5.0: yes)
    assert scoring.number_of_swingups(T, X) == 4


def test_swingup_time_official_and_first_up():
    T = np.arange(0, 100) * 0.1
    q1 = np.zeros(100)
    q1[20:30] = np.pi
    q1[50:] = np.pi
    X = _line(q1, np.zeros(100))
    assert scoring.first_up_time(T, X) == pytest.approx(2.0)
    assert scoring.swingup_time(T, X) == pytest.approx(5.0)  # start of the final up phase
    assert scoring.swingup_time(T, X, t_final=20.0) == math.inf  # run too short
    assert scoring.first_up_time(T, _line(np.zeros(100), np.zeros(100))) == math.inf


def test_torque_extras_follow_the_official_formulas():
    T = np.array([0.0, 0.5, 1.0, 2.0])
    U = np.array([[1.0, -2.0], [3.0, 0.0], [-1.0, 1.0], [0.0, 0.0]])
    X = np.zeros((4, 4))
    X[:, 0] = [0.0, 1.0, 3.0, 2.0]
    assert scoring.max_torque(U) == 3.0
    assert scoring.integrated_torque(T, U) == pytest.approx(0.5 * 1 + 0.5 * 3 + 1 * 1 + 0.5 * 2 + 1)
    assert scoring.torque_smoothness(U) == pytest.approx(
        np.std(np.diff(U[:, 0])) + np.std(np.diff(U[:, 1]))
    )
    assert scoring.mechanical_energy(X, U) == pytest.approx(1 * 1 + 2 * 3 + 1 * 1)
    assert scoring.torque_cost(T, U) == pytest.approx(0.5 * 5 + 0.5 * 9 + 1.0 * 2)


def test_in_memory_run_is_scored_like_its_file():
    T = np.arange(0, 11) * 0.002
    X = _line(np.full(11, np.pi), np.zeros(11))
    U = np.zeros((10, 2))
    s = scoring.score_trajectory(T, X, U)
    assert s["n_samples"] == 10  # the final state dropped, as the official writer does
    assert s["uptime_s"] == pytest.approx(9 * 0.002)
    assert s["t_final"] == pytest.approx(0.02)
    with pytest.raises(ValueError, match="shape"):
        scoring.score_trajectory(T, X[:, :3])


def test_balance_spread_reads_only_the_window() -> None:
    from vimppi_controller.harness.scoring import balance_spread

    T = np.arange(0.0, 10.5, 0.5)  # 21 samples: 10 torques from t = 5 on
    X = np.zeros((len(T), 4))
    X[T < 5.0, 3] = 9.0  # the swing-up: outside the window
    X[T >= 5.0, 2] = np.where(np.arange(np.sum(T >= 5.0)) % 2, 0.3, -0.4)
    U = np.zeros((len(T) - 1, 2))
    U[T[:-1] >= 5.0, 0] = np.tile([1.0, -1.0], 5)[: int(np.sum(T[:-1] >= 5.0))]
    b = balance_spread(T, X, U, 5.0)
    assert b == {"max_abs_dq1": 0.4, "max_abs_dq2": 0.0, "torque_std_nm": pytest.approx(1.0)}
    with pytest.raises(ValueError, match="no samples"):
        balance_spread(T, X, U, 20.0)
