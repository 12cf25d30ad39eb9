"""MPPI costs on wrapped world-frame errors (the VIMPPI paper's cost).

For a rollout ``x_1 .. x_H`` under sampled torques ``v_0 .. v_{H-1}`` (nominal
``u``, noise ``dv = v - u``)::

    S = phi(x_H) + sum_{0<i<H} xe_i^T Q xe_i + sum_i [gamma v_i^T Sigma^-1 u_i + v_i^T R v_i]

with ``xe = [wrap(q1 - g1), wrap(q1 + q2 - g1 - g2), dq1 - g3, dq2 - g4]``
(angles wrapped to ``[-pi, pi)``) and ``phi(x) = terminal_coeff xe^T P xe``.
The terminal state is counted once, in ``phi`` only; the current state ``x_0``
is the same for every sample and is left out.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import jax.numpy as jnp


class CostParams(NamedTuple):
    """Cost weights (a pytree: new values do not recompile)."""

    goal: Any  # (4,) [rad, rad, rad/s, rad/s]
    Q: Any  # (4,)
    R: Any  # (2,)
    P: Any  # (4,)
    terminal_coeff: Any  # ()
    gamma: Any  # () lambda (1 - alpha)
    inv_sigma2: Any  # (2,) 1 / sigma^2 on actuated joints, 0 elsewhere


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
    return stage + terminal + sum_rows(control.reshape(-1, control.shape[-1]))
