"""Rollout integrators, all with the signature ``step(params, x, u, dt) -> x_next``.

``x`` has shape ``(..., 4)`` and ``u`` shape ``(..., 2)``: one state, a batch, or
a single sample under ``vmap`` all work unchanged. The torque is held over the
step. The implementations work on the state's components (structure of arrays),
with analytic 2x2 solves and analytic derivatives, so a batch of thousands of
samples costs a few vectorised element-wise operations per step.

Registry (``INTEGRATORS``, ``get_integrator(name)``):

* ``euler``: explicit Euler, ``x + dt f(x, u)`` (first order).
* ``implicit``: velocity-implicit Euler as in MuJoCo, ``v+ = v + h (M - h D)^-1 f``
  with ``D = -dF/dv - d(C v)/dv``, then ``q+ = q + h v+`` (first order).
* ``implicitfast``: the same without the Coriolis derivative in ``D``.
* ``rk4``: classic fourth-order Runge-Kutta (the harness's integrator).
* ``variational``: discrete Euler-Lagrange equations in momentum form with the
  midpoint discrete Lagrangian; explicit-Euler guess ``q1 = q0 + h v0`` and
  Newton corrections with the exact 2x2 Jacobian (second order, symplectic).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp

from vimppi_controller import fastmath
from vimppi_controller import model as m
from vimppi_controller.model import ModelParams

Step = Callable[[ModelParams, Any, Any, float], Any]


def _components(x: Any, u: Any) -> tuple[Any, ...]:
    x = jnp.asarray(x)
    u = jnp.asarray(u)
    if x.shape[-1:] != (4,):
        raise ValueError(f"state must have shape (..., 4), got {x.shape}")
    if u.shape[-1:] != (2,):
        raise ValueError(f"torque must have shape (..., 2), got {u.shape}")
    return x[..., 0], x[..., 1], x[..., 2], x[..., 3], u[..., 0], u[..., 1]


def _pack(q1: Any, q2: Any, v1: Any, v2: Any) -> Any:
    return jnp.stack(jnp.broadcast_arrays(q1, q2, v1, v2), -1)


State = tuple[Any, Any, Any, Any]  # (q1, q2, dq1, dq2), scalars or same-shaped arrays
Torque = tuple[Any, Any]  # (tau1, tau2)
ComponentStep = Callable[[ModelParams, State, Torque, float], State]


def euler_components(
    p: ModelParams, s: State, u: Torque, dt: float, trig: str = "xla", coulomb: bool = True
) -> State:
    """Explicit Euler on components: ``x_next = x + dt f(x, u)``."""
    q1, q2, v1, v2 = s
    xp = fastmath.get_trig(trig)
    a1, a2 = m.acceleration_terms(p, q1, q2, v1, v2, u[0], u[1], xp, coulomb)
    return q1 + dt * v1, q2 + dt * v2, v1 + dt * a1, v2 + dt * a2


def rk4_components(
    p: ModelParams, s: State, u: Torque, dt: float, trig: str = "xla", coulomb: bool = True
) -> State:
    """Classic RK4 on components, the torque held over the step."""
    return rk4_terms(p, s, u, dt, fastmath.get_trig(trig), coulomb)


def rk4_terms(p: ModelParams, s: State, u: Torque, dt: float, xp: Any, coulomb: bool) -> State:
    """RK4 with the elementary functions of ``xp`` (``math`` for Python floats, as the
    estimator's observer steps; a trig namespace for traced arrays)."""

    def f(z: State) -> State:
        return m.xdot_terms(p, z[0], z[1], z[2], z[3], u[0], u[1], xp, coulomb)

    k1 = f(s)
    k2 = f(tuple(a + 0.5 * dt * k for a, k in zip(s, k1, strict=True)))
    k3 = f(tuple(a + 0.5 * dt * k for a, k in zip(s, k2, strict=True)))
    k4 = f(tuple(a + dt * k for a, k in zip(s, k3, strict=True)))
    return tuple(
        a + dt / 6.0 * (b + 2.0 * c + 2.0 * d + e)
        for a, b, c, d, e in zip(s, k1, k2, k3, k4, strict=True)
    )


def _implicit_velocity(
    p: ModelParams, s: State, u: Torque, dt: float, coriolis: bool, trig: str, coulomb: bool
) -> State:
    q1, q2, v1, v2 = s
    xp = fastmath.get_trig(trig)
    m00, m01, m11 = m.mass_terms(p, xp.cos(q2))
    f1, f2 = m.generalized_force_terms(p, q1, q2, v1, v2, u[0], u[1], xp, coulomb)
    fd1, fd2 = m.friction_derivative_terms(p, v1, v2, coulomb)
    # D = d(force)/dv = -dF/dv - d(C v)/dv; A = M - h D
    a00, a01, a10, a11 = m00 + dt * fd1, m01, m01, m11 + dt * fd2
    if coriolis:
        ks2 = m.coupling(p) * xp.sin(q2)
        # d(C v)/dv = [[-2 k s2 v2, -2 k s2 (v1 + v2)], [2 k s2 v1, 0]]
        a00 = a00 - dt * 2.0 * ks2 * v2
        a01 = a01 - dt * 2.0 * ks2 * (v1 + v2)
        a10 = a10 + dt * 2.0 * ks2 * v1
    det = a00 * a11 - a01 * a10
    n1 = v1 + dt * (a11 * f1 - a01 * f2) / det
    n2 = v2 + dt * (a00 * f2 - a10 * f1) / det
    return q1 + dt * n1, q2 + dt * n2, n1, n2


def implicit_components(
    p: ModelParams, s: State, u: Torque, dt: float, trig: str = "xla", coulomb: bool = True
) -> State:
    """Velocity-implicit Euler with the friction and Coriolis derivatives."""
    return _implicit_velocity(p, s, u, dt, True, trig, coulomb)


def implicitfast_components(
    p: ModelParams, s: State, u: Torque, dt: float, trig: str = "xla", coulomb: bool = True
) -> State:
    """Velocity-implicit Euler with the friction derivative only."""
    return _implicit_velocity(p, s, u, dt, False, trig, coulomb)


def array_step(component_step: ComponentStep) -> Step:
    """Wrap a component step as ``step(params, x (..., 4), u (..., 2), dt) -> (..., 4)``."""

    def step(p: ModelParams, x: Any, u: Any, dt: float, **options: Any) -> Any:
        q1, q2, v1, v2, u1, u2 = _components(x, u)
        return _pack(*component_step(p, (q1, q2, v1, v2), (u1, u2), dt, **options))

    step.__doc__ = component_step.__doc__
    step.__name__ = component_step.__name__.replace("_components", "_step")
    return step


euler_step = array_step(euler_components)
rk4_step = array_step(rk4_components)
implicit_step = array_step(implicit_components)
implicitfast_step = array_step(implicitfast_components)


# ---------------------------------------------------------------------------
# Variational integrator
# ---------------------------------------------------------------------------


VARIATIONAL_GUESSES = ("euler", "taylor")


class VariationalResult(NamedTuple):
    """Output of ``variational_solve``: next state and the final momentum residual."""

    x_next: Any  # (..., 4)
    residual: Any  # (...,) max-norm of the momentum residual after the corrections [N m s]


def _del_residual(
    p: ModelParams, q0: tuple[Any, Any], q1: tuple[Any, Any], p0: tuple[Any, Any],
    u: tuple[Any, Any], h: float, jacobian: bool, xp: Any = fastmath.JNP, coulomb: bool = True,
) -> tuple[Any, ...]:  # fmt: skip
    """Residual ``p0 + D1 Ld(q0, q1) + F-`` and, optionally, its Jacobian in ``q1``.

    Midpoint discrete Lagrangian ``Ld = h L(qm, vm)``, ``qm = (q0 + q1) / 2``,
    ``vm = (q1 - q0) / h``. ``D1 Ld = h/2 Lq - Lv``, ``D2 Ld = h/2 Lq + Lv``.
    Forces at the midpoint, half on each side: ``F- = F+ = h/2 (B u - F(vm))``.
    Returns ``(r1, r2, j00, j01, j10, j11)`` (residual and Jacobian) when
    ``jacobian`` is true, else ``(r1, r2, s1, s2, lv1, lv2)`` with
    ``s = h/2 Lq + F+`` and ``lv = Lv``, so that ``p1 = D2 Ld + F+ = s + lv``
    comes with the residual at no extra cost.
    """
    k = m.coupling(p)
    qm1, qm2 = 0.5 * (q0[0] + q1[0]), 0.5 * (q0[1] + q1[1])
    vm1, vm2 = (q1[0] - q0[0]) / h, (q1[1] - q0[1]) / h
    s1, c1 = xp.sincos(qm1)
    s2, c2 = xp.sincos(qm2)
    m00, m01, m11 = m.mass_terms(p, c2)
    lv1 = m00 * vm1 + m01 * vm2
    lv2 = m01 * vm1 + m11 * vm2
    g1, g2, d00, d11 = m.gravity_from_trig(p, s1, c1, s2, c2)
    w = vm1 * vm1 + vm1 * vm2
    lq1 = g1
    lq2 = g2 - k * s2 * w  # 0.5 vm^T dM/dq2 vm + G2
    fr1, fr2 = m.friction_terms(p, vm1, vm2, xp, coulomb)
    a1, a2 = p.actuation
    side1 = 0.5 * h * (lq1 + a1 * u[0] - fr1)  # h/2 Lq + F+ (= h/2 Lq + F-)
    side2 = 0.5 * h * (lq2 + a2 * u[1] - fr2)
    r1 = p0[0] + side1 - lv1
    r2 = p0[1] + side2 - lv2
    if not jacobian:
        return r1, r2, side1, side2, lv1, lv2
    # d r / d q1 with dqm/dq1 = 1/2, dvm/dq1 = 1/h.
    dw1, dw2 = 2.0 * vm1 + vm2, vm1
    fd1, fd2 = m.friction_derivative_terms(p, vm1, vm2, coulomb)
    # d(h/2 Lq)/dq1 = h/2 (1/2 dLq/dq + 1/h dLq/dv); dG/dq is symmetric with d01 = d11
    j00 = 0.25 * h * d00
    j01 = 0.25 * h * d11
    j10 = 0.25 * h * d11 - 0.5 * k * s2 * dw1
    j11 = 0.25 * h * (d11 - k * c2 * w) - 0.5 * k * s2 * dw2
    # - d(M(qm) vm)/dq1: M/h, plus 1/2 dM/dq2 vm in the q2 column
    j00 = j00 - m00 / h
    j01 = j01 - m01 / h + 0.5 * k * s2 * (2.0 * vm1 + vm2)
    j10 = j10 - m01 / h
    j11 = j11 - m11 / h + 0.5 * k * s2 * vm1
    # d F- / d q1 = -1/2 dF/dv
    j00 = j00 - 0.5 * fd1
    j11 = j11 - 0.5 * fd2
    return r1, r2, j00, j01, j10, j11


def variational_components(
    p: ModelParams,
    s: State,
    u: Torque,
    dt: float,
    newton_steps: int = 1,
    tol: float = 0.0,
    guess: str = "euler",
    trig: str = "xla",
    coulomb: bool = True,
) -> tuple[State, Any]:
    """One variational step on components; returns ``(next state, residual)``.

    See ``variational_solve`` for the arguments; the residual is the max-norm of
    the momentum residual after the corrections [N m s], a by-product of ``p1``.
    """
    if newton_steps < 1:
        raise ValueError(f"newton_steps must be >= 1, got {newton_steps}")
    if guess not in VARIATIONAL_GUESSES:
        raise ValueError(f"unknown guess {guess!r}: choose one of {', '.join(VARIATIONAL_GUESSES)}")
    xp = fastmath.get_trig(trig)
    q1a, q2a, v1, v2 = s
    q0 = (q1a, q2a)
    m00, m01, m11 = m.mass_terms(p, xp.cos(q2a))
    p0 = (m00 * v1 + m01 * v2, m01 * v1 + m11 * v2)
    if guess == "taylor":
        rhs = m.generalized_force_terms(p, q1a, q2a, v1, v2, u[0], u[1], xp, coulomb)
        acc1, acc2 = m.solve2(m00, m01, m11, *rhs)
        start = (q1a + dt * v1 + 0.5 * dt * dt * acc1, q2a + dt * v2 + 0.5 * dt * dt * acc2)
    else:
        start = (q1a + dt * v1, q2a + dt * v2)

    def correct(q: tuple[Any, Any]) -> tuple[Any, Any]:
        r1, r2, j00, j01, j10, j11 = _del_residual(p, q0, q, p0, u, dt, True, xp, coulomb)
        det = j00 * j11 - j01 * j10
        return (
            q[0] - (j11 * r1 - j01 * r2) / det,
            q[1] - (j00 * r2 - j10 * r1) / det,
        )

    def residual_norm(q: tuple[Any, Any]) -> Any:
        r1, r2, *_ = _del_residual(p, q0, q, p0, u, dt, False, xp, coulomb)
        return jnp.maximum(jnp.abs(r1), jnp.abs(r2))

    q = start
    if tol > 0.0:

        def cond(carry: tuple[Any, Any]) -> Any:
            return (carry[0] < newton_steps) & jnp.any(residual_norm(carry[1]) > tol)

        def body(carry: tuple[Any, Any]) -> tuple[Any, Any]:
            return carry[0] + 1, correct(carry[1])

        _, q = jax.lax.while_loop(cond, body, (0, q))
    elif newton_steps == 1:
        q = correct(q)
    else:
        # a loop, not Python unrolling: unrolled corrections make XLA's compile time explode
        q = jax.lax.fori_loop(0, newton_steps, lambda _, q_c: correct(q_c), q)
    r1, r2, side1, side2, lv1, lv2 = _del_residual(p, q0, q, p0, u, dt, False, xp, coulomb)
    # p1 = D2 Ld(q0, q1) + F+ = h/2 Lq + Lv + F+; v1 = M(q1)^-1 p1
    n00, n01, n11 = m.mass_terms(p, xp.cos(q[1]))
    w1, w2 = m.solve2(n00, n01, n11, side1 + lv1, side2 + lv2)
    return (q[0], q[1], w1, w2), jnp.maximum(jnp.abs(r1), jnp.abs(r2))


def variational_solve(
    p: ModelParams,
    x: Any,
    u: Any,
    dt: float,
    newton_steps: int = 1,
    tol: float = 0.0,
    guess: str = "euler",
    trig: str = "xla",
    coulomb: bool = True,
) -> VariationalResult:
    """One variational step on ``x`` ``(..., 4)`` with its final momentum residual.

    Args:
        newton_steps: maximum number of Newton corrections (>= 1).
        tol: stop early once every residual is below this value [N m s]; 0
            runs exactly ``newton_steps`` corrections (no data-dependent loop).
        guess: initial guess of ``q1``: ``"euler"`` (``q0 + h v0``, the paper's)
            or ``"taylor"`` (``q0 + h v0 + h^2/2 a0``, one more acceleration
            evaluation, closer to the solution so one correction goes further).
        trig, coulomb: as for every integrator (``COMMON_OPTIONS``).
    """
    q1, q2, v1, v2, u1, u2 = _components(x, u)
    s, res = variational_components(
        p, (q1, q2, v1, v2), (u1, u2), dt, newton_steps, tol, guess, trig, coulomb
    )
    return VariationalResult(_pack(*s), res)


def variational_step(p: ModelParams, x: Any, u: Any, dt: float, **options: Any) -> Any:
    """Variational step: the next state of ``variational_solve`` (same options)."""
    return variational_solve(p, x, u, dt, **options).x_next


def _variational_state(p: ModelParams, s: State, u: Torque, dt: float, **options: Any) -> State:
    return variational_components(p, s, u, dt, **options)[0]


INTEGRATORS: dict[str, Step] = {
    "euler": euler_step,
    "implicit": implicit_step,
    "implicitfast": implicitfast_step,
    "rk4": rk4_step,
    "variational": variational_step,
}

#: The same integrators on components ``(q1, q2, dq1, dq2)`` (structure of arrays).
COMPONENT_STEPS: dict[str, ComponentStep] = {
    "euler": euler_components,
    "implicit": implicit_components,
    "implicitfast": implicitfast_components,
    "rk4": rk4_components,
    "variational": _variational_state,
}

#: Options every integrator accepts: ``trig`` (``"xla"``: XLA's ``sin``/``cos``;
#: ``"poly"``: the branch-free polynomials of ``fastmath``, to rounding level and
#: much faster on CPU) and ``coulomb`` (``False`` drops the Coulomb friction terms
#: at trace time, exact when the model's ``cf1 = cf2 = 0``, saving the ``atan``).
COMMON_OPTIONS: tuple[str, ...] = ("trig", "coulomb")

#: Options each integrator accepts in ``get_integrator(name, **options)``.
INTEGRATOR_OPTIONS: dict[str, tuple[str, ...]] = {
    "euler": COMMON_OPTIONS,
    "implicit": COMMON_OPTIONS,
    "implicitfast": COMMON_OPTIONS,
    "rk4": COMMON_OPTIONS,
    "variational": ("newton_steps", "tol", "guess", *COMMON_OPTIONS),
}


def check_integrator(name: str) -> str:
    """Return ``name`` if it is a registered integrator, else raise a helpful error."""
    if name not in INTEGRATORS:
        raise ValueError(
            f"unknown integrator {name!r}: choose one of {', '.join(sorted(INTEGRATORS))}"
        )
    return name


def _bind(table: dict[str, Any], name: str, options: dict[str, Any]) -> Any:
    check_integrator(name)
    bad = sorted(set(options) - set(INTEGRATOR_OPTIONS[name]))
    if bad:
        valid = ", ".join(INTEGRATOR_OPTIONS[name]) or "none"
        raise ValueError(f"integrator {name!r} takes no option(s) {bad}; valid options: {valid}")
    if "trig" in options:
        fastmath.get_trig(options["trig"])  # an unknown name fails here, not at trace time
    fn = table[name]
    return partial(fn, **options) if options else fn


def get_integrator(name: str, **options: Any) -> Step:
    """Look up an integrator by name, binding its options (e.g. ``newton_steps=2``)."""
    return _bind(INTEGRATORS, name, options)


def get_component_step(name: str, **options: Any) -> ComponentStep:
    """The integrator ``name`` on components: ``step(params, (q1, q2, dq1, dq2), (u1, u2), dt)``.

    The fast form for large batches: each component is a ``(K,)`` array, and XLA
    compiles it to contiguous element-wise loops (for the variational step about
    ten times faster than slicing a ``(K, 4)`` array on this CPU).
    """
    return _bind(COMPONENT_STEPS, name, options)
