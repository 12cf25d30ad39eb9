"""MPPI costs: wrapped world-frame errors and the structure-of-arrays trajectory cost."""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np
import pytest

from vimppi_controller import costs

GOAL = jnp.array([np.pi, 0.0, 0.0, 0.0])


def params(gamma: float = 0.0) -> costs.CostParams:
    return costs.CostParams(
        goal=GOAL,
        Q=jnp.array([10.0, 1.0, 0.1, 0.1]),
        R=jnp.array([0.1, 0.1]),
        P=jnp.array([5.0, 5.0, 2.0, 2.0]),
        terminal_coeff=1.0e6,
        gamma=gamma,
        inv_sigma2=jnp.array([25.0, 0.0]),
    )


def test_error_is_wrapped_in_the_world_frame():
    # upright reached after several turns of link 1 and link 2 (the harness never wraps)
    x = jnp.array([np.pi + 6 * np.pi, -4 * np.pi, 0.5, -0.5])
    e = np.asarray(costs.state_error(x, GOAL))
    np.testing.assert_allclose(e, [0.0, 0.0, 0.5, -0.5], atol=1e-9)
    # link 2 folded back by pi: its world angle q1 + q2 is off by pi, link 1 is not
    e = np.asarray(costs.state_error(jnp.array([np.pi, np.pi, 0.0, 0.0]), GOAL))
    np.testing.assert_allclose(np.abs(e[:2]), [0.0, np.pi], atol=1e-9)
    w = np.asarray(costs.wrap_angle(jnp.linspace(-10, 10, 101)))
    assert np.all((w >= -np.pi) & (w < np.pi))


@pytest.mark.parametrize("gamma", [0.0, 12.5])
def test_trajectory_cost_equals_its_definition(gamma):
    rng = np.random.default_rng(0)
    H, K = 6, 5
    X = rng.normal(size=(H, K, 4)) * 2.0
    U = rng.normal(size=(H, 2))
    V = rng.normal(size=(H, 2, K))
    c = params(gamma)
    xs = tuple(jnp.asarray(X[..., i]) for i in range(4))
    got = np.asarray(costs.trajectory_cost(c, xs, jnp.asarray(U), jnp.asarray(V)))
    for k in range(K):
        stage = sum(float(costs.stage_cost(c, jnp.asarray(X[i, k]))) for i in range(H - 1))
        terminal = float(costs.terminal_cost(c, jnp.asarray(X[-1, k])))  # counted once
        v = V[:, :, k]
        control = float(np.sum(gamma * v * np.array([25.0, 0.0]) * U + 0.1 * v * v))
        assert got[k] == pytest.approx(stage + terminal + control, rel=1e-12)


def test_wrap_matches_the_modulo_form():
    """The wrap against NumPy's modulo form (float64 exact, float32 to rounding)."""
    a = np.concatenate([np.linspace(-40.0, 40.0, 20001), [-np.pi, np.pi, 0.0, 3 * np.pi]])
    w = np.asarray(costs.wrap_angle(jnp.asarray(a)))
    ref = (a + np.pi) % (2.0 * np.pi) - np.pi
    d = np.abs(w - ref)
    d = np.minimum(d, np.abs(d - 2.0 * np.pi))  # -pi and pi are the same angle
    assert d.max() < 1e-12
    w32 = np.asarray(costs.wrap_angle(jnp.asarray(a, jnp.float32)))
    d32 = np.abs(w32 - ref)
    assert np.minimum(d32, np.abs(d32 - 2.0 * np.pi)).max() < 1e-5


@pytest.mark.parametrize("rows", [0, 1, 19, 40])
def test_sum_rows_is_the_sum_over_the_rows(rows):
    """``sum_rows`` (a matrix-vector product) sums as ``np.sum(a, 0)`` does, empty arrays too."""
    a = np.random.default_rng(rows).normal(size=(rows, 37))
    got = np.asarray(costs.sum_rows(jnp.asarray(a, jnp.float64)))
    assert got.shape == (37,)
    np.testing.assert_allclose(got, a.sum(0), rtol=1e-13, atol=1e-13)
    got32 = np.asarray(costs.sum_rows(jnp.asarray(a, jnp.float32)))
    assert got32.dtype == np.float32
    np.testing.assert_allclose(got32, a.sum(0), rtol=1e-5, atol=1e-5 * max(rows, 1))


def test_soft_bounds_charge_the_raw_excess_of_every_rollout_state():
    # two rollouts of H = 3 states: one inside the bounds, one that winds link 2 past the
    # angle bound and spins link 1 past the velocity bound (raw values: wrapping would
    # hide the winding)
    q1 = jnp.array([[np.pi, np.pi], [np.pi, np.pi + 0.5], [np.pi, np.pi]])
    q2 = jnp.array([[0.0, 8.0], [0.0, 9.0], [0.0, -10.5]])
    v1 = jnp.array([[1.0, 18.0], [-1.0, -21.0], [0.0, 0.0]])
    v2 = jnp.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    xs = (q1, q2, v1, v2)
    U = jnp.zeros((3, 2))
    V = jnp.zeros((3, 2, 2))
    base = params()
    bounded = base._replace(bounds=(16.0, 100.0, 8.5, 100.0))
    extra = np.asarray(costs.trajectory_cost(bounded, xs, U, V)) - np.asarray(
        costs.trajectory_cost(base, xs, U, V)
    )
    expected = 100.0 * ((18 - 16) ** 2 + (21 - 16) ** 2 + (9 - 8.5) ** 2 + (10.5 - 8.5) ** 2)
    np.testing.assert_allclose(extra, [0.0, expected], rtol=1e-5)
    # a bound with weight 0 charges nothing; the weights scale their own terms
    np.testing.assert_allclose(
        np.asarray(costs.bound_cost((16.0, 100.0, 8.5, 0.0), xs)),
        [0.0, 100.0 * (4 + 25)],
        rtol=1e-6,
    )
    np.testing.assert_allclose(
        np.asarray(costs.bound_cost((16.0, 0.0, 8.5, 2.0), xs)),
        [0.0, 2.0 * (0.25 + 4)],
        rtol=1e-6,
    )


def test_soft_bounds_config_is_checked_and_left_out_of_the_default_fingerprint():
    from vimppi_controller.config import ConfigError, load_config
    from vimppi_controller.controller import VIMPPIController

    d = load_config(robot="pendubot").to_dict()["mppi"]
    names = {"velocity_bound", "velocity_bound_weight", "angle_bound", "angle_bound_weight"}
    assert not names & set(d)
    on = ["samples=16", "horizon=4", "velocity_bound_weight=10.0", "velocity_bound=18.0"]
    c = VIMPPIController(load_config(robot="pendubot", overrides=on))
    assert tuple(float(b) for b in c.params.cost.bounds) == (18.0, 10.0, 0.0, 0.0)
    off = VIMPPIController(load_config(robot="pendubot", overrides=on[:2]))
    assert off.params.cost.bounds == ()
    with pytest.raises(ConfigError, match=r"mppi.angle_bound must be a finite number >= 0"):
        load_config(robot="pendubot", overrides=["angle_bound=-1.0"])
    with pytest.raises(ConfigError, match=r"mppi.velocity_bound_weight must be .* \(0: off\)"):
        load_config(robot="pendubot", overrides=["velocity_bound_weight=-1.0"])


def test_energy_term_is_zero_upright_at_rest_and_charges_the_energy_deficit():
    from vimppi_controller import model
    from vimppi_controller.controller import _energy_params

    p = model.make_params("acrobot")
    weight, fp, e_down, e_up = _energy_params(p, 3.0)
    assert _energy_params(p, 0.0) == ()
    # upright at rest (any number of turns): e = 1; hanging at rest: e = 0
    q1 = jnp.array([[np.pi, 0.0], [3 * np.pi, 0.0]])
    q2 = jnp.array([[0.0, 0.0], [-2 * np.pi, 0.0]])
    zero = jnp.zeros((2, 2))
    e = np.asarray(costs.normalised_energy(fp, e_down, e_up, (q1, q2, zero, zero)))
    np.testing.assert_allclose(e, [[1.0, 0.0], [1.0, 0.0]], atol=1e-6)
    cost = np.asarray(costs.energy_cost((weight, fp, e_down, e_up), (q1, q2, zero, zero)))
    np.testing.assert_allclose(cost, [0.0, 3.0 * 2], atol=1e-5)
    # hanging, spinning link 1 at 5 rad/s: e = 0.5 dq^T M dq / (E_up - E_down)
    v1 = jnp.full((1, 1), 5.0)
    m00, _, _ = model.mass_terms(fp, 1.0)
    still = jnp.zeros((1, 1))
    e = float(costs.normalised_energy(fp, e_down, e_up, (still, still, v1, still))[0, 0])
    assert e == pytest.approx(0.5 * m00 * 25.0 / (e_up - e_down), rel=1e-6)


def test_energy_weight_is_checked_and_left_out_of_the_default_fingerprint():
    from vimppi_controller.config import ConfigError, load_config

    assert "energy_weight" not in load_config(robot="acrobot").to_dict()["mppi"]
    assert (
        load_config(robot="acrobot", overrides=["energy_weight=5.0"]).to_dict()["mppi"][
            "energy_weight"
        ]
        == 5.0
    )
    with pytest.raises(ConfigError, match=r"mppi.energy_weight must be a finite number >= 0"):
        load_config(robot="acrobot", overrides=["energy_weight=-1.0"])
