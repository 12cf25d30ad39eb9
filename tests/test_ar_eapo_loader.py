"""AR-EAPO loader and actors: official V3 files, plain SB3 saves, NumPy vs JAX, errors."""

from __future__ import annotations

import pickle
import zipfile
from pathlib import Path

import gymnasium as gym
import jax
import jax.numpy as jnp
import numpy as np
import pytest
import torch
from conftest import shared_file
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from ar_eapo_policy.loader import (
    VEC_NORMALIZE_FILE,
    PolicyFileError,
    load_obs_normalization,
    load_policy,
    resolve_policy_files,
)
from ar_eapo_policy.policy import (
    ArEapoPolicy,
    JaxActorParams,
    check_vmax,
    jax_actor_action,
    scale_observation,
)
from vimppi_controller.integrators import get_integrator
from vimppi_controller.model import make_params

ROBOTS = ("pendubot", "acrobot")
PASSIVE = {"pendubot": 1, "acrobot": 0}


def official_dir(robot: str) -> Path:
    return shared_file("models", "ar_eapo", robot, "model.zip").parent


def fixture(robot: str) -> np.lib.npyio.NpzFile:
    return np.load(shared_file("reference", f"ar_eapo_{robot}_V3_AR_EAPO_actions.npz"))


@pytest.fixture(scope="module", params=ROBOTS)
def official(request: pytest.FixtureRequest) -> tuple[str, ArEapoPolicy, dict[str, np.ndarray]]:
    """(robot, policy at the fixture's vmax and torque limit, fixture arrays)."""
    robot = request.param
    data = dict(fixture(robot))
    policy = ArEapoPolicy.from_path(
        official_dir(robot),
        robot,
        vmax=float(data["max_velocity"]),
        torque_limit=float(data["max_torque"]),
    )
    return robot, policy, data


# -- the official V3 files -------------------------------------------------------------


def test_fixture_uses_the_v3_simulation_settings(official) -> None:
    _, _, data = official
    assert float(data["max_velocity"]) == 30.0
    assert float(data["max_torque"]) == 6.0
    # the states exercise the velocity clip and angles of several turns
    assert np.abs(data["x"][:, 2:]).max() > 30.0
    assert np.abs(data["x"][:, :2]).max() > 3 * np.pi and data["x"][:, :2].min() < -3 * np.pi


def test_official_files_load_without_the_upstream_package(official) -> None:
    _, policy, _ = official
    loaded = policy.loaded
    assert loaded.file_format == "official"
    assert loaded.info["policy_class"] == "double_pendulum.controller.AR_EAPO.ar_eapo.Policy"
    assert loaded.actor.hidden_sizes == (256, 256)
    assert loaded.actor.hidden_activation == "relu"
    assert loaded.actor.squash_output
    assert [w.shape for w in loaded.actor.weights] == [(4, 256), (256, 256), (256, 1)]
    assert loaded.obs_norm.clip_obs == 10.0
    assert loaded.obs_norm.epsilon == 1e-8


def test_obs_statistics_equal_sb3_unpickling(official) -> None:
    """The stub unpickler reads the same numbers as a full SB3 unpickling."""
    _, policy, _ = official
    with policy.loaded.vec_normalize_path.open("rb") as f:
        try:
            vec = pickle.load(f)
        except Exception as e:  # pragma: no cover - depends on installed versions
            pytest.skip(f"full unpickling of the VecNormalize fails here ({e})")
    norm = policy.loaded.obs_norm
    np.testing.assert_array_equal(norm.mean, vec.obs_rms.mean)
    np.testing.assert_array_equal(norm.var, vec.obs_rms.var)
    assert norm.epsilon == vec.epsilon and norm.clip_obs == vec.clip_obs


#: Bound on the float32 rounding of the actor's torque [Nm], whatever the kernel.
#: Measured on the Intel Xeon (AVX-512) project machine over 27 float32 evaluations
#: of the 500 fixture states: torch ``F.linear`` on one sample and on batches of 2, 7,
#: 64 and 500, ``matmul`` on a transposed copy and ``mv``, at 1 and 2 threads, with
#: mkldnn on and off, and MKL's AVX-512, AVX2 and SSE4.2 code paths
#: (``MKL_ENABLE_INSTRUCTIONS``); NumPy float32 (OpenBLAS) gemv and gemm; sequential,
#: reversed and pairwise summation written out; JAX/XLA float32. The largest distance
#: from the float64 actor: 6.4e-5 Nm (pendubot, XLA, which also scales the observation
#: in float32; torch alone 5.0e-5), acrobot 1.8e-5; the fixture (upstream, another CPU)
#: 1.4e-5. The bound leaves a margin of 1.6 over the worst of them.
FLOAT32_BOUND_NM = 1e-4


def _sb3_predict_torques(policy: ArEapoPolicy, x: np.ndarray) -> np.ndarray:
    """Upstream's arithmetic run by SB3 itself: the official controller's steps.

    The loaded weights in an SB3 ``ActorCriticPolicy`` with a squashed Gaussian
    (the project's ``AREAPOPolicy``, 256 x 256 ReLU like the official class), the
    observation normalised as ``VecNormalize.normalize_obs`` does (float64, then
    float32), one state per ``predict(deterministic=True)`` call, times the torque.
    """
    from gymnasium import spaces

    from ar_eapo_policy.algorithm import AREAPOPolicy

    net = AREAPOPolicy(
        spaces.Box(-1.0, 1.0, (4,), np.float64),
        spaces.Box(-1.0, 1.0, (1,), np.float64),
        lambda _: 0.0,
        net_arch={"pi": [256, 256], "vf": [8]},
    )
    actor = policy.loaded.actor
    state = {}
    for i, (w, b) in enumerate(zip(actor.weights, actor.biases, strict=True)):
        name = _ACTOR_KEYS[i] if i < len(actor.weights) - 1 else "action_net"
        state[f"{name}.weight"] = torch.from_numpy(np.ascontiguousarray(w.T, dtype=np.float32))
        state[f"{name}.bias"] = torch.from_numpy(b.astype(np.float32))
    missing = net.load_state_dict(state, strict=False)
    assert not missing.unexpected_keys
    norm = policy.loaded.obs_norm
    obs = np.clip(
        (scale_observation(x, policy.vmax) - norm.mean) / np.sqrt(norm.var + norm.epsilon),
        -norm.clip_obs,
        norm.clip_obs,
    ).astype(np.float32)
    actions = np.array([net.predict(o, deterministic=True)[0] for o in obs])
    return policy.torque_limit * actions[:, 0]


_ACTOR_KEYS = ("mlp_extractor.policy_net.0", "mlp_extractor.policy_net.2")


def test_float32_path_is_sb3_predict_bit_for_bit(official) -> None:
    """The float32 actor is upstream's arithmetic: SB3's own predict, on this CPU's
    kernels, gives the same bits (so this holds on any CPU), and both lie within the
    kernel bound of the float64 actor, as the fixture (upstream's, another CPU) does."""
    robot, policy, data = official
    joint = 1 - PASSIVE[robot]
    f32 = ArEapoPolicy(
        policy.loaded, robot, vmax=policy.vmax, torque_limit=policy.torque_limit, dtype="float32"
    )
    x = data["x"]
    u32 = np.array([f32(xi) for xi in x])
    np.testing.assert_array_equal(u32[:, joint], _sb3_predict_torques(policy, x))
    assert np.all(u32[:, PASSIVE[robot]] == 0.0)
    np.testing.assert_array_equal(f32(x), u32)  # a batch is evaluated state by state
    # the torch thread count does not change a one-sample result
    threads = torch.get_num_threads()
    torch.set_num_threads(2 if threads == 1 else 1)
    try:
        np.testing.assert_array_equal(np.array([f32(xi) for xi in x[:50]]), u32[:50])
    finally:
        torch.set_num_threads(threads)
    assert torch.get_num_threads() == threads  # each call restores it

    u64 = policy(x)[:, joint]
    err32, err_fixture = np.abs(u32[:, joint] - u64), np.abs(data["u"][:, joint] - u64)
    assert err32.max() < FLOAT32_BOUND_NM, f"{robot}: float32 off by {err32.max():.2e} Nm"
    assert err_fixture.max() < FLOAT32_BOUND_NM
    assert err32.max() > 1e-7  # it really is float32 arithmetic
    np.testing.assert_allclose(u32, data["u"], rtol=0, atol=2 * FLOAT32_BOUND_NM)


_FORCED_KERNEL_SCRIPT = """
import json, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
from ar_eapo_policy.policy import ArEapoPolicy
out = {}
for robot, folder, fixture in json.loads(sys.argv[2]):
    data = np.load(fixture)
    p = ArEapoPolicy.from_path(folder, robot, vmax=float(data["max_velocity"]),
                               torque_limit=float(data["max_torque"]), dtype="float32")
    u = np.array([p(x) for x in data["x"]])
    out[robot] = [float(np.abs(u - data["u"]).max()), int((u == data["u"]).all(1).sum())]
print(json.dumps(out))
"""


def test_float32_path_reproduces_the_fixture_bit_for_bit_on_the_fixtures_kernel() -> None:
    """With MKL's SSE4.2 code path forced (the kernel the upstream fixture was made
    with; the same instructions on every x86-64 CPU), the float32 controller path gives
    the upstream controller's torques exactly, all 500 states of both robots."""
    import json
    import platform
    import subprocess
    import sys

    if platform.machine().lower() not in ("x86_64", "amd64"):
        pytest.skip(f"MKL's SSE4.2 code path exists on x86-64 only, not {platform.machine()}")
    if not torch.backends.mkl.is_available():
        pytest.skip("this torch build does not use MKL, whose SSE4.2 kernel made the fixture")
    jobs = [
        [
            r,
            str(official_dir(r)),
            str(shared_file("reference", f"ar_eapo_{r}_V3_AR_EAPO_actions.npz")),
        ]
        for r in ROBOTS
    ]
    env = {**__import__("os").environ, "MKL_ENABLE_INSTRUCTIONS": "SSE4_2"}
    root = str(Path(__file__).resolve().parents[1])
    proc = subprocess.run(
        [sys.executable, "-c", _FORCED_KERNEL_SCRIPT, root, json.dumps(jobs)],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    for robot in ROBOTS:
        max_err, exact = result[robot]
        assert exact == 500 and max_err == 0.0, f"{robot}: {exact}/500 exact, max {max_err:.2e}"


def test_numpy_policy_reproduces_fixture(official) -> None:
    """Float64 NumPy against the upstream float32 torch torques (CPU-independent:
    float64 rounding is 1e-15 Nm here, the distance is the fixture's own rounding).

    The fixture carries float32 rounding of the 256-wide layers (upstream runs
    torch float32), so the exact float64 actor agrees to 2e-5 Nm at worst (1.4e-5,
    pendubot) and to float32 rounding (< 1e-6 Nm) on the median state.
    """
    robot, policy, data = official
    u = np.array([policy(x) for x in data["x"]])
    err = np.abs(u - data["u"])
    assert err.max() < 2e-5, f"{robot}: max error {err.max():.2e} Nm"
    assert np.median(err[:, 1 - PASSIVE[robot]]) < 1e-6
    np.testing.assert_allclose(policy(data["x"]), u, rtol=0, atol=1e-12)  # batched path


def test_passive_joint_exactly_zero(official) -> None:
    robot, policy, data = official
    rng = np.random.default_rng(0)
    x = np.concatenate([data["x"], rng.uniform(-50, 50, (200, 4))])
    u_single = np.array([policy(xi) for xi in x])
    u_batch = policy(x)
    u_jax = np.asarray(jax.jit(jax_actor_action)(policy.jax_params(jnp.float64), x))
    for u in (u_single, u_batch, u_jax):
        assert np.all(u[:, PASSIVE[robot]] == 0.0)
        assert np.all(np.abs(u[:, 1 - PASSIVE[robot]]) <= policy.torque_limit)
        assert np.abs(u[:, 1 - PASSIVE[robot]]).max() > 0.9 * policy.torque_limit


def test_observation_scaling_conventions() -> None:
    x = np.array([[0.0, 0.0, 0.0, 0.0], [np.pi, -np.pi, 45.0, -45.0], [-0.5, 7.0, 15.0, -3.0]])
    obs = scale_observation(x, 30.0)
    # mod with the divisor's sign: -0.5 -> 2 pi - 0.5; hanging down maps to -1
    np.testing.assert_allclose(obs[0], [-1.0, -1.0, 0.0, 0.0])
    np.testing.assert_allclose(obs[1], [0.0, 0.0, 1.0, -1.0], atol=1e-15)
    np.testing.assert_allclose(
        obs[2],
        [(2 * np.pi - 0.5 - np.pi) / np.pi, (7.0 - 2 * np.pi - np.pi) / np.pi, 0.5, -0.1],
    )


def test_torque_limit_and_vmax_settings(official) -> None:
    robot, policy, data = official
    half = ArEapoPolicy(policy.loaded, robot, vmax=policy.vmax, torque_limit=3.0)
    np.testing.assert_allclose(half(data["x"]), 0.5 * policy(data["x"]), rtol=0, atol=1e-12)
    slow = ArEapoPolicy(policy.loaded, robot, vmax=20.0)
    assert not np.allclose(slow(data["x"]), policy(data["x"]))
    for bad in (0.0, -30.0, float("nan"), float("inf"), "fast", None):
        with pytest.raises(ValueError, match="vmax"):
            check_vmax(bad)
    with pytest.raises(ValueError, match="torque_limit"):
        ArEapoPolicy(policy.loaded, robot, vmax=30.0, torque_limit=-1.0)


# -- JAX actor ---------------------------------------------------------------------------


def test_jax_actor_matches_numpy(official) -> None:
    _, policy, data = official
    params = policy.jax_params(jnp.float64)
    assert isinstance(params, JaxActorParams)
    x = data["x"]
    u_np = policy(x)
    jitted = jax.jit(jax_actor_action)
    assert jitted(params, x[0]).shape == (2,)
    np.testing.assert_allclose(jitted(params, x[0]), policy(x[0]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(jitted(params, x), u_np, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        jax.jit(jax.vmap(jax_actor_action, (None, 0)))(params, x), u_np, rtol=0, atol=1e-12
    )
    x3 = x[:500].reshape(5, 100, 4)
    assert jitted(params, x3).shape == (5, 100, 2)
    np.testing.assert_allclose(jitted(params, x3).reshape(-1, 2), u_np, rtol=0, atol=1e-12)


def test_jax_actor_rolls_out_inside_scan(official) -> None:
    """The warm-start use: policy through the model for H steps in one jitted scan."""
    robot, policy, data = official
    params = policy.jax_params(jnp.float64)
    model = make_params(robot)
    step = jax.jit(get_integrator("rk4"))
    dt, horizon = 0.02, 20

    @jax.jit
    def rollout(actor: JaxActorParams, x0: jax.Array) -> tuple[jax.Array, jax.Array]:
        def body(x: jax.Array, _: None) -> tuple[jax.Array, tuple[jax.Array, jax.Array]]:
            u = jax_actor_action(actor, x)
            x_next = step(model, x, u, dt)
            return x_next, (x_next, u)

        _, (xs, us) = jax.lax.scan(body, x0, None, length=horizon)
        return xs, us

    x0 = jnp.asarray(data["x"][3])
    xs, us = rollout(params, x0)
    assert xs.shape == (horizon, 4) and us.shape == (horizon, 2)
    x = x0
    for k in range(horizon):
        np.testing.assert_allclose(us[k], policy(np.asarray(x)), rtol=0, atol=1e-9)
        x = step(model, x, jnp.asarray(policy(np.asarray(x))), dt)
    # new parameter values reuse the compiled rollout (a pytree of arrays)
    other = params._replace(torque_limit=jnp.asarray(3.0, dtype=params.torque_limit.dtype))
    assert rollout._cache_size() == 1
    rollout(other, x0)
    assert rollout._cache_size() == 1


# -- plain stable-baselines3 saves ---------------------------------------------------------


class _BoxEnv(gym.Env):
    """Minimal env with the AR-EAPO spaces: obs Box(-1, 1, (obs_dim,)), action (act_dim,)."""

    def __init__(self, obs_dim: int = 4, act_dim: int = 1) -> None:
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (obs_dim,), np.float64)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (act_dim,), np.float64)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        return np.zeros(self.observation_space.shape), {}

    def step(self, action: np.ndarray):
        return np.zeros(self.observation_space.shape), 0.0, False, False, {}


def save_sb3_policy(
    folder: Path,
    *,
    activation: type[torch.nn.Module] = torch.nn.ReLU,
    pi: tuple[int, ...] = (16, 16),
    obs_dim: int = 4,
    act_dim: int = 1,
    seed: int = 0,
) -> tuple[PPO, VecNormalize]:
    """A plain SB3 PPO save (model.zip + vec_normalize_env.pkl) with random weights."""
    folder.mkdir(parents=True, exist_ok=True)
    venv = VecNormalize(
        DummyVecEnv([lambda: _BoxEnv(obs_dim, act_dim)]), norm_obs=True, norm_reward=False
    )
    rng = np.random.default_rng(seed)
    venv.obs_rms.mean = rng.normal(0.0, 0.3, obs_dim)
    venv.obs_rms.var = rng.uniform(0.01, 0.5, obs_dim)
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=8,
        batch_size=8,
        seed=seed,
        device="cpu",
        policy_kwargs={"net_arch": {"pi": list(pi), "vf": [8]}, "activation_fn": activation},
    )
    with torch.no_grad():  # a larger action scale, so that clipping to [-1, 1] matters
        model.policy.action_net.weight.mul_(300.0)
    model.save(folder / "model.zip")
    venv.save(str(folder / VEC_NORMALIZE_FILE))
    return model, venv


@pytest.mark.parametrize("activation", [torch.nn.ReLU, torch.nn.Tanh, torch.nn.ELU])
def test_plain_sb3_save_acts_like_sb3_predict(tmp_path: Path, activation: type) -> None:
    model, venv = save_sb3_policy(tmp_path / "sb3", activation=activation)
    policy = ArEapoPolicy.from_path(tmp_path / "sb3", "acrobot", vmax=20.0, torque_limit=5.0)
    assert policy.loaded.file_format == "sb3"
    assert policy.loaded.actor.hidden_activation == activation.__name__.lower()
    assert not policy.loaded.actor.squash_output  # plain Gaussian: predict clips
    x = np.random.default_rng(1).uniform(-20.0, 20.0, (64, 4))
    obs = venv.normalize_obs(scale_observation(x, 20.0))
    action, _ = model.predict(obs, deterministic=True)
    assert np.any(np.abs(action) == 1.0) and np.any(np.abs(action) < 0.99)
    u = policy(x)
    np.testing.assert_allclose(u[:, 1], 5.0 * action[:, 0], rtol=0, atol=1e-5)
    assert np.all(u[:, 0] == 0.0)
    np.testing.assert_allclose(
        jax.jit(jax_actor_action)(policy.jax_params(jnp.float64), x), u, rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(np.array([policy(xi) for xi in x]), u, rtol=0, atol=1e-12)


def test_zip_path_and_checkpoint_naming(tmp_path: Path) -> None:
    save_sb3_policy(tmp_path / "run")
    model_zip = tmp_path / "run" / "model.zip"
    assert resolve_policy_files(model_zip) == (model_zip, tmp_path / "run" / VEC_NORMALIZE_FILE)
    ckpt = tmp_path / "run" / "checkpoints"
    ckpt.mkdir()
    (ckpt / "model_1000_steps.zip").write_bytes(model_zip.read_bytes())
    (ckpt / "vec_normalize_1000_steps.pkl").write_bytes(
        (tmp_path / "run" / VEC_NORMALIZE_FILE).read_bytes()
    )
    _, vec = resolve_policy_files(ckpt / "model_1000_steps.zip")
    assert vec == ckpt / "vec_normalize_1000_steps.pkl"
    a = load_policy(tmp_path / "run")
    b = load_policy(ckpt / "model_1000_steps.zip")
    for wa, wb in zip(a.actor.weights, b.actor.weights, strict=True):
        np.testing.assert_array_equal(wa, wb)


def test_training_settings_beside_the_policy(tmp_path: Path) -> None:
    save_sb3_policy(tmp_path / "own")
    (tmp_path / "own" / "config.yaml").write_text(
        "total_timesteps: 100\nenv:\n  robot: acrobot\n  max_velocity: 20.0\n  max_torque: 6.0\n"
    )
    loaded = load_policy(tmp_path / "own")
    assert loaded.training["robot"] == "acrobot"
    assert loaded.training["max_velocity"] == 20.0


# -- errors ----------------------------------------------------------------------------------


def test_missing_files_say_what_is_expected(tmp_path: Path) -> None:
    with pytest.raises(PolicyFileError, match=r"does not exist.*model\.zip"):
        load_policy(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    with pytest.raises(PolicyFileError, match=r"missing policy file .*model\.zip"):
        load_policy(tmp_path / "empty")
    save_sb3_policy(tmp_path / "novec")
    (tmp_path / "novec" / VEC_NORMALIZE_FILE).unlink()
    with pytest.raises(PolicyFileError, match=r"missing observation statistics .*vec_normalize"):
        load_policy(tmp_path / "novec")


def test_corrupt_files_are_reported(tmp_path: Path) -> None:
    save_sb3_policy(tmp_path / "p")
    (tmp_path / "bad.zip").write_text("not a zip")
    with pytest.raises(PolicyFileError, match="not a zip"):
        load_policy(tmp_path / "bad.zip", vec_normalize=tmp_path / "p" / VEC_NORMALIZE_FILE)
    with zipfile.ZipFile(tmp_path / "nopolicy.zip", "w") as z:
        z.writestr("data", "{}")
    with pytest.raises(PolicyFileError, match=r"no policy\.pth"):
        load_policy(tmp_path / "nopolicy.zip", vec_normalize=tmp_path / "p" / VEC_NORMALIZE_FILE)
    (tmp_path / "stats.pkl").write_bytes(pickle.dumps({"mean": np.zeros(4)}))
    with pytest.raises(PolicyFileError, match="not a VecNormalize"):
        load_obs_normalization(tmp_path / "stats.pkl")
    (tmp_path / "garbage.pkl").write_bytes(b"\x80\x05garbage")
    with pytest.raises(PolicyFileError, match="cannot read"):
        load_obs_normalization(tmp_path / "garbage.pkl")


def test_wrong_robot_lists_valid_ones(tmp_path: Path) -> None:
    save_sb3_policy(tmp_path / "p")
    for robot in ("double_pendulum", "cartpole"):
        with pytest.raises(ValueError, match="acrobot, pendubot"):
            ArEapoPolicy.from_path(tmp_path / "p", robot, vmax=30.0)


def test_wrong_observation_size(tmp_path: Path) -> None:
    save_sb3_policy(tmp_path / "obs5", obs_dim=5)
    with pytest.raises(PolicyFileError, match=r"wrong observation size.*\(5,\).*\(4,\)"):
        load_policy(tmp_path / "obs5")


def test_incompatible_network_shows_found_and_expected_shapes(tmp_path: Path) -> None:
    save_sb3_policy(tmp_path / "act2", act_dim=2)
    with pytest.raises(PolicyFileError, match=r"action space of shape \(2,\), expected \(1,\)"):
        load_policy(tmp_path / "act2")
    # the same network with the action space check out of the way: shape check
    model, _ = save_sb3_policy(tmp_path / "p")
    state = model.policy.state_dict()
    state["action_net.weight"] = torch.zeros(3, 16)
    state["action_net.bias"] = torch.zeros(3)
    _rewrite_policy_pth(tmp_path / "p" / "model.zip", tmp_path / "wide" / "model.zip", state)
    (tmp_path / "wide" / VEC_NORMALIZE_FILE).write_bytes(
        (tmp_path / "p" / VEC_NORMALIZE_FILE).read_bytes()
    )
    with pytest.raises(PolicyFileError, match=r"action_net.weight has shape \(3, 16\), expected"):
        load_policy(tmp_path / "wide")
    del state["action_net.weight"]
    _rewrite_policy_pth(tmp_path / "p" / "model.zip", tmp_path / "gone" / "model.zip", state)
    (tmp_path / "gone" / VEC_NORMALIZE_FILE).write_bytes(
        (tmp_path / "p" / VEC_NORMALIZE_FILE).read_bytes()
    )
    with pytest.raises(PolicyFileError, match=r"incompatible network.*expected.*action_net"):
        load_policy(tmp_path / "gone")


def test_two_dimensional_action_needs_the_official_format_or_its_training_config(
    tmp_path: Path,
) -> None:
    """A plain SB3 save with a 2-D action (no trainer config saying what each value drives)
    is refused, saying why and what loads; a 3-D one lists the supported action shapes."""
    save_sb3_policy(tmp_path / "act2", act_dim=2)
    with pytest.raises(
        PolicyFileError, match=r"official RealAIGym format.*hardware.*env.scheme: twin_icra2025"
    ):
        load_policy(tmp_path / "act2")
    save_sb3_policy(tmp_path / "act3", act_dim=3)
    with pytest.raises(PolicyFileError, match=r"shape \(3,\).*\(1,\).*or.*\(2,\)"):
        load_policy(tmp_path / "act3")


def _rewrite_policy_pth(src: Path, dst: Path, state: dict) -> None:
    """Copy an SB3 zip, replacing its ``policy.pth`` by ``state``."""
    import io

    dst.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    torch.save(state, buf)
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for name in zin.namelist():
            zout.writestr(name, buf.getvalue() if name == "policy.pth" else zin.read(name))


def test_state_shape_errors(official) -> None:
    _, policy, _ = official
    with pytest.raises(ValueError, match=r"shape \(4,\) or \(\.\.\., 4\)"):
        policy(np.zeros(3))
    with pytest.raises(ValueError, match=r"shape \(4,\) or \(\.\.\., 4\)"):
        policy(np.zeros((2, 5)))


def test_unpicklable_entries_fall_back_to_readable_fields(tmp_path: Path) -> None:
    """Like the official zips: pickles that reference a missing module are skipped and
    the network settings come from the JSON's readable fields."""
    import base64
    import json

    save_sb3_policy(tmp_path / "p", activation=torch.nn.ELU)
    with zipfile.ZipFile(tmp_path / "p" / "model.zip") as z:
        data = json.loads(z.read("data"))
    missing = base64.b64encode(b"cnot_installed_module\nThing\n.").decode()
    for key in ("policy_class", "policy_kwargs", "observation_space", "lr_schedule"):
        data[key][":serialized:"] = missing
    dst = tmp_path / "q" / "model.zip"
    dst.parent.mkdir()
    with zipfile.ZipFile(tmp_path / "p" / "model.zip") as zin, zipfile.ZipFile(dst, "w") as zout:
        for name in zin.namelist():
            zout.writestr(name, json.dumps(data) if name == "data" else zin.read(name))
    (tmp_path / "q" / VEC_NORMALIZE_FILE).write_bytes(
        (tmp_path / "p" / VEC_NORMALIZE_FILE).read_bytes()
    )
    a = load_policy(tmp_path / "p")
    b = load_policy(tmp_path / "q")
    assert b.actor.hidden_activation == "elu" and not b.actor.squash_output
    assert b.info["policy_class"] == "not_installed_module.Thing"
    for wa, wb in zip(a.actor.weights, b.actor.weights, strict=True):
        np.testing.assert_array_equal(wa, wb)


# -- safety: a policy file runs no code -------------------------------------------------------


class _WritesFile:
    """Pickles to ``exec("open(path, 'w').write(...)")``: unpickling it writes ``path``."""

    def __init__(self, path: Path) -> None:
        self.path = str(path)

    def __reduce__(self):
        return (exec, (f"open({self.path!r}, 'w').write('code ran')",))


class _NumpySavesFile:
    """Pickles to ``numpy.save(path, 0)``: a NumPy function that writes a file."""

    def __init__(self, path: Path) -> None:
        self.path = str(path)

    def __reduce__(self):
        return (np.save, (self.path, 0))


def _rewrite_zip(src: Path, dst: Path, **entries: bytes) -> None:
    dst.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for name in zin.namelist():
            zout.writestr(name, entries.get(name.replace(".", "_"), zin.read(name)))
    vec = src.parent / VEC_NORMALIZE_FILE
    if vec.is_file() and not (dst.parent / VEC_NORMALIZE_FILE).exists():
        (dst.parent / VEC_NORMALIZE_FILE).write_bytes(vec.read_bytes())


def test_crafted_data_pickles_are_not_decoded(tmp_path: Path) -> None:
    """Pickles in the zip's JSON that would write a file: safe loading decodes none of
    them (the file does not appear), warns what they would call, and loads the same
    actor from the readable fields; trust_pickles=True is what runs them."""
    import base64
    import json

    save_sb3_policy(tmp_path / "p", activation=torch.nn.Tanh)
    with zipfile.ZipFile(tmp_path / "p" / "model.zip") as z:
        data = json.loads(z.read("data"))
    marker = tmp_path / "pwned_by_data"
    payload = base64.b64encode(pickle.dumps(_WritesFile(marker))).decode()
    for key in ("policy_kwargs", "observation_space", "action_space", "policy_class"):
        data[key][":serialized:"] = payload
    crafted = tmp_path / "crafted" / "model.zip"
    _rewrite_zip(tmp_path / "p" / "model.zip", crafted, data=json.dumps(data).encode())

    plain = load_policy(tmp_path / "p")
    with pytest.warns(UserWarning, match=r"would run code.*builtins\.exec.*not decoded"):
        safe = load_policy(crafted)
    assert not marker.exists()
    assert safe.info["dangerous_pickles"]["policy_kwargs"] == ["builtins.exec"]
    assert safe.actor.hidden_activation == "tanh" and not safe.info["trust_pickles"]
    plain_layers = plain.actor.weights + plain.actor.biases
    for a, b in zip(plain_layers, safe.actor.weights + safe.actor.biases, strict=True):
        np.testing.assert_array_equal(a, b)
    x = np.random.default_rng(0).uniform(-10, 10, (20, 4))
    np.testing.assert_array_equal(
        ArEapoPolicy(safe, "acrobot", vmax=20.0)(x), ArEapoPolicy(plain, "acrobot", vmax=20.0)(x)
    )
    # the payload is live: the explicit opt-in decodes it, with a warning saying so
    with pytest.warns(UserWarning, match=r"trust_pickles=True.*runs any code.*builtins\.exec"):
        load_policy(crafted, trust_pickles=True)
    assert marker.read_text() == "code ran"


def test_crafted_policy_pth_is_refused(tmp_path: Path) -> None:
    """A policy.pth with a non-tensor object: refused with a clear error, never decoded
    (also with trust_pickles=True: SB3 reads the weights with weights_only too)."""
    import io

    model, _ = save_sb3_policy(tmp_path / "p")
    marker = tmp_path / "pwned_by_pth"
    state = dict(model.policy.state_dict())
    state["extra"] = _WritesFile(marker)
    buf = io.BytesIO()
    torch.save(state, buf)
    crafted = tmp_path / "crafted" / "model.zip"
    _rewrite_zip(tmp_path / "p" / "model.zip", crafted, policy_pth=buf.getvalue())
    refused = r"does not load as a plain state dict of tensors.*could run code.*not loaded"
    with pytest.raises(PolicyFileError, match=refused):
        load_policy(crafted)
    assert not marker.exists()
    with (
        pytest.warns(UserWarning, match="trust_pickles"),
        pytest.raises(PolicyFileError, match=refused),
    ):
        load_policy(crafted, trust_pickles=True)
    assert not marker.exists()


@pytest.mark.parametrize("payload", [_WritesFile, _NumpySavesFile])
def test_crafted_vec_normalize_pickle_runs_no_code(tmp_path: Path, payload: type) -> None:
    """The statistics pickle is read by the restricted unpickler: neither a builtin
    nor a NumPy function that writes files is called."""
    marker = tmp_path / "pwned_by_pkl.npy"
    stats = tmp_path / "stats.pkl"
    stats.write_bytes(pickle.dumps({"obs_rms": payload(marker), "norm_obs": payload(marker)}))
    with pytest.raises(PolicyFileError, match="not a VecNormalize"):
        load_obs_normalization(stats)
    assert not marker.exists()
    pickle.loads(stats.read_bytes())  # the payload is live when unpickled plainly
    assert marker.exists()


def _policy_folders() -> list[Path]:
    own = Path(__file__).resolve().parents[1] / "ar_eapo_policy" / "models"
    shared = [
        official_dir(r).parent.parent / release / r
        for release in ("ar_eapo", "ar_eapo_iros2024")
        for r in ROBOTS
    ]
    return [*shared, *(own / r for r in ROBOTS if (own / r / "model.zip").is_file())]


def test_official_and_own_files_load_the_same_safe_and_trusted() -> None:
    """Safe loading (the default) and SB3's full decoding give the same actor, bit for
    bit, for the official V3 and IROS 2024 files and the project's own policies; the
    real files name nothing dangerous in their pickles."""
    folders = _policy_folders()
    assert len(folders) >= 4
    x = fixture("pendubot")["x"]
    for folder in folders:
        robot = folder.name
        safe = load_policy(folder)
        with pytest.warns(UserWarning, match="trust_pickles=True"):
            trusted = load_policy(folder, trust_pickles=True)
        assert safe.info["dangerous_pickles"] == {}, folder
        assert (safe.actor.hidden_activation, safe.actor.squash_output) == (
            trusted.actor.hidden_activation,
            trusted.actor.squash_output,
        )
        for a, b in zip(
            safe.actor.weights + safe.actor.biases,
            trusted.actor.weights + trusted.actor.biases,
            strict=True,
        ):
            np.testing.assert_array_equal(a, b)
        for dtype in ("float64", "float32"):
            np.testing.assert_array_equal(
                ArEapoPolicy(safe, robot, vmax=30.0, dtype=dtype)(x[:100]),
                ArEapoPolicy(trusted, robot, vmax=30.0, dtype=dtype)(x[:100]),
            )


def test_official_files_are_recognised_with_their_velocity_scale(tmp_path: Path) -> None:
    for robot in ROBOTS:
        v3 = load_policy(official_dir(robot))
        assert v3.known is not None and (v3.known.release, v3.known.vmax) == ("V3_AR_EAPO", 30.0)
        assert v3.known.robot == robot
        assert v3.known.upstream_path.endswith(f"model_1.1/{robot}/V3_AR_EAPO")
        old_dir = official_dir(robot).parent.parent / "ar_eapo_iros2024" / robot
        old = load_policy(old_dir)
        assert old.known is not None and (old.known.release, old.known.vmax) == ("AR_EAPO", 20.0)
        assert "vmax 20" in old.known.describe()
    # an official-format file that is not byte-identical: by its upstream folder name
    src = official_dir("acrobot").parent.parent / "ar_eapo_iros2024" / "acrobot" / "model.zip"
    _rewrite_zip(src, tmp_path / "acrobot" / "AR_EAPO" / "model.zip", system_info_txt=b"edited")
    renamed = load_policy(tmp_path / "acrobot" / "AR_EAPO")
    assert renamed.known is not None and renamed.known.how == "folder name"
    assert (renamed.known.robot, renamed.known.vmax) == ("acrobot", 20.0)
    _rewrite_zip(src, tmp_path / "mine" / "model.zip", system_info_txt=b"edited")
    assert load_policy(tmp_path / "mine").known is None
    save_sb3_policy(tmp_path / "AR_EAPO")  # a plain SB3 file: the folder name says nothing
    assert load_policy(tmp_path / "AR_EAPO").known is None


def test_policy_file_error_is_a_value_error(tmp_path: Path) -> None:
    assert issubclass(PolicyFileError, ValueError)
    (tmp_path / "p").mkdir()
    with zipfile.ZipFile(tmp_path / "p" / "model.zip", "w") as z:
        z.writestr("data", b"\xff not json")
        z.writestr("policy.pth", b"")
    (tmp_path / "p" / VEC_NORMALIZE_FILE).write_bytes(b"")
    with pytest.raises(PolicyFileError, match=r"'data' entry is not the JSON text.*re-save"):
        load_policy(tmp_path / "p")


def test_malformed_entries_raise_policy_file_error(tmp_path: Path) -> None:
    """Malformed readable fields and a truncated policy.pth: PolicyFileError (what the
    scripts report in one line), with and without trust_pickles."""
    import json

    save_sb3_policy(tmp_path / "p")
    src = tmp_path / "p" / "model.zip"
    with zipfile.ZipFile(src) as z:
        data = json.loads(z.read("data"))
        pth = z.read("policy.pth")
    data["observation_space"] = {"_shape": "four"}
    _rewrite_zip(src, tmp_path / "shape" / "model.zip", data=json.dumps(data).encode())
    _rewrite_zip(src, tmp_path / "pth" / "model.zip", policy_pth=pth[: len(pth) // 2])
    for folder, match in [("shape", r"_shape 'four' is not a list"), ("pth", "corrupt")]:
        with pytest.raises(PolicyFileError, match=match):
            load_policy(tmp_path / folder)
        with pytest.warns(UserWarning, match="trust_pickles"), pytest.raises(PolicyFileError):
            load_policy(tmp_path / folder, trust_pickles=True)
