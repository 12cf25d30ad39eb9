"""The official ICRA 2025 hardware AR-EAPO policies run as deployed.

Upstream ran them with ``NumbaJITController`` (``experiments/icra_2025/con_ar_eapo_<robot>.py``):
a 2-D action (one torque per joint, limits [6, 0.5] N m on the pendubot and [0.5, 6]
on the acrobot), velocities clipped to 25 / 20 rad/s, a float32 network, and a lowpass
filter set on the controller. These tests check the files load, the action's shape and
limits, the float32 arithmetic against an independent NumPy re-implementation of the
deployed steps, the velocity clip, the filter, and the ``ar-eapo-hardware`` settings.
"""

from __future__ import annotations

import hashlib
import io
import json
import pickle
import warnings
import zipfile
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import torch
import yaml
from conftest import ROOT, shared_file

import ar_eapo_policy.controller as ctl
from ar_eapo_policy.controller import (
    DEPLOYED_LOWPASS,
    SETTINGS_FILE,
    ArEapoController,
    make_ar_eapo_hardware_controller,
)
from ar_eapo_policy.loader import (
    HARDWARE_ENTRY,
    KNOWN_POLICY_FILES,
    VEC_NORMALIZE_FILE,
    PolicyFileError,
    load_policy,
)
from ar_eapo_policy.policy import ArEapoPolicy, jax_actor_action, scale_observation
from vimppi_controller.config import ConfigError
from vimppi_controller.registry import make_controller

ROBOTS = ("pendubot", "acrobot")
ACTIVE = {"pendubot": 0, "acrobot": 1}
PASSIVE = {"pendubot": 1, "acrobot": 0}
#: The deployed velocity scales [rad/s] (``max_velocity`` of the ICRA 2025 entries).
VMAX = {"pendubot": 25.0, "acrobot": 20.0}
#: SHA-256 of the files (``shared/models/ar_eapo_hardware/README.md``).
SHA256 = {
    "pendubot": "cf1548a21055ea71414b56b54c36925cf86a21e9062a297de0f7f763eafe213b",
    "acrobot": "fb0d2ada20a0b78c077137f78ac4f8f40f19ff4bc2cfa91b87b3ce7148b69a68",
}

#: Bound on the float32 rounding of the hardware policies' torques [Nm], whatever the
#: float32 kernel. Measured on the project machine (AMD EPYC, AVX2; NumPy 2.4 on
#: OpenBLAS 0.3.31) over 20000 random states per robot (angles in +-3 pi, velocities in
#: +-1.5 vmax, a quarter of them near rest), six float32 evaluations: the deployed
#: ``NumbaJITController`` arithmetic compiled by Numba 0.68 (its ``np.dot``, libm's
#: ``tanhf``), the project's float32 path, the re-implementation below (``h @ W.T``), a
#: batched gemm, torch ``F.linear`` on one sample and a pairwise float32 sum written out.
#: Largest distance from the float64 actor: 9.8e-6 Nm (pendubot), 7.3e-6 (acrobot);
#: largest between two of them 1.2e-5 (torch against Numba); the project's path against
#: Numba 7.2e-7 (the same BLAS products: only NumPy's ``tanh`` and libm's differ, by one
#: float32 ulp). Two float32 kernels lie within twice the worst distance from float64,
#: 2.0e-5; the bound leaves a margin of 2.5 over that.
HARDWARE_FLOAT32_BOUND_NM = 5e-5

_LAYERS = ("mlp_extractor.policy_net.0", "mlp_extractor.policy_net.2", "action_net")


def hardware_dir(robot: str) -> Path:
    return shared_file("models", "ar_eapo_hardware", robot, "model.zip").parent


def random_states(n: int, vmax: float, seed: int = 0) -> np.ndarray:
    """``n`` states: angles in +-3 pi, velocities in +-1.5 vmax (a quarter near rest)."""
    rng = np.random.default_rng(seed)
    x = np.column_stack(
        [rng.uniform(-3 * np.pi, 3 * np.pi, (n, 2)), rng.uniform(-1.5 * vmax, 1.5 * vmax, (n, 2))]
    )
    x[: n // 4, 2:] *= 0.01
    return x


def deployed_torques(robot: str, x: np.ndarray) -> np.ndarray:
    """The ICRA 2025 entry's arithmetic, re-implemented in NumPy from the files alone.

    Weights from ``policy.pth`` (torch), statistics from a full unpickling of the
    ``VecNormalize``; per state: angles ``((q mod 2 pi) - pi) / pi``, velocities clipped
    to +-vmax then divided by it, ``clip((obs - mean) / sqrt(var + eps), +-clip_obs)``
    in float64, then float32: ``h @ W.T + b``, ReLU, ``tanh``; times the float64 limits.
    """
    folder = hardware_dir(robot)
    with zipfile.ZipFile(folder / "model.zip") as z:
        state = torch.load(io.BytesIO(z.read("policy.pth")), map_location="cpu", weights_only=True)
    with (folder / VEC_NORMALIZE_FILE).open("rb") as f:
        try:
            vec = pickle.load(f)  # a trusted file: SB3 rebuilds its VecNormalize
        except Exception as e:  # pragma: no cover - depends on installed versions
            pytest.skip(f"full unpickling of the VecNormalize fails here ({e})")
    layers = [
        (state[f"{k}.weight"].numpy(), state[f"{k}.bias"].numpy()) for k in _LAYERS
    ]  # float32, torch layout (out, in)
    vmax = VMAX[robot]
    limits = np.array([6.0, 0.5]) if robot == "pendubot" else np.array([0.5, 6.0])
    mean, std = vec.obs_rms.mean, np.sqrt(vec.obs_rms.var + vec.epsilon)
    out = []
    for xi in np.asarray(x, dtype=np.float64):
        obs = np.concatenate(
            [(np.mod(xi[:2], 2 * np.pi) - np.pi) / np.pi, np.clip(xi[2:], -vmax, vmax) / vmax]
        )
        h = np.clip((obs - mean) / std, -vec.clip_obs, vec.clip_obs).astype(np.float32)
        for i, (w, b) in enumerate(layers):
            h = h @ w.T + b
            if i < len(layers) - 1:
                h = np.maximum(h, np.float32(0.0))
        assert h.dtype == np.float32
        out.append(np.tanh(h).astype(np.float64) * limits)
    return np.array(out)


@pytest.fixture(scope="module", params=ROBOTS)
def hardware(request: pytest.FixtureRequest) -> tuple[str, ArEapoPolicy, ArEapoPolicy]:
    """(robot, float32 policy, float64 policy) at the deployed settings."""
    robot = request.param
    folder = hardware_dir(robot)
    f32 = ArEapoPolicy.from_path(folder, robot, vmax=VMAX[robot], dtype="float32")
    f64 = ArEapoPolicy(f32.loaded, robot, vmax=VMAX[robot], dtype="float64")
    return robot, f32, f64


# -- the files ---------------------------------------------------------------------------


def test_hardware_files_are_recognised_with_the_deployed_settings(hardware) -> None:
    robot, policy, _ = hardware
    assert hashlib.sha256(policy.loaded.model_path.read_bytes()).hexdigest() == SHA256[robot]
    loaded = policy.loaded
    assert loaded.file_format == "official"
    known = loaded.known
    assert known is not None and known is KNOWN_POLICY_FILES[SHA256[robot]]
    assert (known.robot, known.release, known.entry) == (robot, "V3_AR_EAPO", HARDWARE_ENTRY)
    assert (known.vmax, known.action_dim, known.passive_torque_limit) == (VMAX[robot], 2, 0.5)
    assert known.upstream_path == f"data/policies/design_C.1/model_1.0/{robot}/V3_AR_EAPO"
    assert known.label == f"V3_AR_EAPO ICRA 2025 hardware ({robot})"
    assert f"vmax {VMAX[robot]:g} rad/s with 0.5 N m on the passive joint" in known.describe()
    assert [w.shape for w in loaded.actor.weights] == [(4, 256), (256, 256), (256, 2)]
    assert loaded.actor.action_dim == 2 and loaded.actor.hidden_activation == "relu"
    assert loaded.actor.squash_output
    assert loaded.obs_norm.clip_obs == 10.0 and loaded.obs_norm.epsilon == 1e-8
    # defaults of the policy class: the passive limit of the recognised file
    assert policy.passive_torque_limit == 0.5
    expected = [6.0, 0.5] if robot == "pendubot" else [0.5, 6.0]
    np.testing.assert_array_equal(policy.torque_limits, expected)


# -- the action -------------------------------------------------------------------------


def test_actions_are_2d_and_within_the_joint_limits(hardware) -> None:
    """Action index i drives joint i: the active joint within 6 N m, the passive one
    within 0.5 (and used: the policy commands it up to most of its limit)."""
    robot, f32, f64 = hardware
    x = random_states(2000, VMAX[robot], seed=1)
    x[:200, 2:] *= 3.0  # far beyond vmax
    for policy in (f32, f64):
        assert policy(x[0]).shape == (2,)
        u = policy(x)
        assert u.shape == (2000, 2) and policy.action(x).shape == (2000, 2)
        assert policy.action(x[:3].reshape(3, 1, 4)).shape == (3, 1, 2)
        assert np.all(np.abs(policy.action(x)) <= 1.0)
        active, passive = np.abs(u[:, ACTIVE[robot]]), np.abs(u[:, PASSIVE[robot]])
        assert active.max() <= 6.0 and passive.max() <= 0.5
        assert active.max() > 5.0 and passive.max() > 0.3  # both outputs drive a joint
    # the passive limit scales the passive output only (0.25 = 0.5 / 2: exact)
    quarter = ArEapoPolicy(f64.loaded, robot, vmax=VMAX[robot], passive_torque_limit=0.25)
    u, uq = f64(x[:100]), quarter(x[:100])
    np.testing.assert_array_equal(uq[:, PASSIVE[robot]], 0.5 * u[:, PASSIVE[robot]])
    np.testing.assert_array_equal(uq[:, ACTIVE[robot]], u[:, ACTIVE[robot]])


def test_float32_is_the_deployed_arithmetic(hardware) -> None:
    """The float32 torques equal the independent re-implementation of the deployed
    steps within the measured kernel bound, as does the exact float64 actor; the
    registered controller runs the same float32 path."""
    robot, f32, f64 = hardware
    x = random_states(400, VMAX[robot], seed=2)
    ref = deployed_torques(robot, x)
    u32 = np.array([f32(xi) for xi in x])
    np.testing.assert_array_equal(f32(x), u32)  # a batch is evaluated state by state
    u64 = f64(x)
    err32, err64 = np.abs(u32 - ref).max(), np.abs(u64 - ref).max()
    assert err32 < HARDWARE_FLOAT32_BOUND_NM, f"{robot}: float32 off by {err32:.2e} Nm"
    assert err64 < HARDWARE_FLOAT32_BOUND_NM, f"{robot}: float64 off by {err64:.2e} Nm"
    assert np.abs(u32 - u64).max() > 1e-8  # it really is float32 arithmetic
    controller = make_controller("ar-eapo-hardware", robot)
    np.testing.assert_array_equal([controller.get_control_output_(xi) for xi in x], u32)


def test_velocities_are_clipped_at_vmax(hardware) -> None:
    """As the deployed code runs (``clip_velocity=False`` takes the clipping branch):
    velocities beyond +-vmax act as +-vmax; below vmax they are only divided by it."""
    robot, f32, f64 = hardware
    vmax = VMAX[robot]
    rng = np.random.default_rng(3)
    base = random_states(50, vmax, seed=4)
    base[:, 2:] = np.sign(rng.normal(size=(50, 2))) * vmax
    beyond = base.copy()
    beyond[:, 2:] *= rng.uniform(1.0, 4.0, (50, 2))
    for policy in (f32, f64):
        np.testing.assert_array_equal(policy(beyond), policy(base))
        inside = base.copy()
        inside[:, 2:] *= 0.9
        assert np.all(np.abs(policy(inside) - policy(base)).max(axis=1) > 0.0)
    obs = scale_observation(beyond, vmax)
    np.testing.assert_array_equal(obs[:, 2:], np.sign(beyond[:, 2:]))
    # below the deployed scale nothing is clipped: 22 rad/s on the pendubot reads 22 / 25
    np.testing.assert_allclose(scale_observation([0.0, 0.0, 22.0, -19.0], vmax)[2:], [
        min(22.0, vmax) / vmax, -19.0 / vmax
    ], rtol=0, atol=1e-15)  # fmt: skip


def test_jax_actor_takes_the_2d_action(hardware) -> None:
    robot, _, f64 = hardware
    x = random_states(64, VMAX[robot], seed=5)
    params = f64.jax_params(jnp.float64)
    np.testing.assert_array_equal(np.asarray(params.torque_limit), f64.torque_limits)
    u = jax.jit(jax_actor_action)(params, jnp.asarray(x))
    np.testing.assert_allclose(np.asarray(u), f64(x), rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.asarray(jax_actor_action(params, x[0])), f64(x[0]), atol=1e-9)


# -- the filter ------------------------------------------------------------------------------


def _lowpass(xs: np.ndarray, alpha=(1.0, 1.0, 0.2, 0.2), cut: float = 0.1) -> np.ndarray:
    """Upstream's ``lowpass_filter`` as its docstring-free code reads: velocities below
    ``cut`` in magnitude set to 0, then ``(1 - alpha) * previous + alpha * x`` from 0."""
    prev, out = np.zeros(4), []
    for x in xs:
        y = np.array(x, dtype=float)
        y[2:] = np.where(np.abs(y[2:]) < cut, 0.0, y[2:])
        prev = (1.0 - np.asarray(alpha)) * prev + np.asarray(alpha) * y
        out.append(prev)
    return np.array(out)


@pytest.mark.parametrize("robot", ROBOTS)
def test_filter_in_get_control_output_only(robot: str) -> None:
    """On (default): get_control_output feeds the policy the lowpass-filtered state
    (angles passed through, velocities cut below 0.1 and smoothed with weight 0.2);
    get_control_output_ (the perturbation wrapper's call) never filters. init() and
    reset() restart the filter. Off: both calls give the policy's torques of the state."""
    hardware_dir(robot)
    xs = random_states(40, VMAX[robot], seed=6)
    xs[::5, 2:] = [0.05, -0.09]  # below the velocity cut
    on = make_controller("ar-eapo-hardware", robot)
    assert on.lowpass == DEPLOYED_LOWPASS
    on.init()
    filtered = _lowpass(xs)
    np.testing.assert_array_equal(filtered[:, :2], xs[:, :2])
    u_on = np.array([on.get_control_output(x, 0.002 * i) for i, x in enumerate(xs)])
    np.testing.assert_array_equal(u_on, [on.policy(y) for y in filtered])
    raw = np.array([on.get_control_output_(x, 0.0) for x in xs])
    np.testing.assert_array_equal(raw, [on.policy(x) for x in xs])
    assert np.abs(u_on - raw).max() > 0.1  # the filter matters
    for restart in (on.init, on.reset):
        restart()
        np.testing.assert_array_equal(on.get_control_output(xs[0], 0.0), u_on[0])
    np.testing.assert_array_equal(on.filter_state(xs[1]), filtered[1])

    off = make_controller("ar-eapo-hardware", robot, overrides=["filter=none"])
    assert off.lowpass is None and off.settings()["filter"] == "none"
    off.init()
    u_off = np.array([off.get_control_output(x, 0.002 * i) for i, x in enumerate(xs)])
    np.testing.assert_array_equal(u_off, raw)
    # the filter's parameters are settings: alpha 1 and no cut is the identity
    ident = make_controller(
        "ar-eapo-hardware",
        robot,
        overrides=["filter_alpha=[1, 1, 1, 1]", "filter_velocity_cut=0", "filter_x0=1,2,3,4"],
    )
    ident.init()
    np.testing.assert_array_equal([ident.get_control_output(x, 0.0) for x in xs], raw)
    smooth = make_controller("ar-eapo-hardware", robot, overrides=["filter_alpha=1,1,0.5,0.5"])
    smooth.init()
    np.testing.assert_array_equal(
        [smooth.get_control_output(x, 0.0) for x in xs],
        [on.policy(y) for y in _lowpass(xs, alpha=(1.0, 1.0, 0.5, 0.5))],
    )


# -- the registered controller ------------------------------------------------------------


@pytest.mark.parametrize("robot", ROBOTS)
def test_registered_controller_has_the_deployed_settings(robot: str, tmp_path: Path) -> None:
    """``ar-eapo-hardware`` (default policy: the shared hardware files), ``ar-eapo``
    given the hardware files, and ``configs/ar_eapo_hardware_<robot>.yaml`` agree; the
    saved settings load back, a switched-off filter included; the VIMPPI warm start
    takes the deployed velocity scale."""
    folder = hardware_dir(robot)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the recognised file's own values: no warning
        hw = make_controller("ar-eapo-hardware", robot)
        plain = make_controller("ar-eapo", robot, policy=str(folder))
        from_config = make_controller(
            "ar-eapo-hardware",
            robot,
            config=str(ROOT / "configs" / f"ar_eapo_hardware_{robot}.yaml"),
        )
    assert isinstance(hw, ArEapoController) and hw.policy.path == (folder / "model.zip").resolve()
    s = hw.settings()
    assert s["controller"] == "ar-eapo-hardware" and s["robot"] == robot
    assert (s["vmax"], s["torque_limit"], s["passive_torque_limit"]) == (VMAX[robot], 6.0, 0.5)
    assert (s["dtype"], s["trust_pickles"], s["controller_dt"]) == ("float32", False, 0.002)
    assert (s["filter"], s["filter_alpha"], s["filter_x0"], s["filter_velocity_cut"]) == (
        "lowpass", [1.0, 1.0, 0.2, 0.2], [0.0, 0.0, 0.0, 0.0], 0.1
    )  # fmt: skip
    assert s["known_policy"] == f"V3_AR_EAPO ICRA 2025 hardware ({robot})"
    assert hw.controller_dt == 0.002 == hw.hardware_period
    assert "ICRA 2025 hardware" in hw.vmax_source
    slow = make_ar_eapo_hardware_controller(robot, overrides=["controller_dt=0.005"])
    assert slow.hardware_period == 0.005 == slow.settings()["controller_dt"]
    assert plain.settings() == {**s, "controller": "ar-eapo"}
    assert from_config.settings() == s
    x = random_states(20, VMAX[robot], seed=7)
    np.testing.assert_array_equal(
        [plain.get_control_output_(xi) for xi in x], [hw.get_control_output_(xi) for xi in x]
    )

    hw.save(tmp_path / "run")
    text = (tmp_path / "run" / SETTINGS_FILE).read_text()
    assert text.startswith(f"# vmax {VMAX[robot]:g} rad/s: the official ICRA 2025 hardware")
    again = make_ar_eapo_hardware_controller(robot, config=tmp_path / "run" / SETTINGS_FILE)
    assert again.settings() == s
    off = make_ar_eapo_hardware_controller(robot, overrides=["filter=none", "dtype=float64"])
    off.save(tmp_path / "off")
    saved = yaml.safe_load((tmp_path / "off" / SETTINGS_FILE).read_text())
    assert saved["filter"] == "none" and "filter_alpha" not in saved
    back = make_ar_eapo_hardware_controller(robot, config=tmp_path / "off" / SETTINGS_FILE)
    assert back.lowpass is None and back.settings() == off.settings()

    from vimppi_controller.warm_start import load_warm_params

    warm = load_warm_params("ar_eapo", robot, str(folder), None, jnp.float64)
    assert float(warm.vmax) == VMAX[robot]


def test_settings_errors_say_what_to_do(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    robot = "pendubot"
    hardware_dir(robot)
    (tmp_path / "bad.yaml").write_text("controller: ar-eapo-hardware\nhorizon: 20\n")
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['horizon'\].*passive_torque_limit"):
        make_ar_eapo_hardware_controller(robot, config=tmp_path / "bad.yaml")
    (tmp_path / "plain.yaml").write_text("controller: ar-eapo\n")
    with pytest.raises(ConfigError, match=r"'ar-eapo', not 'ar-eapo-hardware'.*--controller"):
        make_ar_eapo_hardware_controller(robot, config=tmp_path / "plain.yaml")
    for bad, match in [
        (["horizon=3"], r"unknown override 'horizon'.*filter_velocity_cut"),
        (["filter=kalman"], "filter must be one of none, lowpass"),
        (["filter_alpha=[1, 1, 0.2]"], r"filter_alpha must be 4 finite numbers"),
        (["filter_alpha=[1, 1, 2, 0.2]"], r"filter_alpha must lie in \[0, 1\]"),
        (["filter_x0=a,b,c,d"], "filter_x0 must be 4 numbers"),
        (["filter=none", "filter_alpha=1,1,1,1"], "filter_alpha set with filter none"),
        (["filter_velocity_cut=fast"], "filter_velocity_cut must be a number"),
        (["controller_dt=0"], "controller_dt must be finite and > 0"),
        (["passive_torque_limit=-0.5"], "passive_torque_limit must be finite and >= 0"),
        (["torque_limit=x"], "torque_limit must be a number"),
    ]:
        with pytest.raises(ConfigError, match=match):
            make_ar_eapo_hardware_controller(robot, overrides=bad)
    v3 = shared_file("models", "ar_eapo", robot, "model.zip").parent
    with pytest.raises(PolicyFileError, match=r"1-D action.*--controller ar-eapo"):
        make_ar_eapo_hardware_controller(robot, policy=v3)
    with pytest.raises(ConfigError, match=r"1-D action.*cannot drive the passive joint"):
        make_controller("ar-eapo", robot, policy=str(v3), overrides=["passive_torque_limit=0.5"])
    with pytest.raises(PolicyFileError, match=r"for the pendubot.*not a policy for the acrobot"):
        make_ar_eapo_hardware_controller("acrobot", policy=hardware_dir("pendubot"))
    monkeypatch.setattr(ctl, "HARDWARE_MODELS_DIR", tmp_path / "nowhere")
    with pytest.raises(PolicyFileError, match=r"--policy .*design_C.1/model_1.0/acrobot/V3_AR"):
        make_ar_eapo_hardware_controller("acrobot")


def _edited_copy(robot: str, dst: Path, *, data: dict | None = None, state=None) -> Path:
    """A copy of a hardware policy folder with its zip's ``data`` or ``policy.pth`` replaced."""
    src = hardware_dir(robot)
    dst.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(src / "model.zip") as zin, zipfile.ZipFile(dst / "model.zip", "w") as z:
        for name in zin.namelist():
            blob = zin.read(name)
            if name == "system_info.txt":
                blob += b"\nedited"
            elif name == "data" and data is not None:
                blob = json.dumps(data).encode()
            elif name == "policy.pth" and state is not None:
                buf = io.BytesIO()
                torch.save(state, buf)
                blob = buf.getvalue()
            z.writestr(name, blob)
    (dst / VEC_NORMALIZE_FILE).write_bytes((src / VEC_NORMALIZE_FILE).read_bytes())
    return dst


def test_unrecognised_and_unsupported_files(tmp_path: Path) -> None:
    """An edited copy of a hardware file (not byte-identical) still loads, as a 2-D
    official policy with the hardware defaults and a warning about vmax, also in a
    folder named like the IROS release; a 3-D action is refused, saying what is
    supported."""
    robot = "acrobot"
    copy = _edited_copy(robot, tmp_path / robot / "AR_EAPO")
    loaded = load_policy(copy)
    assert loaded.known is None and loaded.actor.action_dim == 2
    with pytest.warns(UserWarning, match=r"2-D action.*does not recognise.*vmax 20 rad/s"):
        controller = make_ar_eapo_hardware_controller(robot, policy=copy)
    assert controller.policy.vmax == 20.0 and controller.policy.passive_torque_limit == 0.5
    assert controller.lowpass == DEPLOYED_LOWPASS and controller.settings()["known_policy"] is None

    with zipfile.ZipFile(hardware_dir(robot) / "model.zip") as z:
        data = json.loads(z.read("data"))
        state = torch.load(io.BytesIO(z.read("policy.pth")), map_location="cpu", weights_only=True)
    data["action_space"].update(_shape=[3], low="[-1. -1. -1.]", high="[1. 1. 1.]")
    state["action_net.weight"] = torch.zeros(3, 256)
    state["action_net.bias"] = torch.zeros(3)
    wide = _edited_copy(robot, tmp_path / "wide", data=data, state=state)
    with pytest.raises(
        PolicyFileError, match=r"action space of shape \(3,\).*\(1,\).*\(2,\).*ICRA 2025 hardware"
    ):
        load_policy(wide)
