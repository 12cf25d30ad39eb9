"""Adaptive temperature (``mppi.ess_target``): the ESS target is met, lambda stays in
its bounds, non-finite costs keep weight 0, and the default is today's fixed lambda."""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from vimppi_controller import mppi
from vimppi_controller.config import ConfigError, MPPIConfig, load_config
from vimppi_controller.controller import VIMPPIController
from vimppi_controller.mppi import (
    TemperatureParams,
    adaptive_temperature,
    effective_sample_size,
    mppi_weights,
)

#: relative ESS tolerance; measured error at the default bisection steps: < 1e-4
ESS_RTOL = 0.01
LAM_MIN, LAM_MAX = 1.0e-3, 1.0e9
K = 512


def cost_samples(name: str) -> np.ndarray:
    rng = np.random.default_rng(7)
    if name == "normal":
        return rng.normal(1.0e3, 50.0, K)
    if name == "lognormal":  # heavy tail
        return np.exp(rng.normal(8.0, 2.0, K))
    if name == "exponential":
        return rng.exponential(1.0e5, K)
    if name == "clusters":  # a few good samples far below the rest: ESS jumps with lambda
        return np.where(rng.random(K) < 0.05, 10.0, 1.0e4) + rng.normal(0.0, 1.0, K)
    if name == "controller_scale":  # the size of VIMPPI's costs away from the goal
        return rng.uniform(8.0e7, 1.2e8, K)
    if name == "nonfinite":  # NaN, +inf and -inf mixed in (keep 60 % finite)
        S = rng.normal(500.0, 30.0, K)
        S[rng.random(K) < 0.3] = np.nan
        S[:20], S[20:30] = np.inf, -np.inf
        return S
    raise AssertionError(name)


DISTRIBUTIONS = ("normal", "lognormal", "exponential", "clusters", "controller_scale", "nonfinite")


def temperature(target: float, dtype) -> TemperatureParams:
    return TemperatureParams(*(jnp.asarray(v, dtype) for v in (target, LAM_MIN, LAM_MAX)))


_solve = jax.jit(adaptive_temperature)


@pytest.mark.parametrize("dtype", [jnp.float32, jnp.float64])
@pytest.mark.parametrize("name", DISTRIBUTIONS)
@pytest.mark.parametrize("target", [2.0, 10.0, 64.0, 250.0])
def test_ess_target_is_met_within_bounds(name, target, dtype):
    S = jnp.asarray(cost_samples(name), dtype)
    lam = _solve(S, temperature(target, dtype))
    assert lam.dtype == dtype and LAM_MIN <= float(lam) <= LAM_MAX
    w, finite = mppi_weights(S, lam)
    ess = float(effective_sample_size(w))
    assert ess == pytest.approx(target, rel=ESS_RTOL), (name, float(lam), ess)
    # non-finite costs keep weight 0; the finite ones sum to 1
    assert np.all(np.asarray(w)[~np.asarray(finite)] == 0.0)
    assert float(jnp.sum(w)) == pytest.approx(1.0, rel=1e-5)


def test_ess_grows_with_lambda_and_a_hotter_target_is_a_hotter_lambda():
    S = jnp.asarray(cost_samples("lognormal"))
    lams = jnp.logspace(-3, 9, 200)
    ess = [float(effective_sample_size(mppi_weights(S, lam)[0])) for lam in lams]
    assert np.all(np.diff(ess) >= -1e-9) and ess[0] < 1.01 and ess[-1] > 0.99 * K
    chosen = [float(_solve(S, temperature(t, jnp.float64))) for t in (2.0, 20.0, 200.0)]
    assert chosen[0] < chosen[1] < chosen[2]


def test_unreachable_targets_stop_at_the_bounds():
    # fewer finite costs than the target: the hottest lambda allowed
    S = jnp.asarray(cost_samples("nonfinite"))
    n_finite = int(np.isfinite(np.asarray(S)).sum())
    lam = _solve(S, temperature(n_finite + 10.0, jnp.float64))
    assert float(lam) == LAM_MAX
    # equal costs: every lambda gives ESS = K, so the coldest one
    lam = _solve(jnp.full(K, 3.0), temperature(10.0, jnp.float64))
    assert float(lam) == pytest.approx(LAM_MIN, rel=1e-4)  # the final bracket, 2.6e-5 wide
    # nothing finite: a bound, not NaN (the step rejects such a plan anyway)
    lam = _solve(jnp.full(K, jnp.nan), temperature(10.0, jnp.float64))
    assert LAM_MIN <= float(lam) <= LAM_MAX


def test_narrow_bounds_clip_lambda():
    S = jnp.asarray(cost_samples("exponential"))
    t = TemperatureParams(jnp.asarray(100.0), jnp.asarray(1.0), jnp.asarray(10.0))
    assert float(_solve(S, t)) == pytest.approx(10.0, rel=1e-12)  # the target needs ~1e4


# -- in the controller ------------------------------------------------------------------

UPRIGHT = np.array([np.pi, 0.0, 0.0, 0.0])
SMALL = ["samples=64", "horizon=10", "seed=3", "dtype=float64"]


def run_calls(robot: str, *extra: str) -> tuple[VIMPPIController, list[np.ndarray]]:
    """Six calls from near a fixed state (the inputs of the recorded reference below)."""
    c = VIMPPIController(load_config(robot=robot, overrides=[*SMALL, *extra]))
    c.set_goal(UPRIGHT)
    c.init()
    rng = np.random.default_rng(0)
    x = np.array([0.3, -0.2, 0.5, 0.1])
    out = []
    for i in range(6):
        u = c.get_control_output(x + 0.05 * rng.normal(size=4), 0.002 * i)
        out.append(np.concatenate([u, [np.sum(c.last_info.U), float(c.last_info.cost_min)]]))
    return c, out


#: Actuated torque, sum of the returned plan and the best cost of the six calls of
#: ``run_calls``, recorded with the code before the adaptive temperature existed
#: (commit cc2912a, float64).
REFERENCE = {
    "pendubot": (
        0, ["0x1.b7c10b34aeceap-4", "0x1.dbc793f8ddf08p-4", "0x1.7e4caa5c60ebfp-2",
            "0x1.e2e2178be026ap-2", "0x1.b99c0f1aad136p-2", "0x1.3896587d57362p-1"],
        ["0x1.2ad180a5029cfp+0", "0x1.476ffeee4f798p+1", "0x1.071c6f22d6571p+2",
         "0x1.0a37b8ca9a4c1p+2", "0x1.508db361a0556p+2", "0x1.61a74a90cade2p+2"],
        ["0x1.603e196041981p+26", "0x1.43ffa18fa110bp+26", "0x1.4bb4e4c5e64c2p+26",
         "0x1.5395fdcc478ecp+26", "0x1.3fa7e0f8f8e58p+26", "0x1.39ecd55ca9bc0p+26"],
    ),
    "acrobot": (
        1, ["-0x1.23e0708f1893dp-4", "0x1.ee3c2710a5ecap-3", "0x1.4bee15668ec4bp-2",
            "0x1.8e26c3321fb0ep-2", "0x1.02ec1c85f7057p-2", "0x1.b924d69f5f4adp-2"],
        ["-0x1.bc039a8ba6ed3p+0", "-0x1.5f2816772736cp+0", "-0x1.32a8434960ddap+0",
         "-0x1.2ac09ba038bdap-1", "-0x1.39d31c91e9d3cp-1", "0x1.903bbfccbc680p-3"],
        ["0x1.4914a07d6c99dp+26", "0x1.47b51e3c7319ap+26", "0x1.52026a80a0ea6p+26",
         "0x1.5aab4a97b02ecp+26", "0x1.4a7696f63c0e0p+26", "0x1.45aaba31b942bp+26"],
    ),
}  # fmt: skip


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_off_reproduces_the_fixed_temperature_outputs(robot):
    """Default (ess_target 0) and explicit 0: the outputs recorded before the lever existed."""
    joint, u_ref, plan_ref, cost_ref = REFERENCE[robot]
    ref = np.array([[float.fromhex(a), float.fromhex(b), float.fromhex(c)]
                    for a, b, c in zip(u_ref, plan_ref, cost_ref, strict=True)])  # fmt: skip
    c, out = run_calls(robot)
    assert not c.planner.adaptive_temperature and c.params.temperature == ()
    got = np.array([[o[joint], o[2], o[3]] for o in out])
    # the same computation: equal to rounding (on the recording machine: bit for bit)
    np.testing.assert_allclose(got, ref, rtol=1e-11, atol=1e-14)
    assert c.stats()["lam"] == 50.0
    _, explicit = run_calls(robot, "ess_target=0")
    np.testing.assert_array_equal(np.array(explicit), np.array(out))


def test_controller_meets_the_target_and_reports_lambda():
    c, out = run_calls("pendubot", "ess_target=8")
    assert c.planner.adaptive_temperature
    s = c.stats()
    assert s["ess"] == pytest.approx(8.0, rel=ESS_RTOL)
    assert LAM_MIN <= s["lam"] <= LAM_MAX and s["lam"] > 50.0  # far hotter than the fixed 50
    assert float(c.last_info.lam) == s["lam"]
    assert all(np.all(np.isfinite(o)) and abs(o[0]) <= 6.0 and o[1] == 0.0 for o in out)
    assert c.config.to_dict()["mppi"]["ess_target"] == 8.0


def test_a_new_target_does_not_recompile():
    c, _ = run_calls("pendubot", "ess_target=8")
    before = c.packed.step._cache_size()
    c.params = c.params._replace(
        temperature=mppi.cast_tree(TemperatureParams(30.0, 1e-3, 1e9), c.dtype)
    )
    c.get_control_output(UPRIGHT, 0.1)
    assert c.packed.step._cache_size() == before
    assert c.stats()["ess"] == pytest.approx(30.0, rel=ESS_RTOL)


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["ess_target=1"], "strictly between 1 and samples (64)"),
        (["ess_target=64"], "strictly between 1 and samples (64)"),
        (["ess_target=-3"], "must be 0 (off: the fixed lambda)"),
        (["lambda_min=0"], "0 < lambda_min < lambda_max"),
        (["lambda_min=10", "lambda_max=10"], "0 < lambda_min < lambda_max"),
        (["lambda_max=.inf"], "must be finite"),
    ],
)
def test_bad_values_say_what_is_valid(overrides, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)")):
        load_config(robot="pendubot", overrides=["samples=64", *overrides])


def test_default_dicts_have_no_new_keys():
    """Stored runs are fingerprinted by to_dict(): the new keys stay out at their defaults."""
    new = {"ess_target", "lambda_min", "lambda_max", "noise_knots", "noise_interpolation",
           "noise_bank", "velocity_bound", "velocity_bound_weight", "angle_bound",
           "angle_bound_weight", "energy_weight"}  # fmt: skip
    for robot in ("pendubot", "acrobot"):
        d = load_config(robot=robot).to_dict()
        assert not new & set(d["mppi"]) and "model_draws" not in d
    # exactly the keys (and order) of the dict before the levers existed
    assert list(load_config().to_dict()) == [
        "robot", "model", "torque_limit", "controller_dt", "dtype", "goal", "mppi", "detector",
        "warm_start",
    ]  # fmt: skip
    assert list(load_config().to_dict()["mppi"]) == [
        f.name for f in dataclasses.fields(MPPIConfig) if f.name not in new | {"lambda_"}
    ] + ["lambda"]
    d = load_config(robot="pendubot", overrides=["lambda_max=1.0e6"]).to_dict()
    assert d["mppi"]["lambda_max"] == 1.0e6 and "ess_target" not in d["mppi"]
