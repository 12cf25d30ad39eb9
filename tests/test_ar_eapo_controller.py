"""AR-EAPO controller and its registry factory: fixture torques, settings, errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from conftest import shared_file

import ar_eapo_policy.controller as ctl
from ar_eapo_policy.algorithm import AREAPO, AlgorithmConfig, PolicyConfig
from ar_eapo_policy.controller import (
    SETTINGS_FILE,
    ArEapoController,
    default_policy_path,
    make_ar_eapo_controller,
)
from ar_eapo_policy.env import EnvConfig, make_vec_env, observation
from ar_eapo_policy.loader import PolicyFileError
from ar_eapo_policy.training import TrainConfig, save_config, save_policy
from vimppi_controller.registry import make_controller

ROBOTS = ("pendubot", "acrobot")


def official_dir(robot: str) -> Path:
    return shared_file("models", "ar_eapo", robot, "model.zip").parent


def fixture(robot: str) -> dict[str, np.ndarray]:
    return dict(np.load(shared_file("reference", f"ar_eapo_{robot}_V3_AR_EAPO_actions.npz")))


#: Float32 rounding bound of the actor's torque over kernels [Nm]: see test_ar_eapo_loader.
FLOAT32_BOUND_NM = 1e-4


@pytest.mark.parametrize("robot", ROBOTS)
def test_registry_controller_gives_fixture_torques(robot: str) -> None:
    """Default arithmetic float32 (upstream's, bit for bit against SB3's predict in
    test_ar_eapo_loader): within float32 rounding of the fixture on any CPU; the
    float64 option within the fixture's own rounding (2e-5 Nm, CPU-independent)."""
    data = fixture(robot)
    controller = make_controller("ar-eapo", robot, policy=str(official_dir(robot)), seed=0)
    assert isinstance(controller, ArEapoController)
    assert controller.policy.vmax == 30.0 and controller.policy.torque_limit == 6.0
    assert controller.policy.dtype == "float32" == controller.settings()["dtype"]
    controller.init()
    u = np.array([controller.get_control_output(x, t=0.002 * i) for i, x in enumerate(data["x"])])
    np.testing.assert_allclose(u, data["u"], rtol=0, atol=2 * FLOAT32_BOUND_NM)
    u_ = np.array([controller.get_control_output_(x, None) for x in data["x"]])
    np.testing.assert_array_equal(u_, u)
    assert u_.shape == (500, 2)
    exact = make_controller(
        "ar-eapo", robot, policy=str(official_dir(robot)), overrides=["dtype=float64"]
    )
    assert exact.policy.dtype == "float64"
    u64 = np.array([exact.get_control_output_(x) for x in data["x"]])
    np.testing.assert_allclose(u64, data["u"], rtol=0, atol=2e-5)
    assert np.abs(u - u64).max() < FLOAT32_BOUND_NM
    assert controller.settings() != exact.settings()  # the arithmetic is in the fingerprint


def test_iros2024_policy_runs_at_vmax_20_unless_set(tmp_path: Path) -> None:
    """The older official policy (trained at 20 rad/s) is recognised by content: vmax 20
    unless set, recorded in the settings and the saved file; a mismatching explicit
    vmax warns; the VIMPPI warm start takes the same value."""
    import warnings

    import jax.numpy as jnp

    from vimppi_controller.warm_start import load_warm_params

    older = shared_file("models", "ar_eapo_iros2024", "acrobot", "model.zip").parent
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning for the recognised file's own value
        controller = make_ar_eapo_controller("acrobot", policy=older)
        explicit = make_ar_eapo_controller("acrobot", policy=older, overrides=["vmax=20"])
        v3 = make_ar_eapo_controller("acrobot", policy=official_dir("acrobot"))
    assert controller.policy.vmax == 20.0 == explicit.policy.vmax
    assert "AR_EAPO" in controller.vmax_source and "vmax 20" in controller.vmax_source
    assert controller.settings()["known_policy"] == "AR_EAPO (acrobot)"
    assert v3.policy.vmax == 30.0 and v3.settings()["known_policy"] == "V3_AR_EAPO (acrobot)"
    controller.save(tmp_path / "run")
    text = (tmp_path / "run" / SETTINGS_FILE).read_text()
    assert text.startswith("# vmax 20 rad/s: the official AR_EAPO policy for the acrobot")
    again = make_ar_eapo_controller("acrobot", config=tmp_path / "run" / SETTINGS_FILE)
    assert again.settings() == controller.settings()
    with pytest.warns(UserWarning, match=r"AR_EAPO policy for the acrobot.*set vmax=20"):
        fast = make_ar_eapo_controller("acrobot", policy=older, overrides=["vmax=30"])
    assert fast.policy.vmax == 30.0
    warm = load_warm_params("ar_eapo", "acrobot", str(older), None, jnp.float64)
    assert float(warm.vmax) == 20.0
    with pytest.raises(PolicyFileError, match=r"for the pendubot.*not a policy for the acrobot"):
        make_ar_eapo_controller("acrobot", policy=official_dir("pendubot"))


def test_unrecognised_official_file_warns_about_vmax(tmp_path: Path) -> None:
    import zipfile

    src = official_dir("pendubot") / "model.zip"
    dst = tmp_path / "mine" / "model.zip"
    dst.parent.mkdir()
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for name in zin.namelist():
            zout.writestr(name, b"edited" if name == "system_info.txt" else zin.read(name))
    (dst.parent / "vec_normalize_env.pkl").write_bytes(
        (official_dir("pendubot") / "vec_normalize_env.pkl").read_bytes()
    )
    with pytest.warns(UserWarning, match=r"does not recognise.*vmax 30.*IROS 2024.*need 20"):
        controller = make_ar_eapo_controller("pendubot", policy=dst.parent)
    assert controller.policy.vmax == 30.0 and "unrecognised" in controller.vmax_source
    assert controller.settings()["known_policy"] is None


#: The settings of a 1-D policy's controller, as before the hardware policies came.
_ONE_D_SETTINGS = (
    "controller", "policy", "vec_normalize", "robot", "vmax", "torque_limit", "dtype",
    "trust_pickles", "known_policy",
)  # fmt: skip


def test_one_dimensional_policies_keep_their_settings_and_take_a_filter() -> None:
    """A 1-D policy's settings have the keys they had (so its runs' fingerprints stay),
    with passive_torque_limit 0 accepted; the lowpass filter is off unless set, and
    set it filters in get_control_output only."""
    folder = official_dir("pendubot")
    plain = make_ar_eapo_controller("pendubot", policy=folder)
    assert tuple(plain.settings()) == _ONE_D_SETTINGS
    assert plain.lowpass is None and plain.controller_dt is None
    assert plain.hardware_period == 0.002  # every AR-EAPO entry ran at 2 ms
    zero = make_ar_eapo_controller("pendubot", policy=folder, overrides=["passive_torque_limit=0"])
    assert zero.settings() == plain.settings()
    filtered = make_ar_eapo_controller(
        "pendubot", policy=folder, overrides=["filter=lowpass", "controller_dt=0.005"]
    )
    s = filtered.settings()
    assert s["filter"] == "lowpass" and s["filter_alpha"] == [1.0, 1.0, 0.2, 0.2]
    assert s["controller_dt"] == 0.005 and filtered.controller_dt == 0.005
    x = fixture("pendubot")["x"][:10]
    filtered.init()
    plain.init()
    u = np.array([filtered.get_control_output(xi, 0.0) for xi in x])
    np.testing.assert_array_equal([filtered.get_control_output_(xi) for xi in x], [
        plain.get_control_output(xi, 0.0) for xi in x
    ])  # fmt: skip
    assert np.abs(u - [plain.get_control_output_(xi) for xi in x]).max() > 0.0
    assert np.all(u[:, 1] == 0.0)


def test_dtype_and_trust_pickles_settings() -> None:
    folder = official_dir("pendubot")
    with pytest.warns(UserWarning, match="trust_pickles=True"):
        trusted = make_ar_eapo_controller(
            "pendubot", policy=folder, overrides=["trust_pickles=yes"]
        )
    assert trusted.settings()["trust_pickles"] is True
    assert make_ar_eapo_controller("pendubot", policy=folder).settings()["trust_pickles"] is False
    for bad, match in [
        (["dtype=float16"], "dtype must be one of float32, float64"),
        (["trust_pickles=maybe"], "trust_pickles must be true or false"),
    ]:
        with pytest.raises(ValueError, match=match):
            make_ar_eapo_controller("pendubot", policy=folder, overrides=bad)


def test_overrides_set_vmax_and_torque_limit() -> None:
    robot = "pendubot"
    data = fixture(robot)
    base = make_ar_eapo_controller(robot, policy=official_dir(robot))
    half = make_ar_eapo_controller(
        robot, policy=official_dir(robot), overrides=["torque_limit=3", "vmax=30.0"]
    )
    assert half.policy.torque_limit == 3.0
    x = data["x"][:50]
    np.testing.assert_allclose(
        [half.get_control_output_(xi) for xi in x],
        [0.5 * base.get_control_output_(xi) for xi in x],
        rtol=0,
        atol=1e-12,
    )
    with pytest.warns(UserWarning, match="upstream runs at vmax 30"):
        slow = make_ar_eapo_controller(robot, policy=official_dir(robot), overrides=["vmax=20"])
    assert slow.policy.vmax == 20.0
    for bad, match in [
        (["vmax=0"], "vmax"),
        (["vmax=fast"], "vmax"),
        (["torque_limit=-1"], "torque_limit"),
        (["sigma=0.3"], "unknown override 'sigma'.*vmax, torque_limit"),
        (["vmax"], "not key=value"),
    ]:
        with pytest.raises(ValueError, match=match):
            make_ar_eapo_controller(robot, policy=official_dir(robot), overrides=bad)


def test_save_writes_settings_that_load_back(tmp_path: Path) -> None:
    robot = "acrobot"
    data = fixture(robot)
    with pytest.warns(UserWarning, match="upstream runs at vmax 30"):
        controller = make_ar_eapo_controller(
            robot, policy=official_dir(robot) / "model.zip", overrides=["vmax=25"]
        )
    controller.save(tmp_path / "run")
    settings = yaml.safe_load((tmp_path / "run" / SETTINGS_FILE).read_text())
    assert settings["controller"] == "ar-eapo"
    assert settings["robot"] == robot
    assert settings["vmax"] == 25.0 and settings["torque_limit"] == 6.0
    assert Path(settings["policy"]) == (official_dir(robot) / "model.zip").resolve()
    with pytest.warns(UserWarning, match="upstream runs at vmax 30"):
        again = make_ar_eapo_controller(robot, config=tmp_path / "run" / SETTINGS_FILE)
    assert again.settings() == controller.settings()
    x = data["x"][:20]
    np.testing.assert_array_equal(
        [again.get_control_output_(xi) for xi in x],
        [controller.get_control_output_(xi) for xi in x],
    )
    with pytest.raises(ValueError, match="for the acrobot, not the pendubot"):
        make_ar_eapo_controller("pendubot", config=tmp_path / "run" / SETTINGS_FILE)
    (tmp_path / "bad.yaml").write_text("policy: x\nhorizon: 20\n")
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['horizon'\].*valid keys"):
        make_ar_eapo_controller(robot, config=tmp_path / "bad.yaml")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        make_ar_eapo_controller(robot, config=tmp_path / "none.yaml")


def test_config_paths_are_relative_to_the_config_file(tmp_path: Path) -> None:
    robot = "pendubot"
    folder = tmp_path / "policies" / robot
    folder.mkdir(parents=True)
    for name in ("model.zip", "vec_normalize_env.pkl"):
        (folder / name).write_bytes((official_dir(robot) / name).read_bytes())
    (tmp_path / "ar_eapo.yaml").write_text(f"robot: {robot}\npolicy: policies/{robot}\nvmax: 30\n")
    controller = make_ar_eapo_controller(robot, config=tmp_path / "ar_eapo.yaml")
    assert controller.policy.path == (folder / "model.zip").resolve()


def test_without_policy_uses_the_projects_own_or_says_how_to_pass_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    assert default_policy_path("pendubot") == ctl.MODELS_DIR / "pendubot"
    assert default_policy_path("acrobot").parts[-3:] == ("ar_eapo_policy", "models", "acrobot")
    monkeypatch.setattr(ctl, "MODELS_DIR", tmp_path / "models")
    with pytest.raises(PolicyFileError, match=r"own AR-EAPO policy.*--policy /path/to/official/"):
        make_ar_eapo_controller("acrobot")
    # once the project's policy is there, it is the default
    own = tmp_path / "models" / "acrobot"
    own.mkdir(parents=True)
    for name in ("model.zip", "vec_normalize_env.pkl"):
        (own / name).write_bytes((official_dir("acrobot") / name).read_bytes())
    controller = make_ar_eapo_controller("acrobot")
    assert controller.policy.path == (own / "model.zip").resolve()


def test_a_shipped_policy_by_name(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A bare name that is no path here names a folder under ar_eapo_policy/models; a
    path of that name in the working directory wins; an unknown name lists the shipped."""
    models = tmp_path / "models"
    shipped = models / "pendubot_other"
    shipped.mkdir(parents=True)
    for name in ("model.zip", "vec_normalize_env.pkl"):
        (shipped / name).write_bytes((official_dir("pendubot") / name).read_bytes())
    monkeypatch.setattr(ctl, "MODELS_DIR", models)
    monkeypatch.chdir(tmp_path)
    assert ctl.shipped_policies() == ("pendubot_other",)
    assert ctl.resolve_policy_path("pendubot_other") == shipped
    controller = make_ar_eapo_controller("pendubot", overrides=["policy=pendubot_other", "vmax=30"])
    assert controller.policy.path == (shipped / "model.zip").resolve()
    with pytest.raises(PolicyFileError, match=r"nor is 'pendubot_twn' a policy.*pendubot_other"):
        make_ar_eapo_controller("pendubot", policy="pendubot_twn")
    local = tmp_path / "pendubot_other"
    local.mkdir()
    assert ctl.resolve_policy_path("pendubot_other") == Path("pendubot_other")


def test_errors_for_robot_state_and_goal() -> None:
    with pytest.raises(ValueError, match="acrobot, pendubot"):
        make_ar_eapo_controller("double_pendulum", policy=official_dir("pendubot"))
    with pytest.raises(ValueError, match="unknown robot"):
        make_ar_eapo_controller("cartpole")
    controller = make_ar_eapo_controller("pendubot", policy=official_dir("pendubot"))
    with pytest.raises(ValueError, match=r"shape \(4,\)"):
        controller.get_control_output_(np.zeros(3))
    with pytest.raises(ValueError, match="non-finite"):
        controller.get_control_output_(np.array([np.nan, 0.0, 0.0, 0.0]))
    controller.set_goal([3 * np.pi, -2 * np.pi, 0.0, 0.0])  # upright, several turns
    with pytest.raises(ValueError, match="upright goal"):
        controller.set_goal([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(PolicyFileError, match="does not exist"):
        make_ar_eapo_controller("pendubot", policy="/nowhere/pendubot")


def test_projects_trainer_format(tmp_path: Path) -> None:
    """A save of the project's trainer loads with its squashed actor, vmax and torque."""
    env_cfg = EnvConfig(robot="pendubot", n_envs=2, max_velocity=20.0, max_torque=5.0)
    algo, pol = AlgorithmConfig(n_steps=8, batch_size=16, n_epochs=1), PolicyConfig(pi=(16, 16))
    venv = make_vec_env(env_cfg, seed=0)
    model = AREAPO.from_config(venv, algo, pol, seed=0)
    with torch.no_grad():  # large actions, where tanh and clipping differ
        model.policy.action_net.weight.mul_(300.0)
    vec = model.get_vec_normalize_env()
    rng = np.random.default_rng(0)
    vec.obs_rms.mean = rng.normal(0.0, 0.3, 4)
    vec.obs_rms.var = rng.uniform(0.01, 0.5, 4)
    out = tmp_path / "own"
    out.mkdir()
    save_policy(model, out / "model.zip", out / "vec_normalize_env.pkl")
    save_config(
        TrainConfig(total_timesteps=16, seed=0, env=env_cfg, algorithm=algo, policy=pol),
        out / "config.yaml",
    )
    controller = make_ar_eapo_controller("pendubot", policy=out)
    loaded = controller.policy.loaded
    assert loaded.file_format == "sb3" and loaded.actor.squash_output
    assert controller.policy.vmax == 20.0 and controller.policy.torque_limit == 5.0
    x = rng.uniform(-15.0, 15.0, (64, 4))
    # one state per predict call, as the official controller calls it: the float32
    # controller is the same arithmetic on any CPU, bit for bit
    obs = vec.normalize_obs(observation(x, 20.0))
    actions = np.array([model.predict(o, deterministic=True)[0] for o in obs])
    assert np.any((np.abs(actions) > 0.3) & (np.abs(actions) < 0.999))
    u = np.array([controller.get_control_output_(xi) for xi in x])
    np.testing.assert_array_equal(u[:, 0], 5.0 * actions[:, 0])
    assert np.all(u[:, 1] == 0.0)
    with pytest.raises(PolicyFileError, match="trained for the pendubot"):
        make_ar_eapo_controller("acrobot", policy=out)
