"""VIMPPIController in the harness, its configs, the registry factories, warm starts."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from tests.conftest import ROOT, shared_file
from vimppi_controller import registry
from vimppi_controller.config import CONFIG_DIR, ConfigError, load_config
from vimppi_controller.controller import CONFIG_FILE, VIMPPIController
from vimppi_controller.harness.episode import run_episode
from vimppi_controller.harness.scoring import up_mask

UPRIGHT = np.array([math.pi, 0.0, 0.0, 0.0])
RESULTS = ROOT / "results"


# -- configs -----------------------------------------------------------------------------


def test_robot_configs_hold_table_one():
    for robot in ("pendubot", "acrobot"):
        cfg = load_config(robot)
        m = cfg.mppi
        assert cfg.robot == robot
        assert (m.horizon, m.samples, m.lambda_, m.alpha, m.mppi_dt) == (20, 4096, 50.0, 1.0, 0.02)
        assert m.sigma == (0.2, 0.2)
        assert m.Q == (10.0, 1.0, 0.1, 0.1) and m.R == (0.1, 0.1)
        assert m.P == (5.0, 5.0, 2.0, 2.0) and m.terminal_coeff == 1.0e6
        assert m.integrator == "variational"
        assert (cfg.detector.name, cfg.detector.threshold) == ("call_gap", 0.02)
        assert cfg.warm_start.name == "zero"


def test_smooth_configs_change_two_knobs_and_add_the_guard():
    """``<robot>_smooth``: Table I with the update smoothed and a softer temperature, and the
    configs of the committed ``vimppi-smooth`` rows of ``results/leaderboard_paper/``."""
    for robot in ("pendubot", "acrobot"):
        smooth = load_config(f"{robot}_smooth")
        changed = ["lambda=5000.0", "smoothing_window=4", "spin_guard.energy=8.0"]
        assert smooth == load_config(robot, overrides=changed)
        assert smooth != load_config(robot)
        run = RESULTS / "leaderboard_paper" / robot / "data" / "vimppi-smooth" / "seed_0"
        assert load_config(yaml.safe_load((run / CONFIG_FILE).read_text())) == smooth


def test_hardware_configs():
    cfg = load_config("pendubot_hardware")
    assert cfg.controller_dt == 0.005
    assert cfg.torque_limit == (5.0, 0.5)
    assert cfg.mppi.sigma == (0.075, 0.075)
    assert cfg.mppi.samples == 4096  # the rest comes from pendubot.yaml
    assert load_config("acrobot_hardware").robot == "acrobot"


def test_variants_change_only_what_they_name():
    base = load_config(robot="acrobot")
    for variant, integ in [("emppi", "euler"), ("imppi", "implicit"), ("ifmppi", "implicitfast"),
                           ("rk4mppi", "rk4")]:  # fmt: skip
        cfg = load_config(robot="acrobot", variant=variant)
        assert cfg.mppi.integrator == integ
        assert cfg.mppi.samples == base.mppi.samples and cfg.detector == base.detector
    assert load_config(robot="pendubot", variant="vimppi-ar-eapo").warm_start.name == "ar_eapo"
    both = load_config(robot="pendubot", variant="imppi-ar-eapo")
    assert both.warm_start.name == "ar_eapo" and both.mppi.integrator == "implicit"
    assert both.mppi.samples == load_config(robot="pendubot").mppi.samples


def test_overrides():
    cfg = load_config(
        "pendubot", overrides=["samples=1024", "lambda=25", "mppi.terminal_coeff=1e5",
                               "detector.name=model_mismatch", "sigma=0.1", "robot=pendubot"]
    )  # fmt: skip
    assert cfg.mppi.samples == 1024
    assert cfg.mppi.lambda_ == 25.0
    assert cfg.mppi.terminal_coeff == 1.0e5  # "1e5" is a string to PyYAML: converted
    assert cfg.detector.name == "model_mismatch"
    assert cfg.mppi.sigma == (0.1, 0.1)


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["samplez=10"], "unknown config key 'samplez'"),
        (["samples=many"], "mppi.samples: expected an integer"),
        (["samples=10.5"], "expected an integer"),
        (["integrator=leapfrog"], "choose one of euler, implicit, implicitfast, rk4, variational"),
        (["robot=cartpole"], "acrobot, double_pendulum, pendubot"),
        (["detector.name=kalman"], "call_gap, model_mismatch, none"),
        (["warm_start.name=lqr"], "ar_eapo, keep, zero"),
        (["name=zero"], "ambiguous"),
        (["Q=[1, 2]"], "expected a list of 4 numbers"),
        (["alpha=2"], r"alpha must lie in \[0, 1\]"),
        (["horizon=0"], "horizon must be positive"),
        (["nonsense"], "key=value"),
    ],
)
def test_bad_values_explain_themselves(overrides, message):
    with pytest.raises(ConfigError, match=message):
        load_config("pendubot", overrides=overrides)


def test_unknown_yaml_key_and_extends(tmp_path):
    (tmp_path / "base.yaml").write_text((CONFIG_DIR / "pendubot.yaml").read_text())
    (tmp_path / "mine.yaml").write_text("extends: base.yaml\nmppi:\n  samples: 512\n")
    assert load_config(tmp_path / "mine.yaml").mppi.samples == 512
    (tmp_path / "bad.yaml").write_text("extends: base.yaml\nmppi:\n  smaples: 512\n")
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['mppi.smaples'\]"):
        load_config(tmp_path / "bad.yaml")
    with pytest.raises(ConfigError, match="neither a file nor a name"):
        load_config("no_such_config")
    with pytest.raises(ConfigError, match="is for robot 'pendubot'"):
        load_config(tmp_path / "mine.yaml", robot="acrobot")


def test_resolved_config_round_trips(tmp_path):
    cfg = load_config("acrobot", overrides=["samples=128"])
    again = load_config(yaml.safe_load(cfg.to_yaml()))
    assert again == cfg


# -- the controller in the harness ---------------------------------------------------------


@pytest.fixture(scope="module")
def fast_pendubot() -> VIMPPIController:
    return registry.make_controller(
        "vimppi", "pendubot", overrides=["samples=64", "horizon=10"], seed=0
    )


def test_registry_factories_build_the_variants():
    c = registry.make_controller("emppi", "acrobot", overrides=["samples=32"], seed=3)
    assert isinstance(c, VIMPPIController)
    assert c.config.mppi.integrator == "euler" and c.config.mppi.seed == 3
    assert c.config.robot == "acrobot"
    with pytest.raises(ValueError, match="unknown controller"):
        registry.make_controller("lqr", "pendubot")


def test_call_gap_detector_fires_at_every_reset(fast_pendubot):
    c = fast_pendubot
    result = run_episode(c, "pendubot", seed=0, t_final=6.0)
    n_resets = len(result.disturbance_intervals)
    assert n_resets == 15
    assert c.n_detections == n_resets
    assert c.n_invalid == 0


def test_detector_none_never_fires():
    c = registry.make_controller(
        "vimppi", "pendubot", overrides=["samples=32", "horizon=5", "detector.name=none"]
    )
    run_episode(c, "pendubot", seed=1, t_final=3.0)
    assert c.n_detections == 0


def test_save_writes_the_resolved_config(fast_pendubot, tmp_path):
    fast_pendubot.save(tmp_path)
    cfg = load_config(tmp_path / CONFIG_FILE)
    assert cfg == fast_pendubot.config
    assert (tmp_path / "vimppi_stats.json").is_file()


def test_compilation_happens_in_init():
    # settings no other test uses, so the compiled-step cache starts empty
    c = registry.make_controller("vimppi", "pendubot", overrides=["samples=48", "horizon=6"])
    compiled = [c.packed.step, c.packed.pack_params, c.packed.pack_state, c.packed.unpack_state]
    assert [f._cache_size() for f in compiled] == [0, 0, 0, 0]
    c.init()
    assert [f._cache_size() for f in compiled] == [1, 1, 1, 1]
    for i in range(3):
        c.get_control_output(np.array([0.1, 0.2, 0.0, 0.0]), 0.002 * i)
    c.get_control_output(np.zeros(4), 1)  # an int time, as a hardware loop might pass
    c.set_goal([np.pi, 0.0, 0.0, 0.0])  # new parameters: packed again, not recompiled
    c.get_control_output(np.zeros(4), 1.002)
    assert [f._cache_size() for f in compiled] == [1, 1, 1, 1]
    # the calls use the packed step only: the plain one was never compiled
    assert c.planner.plan._cache_size() == 0


def test_same_seed_same_run():
    runs = []
    for _ in range(2):
        c = registry.make_controller(
            "vimppi", "acrobot", overrides=["samples=32", "horizon=8"], seed=5
        )
        runs.append(run_episode(c, "acrobot", seed=2, t_final=1.0).X)
    np.testing.assert_array_equal(runs[0], runs[1])


def test_period_independence_of_the_plan_grid():
    """At a 0.005 s period the nominal plan is shifted by 0.25 cells per call."""
    c = registry.make_controller("vimppi", "pendubot", overrides=["samples=32", "horizon=10"])
    c.init()
    x = np.array([0.1, 0.0, 0.0, 0.0])
    c.get_control_output_(x, 0.0)
    U0 = np.asarray(c.state.U)
    c.params = c.params._replace(sigma=c.params.sigma * 0.0)  # no noise: the update is zero
    c.get_control_output_(x, 0.005)
    expected = U0[:-1] * 0.75 + U0[1:] * 0.25
    np.testing.assert_allclose(np.asarray(c.state.U)[:-1], expected, rtol=1e-5, atol=1e-6)


# -- AR-EAPO warm start ------------------------------------------------------------------------


def test_ar_eapo_warm_start_rolls_the_policy():
    from ar_eapo_policy.policy import ArEapoPolicy

    folder = shared_file("models", "ar_eapo", "pendubot")
    c = registry.make_controller(
        "vimppi-ar-eapo", "pendubot", policy=str(folder),
        overrides=["samples=32", "horizon=10", "warm_start.vmax=30", "dtype=float64"],
    )  # fmt: skip
    c.init()
    policy = ArEapoPolicy.from_path(folder, "pendubot", vmax=30.0)
    x = np.array([0.3, -0.2, 1.0, 0.5])
    U = np.asarray(c.planner.warm(c.params.warm, c.params.model, x, c.state.U))
    assert U.shape == (10, 2) and np.all(U[:, 1] == 0.0)
    np.testing.assert_allclose(U[0], policy(x), atol=1e-5)
    # the second torque is the policy at the state one rollout step later
    x1 = np.asarray(c.planner.array_step(c.params.model, x, U[0], 0.02))
    np.testing.assert_allclose(U[1], policy(x1), atol=1e-4)


# -- behaviour (slow) -------------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_swings_up_and_stays_up(robot):
    c = registry.make_controller("vimppi", robot, overrides=["samples=1024"])
    result = run_episode(c, robot, t_final=10.0, perturbed=False)
    T, X = result.T, result.X
    last = T >= 5.0
    up = up_mask(X[last], robot)
    dt = np.diff(T, prepend=0.0)[last]
    uptime_last_5s = float(np.sum(dt[up]))
    print(f"{robot}: uptime in the last 5 s of 10 s: {uptime_last_5s:.3f} s")
    assert uptime_last_5s > 4.5
