"""Robust rollouts (``model_draws``): seeded draws within their bounds, sample 0 nominal,
elementwise per-sample models in the batched rollout, off = the nominal rollouts."""

from __future__ import annotations

import jax
import numpy as np
import pytest

from vimppi_controller import model, model_draws
from vimppi_controller.config import ConfigError, from_dict, load_config
from vimppi_controller.controller import VIMPPIController
from vimppi_controller.model_draws import apply_draws, draw

RELATIVE = {"m2": (0.75, 1.25), "l1": (0.9, 1.1), "I2": (0.95, 1.05)}
ABSOLUTE = {"Ir": (0.0, 1.0e-4), "b1": (-0.1, 0.1), "cf1": (-0.2, 0.2)}
K = 256
UPRIGHT = np.array([np.pi, 0.0, 0.0, 0.0])


def test_draws_are_seeded_within_bounds_and_sample_zero_is_nominal():
    a = draw(RELATIVE, ABSOLUTE, K, seed=4)
    b = draw(RELATIVE, ABSOLUTE, K, seed=4)
    c = draw(RELATIVE, ABSOLUTE, K, seed=5)
    assert set(a) == set(RELATIVE) | set(ABSOLUTE)
    for key in a:
        for x, y in zip(a[key], b[key], strict=True):
            np.testing.assert_array_equal(x, y)
        scale, offset = a[key]
        assert scale.shape == offset.shape == (K,)
        assert scale[0] == 1.0 and offset[0] == 0.0  # sample 0: the nominal model
        drawn, fixed = (scale, offset) if key in RELATIVE else (offset, scale)
        low, high = RELATIVE[key] if key in RELATIVE else ABSOLUTE[key]
        assert np.all((drawn[1:] >= low) & (drawn[1:] <= high))
        assert np.all(fixed == (0.0 if key in RELATIVE else 1.0))
        # they really spread over the range, and another seed draws other values
        assert np.ptp(drawn[1:]) > 0.9 * (high - low)
        assert not np.array_equal(drawn, c[key][0 if key in RELATIVE else 1])


def test_a_keys_draws_do_not_depend_on_the_other_keys():
    alone = draw({"m2": (0.75, 1.25)}, {}, K, seed=1)
    together = draw(RELATIVE, ABSOLUTE, K, seed=1)
    np.testing.assert_array_equal(alone["m2"][0], together["m2"][0])


def test_width_zero_draws_are_the_nominal_values():
    d = draw({"m2": (1.0, 1.0)}, {"b1": (0.0, 0.0)}, K, seed=0)
    nominal = model.make_params("pendubot")
    p = apply_draws(nominal, d)
    assert np.all(p.m2 == nominal.m2) and np.all(p.b1 == nominal.b1)


@pytest.mark.parametrize(
    "section, message",
    [
        ({"relative": {"mass2": [0.9, 1.1]}}, "unknown model parameter"),
        ({"absolute": {"tl1": [0.0, 1.0]}}, "tl1/tl2 are torque limits"),
        ({"relative": {"m2": [1.2, 0.8]}}, "low must not exceed high"),
        ({"relative": {"m2": [0.8, 1.2]}, "absolute": {"m2": [0.0, 0.1]}}, "both relative"),
        ({"absolute": {"b1": [0.0, float("nan")]}}, "two finite numbers"),
    ],
)
def test_bad_sections_say_what_is_valid(section, message):
    with pytest.raises(ConfigError, match=message):
        from_dict({"robot": "pendubot", "model_draws": section})


@pytest.mark.parametrize(
    "section, message",
    [
        ({"relative": {"m2": [-0.1, 1.2]}}, "m2 must stay positive"),
        ({"absolute": {"l1": [-0.3, 0.0]}}, "l1 must stay positive"),
        ({"absolute": {"Ir": [-1.0e-4, 1.0e-4]}}, "Ir must stay non-negative"),
        ({"relative": {"Ir": [0.5, 2.0]}}, "nominal Ir is 0"),
        ({"relative": {"I2": [0.01, 0.02]}}, "not positive definite"),
    ],
)
def test_unphysical_draws_are_an_error_at_build_time(section, message):
    cfg = from_dict({"robot": "pendubot", "mppi": {"samples": 16}, "model_draws": section})
    with pytest.raises(ConfigError, match=message):
        VIMPPIController(cfg)


def controller(*extra: str, robot: str = "pendubot") -> VIMPPIController:
    cfg = load_config(robot=robot, overrides=["samples=64", "horizon=4", "seed=2", *extra])
    c = VIMPPIController(cfg)
    c.set_goal(UPRIGHT)
    c.init()
    return c


DRAWS = [
    "model_draws.relative={m2: [0.75, 1.25], I2: [0.9, 1.1]}",
    "model_draws.absolute={Ir: [0.0, 1.0e-4], b1: [-0.1, 0.1], cf1: [-0.2, 0.2]}",
]


def test_off_is_the_nominal_model_and_dicts_leave_the_section_out():
    c = controller()
    assert c.params.draws == () and c.model_draws == {}
    assert c.planner.sample_models(c.params) is c.params.model
    assert not c.planner.integrator_options["coulomb"]
    assert "model_draws" not in c.config.to_dict()
    on = load_config(robot="pendubot", overrides=DRAWS)
    d = on.to_dict()["model_draws"]
    assert d["relative"]["m2"] == [0.75, 1.25] and d["draw_seed"] == 0
    assert from_dict(on.to_dict()) == on  # the resolved config round-trips


def test_each_sample_is_rolled_out_with_its_own_model():
    """The batched rollout broadcasts (K,) model leaves elementwise: column k is a
    single rollout with the scalar parameter set k (the nominal one for k = 0)."""
    c = controller(*DRAWS, "dtype=float64")
    assert c.planner.integrator_options["coulomb"]  # friction is drawn
    x = np.array([2.5, 0.4, -1.0, 0.7])
    V, _ = c.planner.sample(c.params, jax.random.PRNGKey(0), c.state.U + 0.5)
    batched = c.planner.rollout(c.planner.sample_models(c.params), x, V)
    nominal = c.planner.rollout(c.params.model, x, V)
    for k in (0, 1, 17, 63):
        set_k = c.params.model._replace(
            **{key: c.params.model[c.params.model._fields.index(key)] * s[k] + o[k]
               for key, (s, o) in c.params.draws.items()}
        )  # fmt: skip
        single = c.planner.rollout(set_k, x, V[:, :, k : k + 1])
        for comp, one in zip(batched, single, strict=True):
            np.testing.assert_allclose(comp[:, k], one[:, 0], rtol=1e-10, atol=1e-10)
    # sample 0 is the nominal model; the others differ from it
    for comp, nom in zip(batched, nominal, strict=True):
        np.testing.assert_allclose(comp[:, 0], nom[:, 0], rtol=1e-12, atol=1e-12)
    assert np.max(np.abs(batched[2][-1, 1:] - nominal[2][-1, 1:])) > 1e-3


def test_width_zero_draws_roll_out_like_the_nominal_model():
    c = controller(*DRAWS, "dtype=float64")
    zero = {k: (np.ones(64), np.zeros(64)) for k in c.params.draws}
    params = c.params._replace(draws=zero)
    x = np.array([0.3, -0.2, 0.5, 0.1])
    V, _ = c.planner.sample(params, jax.random.PRNGKey(1), c.state.U)
    drawn = c.planner.rollout(c.planner.sample_models(params), x, V)
    nominal = c.planner.rollout(c.params.model, x, V)
    for a, b in zip(drawn, nominal, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_a_controller_with_draws_returns_finite_torques_within_limits(robot):
    c = controller(*DRAWS, robot=robot)
    lim = np.asarray(c.params.model.torque_limit)
    passive = 1 if robot == "pendubot" else 0
    rng = np.random.default_rng(3)
    for i, x0 in enumerate([np.zeros(4), UPRIGHT, np.array([2.0, 1.0, -3.0, 4.0])]):
        for j in range(4):
            u = c.get_control_output(x0 + 0.01 * rng.normal(size=4), 0.002 * (4 * i + j))
            assert np.all(np.isfinite(u)) and np.all(np.abs(u) <= lim + 1e-12)
            assert u[passive] == 0.0
    assert c.n_invalid == 0
    # the prediction of the returned plan uses the nominal model
    X = c.planner.predict(c.params.model, c.state.x_prev, c.last_info.U)
    # float32, the forecast traced in another jitted function: XLA may fuse and so round it
    # differently (measured: at most 1 ulp, 9e-8 relative; bit-equal at some horizons)
    np.testing.assert_allclose(c.get_forecast()[1], np.asarray(X), rtol=1e-6, atol=1e-6)


def test_draw_seed_changes_the_draws_not_the_sampling_seed():
    a = controller(*DRAWS)
    b = controller(*DRAWS, "model_draws.draw_seed=1")
    assert not np.array_equal(a.model_draws["m2"][0], b.model_draws["m2"][0])
    np.testing.assert_array_equal(a.state.key, b.state.key)
    # the bare override seed=N still names the sampling seed
    assert load_config(overrides=["seed=9"]).mppi.seed == 9
    assert tuple(k for k in model.MODEL_KEYS if k not in ("tl1", "tl2")) == model_draws.DRAW_KEYS
