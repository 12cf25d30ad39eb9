"""The LQR stabiliser near the top: linearisation, gain, switch, config and controller wiring."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vimppi_controller import model as m
from vimppi_controller.config import ConfigError, StabilizerConfig, load_config
from vimppi_controller.controller import VIMPPIController
from vimppi_controller.harness.simulator import Simulator
from vimppi_controller.stabilizer import (
    Hysteresis,
    LQRStabilizer,
    linearize,
    lqr_gain,
    wrap_error,
)

UPRIGHT = np.array([math.pi, 0.0, 0.0, 0.0])
ROBOTS = ("pendubot", "acrobot")
#: a small MPPI (fast to compile): the stabiliser's tests are about the switch
SMALL = ["samples=32", "horizon=5"]


def _xdot(p: m.ModelParams, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    return np.array(m.xdot_terms(p.as_floats(), *x, *u, xp=math, coulomb=True))


def _stab(robot: str, **kw: float) -> LQRStabilizer:
    cfg = StabilizerConfig(name="lqr")
    args = {"Q": cfg.lqr_Q, "R": cfg.lqr_R, "enter": cfg.enter, "leave": cfg.leave} | kw
    return LQRStabilizer(m.make_params(robot), UPRIGHT, **args)


def _controller(robot: str, *extra: str) -> VIMPPIController:
    cfg = load_config(f"{robot}_lqr", overrides=[*SMALL, *extra])
    c = VIMPPIController(cfg)
    c.init()
    return c


# -- linearisation and gain ---------------------------------------------------------------


@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("extra", [{}, {"b1": 0.01, "b2": 0.02, "cf1": 0.05, "Ir": 1e-4}])
def test_linearization_matches_finite_differences(robot, extra):
    p = m.make_params(robot, extra or None)
    A, B = linearize(p, UPRIGHT)
    h = 1e-6
    A_fd = np.zeros((4, 4))
    for i in range(4):
        dx = np.zeros(4)
        dx[i] = h
        A_fd[:, i] = (_xdot(p, UPRIGHT + dx, np.zeros(2)) - _xdot(p, UPRIGHT - dx, np.zeros(2))) / (
            2 * h
        )
    j = 0 if robot == "pendubot" else 1
    du = np.zeros(2)
    du[j] = h
    B_fd = (_xdot(p, UPRIGHT, du) - _xdot(p, UPRIGHT, -du)) / (2 * h)
    np.testing.assert_allclose(A, A_fd, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(B[:, 0], B_fd, rtol=1e-6, atol=1e-6)
    # the upright is unstable open loop: the test has something to stabilise
    assert np.max(np.linalg.eigvals(A).real) > 1.0


@pytest.mark.parametrize("robot", ROBOTS)
def test_closed_loop_is_stable_and_riccati_holds(robot):
    st = _stab(robot)
    assert np.all(st.closed_loop_eigenvalues().real < -1.0)
    A, B, S, K = st.A, st.B, st.S, st.K
    Q = np.diag(st.Q)
    residual = A.T @ S + S @ A - S @ B @ B.T @ S / st.R + Q
    assert np.max(np.abs(residual)) < 1e-8 * np.max(np.abs(S))
    np.testing.assert_allclose(K, B.T @ S / st.R)
    assert np.all(np.linalg.eigvalsh(S) > 0)
    K2, _ = lqr_gain(A, B, st.Q, 10 * st.R)  # a costlier torque: a smaller gain
    assert np.linalg.norm(K2) < np.linalg.norm(K)


@pytest.mark.parametrize("robot", ROBOTS)
def test_eigenvector_riccati_solution_equals_scipys_on_varied_models(robot, monkeypatch):
    """The Hamiltonian eigenvector solve (what an identified model is re-linearised with)
    gives SciPy's Schur-method solution on models 20 % off, and SciPy takes over when the
    eigenvector solution is refused."""
    import scipy.linalg

    from vimppi_controller import stabilizer

    cfg = StabilizerConfig(name="lqr")
    base = m.make_params(robot)
    floats = base.as_floats()
    rng = np.random.default_rng(3)
    Qm, Rm = np.diag(cfg.lqr_Q), np.array([[cfg.lqr_R]])
    refused = {"n": 0}
    for _ in range(12):
        scaled = {
            k: getattr(floats, k) * (1 + 0.2 * rng.standard_normal())
            for k in ("m2", "I2", "I1", "r2")
        }
        A, B = linearize(base._replace(**scaled, b2=abs(rng.normal(0, 0.1))), UPRIGHT)
        K, S = lqr_gain(A, B, cfg.lqr_Q, cfg.lqr_R)
        S_ref = scipy.linalg.solve_continuous_are(A, B, Qm, Rm)
        np.testing.assert_allclose(S, S_ref, rtol=1e-6, atol=1e-9 * np.abs(S_ref).max())
        np.testing.assert_allclose(K, B.T @ S_ref / cfg.lqr_R, rtol=1e-6)
        if stabilizer._riccati_eigenvectors(A, B, Qm, Rm) is None:
            refused["n"] += 1
    assert refused["n"] == 0  # these models are well inside what the fast path handles

    def refuse(*args):
        refused["n"] += 1

    monkeypatch.setattr(stabilizer, "_riccati_eigenvectors", refuse)
    _, S2 = lqr_gain(A, B, cfg.lqr_Q, cfg.lqr_R)
    assert refused["n"] == 1
    np.testing.assert_allclose(S2, S_ref, rtol=1e-12)


def test_goal_must_be_an_equilibrium():
    p = m.make_params("pendubot")
    with pytest.raises(ValueError, match="not an equilibrium"):
        linearize(p, [math.pi / 2, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="at rest"):
        linearize(p, [math.pi, 0.0, 1.0, 0.0])
    with pytest.raises(ValueError, match="needs one actuated joint"):
        linearize(m.make_params("double_pendulum"), UPRIGHT)


# -- the passive joint driven within its small limit (``passive_torque``) -------------------


@pytest.mark.parametrize("robot", ROBOTS)
def test_linearization_with_the_passive_joint_driven(robot):
    """Driving the passive joint adds its column to B and leaves A as it was."""
    plain = m.make_params(robot, {"cf1": 0.05, "b2": 0.01})
    driven = m.drive_passive(plain, 0.5)
    assert np.asarray(driven.actuation).tolist() == [1.0, 1.0]
    passive = 1 if robot == "pendubot" else 0
    assert float(driven.torque_limit[passive]) == 0.5
    assert float(driven.torque_limit[1 - passive]) == 6.0
    A0, B0 = linearize(plain, UPRIGHT)
    A, B = linearize(driven, UPRIGHT)
    np.testing.assert_array_equal(A, A0)
    assert B.shape == (4, 2)
    h = 1e-6
    for col in range(2):  # columns in joint order
        du = np.zeros(2)
        du[col] = h
        B_fd = (_xdot(driven, UPRIGHT, du) - _xdot(driven, UPRIGHT, -du)) / (2 * h)
        np.testing.assert_allclose(B[:, col], B_fd, rtol=1e-6, atol=1e-6)
    np.testing.assert_array_equal(B[:, 1 - passive], B0[:, 0])


@pytest.mark.parametrize("robot", ROBOTS)
def test_two_input_lqr_solves_riccati_and_keeps_the_passive_torque_small(robot):
    passive = 1 if robot == "pendubot" else 0
    st = _stab(robot, R_passive=10.0)
    st_driven = LQRStabilizer(
        m.drive_passive(m.make_params(robot), 0.5), UPRIGHT, Q=st.Q, R=st.R, R_passive=10.0,
        enter=1.0, leave=2.0,
    )  # fmt: skip
    assert st_driven.joints == (0, 1) and st_driven.joint == 1 - passive
    A, B, S, K = st_driven.A, st_driven.B, st_driven.S, st_driven.K
    assert K.shape == (2, 4)
    Rm = np.diag([st.R if j == 1 - passive else 10.0 for j in range(2)])
    residual = A.T @ S + S @ A - S @ B @ np.linalg.solve(Rm, B.T) @ S + np.diag(st.Q)
    assert np.max(np.abs(residual)) < 1e-8 * np.max(np.abs(S))
    np.testing.assert_allclose(K, np.linalg.solve(Rm, B.T @ S))
    assert np.all(st_driven.closed_loop_eigenvalues().real < 0.0)
    # a second input can only lower the cost-to-go
    assert np.all(np.linalg.eigvalsh(st.S - S) > -1e-9)
    e = np.array([0.01, -0.02, 0.05, -0.05])
    u = st_driven.torque(UPRIGHT + e)
    np.testing.assert_allclose(u, -(K @ e))
    e_far = 40 * e
    far = st_driven.torque(UPRIGHT + e_far)
    limits = np.where(np.arange(2) == passive, 0.5, 6.0)
    np.testing.assert_allclose(far, np.clip(-(K @ e_far), -limits, limits))  # each its own limit
    assert abs(far[passive]) == 0.5
    with pytest.raises(ValueError, match="needs R_passive"):
        LQRStabilizer(st_driven.params, UPRIGHT, Q=st.Q, R=st.R, enter=1.0, leave=2.0)


def test_drive_passive_refuses_what_it_cannot_mean():
    with pytest.raises(ValueError, match="one passive joint"):
        m.drive_passive(m.make_params("double_pendulum"), 0.5)
    with pytest.raises(ValueError, match="between 0 and the active joint's 6 N m"):
        m.drive_passive(m.make_params("acrobot"), 6.0)
    with pytest.raises(ValueError, match="between 0"):
        m.drive_passive(m.make_params("pendubot"), 0.0)


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["passive_torque=-0.1"], "passive_torque must be a non-negative number"),
        (["robot=double_pendulum", "passive_torque=0.5"], "has no passive joint"),
    ],
)
def test_bad_passive_torque_is_a_config_error(overrides, message):
    with pytest.raises(ConfigError, match=message):
        load_config("pendubot", overrides=overrides)


def test_passive_torque_is_left_out_of_the_resolved_config_while_off():
    base = load_config("acrobot_lqr")
    assert base.passive_torque == 0.0 and "passive_torque" not in base.to_dict()
    assert "lqr_R_passive" not in base.to_dict()["stabilizer"]
    on = load_config("acrobot_lqr", overrides=["passive_torque=0.5", "lqr_R_passive=3"])
    assert on.to_dict()["passive_torque"] == 0.5
    assert on.to_dict()["stabilizer"]["lqr_R_passive"] == 3.0


@pytest.mark.parametrize("robot", ROBOTS)
def test_lqr_with_the_passive_joint_holds_the_upright_within_its_limit(robot):
    """The controller plans and stabilises with both joints; on a plant whose passive joint
    takes a torque, it holds the top with the passive torque non-zero and within 0.5 N m."""
    passive = 1 if robot == "pendubot" else 0
    c = _controller(robot, "passive_torque=0.5", "sigma=[0.2, 0.2]")
    np.testing.assert_array_equal(np.asarray(c.model_params.actuation), [1.0, 1.0])
    x0 = UPRIGHT + np.array([0.02, -0.02, 0.1, -0.1])
    plant = m.drive_passive(m.make_params(robot), 0.5)
    res = Simulator(plant, 0.002).simulate(c, t_final=3.0, x0=x0)
    assert np.max(np.abs(wrap_error(res.X[-1], UPRIGHT)[:2])) < 1e-3
    assert np.max(np.abs(res.U[:, passive])) <= 0.5
    assert np.max(np.abs(res.U[:10, passive])) > 1e-3  # it is used
    # far from the top MPPI samples the passive joint too, within its limit
    c.reset()
    c.init()
    u = np.array(
        [c.get_control_output(np.array([0.3, 0.0, 0.0, 0.0]), 0.002 * i) for i in range(5)]
    )
    assert np.max(np.abs(u[:, passive])) <= 0.5 and np.any(u[:, passive] != 0.0)


# -- wrapping and the switch ---------------------------------------------------------------


def test_wrap_error_over_several_turns():
    e = np.array([0.1, -0.2, 0.3, -0.4])
    for k1, k2 in [(0, 0), (3, -2), (-5, 7)]:
        x = UPRIGHT + e + np.array([2 * math.pi * k1, 2 * math.pi * k2, 0.0, 0.0])
        np.testing.assert_allclose(wrap_error(x, UPRIGHT), e, atol=1e-12)
    # q1 = 0 (hanging) is pi away from the goal, never 0 away
    assert abs(wrap_error([0.0, 0.0, 0.0, 0.0], UPRIGHT)[0]) == pytest.approx(math.pi)


def test_hysteresis_enter_and_leave():
    h = Hysteresis(1.0, 2.0)
    seq = [3.0, 1.5, 0.9, 1.5, 1.99, 2.01, 1.5, 0.5, math.nan, 0.5]
    got = [h.update(v) for v in seq]
    assert got == [False, False, True, True, True, False, False, True, False, True]
    h.reset()
    assert not h.active and not h.update(1.5)  # after a reset the switch needs `enter`
    with pytest.raises(ValueError, match="enter < leave"):
        Hysteresis(2.0, 1.0)


@pytest.mark.parametrize("robot", ROBOTS)
def test_switch_and_torque_over_several_turns(robot):
    st = _stab(robot)
    e = np.array([0.002, -0.001, 0.01, -0.01])
    near = UPRIGHT + e
    turned = near + np.array([-6 * math.pi, 4 * math.pi, 0.0, 0.0])  # three turns back
    assert st.value(turned) == pytest.approx(st.value(near), rel=1e-9)
    assert st.value(near) < st.switch.enter
    assert st.update(turned)
    u, u_turned = st.torque(near), st.torque(turned)
    np.testing.assert_allclose(u, u_turned, rtol=1e-9, atol=1e-12)
    passive = 1 if robot == "pendubot" else 0
    assert u[passive] == 0.0 and u[1 - passive] == pytest.approx(-(st.K[0] @ e))
    far = UPRIGHT + np.array([0.5, 0.5, 3.0, 3.0])
    u_far = st.torque(far)
    assert abs(u_far[1 - passive]) == 6.0 and u_far[passive] == 0.0  # clipped to the limit
    assert not st.update(far)  # far above `leave`


# -- config -----------------------------------------------------------------------------------


def test_default_config_has_no_stabilizer_and_lqr_configs_change_only_the_name():
    for robot in ROBOTS:
        base = load_config(robot)
        assert base.stabilizer == StabilizerConfig() and base.stabilizer.name == "none"
        assert "stabilizer" not in base.to_dict()  # resolved configs stay as before
        lqr = load_config(f"{robot}_lqr")
        assert lqr.stabilizer.name == "lqr"
        assert lqr.mppi == base.mppi and lqr.detector == base.detector
        assert lqr.to_dict()["stabilizer"]["name"] == "lqr"
    cfg = load_config(
        "pendubot", overrides=["stabilizer.name=lqr", "enter=0.5", "leave=3", "lqr_R=2"]
    )
    assert (cfg.stabilizer.name, cfg.stabilizer.enter, cfg.stabilizer.leave) == ("lqr", 0.5, 3.0)
    assert cfg.stabilizer.lqr_R == 2.0
    assert load_config("pendubot", overrides=["Q=[1, 1, 1, 1]"]).mppi.Q == (1.0, 1.0, 1.0, 1.0)


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["stabilizer.name=pid"], "unknown stabilizer 'pid': choose one of none, lqr"),
        (["stabilizer.gain=3"], "unknown key(s) ['stabilizer.gain']"),
        (["enter=-1"], "stabilizer.enter must be a positive number"),
        (["enter=3", "leave=2"], "stabilizer.leave must be larger than stabilizer.enter"),
        (["lqr_R=0"], "stabilizer.lqr_R must be a positive number"),
        (["lqr_R_passive=-1"], "stabilizer.lqr_R_passive must be a positive number"),
        (["lqr_Q=[1, 1, 1]"], "stabilizer.lqr_Q: expected a list of 4 numbers"),
        (["lqr_Q=[1, -1, 1, 1]"], "stabilizer.lqr_Q must be four finite, non-negative"),
        (["while_active=sometimes"], "stabilizer.while_active must be one of plan, skip"),
    ],
)
def test_bad_stabilizer_values_are_config_errors(overrides, message):
    with pytest.raises(ConfigError) as err:
        load_config("pendubot", overrides=overrides)
    assert message in str(err.value)


def test_lqr_at_a_goal_that_is_not_an_equilibrium_is_a_config_error():
    cfg = load_config("pendubot_lqr", overrides=[*SMALL, "goal=[1.0, 0.0, 0.0, 0.0]"])
    with pytest.raises(ConfigError, match=r"stabilizer: goal .* is not an equilibrium"):
        VIMPPIController(cfg)


# -- the controller --------------------------------------------------------------------------


def test_default_config_reproduces_mppi_bit_for_bit():
    """``stabilizer: none`` (with any other stabiliser values) is today's MPPI call, exactly."""
    plain = VIMPPIController(load_config("pendubot", overrides=SMALL))
    inert = VIMPPIController(
        load_config("pendubot", overrides=[*SMALL, "enter=5", "leave=9", "while_active=skip"])
    )
    plain.init()
    inert.init()
    assert plain.stabilizer is None and inert.stabilizer is None
    state = plain.planner.initial_state(plain.config.mppi.seed, plain.dtype)
    rng = np.random.default_rng(0)
    for i in range(6):
        # near the top, where the LQR would take over, and with a call gap at i = 3
        x = UPRIGHT + rng.normal(0.0, 0.01, 4)
        t = 0.002 * i + (0.3 if i >= 3 else 0.0)
        u_ref, state, _ = plain.planner.plan(plain.params, state, x, t)
        u_plain, u_inert = plain.get_control_output(x, t), inert.get_control_output(x, t)
        np.testing.assert_array_equal(u_plain, np.asarray(u_ref, float))
        np.testing.assert_array_equal(u_inert, u_plain)
    assert plain.stats().keys() == inert.stats().keys()
    assert "stabilizer_calls" not in plain.stats()


@pytest.mark.parametrize(("robot", "mode"), [("pendubot", "plan"), ("acrobot", "skip")])
def test_lqr_holds_the_upright(robot, mode):
    c = _controller(robot, f"while_active={mode}")
    x0 = UPRIGHT + np.array([0.02, -0.02, 0.1, -0.1])
    assert c.stabilizer.value(x0) < c.stabilizer.switch.enter
    res = Simulator(m.make_params(robot), 0.002).simulate(c, t_final=3.0, x0=x0)
    assert np.max(np.abs(res.X[-1, 2:])) < 1e-3
    assert np.max(np.abs(wrap_error(res.X[-1], UPRIGHT)[:2])) < 1e-3
    s = c.stats()
    assert s["stabilizer_fraction"] == 1.0 and s["stabilizer_calls"] == s["calls"] == len(res.U)
    assert s["mppi_calls"] == (len(res.U) if mode == "plan" else 0)
    passive = 1 if robot == "pendubot" else 0
    assert np.all(res.U[:, passive] == 0.0) and np.max(np.abs(res.U)) <= 6.0


@pytest.mark.parametrize("mode", ["plan", "skip"])
def test_a_disturbance_resets_the_switch(mode):
    c = _controller("pendubot", f"while_active={mode}")
    st = c.stabilizer
    near = UPRIGHT + np.array([0.001, 0.0, 0.0, 0.0])
    # a state between `enter` and `leave`: held by the hysteresis, not entered afresh
    direction = np.array([0.0, 0.0, 0.0, 1.0])
    mid = UPRIGHT + direction * math.sqrt(1.5 / float(direction @ st.S @ direction))
    assert st.switch.enter < st.value(mid) < st.switch.leave
    c.get_control_output(near, 0.0)
    c.get_control_output(mid, 0.002)
    assert c.stats()["stabilizer_calls"] == 2 and st.switch.active  # hysteresis holds it
    u = c.get_control_output(mid, 0.3)  # after a reset-like gap of 0.3 s
    s = c.stats()
    assert not st.switch.active and s["stabilizer_calls"] == 2 and s["detections"] == 1
    assert u[1] == 0.0 and not np.allclose(u, st.torque(mid))  # MPPI's torque
    assert s["mppi_calls"] == (3 if mode == "plan" else 1)
    c.get_control_output(near, 0.302)  # back in: entered again
    assert st.switch.active and c.stats()["stabilizer_entries"] == 2
    c.reset()
    assert not st.switch.active
    assert c.stats()["calls"] == 0 and c.stats()["stabilizer_calls"] == 0
    assert c.n_detections == 0


def test_skip_mode_reseeds_mppi_without_counting_a_detection():
    c = _controller("pendubot", "while_active=skip")
    near = UPRIGHT + np.array([0.001, 0.0, 0.0, 0.0])
    far = UPRIGHT + np.array([0.3, 0.0, 0.0, 0.0])
    for i in range(5):
        c.get_control_output(near, 0.002 * i)
    assert c.stats()["mppi_calls"] == 0
    c.get_control_output(far, 0.010)  # leaves the stabiliser: MPPI starts afresh
    s = c.stats()
    assert s["mppi_calls"] == 1 and s["detections"] == 0 and not s["stabilizer_active"]
    assert float(c.state.t_prev) == pytest.approx(0.010)
