"""AR-EAPO training: environment definitions, algorithm pieces, config, save/load, resume."""

from __future__ import annotations

import dataclasses
import math
import os
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from ar_eapo_policy.algorithm import AREAPO, AlgorithmConfig, AREAPORolloutBuffer, PolicyConfig
from ar_eapo_policy.env import (
    EnvConfig,
    SwingUpEnv,
    SwingUpVecEnv,
    env_params,
    make_vec_env,
    observation,
    reward,
    state_error,
    torques,
)
from ar_eapo_policy.training import (
    TrainConfig,
    config_from_dict,
    load_config,
    resolve_resume,
    train,
)

ROOT = Path(__file__).resolve().parents[1]
PI = math.pi

torch.set_num_threads(1)


def tiny_config(total: int = 256, **env_overrides) -> TrainConfig:
    """A stable-baselines3 run of a few hundred steps with a tiny network (the JAX
    trainer's tests are in test_ar_eapo_jax.py)."""
    env = EnvConfig(n_envs=4, **env_overrides)
    algo = AlgorithmConfig(n_steps=32, batch_size=64, n_epochs=2)
    policy = PolicyConfig(pi=(16, 16), vf=(16, 16))
    return TrainConfig(
        total_timesteps=total,
        seed=3,
        checkpoint_every=128,
        trainer="sb3",
        env=env,
        algorithm=algo,
        policy=policy,
    )


# ---------------------------------------------------------------------------
# Environment definitions on hand-computed states
# ---------------------------------------------------------------------------


def test_reward_on_hand_computed_state():
    cfg = EnvConfig(robot="pendubot")
    x = np.array([PI + 0.1, 2 * PI + 0.2, 25.0, -3.0])
    # xe = [0.1, 0.2, 25, -3]; cost = 50*0.01 + 50*0.04 + 4*625 + 2*9 + 1*(0.5*6)^2
    expected = -0.001 * (0.5 + 2.0 + 2500.0 + 18.0 + 9.0)
    assert reward(cfg, x, 0.5) == pytest.approx(expected, rel=1e-12)
    # Hanging at rest, no torque: only the q1 error pi remains.
    assert reward(cfg, np.zeros(4), 0.0) == pytest.approx(-0.001 * 50 * PI**2, rel=1e-12)
    # Upright at rest, no torque: the best reward, 0.
    assert reward(cfg, np.array([PI, 0.0, 0, 0]), 0.0) == pytest.approx(0.0, abs=1e-15)
    assert reward(cfg, np.array([3 * PI, -2 * PI, 0, 0]), 0.0) == pytest.approx(0.0, abs=1e-12)


def test_state_error_wraps_q1_to_0_2pi_and_q2_to_minus_pi_pi():
    xe = state_error(np.array([-0.1, PI, 1.0, 2.0]))
    assert xe[0] == pytest.approx(2 * PI - 0.1 - PI)  # q1 in [0, 2pi)
    assert xe[1] == pytest.approx(-PI)  # pi maps to -pi: the interval is [-pi, pi)
    np.testing.assert_allclose(xe[2:], [1.0, 2.0])
    xe = state_error(np.array([4 * PI + 0.3, -PI - 0.2, 0.0, 0.0]))
    assert xe[0] == pytest.approx(0.3 - PI)
    assert xe[1] == pytest.approx(PI - 0.2)


def test_observation_scaling_on_hand_computed_state():
    x = np.array([PI + 0.1, 0.2, 25.0, -3.0])
    obs = observation(x, 20.0)
    np.testing.assert_allclose(obs, [0.1 / PI, (0.2 - PI) / PI, 1.0, -0.15], rtol=1e-12)
    # Unwrapped angles: several turns give the same observation.
    np.testing.assert_allclose(
        observation(np.array([PI + 0.1 - 6 * PI, 0.2 + 4 * PI, -40.0, 0.0]), 20.0),
        [0.1 / PI, (0.2 - PI) / PI, -1.0, 0.0],
        atol=1e-12,
    )
    assert np.all(np.abs(observation(np.random.default_rng(0).normal(0, 50, (100, 4)), 20.0)) <= 1)


def test_action_goes_to_the_actuated_joint_only():
    assert torques(EnvConfig(robot="pendubot"), 0.5) == (3.0, 0.0)
    assert torques(EnvConfig(robot="acrobot"), -1.0) == (0.0, -6.0)
    with pytest.raises(ValueError, match="pendubot"):
        EnvConfig(robot="double_pendulum")
    with pytest.raises(ValueError, match="unknown robot"):
        EnvConfig(robot="cartpole")


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_env_dynamics_agree_with_the_project_model(robot):
    from vimppi_controller.integrators import get_integrator
    from vimppi_controller.model import make_params

    cfg = EnvConfig(robot=robot)
    limit = [6.0, 0.0] if robot == "pendubot" else [0.0, 6.0]
    params = make_params(robot, torque_limit=limit)
    rng = np.random.default_rng(1)
    x = rng.uniform(-4, 4, (50, 4))
    a = rng.uniform(-1, 1, 50)
    u = np.stack(torques(cfg, a), -1)
    expected = np.asarray(get_integrator("rk4")(params, x, u, cfg.dt))

    env = SwingUpEnv(cfg)
    env.reset(seed=0)
    for i in range(5):
        env.x = x[i].copy()
        obs, r, terminated, _, _ = env.step(np.array([a[i]]))
        np.testing.assert_allclose(env.x, expected[i], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(obs, observation(expected[i], cfg.max_velocity))
        assert r == pytest.approx(float(reward(cfg, expected[i], a[i])), rel=1e-12)
        assert not terminated

    venv = SwingUpVecEnv(dataclasses.replace(cfg, n_envs=50), seed=0)
    venv.reset()
    venv.x = x.copy()
    obs, rewards, dones, _ = venv.step(a[:, None])
    np.testing.assert_allclose(venv.x[~dones], expected[~dones], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(rewards[~dones], reward(cfg, expected, a)[~dones], rtol=1e-6)


def test_env_params_use_the_competition_model_without_friction():
    p = env_params(EnvConfig(robot="acrobot"))
    assert (p.Ir, p.b1, p.b2, p.cf1, p.cf2) == (0.0, 0.0, 0.0, 0.0, 0.0)
    assert p.actuation == (0.0, 1.0)
    assert p.torque_limit == (0.0, 6.0)


def test_reset_near_rest_and_truncation_without_termination():
    cfg = EnvConfig(max_steps=5, random_truncation_probability=0.0)
    env = SwingUpEnv(cfg)
    obs, _ = env.reset(seed=0)
    assert np.all(np.abs(env.x) < 0.05)  # 0.01 noise
    np.testing.assert_allclose(obs, observation(env.x, cfg.max_velocity))
    flags = []
    for _ in range(5):
        _, _, terminated, truncated, _ = env.step(np.array([1.0]))
        flags.append((terminated, truncated))
    assert flags == [(False, False)] * 4 + [(False, True)]

    # Very high velocities do not terminate (upstream has no termination) and
    # the observation saturates at +-1.
    env.reset(seed=1)
    env.x = np.array([0.0, 0.0, 100.0, -100.0])
    obs, _, terminated, truncated, _ = env.step(np.array([0.0]))
    assert not terminated and not truncated
    np.testing.assert_allclose(obs[2:], [1.0, -1.0])


def test_random_truncation_probability():
    cfg = EnvConfig(n_envs=200, random_truncation_probability=0.1)
    venv = SwingUpVecEnv(cfg, seed=0)
    venv.reset()
    lengths = []
    for _ in range(60):
        _, _, dones, infos = venv.step(np.zeros((cfg.n_envs, 1)))
        lengths += [infos[i]["episode"]["l"] for i in np.flatnonzero(dones)]
    # Geometric lengths with p = 0.1: mean of those finished in 60 steps is about 8.
    assert 6.0 < np.mean(lengths) < 10.5


def test_vec_env_reports_timeouts_like_sb3_monitor():
    cfg = EnvConfig(n_envs=3, max_steps=4, random_truncation_probability=0.0)
    venv = SwingUpVecEnv(cfg, seed=0)
    venv.reset()
    total = np.zeros(3)
    for _ in range(4):
        obs, rewards, dones, infos = venv.step(np.full((3, 1), 0.3))
        total += rewards
    assert dones.all()
    for i, info in enumerate(infos):
        assert info["TimeLimit.truncated"] is True
        assert info["terminal_observation"].shape == (4,)
        assert info["episode"]["l"] == 4
        assert info["episode"]["r"] == pytest.approx(total[i], rel=1e-5)
    # Reset after the timeout: back near rest.
    assert np.all(np.abs(venv.x) < 0.05)
    np.testing.assert_allclose(obs, observation(venv.x, cfg.max_velocity))


# ---------------------------------------------------------------------------
# Algorithm pieces
# ---------------------------------------------------------------------------


def _buffer(n_steps: int, n_envs: int = 1, gae_lambda: float = 0.5, e_lambda: float = 0.5):
    venv = SwingUpVecEnv(EnvConfig(n_envs=n_envs))
    buf = AREAPORolloutBuffer(
        n_steps,
        venv.observation_space,
        venv.action_space,
        device="cpu",
        gamma=1.0,
        gae_lambda=gae_lambda,
        n_envs=n_envs,
        e_lambda=e_lambda,
    )
    buf.reset()
    return buf


def test_differential_gae_by_hand():
    buf = _buffer(2, gae_lambda=0.5, e_lambda=0.25)
    zero = torch.zeros(1, 1)
    for r, h in ((3.0, 2.0), (3.0, 2.0)):
        buf.add_entropy(np.array([h]), zero)
        buf.add(
            np.zeros((1, 4)), np.zeros((1, 1)), np.array([r]), np.array([0.0]), zero, torch.zeros(1)
        )
    buf.compute_differential_returns(zero, zero, np.array([False]), rho_r=1.0, rho_e=1.5)
    # Values 0, gamma 1: delta = r - rho; A1 = delta, A0 = delta + lambda * A1.
    np.testing.assert_allclose(buf.advantages[:, 0], [2.0 + 0.5 * 2.0, 2.0])
    np.testing.assert_allclose(buf.entropy_advantages[:, 0], [0.5 + 0.25 * 0.5, 0.5])
    np.testing.assert_allclose(buf.entropy_returns, buf.entropy_advantages)


def test_average_step_is_unbiased_constant_step():
    venv = make_vec_env(tiny_config().env, seed=0)
    model = AREAPO.from_config(venv, tiny_config().algorithm, tiny_config().policy, seed=0)
    b1 = model._average_step()
    b2 = model._average_step()
    assert b1 == pytest.approx(1.0)
    assert b2 == pytest.approx(0.01 / (0.01 + 0.01 * 0.99))
    for _ in range(2000):
        b = model._average_step()
    assert b == pytest.approx(0.01, rel=1e-6)


def test_policy_has_the_official_module_layout():
    venv = make_vec_env(EnvConfig(n_envs=8), seed=0)
    model = AREAPO.from_config(venv, AlgorithmConfig(), PolicyConfig(), seed=0)
    shapes = {k: tuple(v.shape) for k, v in model.policy.state_dict().items()}
    assert shapes["mlp_extractor.policy_net.0.weight"] == (256, 4)
    assert shapes["mlp_extractor.policy_net.2.weight"] == (256, 256)
    assert shapes["mlp_extractor.value_net.2.weight"] == (512, 512)
    assert shapes["action_net.weight"] == (1, 256)
    assert shapes["entropy_net.weight"] == (1, 512)
    assert shapes["log_std_net.weight"] == (1, 256)
    # Deterministic action = tanh(action_net(policy_net(obs))).
    obs = torch.randn(7, 4)
    with torch.no_grad():
        latent = model.policy.mlp_extractor.policy_net(obs)
        expected = torch.tanh(model.policy.action_net(latent))
        actions, _, _ = model.policy(obs, deterministic=True)
    torch.testing.assert_close(actions, expected)
    # Initial standard deviation exp(log_std_init) = exp(-1).
    dist = model.policy.get_distribution(obs)
    np.testing.assert_allclose(dist.distribution.stddev.detach().numpy(), math.exp(-1), rtol=0.05)


# ---------------------------------------------------------------------------
# Config
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_shipped_configs_hold_the_upstream_values(robot):
    cfg = load_config(ROOT / "configs" / f"ar_eapo_{robot}.yaml")
    assert cfg.env.robot == robot
    assert (cfg.env.dt, cfg.env.max_torque, cfg.env.max_velocity) == (0.01, 6.0, 20.0)
    assert cfg.env.Q == (50.0, 50.0, 4.0, 2.0)
    assert cfg.env.reward_scale == 1e-3 and cfg.env.random_truncation_probability == 1e-3
    assert (cfg.env.max_steps, cfg.env.n_envs, cfg.env.norm_obs) == (1000, 64, True)
    a = cfg.algorithm
    assert (a.learning_rate, a.n_steps, a.batch_size, a.n_epochs) == (5e-4, 128, 1024, 6)
    assert (a.gae_lambda, a.clip_range, a.vf_coef, a.max_grad_norm) == (0.8, 0.05, 0.25, 10.0)
    assert (a.tau, a.e_lambda, a.c2, a.r_step_size) == (2.0, 0.6, 0.5, 0.01)
    assert (cfg.policy.pi, cfg.policy.vf, cfg.policy.activation) == ((256, 256), (512, 512), "relu")


def test_config_rejects_unknown_keys_with_the_valid_ones():
    with pytest.raises(
        ValueError, match=r"unknown key\(s\) env\.dtt.*valid keys of env: robot, dt"
    ):
        config_from_dict({"env": {"dtt": 0.01}})
    with pytest.raises(ValueError, match=r"unknown key\(s\) epochs.*total_timesteps"):
        config_from_dict({"epochs": 3})


def test_config_converts_yaml_strings_and_rejects_bad_types(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("total_timesteps: 2e5\nalgorithm:\n  learning_rate: 1e-3\n")
    cfg = load_config(path)
    assert yaml.safe_load(path.read_text())["algorithm"]["learning_rate"] == "1e-3"
    assert cfg.algorithm.learning_rate == 1e-3 and cfg.total_timesteps == 200_000
    with pytest.raises(ValueError, match=r"algorithm\.n_steps: expected an integer"):
        config_from_dict({"algorithm": {"n_steps": 12.5}})
    with pytest.raises(ValueError, match=r"env\.norm_obs: expected true or false"):
        config_from_dict({"env": {"norm_obs": "yes"}})
    with pytest.raises(ValueError, match=r"policy\.pi\[1\]: expected an integer"):
        config_from_dict({"policy": {"pi": [64, "wide"]}})
    assert config_from_dict({"policy": {"pi": [64, "32"]}}).policy.pi == (64, 32)
    with pytest.raises(ValueError, match="batch_size"):
        config_from_dict({"env": {"n_envs": 2}, "algorithm": {"n_steps": 8}})
    with pytest.raises(ValueError, match=r"unknown policy\.activation"):
        config_from_dict({"policy": {"activation": "swish"}})
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_config(tmp_path / "missing.yaml")


# ---------------------------------------------------------------------------
# Training, saving, loading, resuming
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "pendubot"
    model = train(tiny_config(256), out, show_progress=False)
    return out, model


def test_short_training_writes_the_run_folder(short_run):
    out, model = short_run
    assert model.num_timesteps == 256
    for name in (
        "config.yaml",
        "progress.csv",
        "learning_curve.png",
        "model.zip",
        "vec_normalize_env.pkl",
    ):
        assert (out / name).is_file(), name
    assert load_config(out / "config.yaml") == tiny_config(256)
    rows = (out / "progress.csv").read_text().strip().splitlines()
    assert rows[0].startswith("steps,wall_time_s,mean_reward")
    assert [int(r.split(",")[0]) for r in rows[1:]] == [128, 256]
    assert sorted(p.name for p in (out / "checkpoints").iterdir()) == [
        "model_128_steps.zip", "model_256_steps.zip",
        "vec_normalize_128_steps.pkl", "vec_normalize_256_steps.pkl",
    ]  # fmt: skip
    with zipfile.ZipFile(out / "model.zip") as zf:
        assert {"data", "policy.pth"} <= set(zf.namelist())


def test_saved_policy_loads_with_sb3_and_acts_identically(short_run):
    from stable_baselines3.common.vec_env import VecNormalize

    out, model = short_run
    obs = np.random.default_rng(0).uniform(-1, 1, (32, 4))
    before, _ = model.predict(obs, deterministic=True)
    loaded = AREAPO.load(out / "model.zip", device="cpu")
    after, _ = loaded.predict(obs, deterministic=True)
    np.testing.assert_array_equal(before, after)
    assert loaded.rho_r == model.rho_r and loaded.num_timesteps == 256

    vec = VecNormalize.load(str(out / "vec_normalize_env.pkl"), SwingUpVecEnv(tiny_config().env))
    live = model.get_vec_normalize_env()
    np.testing.assert_array_equal(vec.obs_rms.mean, live.obs_rms.mean)
    np.testing.assert_array_equal(vec.obs_rms.var, live.obs_rms.var)
    assert vec.obs_rms.count == live.obs_rms.count


def test_saved_policy_round_trips_through_the_project_loader(short_run):
    policy_mod = pytest.importorskip("ar_eapo_policy.policy")
    if not hasattr(policy_mod, "ArEapoPolicy"):
        pytest.skip("ar_eapo_policy.policy has no ArEapoPolicy yet")
    out, model = short_run
    cfg = tiny_config().env
    policy = policy_mod.ArEapoPolicy.from_path(out, "pendubot", vmax=cfg.max_velocity)
    x = np.random.default_rng(2).uniform(-8, 8, (16, 4))
    vec = model.get_vec_normalize_env()
    actions, _ = model.predict(
        vec.normalize_obs(observation(x, cfg.max_velocity)), deterministic=True
    )
    u = np.stack([policy(xi) for xi in x])
    # float64 actor vs SB3's float32 batch: rounding of 16-wide layers, far below 1e-5 Nm
    np.testing.assert_allclose(u[:, 0], cfg.max_torque * actions[:, 0], atol=1e-5)
    np.testing.assert_array_equal(u[:, 1], 0.0)
    # the float32 actor is SB3's arithmetic, one state per predict call: bit for bit
    f32 = policy_mod.ArEapoPolicy.from_path(out, "pendubot", vmax=cfg.max_velocity, dtype="float32")
    obs = vec.normalize_obs(observation(x, cfg.max_velocity))
    one = np.array([model.predict(o, deterministic=True)[0] for o in obs])
    np.testing.assert_array_equal(np.stack([f32(xi) for xi in x])[:, 0], cfg.max_torque * one[:, 0])


def test_resume_continues_steps_and_statistics(short_run, tmp_path):
    import shutil

    out, model = short_run
    run = tmp_path / "resumed"
    shutil.copytree(out, run)
    count_before = model.get_vec_normalize_env().obs_rms.count
    resumed = train(tiny_config(512), run, resume=run, show_progress=False)
    assert resumed.num_timesteps == 512
    assert resumed.get_vec_normalize_env().obs_rms.count > count_before
    steps = [int(r.split(",")[0]) for r in (run / "progress.csv").read_text().splitlines()[1:]]
    assert steps == [128, 256, 384, 512]
    assert resolve_resume(run)[0].name == "model_512_steps.zip"
    with pytest.raises(ValueError, match="raise --total-steps"):
        train(tiny_config(512), run, resume=run, show_progress=False)


def test_script_refuses_to_overwrite_without_force(short_run, tmp_path, capsys):
    sys.path.insert(0, str(ROOT / "scripts"))
    import train_ar_eapo

    out, _ = short_run
    config = tmp_path / "tiny.yaml"
    config.write_text(yaml.safe_dump(tiny_config(128).to_dict()))
    with pytest.raises(SystemExit) as refused:
        train_ar_eapo.main(["--config", str(config), "--out", str(out), "--no-progress"])
    assert refused.value.code == 2
    err = capsys.readouterr().err
    assert "--force" in err and ": error: output folder" in err and "Traceback" not in err
    fresh = tmp_path / "fresh"
    assert (
        train_ar_eapo.main(
            ["--config", str(config), "--out", str(fresh), "--no-progress", "--total-steps", "128"]
        )
        == 0
    )
    assert AREAPO.load(fresh / "model.zip", device="cpu").num_timesteps == 128
    assert (
        train_ar_eapo.main(
            ["--config", str(config), "--out", str(fresh), "--no-progress", "--force"]
        )
        == 0
    )


def test_single_thread_gives_xla_one_thread(monkeypatch, tmp_path):
    """``--single-thread`` sizes XLA's own pool (PJRT_NPROC, NPROC) to one thread, as the
    leaderboard's workers do, not only Eigen's: with the Eigen flag alone a run still
    kept one XLA thread per core busy."""
    sys.path.insert(0, str(ROOT / "scripts"))
    import train_ar_eapo

    for var in ("PJRT_NPROC", "NPROC"):
        monkeypatch.setenv(var, "2")  # restored after the test
    monkeypatch.setenv("XLA_FLAGS", "--xla_dump_to=/nowhere")
    monkeypatch.setattr(train_ar_eapo, "_run", lambda args: 0)
    argv = ["--config", "ar_eapo_pendubot", "--out", str(tmp_path / "run"), "--no-progress"]
    assert train_ar_eapo.main(argv) == 0
    assert os.environ["PJRT_NPROC"] == os.environ["NPROC"] == "2"  # without it: untouched
    assert train_ar_eapo.main([*argv, "--single-thread"]) == 0
    assert os.environ["PJRT_NPROC"] == os.environ["NPROC"] == "1"
    flags = os.environ["XLA_FLAGS"].split()
    assert flags == ["--xla_dump_to=/nowhere", "--xla_cpu_multi_thread_eigen=false"]


def test_evaluate_swingup_reports_heights_in_range(short_run):
    from ar_eapo_policy.training import evaluate_swingup

    out, _ = short_run
    result = evaluate_swingup(out, seconds=0.5)
    assert result["seconds"] == pytest.approx(0.5)
    assert -0.5 <= result["max_height_m"] <= 0.5
    assert 0.0 <= result["uptime_s"] <= 0.5
    assert result["mean_reward"] < 0.0


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_committed_policies_load_with_their_config(robot):
    folder = ROOT / "ar_eapo_policy" / "models" / robot
    if not (folder / "model.zip").is_file():
        pytest.skip(f"no committed policy in {folder}")
    cfg = load_config(folder / "config.yaml")
    assert cfg.env.robot == robot and cfg.env.max_velocity == 20.0
    model = AREAPO.load(folder / "model.zip", device="cpu")
    assert model.num_timesteps > 1_000_000
    shapes = {k: tuple(v.shape) for k, v in model.policy.state_dict().items()}
    assert shapes["mlp_extractor.policy_net.0.weight"] == (256, 4)
    assert shapes["action_net.weight"] == (1, 256)
    actions, _ = model.predict(np.zeros((3, 4)), deterministic=True)
    assert actions.shape == (3, 1) and np.all(np.abs(actions) <= 1.0)
