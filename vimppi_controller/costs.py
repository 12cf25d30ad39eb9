"""MPPI costs on wrapped world-frame errors (the VIMPPI paper's cost).

For a rollout ``x_1 .. x_H`` under sampled torques ``v_0 .. v_{H-1}`` (nominal
``u``, noise ``dv = v - u``)::

    S = phi(x_H) + sum_{0<i<H} xe_i^T Q xe_i + sum_i [gamma v_i^T Sigma^-1 u_i + v_i^T R v_i]

with ``xe = [wrap(q1 - g1), wrap(q1 + q2 - g1 - g2), dq1 - g3, dq2 - g4]``
(angles wrapped to ``[-pi, pi)``) and ``phi(x) = terminal_coeff xe^T P xe``.
The terminal state is counted once, in ``phi`` only; the current state ``x_0``
is the same for every sample and is left out.

Optional soft bounds (``CostParams.bounds``, off by default) add, on every rollout
state ``x_1 .. x_H``::

    sum_j [w_v max(|dq_j| - v_b, 0)^2 + w_q max(|q_j| - q_b, 0)^2]

on the raw (unwrapped) joint angles and velocities: the wrapped error cannot tell a
pendulum that reached the top by winding a joint several turns from one that did not,
and the hardware loop's limit reset fires at ``|q| > 3.5 pi`` or ``|dq| > 20 rad/s``
(the ICRA 2025 protocol), costing a 1 s reset and a new swing-up.

An optional energy term (``CostParams.energy``, off by default) adds, on the same
states::

    w_E sum_i (e(x_i) - 1)^2,   e = (E - E_down) / (E_up - E_down)

with ``E`` the kinetic plus potential energy of the configured model and ``e`` the
normalised energy (0 hanging at rest, 1 upright at rest). Far from the top a 0.4-0.6 s
horizon sees no rollout that reaches it, and the wrapped-angle cost barely tells a
pumping rollout from a still one; the energy term does (energy shaping, as in the
classical swing-up controllers), and it vanishes at the upright at rest.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import jax.numpy as jnp

from vimppi_controller import model as m


class CostParams(NamedTuple):
    """Cost weights (a pytree: new values do not recompile)."""

    goal: Any  # (4,) [rad, rad, rad/s, rad/s]
    Q: Any  # (4,)
    R: Any  # (2,)
    P: Any  # (4,)
    terminal_coeff: Any  # ()
    gamma: Any  # () lambda (1 - alpha)
    inv_sigma2: Any  # (2,) 1 / sigma^2 on actuated joints, 0 elsewhere
    #: ``()`` (off) or ``(v_bound, v_weight, q_bound, q_weight)``, each ``()``: the soft
    #: bounds above
    bounds: Any = ()
    #: ``()`` (off) or ``(weight, model, E_down, E_up)``: the energy term above (``model``
    #: a ``ModelParams``, the energy's masses and lengths)
    energy: Any = ()


def wrap_angle(a: Any) -> Any:
    """Wrap angles to ``[-pi, pi)`` (up to rounding at the ends).

    Written with ``floor``: XLA CPU's floating ``%`` is several times slower, and in
    the 4096 x 20 control step the two wrapped angles of the cost took 0.6 of its
    4.1 ms (README, "VIMPPI controller").
    """
    two_pi = 2.0 * jnp.pi
    return a - two_pi * jnp.floor((a + jnp.pi) / two_pi)


def error_terms(goal: Any, q1: Any, q2: Any, v1: Any, v2: Any) -> tuple[Any, Any, Any, Any]:
    """World-frame error on components: link angles wrapped, velocities as they are."""
    return (
        wrap_angle(q1 - goal[0]),
        wrap_angle(q1 + q2 - goal[0] - goal[1]),
        v1 - goal[2],
        v2 - goal[3],
    )


def _weighted(w: Any, e: tuple[Any, ...]) -> Any:
    return sum(w[i] * e[i] * e[i] for i in range(len(e)))


def sum_rows(a: Any) -> Any:
    """``a`` ``(n, K)`` summed over its ``n`` rows, ``(K,)``: a vector of ones times ``a``.

    The same sum as ``jnp.sum(a, 0)`` (added in another order); XLA CPU computes it
    as a matrix-vector product instead of a reduction fusion, which made the whole
    control step 1.14 times faster at 1024 x 20 and 1.17 times at 4096 x 20 on one
    CPU (together with the update's weighted sum written the same way,
    ``mppi.Planner.update``; README, "Sums as matrix-vector products").
    """
    return jnp.ones((a.shape[0],), a.dtype) @ a


def state_error(x: Any, goal: Any) -> Any:
    """World-frame error ``(..., 4)`` of states ``x`` ``(..., 4)``."""
    return jnp.stack(error_terms(goal, x[..., 0], x[..., 1], x[..., 2], x[..., 3]), -1)


def stage_cost(c: CostParams, x: Any) -> Any:
    """``xe^T Q xe`` of states ``x`` ``(..., 4)``, shape ``(...)``."""
    return _weighted(c.Q, error_terms(c.goal, x[..., 0], x[..., 1], x[..., 2], x[..., 3]))


def terminal_cost(c: CostParams, x: Any) -> Any:
    """``terminal_coeff xe^T P xe`` of states ``x`` ``(..., 4)``, shape ``(...)``."""
    e = error_terms(c.goal, x[..., 0], x[..., 1], x[..., 2], x[..., 3])
    return c.terminal_coeff * _weighted(c.P, e)


def trajectory_cost(c: CostParams, xs: tuple[Any, Any, Any, Any], U: Any, V: Any) -> Any:
    """Total cost of ``K`` rollouts, in structure-of-arrays layout.

    Args:
        xs: components ``(q1, q2, dq1, dq2)`` of the states ``x_1 .. x_H``, each ``(H, K)``.
        U: nominal sequence ``(H, 2)`` [Nm].
        V: sampled, clipped sequences ``(H, 2, K)`` [Nm].

    Returns:
        ``(K,)`` costs.
    """
    e = error_terms(c.goal, *xs)
    stage = sum_rows(_weighted(c.Q, tuple(ei[:-1] for ei in e)))
    terminal = c.terminal_coeff * _weighted(c.P, tuple(ei[-1] for ei in e))
    coupling = c.gamma * c.inv_sigma2[None, :, None] * U[:, :, None]
    control = V * (coupling + c.R[None, :, None] * V)
    total = stage + terminal + sum_rows(control.reshape(-1, control.shape[-1]))
    if len(c.bounds):
        total = total + bound_cost(c.bounds, xs)
    if len(c.energy):
        total = total + energy_cost(c.energy, xs)
    return total


def normalised_energy(p: Any, e_down: Any, e_up: Any, xs: tuple[Any, Any, Any, Any]) -> Any:
    """``(E - E_down) / (E_up - E_down)`` of states in components (any shape)."""
    q1, q2, v1, v2 = xs
    energy = m.kinetic_energy_terms(p, q2, v1, v2) + m.potential_energy_terms(p, q1, q2)
    return (energy - e_down) / (e_up - e_down)


def energy_cost(energy: Any, xs: tuple[Any, Any, Any, Any]) -> Any:
    """The energy term's cost ``(K,)`` of the states ``xs`` (components, each ``(H, K)``)."""
    weight, p, e_down, e_up = energy
    return weight * sum_rows(jnp.square(normalised_energy(p, e_down, e_up, xs) - 1.0))


def bound_cost(bounds: Any, xs: tuple[Any, Any, Any, Any]) -> Any:
    """The soft bounds' cost ``(K,)`` of the states ``xs`` (components, each ``(H, K)``)."""
    v_bound, v_weight, q_bound, q_weight = bounds
    q1, q2, v1, v2 = xs

    def excess(a: Any, b: Any) -> Any:
        return jnp.square(jnp.maximum(jnp.abs(a) - b, 0.0))

    per_step = v_weight * (excess(v1, v_bound) + excess(v2, v_bound)) + q_weight * (
        excess(q1, q_bound) + excess(q2, q_bound)
    )
    return sum_rows(per_step)
