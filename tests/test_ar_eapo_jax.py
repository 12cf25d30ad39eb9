"""The JAX AR-EAPO trainer: environment against the harness, update against SB3, files, resume."""

from __future__ import annotations

import dataclasses
import math
import shutil

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import torch
from conftest import shared_file

from ar_eapo_policy import jax_algorithm as ja
from ar_eapo_policy import jax_env
from ar_eapo_policy.algorithm import AREAPO, AlgorithmConfig, PolicyConfig
from ar_eapo_policy.env import EnvConfig, SwingUpVecEnv
from ar_eapo_policy.env import observation as np_observation
from ar_eapo_policy.env import reward as np_reward
from ar_eapo_policy.training import TrainConfig, load_config, train
from vimppi_controller import model as m
from vimppi_controller.harness.perturbation import PerturbationSchedule, PerturbationWrapper
from vimppi_controller.harness.simulator import FloatParams, Simulator
from vimppi_controller.harness.simulator import rk4_step as harness_rk4

torch.set_num_threads(1)

V3 = {"scheme": "simulation_v3", "random_truncation_probability": 0.0}


def tiny(total: int = 256, **env) -> TrainConfig:
    """A JAX run of a few iterations with a tiny network (128 steps per iteration)."""
    return TrainConfig(
        total_timesteps=total,
        seed=5,
        checkpoint_every=128,
        trainer="jax",
        env=EnvConfig(n_envs=8, **env),
        algorithm=AlgorithmConfig(n_steps=16, batch_size=64, n_epochs=2),
        policy=PolicyConfig(pi=(16, 16), vf=(16, 16)),
    )


# ---------------------------------------------------------------------------
# Physics against the harness's plant
# ---------------------------------------------------------------------------


def test_rk4_equals_the_harness_step_on_the_reference_states():
    ref = np.load(shared_file("reference", "plant_reference.npz"))
    p = jax_env.plant()
    x, u = ref["x"], ref["u"]
    got = np.asarray(jax_env.rk4_step(p, jnp.asarray(x), u[:, 0], u[:, 1], 0.002))
    np.testing.assert_allclose(got, ref["x_next_rk4_dt0002"], rtol=0, atol=1e-12)


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_env_step_follows_the_harness_plant_step_by_step(robot):
    """A 20 s policy-like trajectory at the training dt: every step of the JAX environment
    (torque on the actuated joint only) equals the harness's RK4 step from the same state."""
    cfg = EnvConfig(robot=robot, n_envs=1)
    p = jax_env.plant()
    fp = FloatParams(m.plant_params())
    rng = np.random.default_rng(1)
    actions = np.clip(np.cumsum(rng.normal(0, 0.3, 2000)), -1, 1)
    x = np.array([0.01, -0.02, 0.0, 0.0])
    step = jax.jit(lambda x, a: jax_env.rk4_step(p, x, *jax_env.torques(cfg, a), cfg.dt))
    worst = 0.0
    heights = []
    for a in actions:
        u = [0.0, 0.0]
        u[0 if robot == "pendubot" else 1] = 6.0 * a
        want = np.array(harness_rk4(fp, tuple(x), u[0], u[1], cfg.dt))
        got = np.asarray(step(jnp.asarray(x), jnp.asarray(a)))
        worst = max(worst, float(np.max(np.abs(got - want))))
        x = want
        heights.append(-0.2 * math.cos(x[0]) - 0.3 * math.cos(x[0] + x[1]))
    assert worst < 1e-11
    assert max(heights) - min(heights) > 0.2  # the trajectory actually moved


def test_reward_and_observation_equal_the_numpy_environment():
    rng = np.random.default_rng(3)
    x = rng.uniform(-20, 20, (500, 4))
    a = rng.uniform(-1, 1, 500)
    for robot in ("pendubot", "acrobot"):
        cfg = EnvConfig(robot=robot)
        np.testing.assert_allclose(
            np.asarray(jax_env.reward(cfg, jnp.asarray(x), jnp.asarray(a))),
            np_reward(cfg, x, a),
            rtol=1e-12,
        )
    np.testing.assert_allclose(
        np.asarray(jax_env.observation(jnp.asarray(x), 30.0)), np_observation(x, 30.0), atol=1e-6
    )


def test_reset_phase_equals_the_harness_reset_mode():
    """Two resets of the simulation stage's wrapper (zero controller in between): the JAX
    phase from the harness's state at the reset's start, with the PID's memory carried
    from the first reset to the second, ends where the harness's reset mode ends."""

    class Zero:
        def get_control_output_(self, x, t=None):
            return np.zeros(2)

    targets = np.zeros((21, 4))
    targets[0, :2] = (2.5, -1.0)
    targets[1, :2] = (-0.7, 2.9)
    schedule = PerturbationSchedule(np.array([0.3, 1.1]), targets)
    wrapper = PerturbationWrapper(Zero(), schedule=schedule)
    res = Simulator().simulate(wrapper, t_final=1.6, x0=(0.4, -0.3, 1.0, -2.0))
    assert jax_env.reset_phase_steps(0.2) == 101
    p = jax_env.plant()
    total = 0
    memory = (jnp.zeros((1, 2)), jnp.zeros((1, 2)), jnp.zeros(1, jnp.int32))
    for k, (start, end) in enumerate(wrapper.disturbance_intervals):
        i, j = round(start / 0.002), round(end / 0.002)
        n_phase = j - i
        assert n_phase in (100, 101)  # as the harness's float time rounds
        total += n_phase
        x, *memory = jax_env.reset_phase(
            p, jnp.asarray(res.X[i][None]), jnp.asarray(targets[k, :2][None]), *memory, n_phase
        )
        np.testing.assert_allclose(np.asarray(x[0]), res.X[j], rtol=0, atol=1e-9)
        # it drives toward the target (0.2 s do not get there: the policy takes over mid-way)
        gap = np.linalg.norm(res.X[i][:2] - targets[k, :2])
        assert np.linalg.norm(res.X[j][:2] - targets[k, :2]) < gap
    assert int(memory[2][0]) == total


# ---------------------------------------------------------------------------
# Episode schemes
# ---------------------------------------------------------------------------


def _play(cfg: EnvConfig, n_steps: int, seed: int = 0):
    p = jax_env.plant()
    state, _ = jax_env.reset(cfg, p, jax.random.PRNGKey(seed))

    @jax.jit
    def roll(state, key):
        def body(s, k):
            s2, out = jax_env.step(cfg, p, s, jnp.zeros(cfg.n_envs), k)
            return s2, (out, s2.t, s2.x, s.reset_index)

        return jax.lax.scan(body, state, jax.random.split(key, n_steps))

    return state, jax.device_get(roll(state, jax.random.PRNGKey(seed + 1)))


def test_simulation_v3_runs_have_the_protocols_resets():
    cfg = EnvConfig(n_envs=8, **V3)
    start, (_, (out, t, x, _)) = _play(cfg, 13_000)
    # out of phase at the start: each environment somewhere in its first run
    assert len(set(np.round(np.asarray(start.t), 3))) == 8
    new_run = out.done & ~out.perturbed
    for e in range(8):
        runs = np.flatnonzero(new_run[:, e])
        assert len(runs) >= 2
        first, second = runs[0], runs[1]
        # a whole run: exactly 15 resets, 60 s of simulated time including the phases
        assert out.perturbed[first + 1 : second + 1, e].sum() == 15
        assert t[second - 1, e] == pytest.approx(60.0, abs=0.011)
        # a run starts near rest at t = 0, with the schedule restarted
        assert np.max(np.abs(x[first, e])) < 0.05 and t[first, e] == 0.0
        # a reset is a truncation; the next episode starts after the 0.202 s phase
        k = np.flatnonzero(out.perturbed[first + 1 : second + 1, e])[0] + first + 1
        assert out.done[k, e]
        assert t[k, e] - t[k - 1, e] == pytest.approx(0.01 + 0.202, abs=1e-9)
        assert 2.75 - 0.01 <= t[k - 1, e] + 0.01 <= 4.75 + 0.01  # 60/16 +- 1 s
        # the episode's first observation is the post-reset state, its terminal one is not
        assert not np.allclose(out.obs[k, e], out.terminal_obs[k, e])
    # about 16 episodes per 60 s run (15 resets + the run's end)
    assert out.done.sum() == pytest.approx(8 * 13_000 / (6000 - 15 * 20.2) * 16, rel=0.15)


def test_official_scheme_starts_near_rest_and_truncates():
    cfg = EnvConfig(n_envs=64, max_steps=200, random_truncation_probability=0.01)
    start, (_, (out, _, x, _)) = _play(cfg, 1000)
    assert np.max(np.abs(np.asarray(start.x))) < 0.06
    assert not out.perturbed.any()
    lengths = out.episode_length[out.done]
    assert lengths.max() == 200
    # geometric(0.01) truncated at 200: mean length 1/0.01 * (1 - 0.99**200) = 86.6
    assert lengths.mean() == pytest.approx(86.6, rel=0.1)
    ends = np.argwhere(out.done)
    assert np.max(np.abs(x[ends[:, 0], ends[:, 1]])) < 0.06  # the next episode near rest


def test_unknown_scheme_is_refused_with_the_valid_ones():
    with pytest.raises(ValueError, match="official, simulation_v3"):
        EnvConfig(scheme="v4")
    with pytest.raises(ValueError, match="needs trainer: jax"):
        TrainConfig(trainer="sb3", env=EnvConfig(scheme="simulation_v3"))


# ---------------------------------------------------------------------------
# The update against stable-baselines3's AREAPO
# ---------------------------------------------------------------------------


def test_squashed_log_prob_equals_sb3():
    from stable_baselines3.common.distributions import SquashedDiagGaussianDistribution

    rng = np.random.default_rng(0)
    mean = rng.normal(0, 1, 64).astype(np.float32)
    log_std = rng.uniform(-2, 0.5, 64).astype(np.float32)
    g = (mean + np.exp(log_std) * rng.normal(0, 1, 64)).astype(np.float32)
    a = np.tanh(g)
    dist = SquashedDiagGaussianDistribution(1).proba_distribution(
        torch.tensor(mean[:, None]), torch.tensor(log_std[:, None])
    )
    with_g = dist.log_prob(torch.tensor(a[:, None]), torch.tensor(g[:, None])).numpy()
    inverted = dist.log_prob(torch.tensor(a[:, None])).numpy()
    np.testing.assert_allclose(ja.squashed_log_prob(mean, log_std, g, a), with_g, atol=2e-5)
    np.testing.assert_allclose(
        ja.squashed_log_prob(mean, log_std, ja.atanh_clamped(a), a), inverted, atol=2e-4
    )


def test_running_stats_equal_sb3():
    from stable_baselines3.common.running_mean_std import RunningMeanStd

    rng = np.random.default_rng(1)
    ref = RunningMeanStd(shape=(4,))
    ours = ja.rms_init(jnp.float64)
    for _ in range(5):
        batch = rng.normal(2.0, 3.0, (64, 4))
        ref.update(batch)
        ours = ja.rms_update(ours, jnp.asarray(batch))
    np.testing.assert_allclose(ours.mean, ref.mean, rtol=1e-12)
    np.testing.assert_allclose(ours.var, ref.var, rtol=1e-12)
    assert float(ours.count) == pytest.approx(ref.count)


def test_differential_gae_equals_the_sb3_buffer():
    from gymnasium import spaces

    from ar_eapo_policy.algorithm import AREAPORolloutBuffer

    rng = np.random.default_rng(2)
    T, n = 16, 4
    buf = AREAPORolloutBuffer(
        T, spaces.Box(-1, 1, (4,)), spaces.Box(-1, 1, (1,)), gamma=1.0, gae_lambda=0.8,
        n_envs=n, e_lambda=0.6,
    )  # fmt: skip
    buf.reset()
    arrays = {k: rng.normal(0, 1, (T, n)).astype(np.float32) for k in ("r", "v", "h", "ve")}
    starts = (rng.random((T, n)) < 0.2).astype(np.float32)
    buf.rewards[:] = arrays["r"]
    buf.values[:] = arrays["v"]
    buf.entropy_rewards[:] = arrays["h"]
    buf.entropy_values[:] = arrays["ve"]
    buf.episode_starts[:] = starts
    last_v, last_ve = rng.normal(0, 1, n), rng.normal(0, 1, n)
    dones = rng.random(n) < 0.5
    buf.compute_differential_returns(
        torch.tensor(last_v), torch.tensor(last_ve), dones, rho_r=0.3, rho_e=-0.2
    )
    adv, ret = ja.differential_gae(
        arrays["r"] - 0.3, arrays["v"], starts, last_v.astype(np.float32), dones, 0.8
    )
    e_adv, e_ret = ja.differential_gae(
        arrays["h"] + 0.2, arrays["ve"], starts, last_ve.astype(np.float32), dones, 0.6
    )
    np.testing.assert_allclose(adv, buf.advantages, atol=1e-5)
    np.testing.assert_allclose(ret, buf.returns, atol=1e-5)
    np.testing.assert_allclose(e_adv, buf.entropy_advantages, atol=1e-5)
    np.testing.assert_allclose(e_ret, buf.entropy_returns, atol=1e-5)


def test_loss_and_gradient_equal_sb3_areapo_train():
    """One minibatch through SB3's ``AREAPO.train`` (learning rate 0, so the clipped
    gradient stays in ``.grad``) and through the JAX loss, from the same weights."""
    from stable_baselines3.common.logger import Logger

    cfg = tiny()
    venv = SwingUpVecEnv(cfg.env)
    alg = cfg.algorithm
    model = AREAPO.from_config(
        venv, dataclasses.replace(alg, n_epochs=1, batch_size=128), cfg.policy
    )
    model.set_logger(Logger(None, []))
    model.lr_schedule = lambda _: 0.0
    params = ja.init_params(jax.random.PRNGKey(0), cfg.policy)
    model.policy.load_state_dict(
        {k: torch.as_tensor(v) for k, v in ja.to_sb3_state_dict(params).items()}
    )
    rng = np.random.default_rng(4)
    T, n = alg.n_steps, cfg.env.n_envs
    buf = model.rollout_buffer
    buf.reset()
    obs = rng.normal(0, 1, (T, n, 4)).astype(np.float32)
    with torch.no_grad():
        dist = model.policy._get_action_dist_from_latent(
            model.policy._latents(torch.tensor(obs.reshape(-1, 4)))[0]
        )
        act = dist.sample()
        old = dist.log_prob(act, dist.gaussian_actions).numpy() + rng.normal(0, 0.05, T * n)
    actions = act.numpy().reshape(T, n, 1)
    fields = {k: rng.normal(0, 1, (T, n)).astype(np.float32) for k in ("a", "g", "ea", "eg")}
    buf.observations[:] = obs
    buf.actions[:] = actions
    buf.log_probs[:] = old.reshape(T, n).astype(np.float32)
    buf.advantages[:], buf.returns[:] = fields["a"], fields["g"]
    buf.entropy_advantages[:], buf.entropy_returns[:] = fields["ea"], fields["eg"]
    buf.full = True
    model.train()
    grads_ref = {k: v.grad.numpy().copy() for k, v in model.policy.named_parameters()}

    batch = ja.Batch(
        obs=obs.reshape(-1, 4), actions=actions.reshape(-1),
        old_log_probs=old.astype(np.float32), advantages=fields["a"].reshape(-1),
        returns=fields["g"].reshape(-1), entropy_advantages=fields["ea"].reshape(-1),
        entropy_returns=fields["eg"].reshape(-1),
    )  # fmt: skip
    grads, stats = jax.grad(ja.losses, has_aux=True)(params, batch, alg, "relu")
    grads, _ = ja.clip_grad_norm(grads, alg.max_grad_norm)
    for key in ("policy_loss", "value_loss", "entropy_value_loss", "approx_kl"):
        assert float(stats[key]) == pytest.approx(model.train_stats[key], rel=1e-4, abs=1e-7), key
    ours = ja.to_sb3_state_dict(grads)
    assert set(ours) == set(grads_ref)
    for k, v in grads_ref.items():
        np.testing.assert_allclose(ours[k], v, rtol=1e-3, atol=1e-6, err_msg=k)


def test_adam_and_clipping_follow_torch():
    rng = np.random.default_rng(5)
    w0 = rng.normal(0, 1, (6, 3)).astype(np.float32)
    targets = [rng.normal(0, 1, (6, 3)).astype(np.float32) for _ in range(5)]
    w = torch.tensor(w0, requires_grad=True)
    opt = torch.optim.Adam([w], lr=1e-2, eps=1e-5)
    params, state = {"w": jnp.asarray(w0)}, ja.adam_init({"w": jnp.asarray(w0)})
    for tgt in targets:
        opt.zero_grad()
        loss = (100.0 * (w - torch.tensor(tgt)) ** 2).sum()
        loss.backward()
        torch.nn.utils.clip_grad_norm_([w], 10.0)
        opt.step()
        g = {"w": 200.0 * (params["w"] - tgt)}
        g, norm = ja.clip_grad_norm(g, 10.0)
        assert float(norm) > 10.0  # the clip is active
        params, state = ja.adam_step(params, g, state, 1e-2)
    np.testing.assert_allclose(params["w"], w.detach().numpy(), atol=1e-6)


def test_initial_policy_has_sb3s_standard_deviation_and_small_actions():
    params = ja.init_params(jax.random.PRNGKey(1), PolicyConfig(log_std_init=0.5))
    obs = jax.random.normal(jax.random.PRNGKey(2), (256, 4))
    mean, log_std = ja.actor(params, obs, "relu")
    np.testing.assert_allclose(np.exp(log_std), math.exp(0.5), rtol=0.05)
    assert float(jnp.max(jnp.abs(mean))) < 0.2  # action_net gain 0.01


# ---------------------------------------------------------------------------
# Training runs: files, loader, resume, refusal
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def v3_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("jax") / "pendubot"
    trainer = train(tiny(256, **V3), out, show_progress=False, log=lambda s: None)
    return out, trainer


def test_jax_run_writes_the_run_folder(v3_run):
    out, trainer = v3_run
    assert trainer.num_timesteps == 256
    assert load_config(out / "config.yaml") == tiny(256, **V3)
    names = sorted(p.name for p in (out / "checkpoints").iterdir())
    assert names == [
        "model_128_steps.zip", "model_256_steps.zip",
        "trainer_128_steps.npz", "trainer_256_steps.npz",
        "vec_normalize_128_steps.pkl", "vec_normalize_256_steps.pkl",
    ]  # fmt: skip
    rows = (out / "progress.csv").read_text().strip().splitlines()
    assert [int(r.split(",")[0]) for r in rows[1:]] == [128, 256]
    for name in ("model.zip", "vec_normalize_env.pkl", "learning_curve.png"):
        assert (out / name).is_file()


def test_trained_policy_through_the_loader_acts_as_the_trainer(v3_run):
    """The brief's round trip: the saved SB3 zip + VecNormalize read by the project's
    loader give the trainer's own deterministic actions."""
    from ar_eapo_policy.policy import ArEapoPolicy

    out, trainer = v3_run
    cfg = trainer.config.env
    x = np.random.default_rng(6).uniform(-8, 8, (64, 4))
    want = trainer.deterministic_action(x)
    policy = ArEapoPolicy.from_path(out, "pendubot", vmax=cfg.max_velocity)
    assert policy.loaded.training["max_velocity"] == cfg.max_velocity
    u = np.stack([policy(xi) for xi in x])
    np.testing.assert_allclose(u[:, 0], cfg.max_torque * want, atol=2e-5)
    np.testing.assert_array_equal(u[:, 1], 0.0)
    # and SB3 itself reads the zip: AREAPO.load + predict on the normalised observation
    from stable_baselines3.common.vec_env import VecNormalize

    model = AREAPO.load(out / "model.zip", device="cpu")
    vec = VecNormalize.load(str(out / "vec_normalize_env.pkl"), SwingUpVecEnv(cfg))
    a, _ = model.predict(vec.normalize_obs(np_observation(x, cfg.max_velocity)), deterministic=True)
    np.testing.assert_allclose(a[:, 0], want, atol=2e-5)
    assert model.num_timesteps == 256
    assert model.rho_r == pytest.approx(float(trainer.state.averages.rho_r))


def test_resumed_run_equals_an_uninterrupted_one(v3_run, tmp_path):
    """Stop after one iteration, resume: the same networks, bit for bit, as two
    iterations in one go (the checkpoint holds environments, Adam and PRNG key)."""
    _, straight = v3_run
    half = tmp_path / "half"
    train(tiny(128, **V3), half, show_progress=False, log=lambda s: None)
    resumed = train(tiny(256, **V3), half, resume=half, show_progress=False, log=lambda s: None)
    assert resumed.num_timesteps == 256
    for a, b in zip(
        jax.tree_util.tree_leaves(resumed.state), jax.tree_util.tree_leaves(straight.state),
        strict=True,
    ):  # fmt: skip
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))
    rows = (half / "progress.csv").read_text().strip().splitlines()
    assert [int(r.split(",")[0]) for r in rows[1:]] == [128, 256]
    with pytest.raises(ValueError, match="raise --total-steps"):
        train(tiny(256, **V3), half, resume=half, show_progress=False, log=lambda s: None)


def test_resume_drops_progress_rows_past_the_checkpoint(v3_run, tmp_path):
    out, _ = v3_run
    run = tmp_path / "crashed"
    shutil.copytree(out, run)
    # as if the run died after its 256-step row but before that checkpoint
    for p in (run / "checkpoints").glob("*256_steps*"):
        p.unlink()
    train(tiny(384, **V3), run, resume=run, show_progress=False, log=lambda s: None)
    rows = (run / "progress.csv").read_text().strip().splitlines()
    assert [int(r.split(",")[0]) for r in rows[1:]] == [128, 256, 384]


def test_warm_start_from_an_sb3_zip(v3_run, tmp_path):
    out, _ = v3_run
    other = tmp_path / "warm"
    warm = train(
        tiny(384, **V3), other, resume=out / "model.zip", show_progress=False, log=lambda s: None
    )
    assert warm.num_timesteps == 384
    assert int(warm.state.opt.count) == 4  # a fresh Adam: one iteration, 2 epochs x 2 minibatches
    x = np.zeros((2, 4))
    assert warm.deterministic_action(x).shape == (2,)


def test_a_trained_policy_is_not_overwritten_without_force(v3_run, tmp_path):
    out, _ = v3_run
    run = tmp_path / "kept"
    shutil.copytree(out, run)
    before = (run / "model.zip").read_bytes()
    with pytest.raises(FileExistsError, match="--force"):
        train(tiny(128, **V3), run, show_progress=False, log=lambda s: None)
    other = tmp_path / "other"
    shutil.copytree(out, other)
    with pytest.raises(FileExistsError, match="another run"):
        train(tiny(384, **V3), run, resume=other, show_progress=False, log=lambda s: None)
    assert (run / "model.zip").read_bytes() == before
    train(tiny(128, **V3), run, force=True, show_progress=False, log=lambda s: None)
    names = sorted(p.name for p in (run / "checkpoints").iterdir())
    assert all("_128_steps" in n for n in names)  # the old run's checkpoints are gone


def test_stop_request_saves_a_resumable_checkpoint(tmp_path):
    out = tmp_path / "stopped"
    lines: list[str] = []
    trainer = train(
        tiny(100_000, **V3), out, show_progress=False, on_start=lambda s: s.request_stop(),
        log=lines.append,
    )  # fmt: skip
    assert trainer.num_timesteps == 0
    assert (out / "checkpoints" / "trainer_0_steps.npz").is_file()
    assert any("compiling" in line for line in lines)


def test_benchmark_reports_both_trainers_and_variants(tmp_path):
    import yaml
    from conftest import load_script

    bench = load_script("scripts/benchmark_ar_eapo_training.py", "bench_ar_eapo_training")
    config = tmp_path / "tiny.yaml"
    config.write_text(yaml.safe_dump(tiny(128).to_dict()))
    out = tmp_path / "bench.md"
    code = bench.main(
        ["--config", str(config), "--repeats", "1", "--iterations", "1", "--out", str(out),
         "--variant", "wide:policy.vf=[32,32],algorithm.n_epochs=1"]
    )  # fmt: skip
    assert code == 0
    report = out.read_text()
    for row in ("| sb3 |", "| jax |", "| wide |"):
        assert row in report
    assert "vf [32, 32]" in report and "1 epochs" in report
    assert "load average before" in report and "x today's" in report
    with pytest.raises(ValueError, match="no config section"):
        bench.override(tiny(), "nope.n_epochs=2")


def test_train_script_runs_the_jax_trainer_and_logs_progress(tmp_path, capsys):
    import yaml
    from conftest import load_script

    script = load_script("scripts/train_ar_eapo.py", "train_ar_eapo_jax")
    config = tmp_path / "tiny.yaml"
    config.write_text(yaml.safe_dump(tiny(128, **V3).to_dict()))
    out = tmp_path / "run"
    assert script.main(["--config", str(config), "--out", str(out), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "compiling the iteration" in text and "saved" in text
    assert (out / "checkpoints" / "trainer_128_steps.npz").is_file()
    with pytest.raises(SystemExit) as refused:
        script.main(["--config", str(config), "--out", str(out), "--no-progress"])
    assert refused.value.code == 2
    assert "--force" in capsys.readouterr().err


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_v3_configs_hold_the_v3_policies_hyperparameters(robot):
    from conftest import ROOT

    cfg = load_config(ROOT / "configs" / f"ar_eapo_{robot}_v3.yaml")
    assert (cfg.trainer, cfg.env.robot, cfg.env.scheme) == ("jax", robot, "simulation_v3")
    assert (cfg.env.max_velocity, cfg.env.random_truncation_probability) == (30.0, 0.0)
    a = cfg.algorithm
    assert (a.tau, a.e_lambda, cfg.policy.log_std_init) == (1.0, 0.8, 0.5)  # the V3 zip's
    assert (a.learning_rate, a.n_steps, a.batch_size, a.n_epochs) == (5e-4, 128, 1024, 6)
    assert (a.gae_lambda, a.clip_range, a.vf_coef, a.max_grad_norm) == (0.8, 0.05, 0.25, 10.0)
    assert (cfg.policy.pi, cfg.policy.vf) == ((256, 256), (256, 256))
    assert cfg.total_timesteps == 50_000_000
