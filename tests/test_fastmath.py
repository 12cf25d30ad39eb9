"""Polynomial sin/cos and the fast-rollout options (``trig``, ``coulomb``, unrolling)."""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np
import pytest

from vimppi_controller import fastmath, integrators, model
from vimppi_controller.config import ConfigError, load_config
from vimppi_controller.controller import VIMPPIController

# angles where the range reduction changes quadrant, plus wide random ones
EDGES = np.concatenate([np.arange(-40, 41) * np.pi / 4 + d for d in (-1e-6, 0.0, 1e-6)])
ANGLES = np.concatenate(
    [EDGES, np.random.default_rng(0).uniform(-300.0, 300.0, 50_000), [0.0, -0.0, 1e-30]]
)


@pytest.mark.parametrize(("dtype", "tol"), [(np.float32, 1.5e-7), (np.float64, 4.5e-16)])
def test_sincos_is_accurate_to_rounding(dtype, tol):
    x = ANGLES.astype(dtype)
    s, c = fastmath.sincos(jnp.asarray(x))
    assert s.dtype == dtype and c.dtype == dtype
    exact = x.astype(np.float64)
    assert np.max(np.abs(np.asarray(s, np.float64) - np.sin(exact))) < tol
    assert np.max(np.abs(np.asarray(c, np.float64) - np.cos(exact))) < tol
    np.testing.assert_array_equal(fastmath.sin(jnp.asarray(x)), s)
    np.testing.assert_array_equal(fastmath.cos(jnp.asarray(x)), c)


@pytest.mark.parametrize(
    ("dtype", "limit", "tol"), [(np.float32, 1e5, 1.5e-7), (np.float64, 3e9, 1e-15)]
)
def test_sincos_holds_over_the_documented_range(dtype, limit, tol):
    x = np.random.default_rng(4).uniform(-limit, limit, 20_000).astype(dtype)
    s, c = fastmath.sincos(jnp.asarray(x))
    exact = x.astype(np.float64)
    assert np.max(np.abs(np.asarray(s, np.float64) - np.sin(exact))) < tol
    assert np.max(np.abs(np.asarray(c, np.float64) - np.cos(exact))) < tol


def test_sincos_signs_by_quadrant():
    x = jnp.asarray([0.3, 0.3 + np.pi / 2, 0.3 + np.pi, 0.3 - np.pi / 2, -0.3 - np.pi])
    s, c = fastmath.sincos(x)
    np.testing.assert_allclose(s, np.sin(np.asarray(x)), atol=1e-15)
    np.testing.assert_allclose(c, np.cos(np.asarray(x)), atol=1e-15)


def test_unknown_trig_is_explained():
    with pytest.raises(ValueError, match="choose one of xla, poly"):
        integrators.get_integrator("euler", trig="fast")
    with pytest.raises(ConfigError, match=r"mppi\.trig must be one of xla, poly"):
        load_config("pendubot", overrides=["trig=fast"])
    with pytest.raises(ConfigError, match="rollout_unroll must be >= 0"):
        load_config("pendubot", overrides=["rollout_unroll=-1"])


STATES = np.random.default_rng(1).normal(size=(64, 4)) * np.array([3.0, 3.0, 6.0, 6.0])
TORQUES = np.random.default_rng(2).normal(size=(64, 2))


@pytest.mark.parametrize("name", sorted(integrators.INTEGRATORS))
def test_poly_trig_step_matches_xla(name):
    p = model.make_params("double_pendulum", {"b1": 0.01, "cf1": 0.05, "cf2": 0.1})
    ref = integrators.get_integrator(name)(p, STATES, TORQUES, 0.02)
    fast = integrators.get_integrator(name, trig="poly")(p, STATES, TORQUES, 0.02)
    np.testing.assert_allclose(fast, ref, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", sorted(integrators.INTEGRATORS))
def test_coulomb_flag_drops_exactly_the_coulomb_term(name):
    free = model.make_params("pendubot", {"b1": 0.02, "b2": 0.01})  # viscous only
    on = integrators.get_integrator(name)(free, STATES, TORQUES, 0.02)
    off = integrators.get_integrator(name, coulomb=False)(free, STATES, TORQUES, 0.02)
    np.testing.assert_allclose(off, on, rtol=1e-13, atol=1e-13)  # cf = 0: the same step
    dry = model.make_params("pendubot", {"cf1": 0.1, "cf2": 0.1})
    with_cf = integrators.get_integrator(name)(dry, STATES, TORQUES, 0.02)
    without = integrators.get_integrator(name, coulomb=False)(dry, STATES, TORQUES, 0.02)
    assert np.max(np.abs(with_cf - without)) > 1e-3  # the flag does drop the term


def test_controller_traces_coulomb_only_when_the_model_has_it():
    plain = VIMPPIController(load_config("pendubot", overrides=["samples=16"]))
    dry = VIMPPIController(load_config("pendubot", overrides=["samples=16", "model={cf2: 0.1}"]))
    assert plain.planner.integrator_options["coulomb"] is False
    assert dry.planner.integrator_options["coulomb"] is True
    assert plain.planner.integrator_options["trig"] == "poly"


def test_unrolled_rollout_matches_the_loop():
    plans = {}
    for unroll in (0, 1, 3):  # 3 does not divide the 8 steps: a remainder iteration
        cfg = load_config(
            "pendubot",
            overrides=["samples=64", "horizon=8", "dtype=float64", f"rollout_unroll={unroll}",
                       "trig=xla"],
        )  # fmt: skip
        c = VIMPPIController(cfg)
        c.set_goal([np.pi, 0.0, 0.0, 0.0])
        c.init()  # the official base class needs init() before get_control_output
        u = [c.get_control_output(np.array([0.1 * i, 0.0, 0.0, 0.0]), 0.002 * i) for i in range(5)]
        plans[unroll] = np.asarray(u)
        assert c.planner.unroll == (8 if unroll == 0 else unroll)
    np.testing.assert_allclose(plans[0], plans[1], rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(plans[3], plans[1], rtol=1e-9, atol=1e-10)
