"""The twin_icra2025 training scheme: physics against the numpy twin, the reset against the
hardware reset wrapper, action, sensing, domain randomisation, and a trained 2-D policy
through the loader, the ar-eapo-hardware controller and the twin's hardware protocol."""

from __future__ import annotations

import dataclasses
import math
import shutil

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import torch

from ar_eapo_policy import jax_env
from ar_eapo_policy import jax_twin_env as tw
from ar_eapo_policy.algorithm import AlgorithmConfig, PolicyConfig
from ar_eapo_policy.env import EnvConfig
from ar_eapo_policy.env import reward as np_reward
from ar_eapo_policy.training import TrainConfig, config_from_dict, load_config, train
from vimppi_controller import model as m
from vimppi_controller.config import ConfigError
from vimppi_controller.harness.perturbation import PerturbationSchedule, PerturbationWrapper
from vimppi_controller.twin.model import MODEL_1_0, lagged_rk4_step, load_twin, quantise
from vimppi_controller.twin.protocols import ResetSettings

torch.set_num_threads(1)

ROBOTS = ("pendubot", "acrobot")
VMAX = {"pendubot": 25.0, "acrobot": 20.0}


def twin_cfg(robot: str = "pendubot", **kw) -> EnvConfig:
    base = {
        "robot": robot,
        "dt": 0.002,
        "scheme": "twin_icra2025",
        "n_disturbances": 10,
        "reset_length": 1.0,
        "max_velocity": VMAX[robot],
        "max_steps": 100000,
        "random_truncation_probability": 0.0,
        "n_envs": 4,
    }
    base.update(kw)
    return EnvConfig(**base)


def np_sense(twin, x):
    s = twin.sensing
    q = [quantise(float(v), s.position_quantum) for v in x[:2]]
    vr = s.velocity_range
    v = [quantise(min(max(float(w), -vr), vr), s.velocity_quantum) for w in x[2:]]
    return np.array(q + v)


def np_period(twin, p, x, tau, command, lag, dt):
    """The hardware loop's plant over one period: the 6 N m clip, ceil(dt / 0.5 ms) steps."""
    target = [min(max(float(c), -6.0), 6.0) for c in command]
    n = max(1, math.ceil(dt / 5e-4 - 1e-9))
    for _ in range(n):
        x, tau = lagged_rk4_step(p, x, tau, target, lag, dt / n)
    return x, tau


# ---------------------------------------------------------------------------
# Physics and actuation against the numpy twin
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("robot", ROBOTS)
def test_lagged_step_equals_the_twins_numpy_step_over_a_trajectory(robot):
    cfg = twin_cfg(robot, n_envs=3)
    twin = load_twin(robot)
    tp = tw.twin_params(cfg, twin)
    draw = tw.draw_values(tp, jax.random.PRNGKey(3), 3)  # three different plants
    p = tw.env_plant(tp, draw)
    rng = np.random.default_rng(0)
    x = jnp.asarray(rng.uniform(-1, 1, (3, 4)))
    tau = jnp.zeros((3, 2))
    xs = [tuple(map(float, xi)) for xi in x]
    taus = [(0.0, 0.0)] * 3
    twins = [
        twin.replace({k: float(getattr(draw, f)[i]) for f, k in tw.DRAWN.items()}) for i in range(3)
    ]
    period = jax.jit(lambda x, tau, u: tw.plant_period(cfg, p, x, tau, u, draw.lag))
    u = rng.uniform(-7, 7, (3, 2))
    for k in range(300):
        if k % 7 == 0:  # a new command every 7 periods (beyond 6 N m: the loop's clip)
            u = rng.uniform(-7, 7, (3, 2))
        x, tau = period(x, tau, jnp.asarray(u))
        for i in range(3):
            xs[i], taus[i] = np_period(
                twins[i], twins[i].float_params(), xs[i], taus[i], u[i],
                twins[i].actuation.lag, cfg.dt,
            )  # fmt: skip
    np.testing.assert_allclose(np.asarray(x), np.array(xs), rtol=1e-12, atol=1e-11)
    np.testing.assert_allclose(np.asarray(tau), np.array(taus), rtol=1e-12, atol=1e-12)
    assert float(jnp.max(jnp.abs(x[:, 2:]))) > 1.0  # the trajectory moved


def test_zero_lag_applies_the_command_at_once_as_the_numpy_step():
    twin = load_twin("acrobot")
    tp = tw.twin_params(twin_cfg("acrobot"), twin)
    p = tw.env_plant(tp, tw.fitted_draw(tp, 1))
    x0, tau0, target = (0.3, -0.2, 1.0, 0.5), (2.0, -1.0), (0.5, 0.25)
    x, tau = tw.lagged_rk4_step(p, jnp.asarray([x0]), jnp.asarray([tau0]),
                                jnp.asarray([target]), 0.0, 5e-4)  # fmt: skip
    xn, taun = lagged_rk4_step(twin.float_params(), x0, tau0, target, 0.0, 5e-4)
    np.testing.assert_allclose(np.asarray(x[0]), xn, rtol=1e-13, atol=1e-14)
    np.testing.assert_allclose(np.asarray(tau[0]), taun)


# ---------------------------------------------------------------------------
# The reset against the hardware reset wrapper
# ---------------------------------------------------------------------------


class _Hold:
    def get_control_output_(self, x, t=None):
        return np.array([0.3, -0.1])


@pytest.mark.parametrize("robot", ROBOTS)
def test_reset_phase_equals_the_icra_reset_wrapper_in_the_hardware_loop(robot):
    """The numpy wrapper with the ICRA 2025 settings, called each period with the previous
    period's replies, its command through the twin's lag: the JAX reset phase from the same
    state gives the same state at the first call after the reset."""
    cfg = twin_cfg(robot, n_envs=1)
    twin = load_twin(robot)
    tp = tw.twin_params(cfg, twin)
    p, lag, dt = twin.float_params(), twin.actuation.lag, cfg.dt
    goal = np.array([2.5, -1.2, 0.0, 0.0])
    states = np.zeros((101, 4))
    states[0] = goal
    r = ResetSettings()
    wrapper = PerturbationWrapper(
        _Hold(),
        schedule=PerturbationSchedule(np.array([2.5 * dt] + [1e9] * 9), states),
        n_disturbances=10, t_max=60.0, reset_length=r.reset_length,
        params=m.plant_params(dict(MODEL_1_0)), kp=r.kp, ki=r.ki, kd=r.kd, pid_dt=r.pid_dt,
        pos_limit=r.pos_limit, vel_limit=r.vel_limit,
        pid_pos_contribution_limit=r.pid_pos_contribution_limit,
        shift_after_limit_reset=r.shift_after_limit_reset,
    )  # fmt: skip
    x, tau = (0.1, -0.05, 0.0, 0.0), (0.0, 0.0)
    x_meas = np_sense(twin, x)
    n_phase = jax_env.reset_phase_steps(cfg.reset_length, dt)
    start = None
    phase_reward = 0.0  # the reset's states' reward (numpy environment's), no torque cost
    for k in range(3 + n_phase + 1):
        t = k * dt
        u = wrapper.get_control_output(x_meas, t)
        if wrapper.reset_mode and start is None:
            start = (x, x_meas.copy(), tau)
            assert k == 3
        if k == 3 + n_phase:  # the first call after the reset is the controller's again
            assert not wrapper.reset_mode
            break
        x_meas = np_sense(twin, x)
        x, tau = np_period(twin, p, x, tau, u, lag, dt)
        if start is not None:
            phase_reward += float(np_reward(cfg, np.asarray(x), 0.0))
    x0, xm0, tau0 = start
    zeros = (jnp.zeros((1, 2)), jnp.zeros((1, 2)), jnp.zeros(1, jnp.int32))
    xj, xmj, tauj, _, total = tw.reset_phase(
        cfg, tp, tw.fitted_draw(tp, 1), jnp.asarray([x0]), jnp.asarray([xm0]),
        jnp.asarray([tau0]), jnp.asarray([goal[:2]]), zeros,
    )  # fmt: skip
    np.testing.assert_allclose(np.asarray(xj[0]), x, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(np.asarray(xmj[0]), x_meas, atol=1e-12)
    np.testing.assert_allclose(np.asarray(tauj[0]), tau, rtol=1e-9, atol=1e-9)
    assert abs(x[0] - goal[0]) < 0.3  # the reset reached its target
    # the phase's reward: its states' cost only (the reset's torques are not the policy's)
    np.testing.assert_allclose(float(total[0]), phase_reward, rtol=1e-9)


def test_reset_pid_keeps_its_memory_and_caps_the_position_term():
    cfg = twin_cfg(n_envs=1)
    tp = tw.twin_params(cfg)
    x = jnp.asarray([[0.0, 0.0, 0.0, 0.0]])
    goal = jnp.asarray([[3.0, -3.0]])
    pid = (jnp.zeros((1, 2)), jnp.zeros((1, 2)), jnp.zeros(1, jnp.int32))
    u, pid = tw.reset_pid(tp, x, goal, pid)
    np.testing.assert_allclose(np.asarray(u[0]), [3.0, -3.0])  # kp e = 6 capped at 3, G(0) = 0
    u, pid = tw.reset_pid(tp, x, goal, pid)
    u, pid = tw.reset_pid(tp, x.at[0, 0].set(0.01), goal, pid)  # third error: the D term acts
    assert int(pid[2][0]) == 3
    assert float(u[0, 0]) < 3.0 - 1.0  # kd (-0.01) / 0.001 = -3 before gravity


# ---------------------------------------------------------------------------
# Action, sensing, episodes
# ---------------------------------------------------------------------------


def test_two_d_action_scales_to_the_active_and_passive_limits():
    a = jnp.asarray([[1.0, 1.0], [-0.5, 0.5]])
    np.testing.assert_allclose(np.asarray(tw.torques(twin_cfg("pendubot"), a)),
                               [[6.0, 0.5], [-3.0, 0.25]])  # fmt: skip
    np.testing.assert_allclose(np.asarray(tw.torques(twin_cfg("acrobot"), a)),
                               [[0.5, 6.0], [-0.25, 3.0]])  # fmt: skip
    cfg = twin_cfg("pendubot", passive_torque=0.3)
    np.testing.assert_allclose(np.asarray(tw.torques(cfg, a))[0], [6.0, 0.3])
    assert cfg.action_dim == 2 and EnvConfig().action_dim == 1


def test_invalid_twin_settings_are_refused():
    with pytest.raises(ValueError, match="passive_torque"):
        twin_cfg(passive_torque=7.0)
    with pytest.raises(ValueError, match="randomisation_scale"):
        twin_cfg(randomisation_scale=-1.0)
    with pytest.raises(ValueError, match="twin must be"):
        twin_cfg(twin="")
    with pytest.raises(ConfigError, match="neither a file nor a shipped twin"):
        tw.twin_params(twin_cfg(twin="no_such_twin"))
    with pytest.raises(ConfigError, match=r"unknown env\.scheme"):
        config_from_dict({"env": {"scheme": "twin"}})
    with pytest.raises(ValueError, match="jax_twin_env"):
        jax_env.reset(twin_cfg(), jax_env.plant(), jax.random.PRNGKey(0))


def test_observation_is_the_previous_periods_quantised_saturated_reply():
    cfg = twin_cfg("pendubot", n_envs=2)
    twin = load_twin("pendubot")
    tp = tw.twin_params(cfg, twin)
    state, _ = tw.reset(cfg, tp, jax.random.PRNGKey(0))
    x = jnp.asarray([[0.1234, -2.0, 19.9, -0.123], [1.0, 0.5, -1.0, -15.0]])
    state = state._replace(x=x, t=jnp.zeros(2), reset_times=state.reset_times + 100.0)
    state2, out = tw.step(cfg, tp, state, jnp.zeros((2, 2)), jax.random.PRNGKey(1))
    want = np.stack([np_sense(twin, xi) for xi in np.asarray(x)])
    np.testing.assert_allclose(np.asarray(state2.x_meas), want, atol=1e-15)
    fast = np.asarray(tw.sense(tp, jnp.asarray([[0.0, 0.0, 30.0, -24.0]])))[0, 2:]
    vq = twin.sensing.velocity_quantum
    np.testing.assert_allclose(fast, [quantise(22.5, vq), quantise(-22.5, vq)])  # saturated
    obs = jax_env.observation(jnp.asarray(want), cfg.max_velocity)
    np.testing.assert_array_equal(np.asarray(out.obs), np.asarray(obs))  # one period old
    assert not np.allclose(np.asarray(state2.x), np.asarray(x))  # the plant moved on
    # the next step observes the state this step reached
    _, out3 = tw.step(cfg, tp, state2, jnp.zeros((2, 2)), jax.random.PRNGKey(2))
    np.testing.assert_array_equal(
        np.asarray(out3.obs), np.asarray(jax_env.observation(tw.sense(tp, state2.x), 25.0))
    )


def test_domain_randomisation_draws_per_env_and_per_run():
    cfg = twin_cfg("acrobot", n_envs=16)
    twin = load_twin("acrobot")
    tp = tw.twin_params(cfg, twin)
    a = tw.draw_values(tp, jax.random.PRNGKey(0), 16)
    b = tw.draw_values(tp, jax.random.PRNGKey(1), 16)
    for name, key in tw.DRAWN.items():
        va, vb = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert np.all(va >= 0) and np.all(vb >= 0), name
        if twin.uncertainty.get(key, 0.0) > 0:
            assert len(np.unique(va[va > 0])) > 4, name  # differ per environment
            assert not np.allclose(va, vb), name  # and per run
    fitted = tw.twin_params(dataclasses.replace(cfg, randomisation_scale=0.0), twin)
    c = tw.draw_values(fitted, jax.random.PRNGKey(0), 16)
    for name, key in tw.DRAWN.items():
        np.testing.assert_array_equal(np.asarray(getattr(c, name)), twin.value(key))
    # a new run draws again: runs of 0.01 s (no resets) end after five steps
    short = dataclasses.replace(cfg, run_seconds=0.01, n_disturbances=0)
    state, _ = tw.reset(short, tp, jax.random.PRNGKey(2))
    state = state._replace(t=jnp.zeros(16), reset_times=state.reset_times + 100.0)
    before = np.asarray(state.draw.cf1)
    step = jax.jit(lambda s, k: tw.step(short, tp, s, jnp.zeros((16, 2)), k))
    ended = np.zeros(16, bool)
    for k in range(6):
        state, out = step(state, jax.random.PRNGKey(10 + k))
        ended |= np.asarray(out.done)
        assert not bool(jnp.any(out.perturbed))
    assert ended.all()
    after = np.asarray(state.draw.cf1)
    assert np.all(after != before) and np.all(after >= 0)


def test_runs_have_the_scheduled_and_the_limit_resets():
    cfg = twin_cfg("pendubot", n_envs=2)
    tp = tw.twin_params(cfg)
    state, _ = tw.reset(cfg, tp, jax.random.PRNGKey(0))
    times = jnp.asarray([[0.001] + [30.0] * 9, [50.0 + i for i in range(10)]])
    x = jnp.asarray([[0.0, 0.0, 0.0, 0.0], [11.5, 0.0, 0.0, 0.0]])  # env 1 beyond 3.5 pi
    state = state._replace(x=x, x_meas=tw.sense(tp, x), t=jnp.zeros(2), reset_times=times,
                           reset_index=jnp.zeros(2, jnp.int32))  # fmt: skip
    state, out = tw.step(cfg, tp, state, jnp.zeros((2, 2)), jax.random.PRNGKey(1))
    assert out.perturbed.tolist() == [True, True] and out.done.tolist() == [True, True]
    n_phase = jax_env.reset_phase_steps(1.0, 0.002)
    np.testing.assert_allclose(np.asarray(state.t), (1 + n_phase) * 0.002)
    assert state.reset_index.tolist() == [1, 0]  # a limit reset is not a scheduled one
    np.testing.assert_allclose(np.asarray(state.reset_times[1]), np.asarray(times[1]) + 1.0)
    assert float(jnp.max(jnp.abs(state.x[:, :2]))) < 3.5 * math.pi  # pulled back in range
    assert state.steps.tolist() == [0, 0]
    # by default both are timeouts to the trainer; the limit reset's phase is reported
    assert out.through.tolist() == [False, False]
    assert out.through_periods.tolist() == [0, n_phase]
    assert float(out.through_reward[0]) == 0.0 and float(out.through_reward[1]) < 0.0


def test_a_limit_reset_seen_through_is_a_transition_to_the_state_after_it():
    """``limit_reset: continue``: the step that ran out of bounds is not a timeout; its
    reward adds the reset phase's reward net of the average over the phase's periods,
    the next value is that of the state after the reset. A scheduled reset stays a
    timeout, bootstrapped from the state before it."""
    from ar_eapo_policy import jax_algorithm as ja

    policy = PolicyConfig(pi=(8, 8), vf=(8, 8))
    alg = AlgorithmConfig(n_steps=2, batch_size=4, n_epochs=1)
    rows = {}
    for mode in ("truncate", "continue"):
        cfg = twin_cfg("pendubot", n_envs=2, dt=0.01, limit_reset=mode)
        tp = tw.twin_params(cfg)
        st = ja.init_state(cfg, policy, tp, seed=0)
        env = st.env
        times = jnp.asarray([[0.001] + [30.0] * 9, [50.0 + i for i in range(10)]])
        x = jnp.asarray([[0.0, 0.0, 0.0, 0.0], [11.5, 0.0, 0.0, 0.0]])  # env 1 out of range
        env = env._replace(x=x, x_meas=tw.sense(tp, x), t=jnp.zeros(2), reset_times=times,
                           reset_index=jnp.zeros(2, jnp.int32))  # fmt: skip
        rho = jnp.asarray(-0.25, st.averages.rho_r.dtype)
        st = st._replace(
            env=env,
            last_obs=ja.normalize(st.rms, tw.observe(cfg, env)),
            last_starts=jnp.zeros(2, bool),
            averages=st.averages._replace(rho_r=rho),
        )
        key = jax.random.PRNGKey(4)
        _, roll, _ = ja._rollout(cfg, alg, policy.activation, tp, st, key)
        # the environment's own step with the same keys and actions
        k_env = jax.random.split(jax.random.split(key, alg.n_steps)[0])[1]
        _, out = tw.step(cfg, tp, env, roll.actions[0], k_env)
        rms = ja.rms_update(st.rms, out.obs)  # the statistics the rollout's first step used
        v_end, _ = ja.critic(st.params, ja.normalize(rms, out.terminal_obs), policy.activation)
        rows[mode] = (roll, out, v_end)
    n_phase = jax_env.reset_phase_steps(1.0, 0.01)
    roll, out, v_end = rows["truncate"]
    assert out.done.tolist() == [True, True] and out.through.tolist() == [False, False]
    timeout = np.asarray(out.reward + v_end)
    np.testing.assert_allclose(np.asarray(roll.rewards[0]), timeout, rtol=1e-5)
    assert np.asarray(roll.starts[1]).tolist() == [True, True]
    roll, out, v_end = rows["continue"]
    assert out.through.tolist() == [False, True] and out.through_periods.tolist() == [0, n_phase]
    want = float(out.reward[1]) + float(out.through_reward[1]) + 0.25 * n_phase
    np.testing.assert_allclose(float(roll.rewards[0, 1]), want, rtol=1e-5)
    timeout = float(out.reward[0] + v_end[0])
    np.testing.assert_allclose(float(roll.rewards[0, 0]), timeout, rtol=1e-5)
    assert np.asarray(roll.starts[1]).tolist() == [True, False]  # env 1 goes on
    assert np.asarray(roll.dones[0]).tolist() == [True, True]  # both episodes still counted


def test_limit_reset_setting_is_checked():
    with pytest.raises(ValueError, match=r"unknown env\.limit_reset 'ignore'.*truncate, continue"):
        twin_cfg(limit_reset="ignore")
    with pytest.raises(ValueError, match="only scheme twin_icra2025 has them"):
        EnvConfig(scheme="simulation_v3", limit_reset="continue")


# ---------------------------------------------------------------------------
# Training and the trained policy on the twin's leaderboard
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def twin_run(tmp_path_factory):
    base = load_config("configs/ar_eapo_pendubot_twin.yaml")
    cfg = TrainConfig(
        total_timesteps=256,
        seed=3,
        checkpoint_every=128,
        trainer="jax",
        env=dataclasses.replace(base.env, n_envs=8, limit_reset="continue"),
        algorithm=AlgorithmConfig(n_steps=16, batch_size=64, n_epochs=2),
        policy=PolicyConfig(pi=(16, 16), vf=(16, 16)),
    )
    out = tmp_path_factory.mktemp("twin") / "pendubot"
    trainer = train(cfg, out, show_progress=False, log=lambda s: None)
    return out, trainer


def test_smoke_run_writes_a_two_d_policy_the_loader_reads(twin_run):
    from ar_eapo_policy.loader import load_policy

    out, trainer = twin_run
    assert trainer.num_timesteps == 256
    loaded = load_policy(out)
    assert loaded.actor.action_dim == 2
    assert loaded.training["scheme"] == "twin_icra2025"
    assert loaded.training["passive_torque"] == 0.5
    assert loaded.training["dt"] == trainer.config.env.dt == 0.01  # the config's
    x = np.random.default_rng(1).uniform(-3, 3, (16, 4))
    want = trainer.deterministic_action(x)
    assert want.shape == (16, 2)
    from ar_eapo_policy.policy import ArEapoPolicy

    policy = ArEapoPolicy.from_path(out, "pendubot", vmax=25.0, dtype="float64")
    u = np.stack([policy(xi) for xi in x])
    np.testing.assert_allclose(u, want * np.array([6.0, 0.5]), atol=1e-5)


def test_hardware_controller_runs_the_trained_policy_on_the_twin(twin_run):
    from ar_eapo_policy.controller import make_ar_eapo_hardware_controller
    from vimppi_controller.twin.protocols import protocol_for

    out, _ = twin_run
    ctrl = make_ar_eapo_hardware_controller("pendubot", policy=out)
    assert ctrl.policy.vmax == 25.0 and ctrl.policy.passive_torque_limit == 0.5
    assert ctrl.controller_dt == 0.01 and ctrl.lowpass is None  # the period it trained at
    fast = make_ar_eapo_hardware_controller(
        "pendubot", policy=out, overrides=["controller_dt=0.002"]
    )
    assert fast.controller_dt == 0.002  # or the hardware entry's, when asked
    ctrl.init()
    x = np.random.default_rng(2).uniform(-20, 20, (200, 4))
    u = np.stack([ctrl.get_control_output(xi, 0.0) for xi in x])
    assert np.all(np.abs(u) <= np.array([6.0, 0.5]) + 1e-12)
    proto = protocol_for("icra2025_hardware", "pendubot", latency=1e-4)
    res = proto.episode(ctrl, "pendubot", 0, t_final=0.2)
    assert res.hardware_record.safety_stop is None
    assert res.metadata["hardware_events"]["rules_clipped_calls"] == 0
    assert len(res.T) == round(0.2 / ctrl.controller_dt)  # the loop runs at its period


def test_a_two_d_file_without_its_training_config_is_refused(twin_run, tmp_path):
    from ar_eapo_policy.loader import PolicyFileError, load_policy

    out, _ = twin_run
    bare = tmp_path / "bare"
    bare.mkdir()
    for name in ("model.zip", "vec_normalize_env.pkl"):
        shutil.copy(out / name, bare / name)
    with pytest.raises(PolicyFileError, match="twin_icra2025"):
        load_policy(bare)
