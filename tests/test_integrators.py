"""Integrators: order of convergence, energy behaviour, Newton residual, batching."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from vimppi_controller import integrators, model

PARAMS = model.make_params("pendubot")  # competition model: no friction, no motor inertia

# high-energy states: well above the upright potential, fast joints
HIGH_ENERGY_STATES = np.array(
    [
        [np.pi - 0.5, 1.0, 3.0, -4.0],
        [2.5, 1.5, -4.0, 6.0],
        [-3.0, 0.2, 5.0, 2.0],
        [1.0, 3.0, 0.0, 8.0],
        [np.pi, 0.0, 6.0, -6.0],
    ]
)


SWING_UP_ENERGY = float(
    model.total_energy(PARAMS, jnp.array([np.pi, 0.0, 0.0, 0.0]))
    - model.total_energy(PARAMS, jnp.zeros(4))
)


def rollout(step, x, u, dt: float, n: int):
    def body(x, _):
        x_next = step(PARAMS, x, u, dt)
        return x_next, x_next

    return jax.lax.scan(body, jnp.asarray(x), None, length=n)


def energy_drift(name: str, dt: float = 0.02, t_final: float = 60.0, **options) -> float:
    """Max over states and time of |E(t) - E(0)| [J], relative to the swing-up energy.

    The scale is ``E(upright) - E(hanging)`` (7.6 J): the zero of the potential
    is arbitrary, so dividing by ``E(0)`` itself would mean little.
    """
    x0 = jnp.asarray(HIGH_ENERGY_STATES)
    u = jnp.zeros((len(x0), 2))
    step = integrators.get_integrator(name, **options)
    _, xs = rollout(step, x0, u, dt, round(t_final / dt))
    e0 = model.total_energy(PARAMS, x0)
    e = model.total_energy(PARAMS, xs)
    drift = jnp.max(jnp.abs(e - e0)) / SWING_UP_ENERGY
    return float(drift) if bool(jnp.isfinite(drift)) else float("inf")


def test_high_energy_states_are_high_energy():
    hanging = float(model.total_energy(PARAMS, jnp.zeros(4)))
    # each state has more than the energy needed to reach the upright position
    e = np.asarray(model.total_energy(PARAMS, HIGH_ENERGY_STATES))
    assert np.all(e - hanging > 0.6 * SWING_UP_ENERGY)


def test_variational_conserves_energy_where_euler_drifts():
    """60 s at dt 0.02 without torque and friction (SPEC section 5).

    Measured (max |dE| over 5 chaotic states, relative to the swing-up
    energy): converged variational about 0.1, one correction from the Euler guess
    0.24 (the unconverged Newton step is not exactly symplectic), one
    correction from the Taylor guess 0.09, explicit Euler 1.56 (it gains
    energy until the links spin, then the gain slows down).
    """
    converged = energy_drift("variational", newton_steps=3)
    default = energy_drift("variational")
    taylor = energy_drift("variational", guess="taylor")
    euler = energy_drift("euler")
    print(
        f"relative energy error over 60 s at dt 0.02: variational converged {converged:.3g}, "
        f"1 correction {default:.3g}, taylor guess {taylor:.3g}; euler {euler:.3g}"
    )
    assert converged < 0.15
    assert taylor < 0.15
    assert default < 0.35
    assert euler > 10.0 * converged
    assert euler > 5.0 * default


def test_rk4_energy_error_is_tiny_at_harness_step():
    assert energy_drift("rk4", dt=0.002, t_final=10.0) < 1e-6


def _order(name: str) -> float:
    rng = np.random.default_rng(1)
    x0 = np.concatenate([rng.uniform(-np.pi, np.pi, (40, 2)), rng.uniform(-4, 4, (40, 2))], 1)
    u = np.zeros((40, 2))
    u[:, 0] = rng.uniform(-3.0, 3.0, 40)
    t_final = 0.4
    ref, _ = rollout(integrators.rk4_step, x0, u, 1.0e-4, 4000)
    dts = [0.01, 0.005, 0.0025]
    errs = []
    for dt in dts:
        x, _ = rollout(integrators.get_integrator(name), x0, u, dt, round(t_final / dt))
        errs.append(float(jnp.mean(jnp.linalg.norm(x - ref, axis=-1))))
    slope, _ = np.polyfit(np.log(dts), np.log(errs), 1)
    return slope


@pytest.mark.parametrize(
    ("name", "order"),
    [("euler", 1), ("implicit", 1), ("implicitfast", 1), ("rk4", 4), ("variational", 2)],
)
def test_convergence_order(name, order):
    slope = _order(name)
    assert abs(slope - order) < 0.5, f"{name}: fitted order {slope:.2f}, expected {order}"


def test_newton_residual_is_small_after_one_correction():
    rng = np.random.default_rng(2)
    x = np.concatenate([rng.uniform(-np.pi, np.pi, (500, 2)), rng.uniform(-8, 8, (500, 2))], 1)
    u = np.stack([rng.uniform(-6, 6, 500), np.zeros(500)], 1)
    one = integrators.variational_solve(PARAMS, x, u, 0.02, newton_steps=1)
    three = integrators.variational_solve(PARAMS, x, u, 0.02, newton_steps=3)
    taylor = integrators.variational_solve(PARAMS, x, u, 0.02, guess="taylor")
    # momentum scale: |p| ~ M v ~ 0.1 * 8 N m s; the residual is quadratic in the guess error
    assert float(jnp.max(one.residual)) < 2e-3
    assert float(jnp.median(one.residual)) < 2e-4
    assert float(jnp.max(taylor.residual)) < 5e-5
    assert float(jnp.max(three.residual)) < 1e-11
    # one correction is close to the converged step: angles to 2e-3 rad, velocities to 0.1 rad/s
    np.testing.assert_allclose(one.x_next[:, :2], three.x_next[:, :2], atol=2e-3)
    np.testing.assert_allclose(one.x_next[:, 2:], three.x_next[:, 2:], atol=0.1)


def test_tolerance_stops_early_and_converges():
    x = jnp.array([[0.3, 2.0, 7.0, -9.0]])
    u = jnp.array([[2.0, 0.0]])
    res = integrators.variational_solve(PARAMS, x, u, 0.02, newton_steps=10, tol=1e-12)
    assert float(res.residual[0]) <= 1e-12


def test_variational_with_friction_and_torque_matches_rk4_at_small_dt():
    p = PARAMS._replace(b1=0.05, b2=0.02, cf1=0.1, cf2=0.05)
    x0 = jnp.array([0.4, -0.3, 2.0, -1.0])
    u = jnp.array([1.5, 0.0])

    def roll(step, dt, n):
        return jax.lax.fori_loop(0, n, lambda _, x: step(p, x, u, dt), x0)

    ref = roll(integrators.rk4_step, 0.0005, 400)
    err = [
        float(jnp.max(jnp.abs(roll(integrators.variational_step, dt, n) - ref)))
        for dt, n in ((0.002, 100), (0.001, 200))
    ]
    assert err[1] < 3e-5
    assert 3.0 < err[0] / err[1] < 5.0  # second order with friction and torque too


@pytest.mark.parametrize("name", sorted(integrators.INTEGRATORS))
def test_vmap_matches_batched_and_single(name):
    step = integrators.get_integrator(name)
    rng = np.random.default_rng(3)
    x = jnp.asarray(rng.normal(size=(16, 4)) * 2.0)
    u = jnp.asarray(rng.normal(size=(16, 2)))
    batched = step(PARAMS, x, u, 0.02)
    mapped = jax.vmap(step, in_axes=(None, 0, 0, None))(PARAMS, x, u, 0.02)
    single = jnp.stack([step(PARAMS, x[i], u[i], 0.02) for i in range(3)])
    assert batched.shape == (16, 4)
    np.testing.assert_allclose(mapped, batched, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(single, batched[:3], rtol=1e-12, atol=1e-14)


def test_unknown_integrator_lists_valid_names():
    with pytest.raises(ValueError, match="euler, implicit, implicitfast, rk4, variational"):
        integrators.get_integrator("leapfrog")


def test_unknown_option_is_explained():
    with pytest.raises(ValueError, match="newton_steps, tol, guess"):
        integrators.get_integrator("variational", iterations=2)
    with pytest.raises(ValueError, match="valid options: trig, coulomb"):
        integrators.get_integrator("euler", newton_steps=2)
    with pytest.raises(ValueError, match=">= 1"):
        integrators.variational_solve(PARAMS, jnp.zeros(4), jnp.zeros(2), 0.02, newton_steps=0)
    with pytest.raises(ValueError, match="euler, taylor"):
        integrators.variational_solve(PARAMS, jnp.zeros(4), jnp.zeros(2), 0.02, guess="rk")
