"""Double-pendulum model: parameters pytree and the physics as pure functions.

State ``x = [q1, q2, dq1, dq2]`` in ``[rad, rad, rad/s, rad/s]``: ``q1`` is link 1's
angle from hanging down, ``q2`` link 2's angle relative to link 1. Torques
``u = [tau1, tau2]`` in Nm. Equations of motion (SPEC section 2)::

    M(q) ddq + C(q, dq) dq = G(q) + B u - F(dq)

This module is the single source of truth for these equations. Every function
exists in two forms:

* *component* functions (``*_terms``) that take scalars or arrays of any common
  shape and an array namespace ``xp`` (``jax.numpy``, ``numpy`` or ``math``).
  The MPPI rollouts use them in structure-of-arrays form, the harness simulator
  uses them with ``math`` on Python floats, which is far faster than any array
  library for a single state;
* array functions on ``x`` of shape ``(..., 4)`` (JAX), which work on one state
  and, unchanged, on batches or under ``vmap``.

Parameters are a ``NamedTuple`` (hence a JAX pytree): passing new values into a
jitted function does not recompile it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, NamedTuple

import jax.numpy as jnp
import numpy as np
import yaml

ROBOTS: dict[str, tuple[float, float]] = {
    # robot name -> diagonal of the actuation matrix B
    "pendubot": (1.0, 0.0),
    "acrobot": (0.0, 1.0),
    "double_pendulum": (1.0, 1.0),
}

#: Keys of the official ``model_parameters.yml`` files, in upstream spelling.
MODEL_KEYS: tuple[str, ...] = (
    "m1", "m2", "l1", "l2", "r1", "r2", "I1", "I2",
    "Ir", "gr", "b1", "b2", "cf1", "cf2", "g", "tl1", "tl2",
)  # fmt: skip

#: The competition model: design C.1, model 1.1 (SPEC section 2).
COMPETITION_MODEL: dict[str, float] = {
    "m1": 0.5234602302310271,
    "m2": 0.6255677234174437,
    "l1": 0.2,
    "l2": 0.3,
    "r1": 0.2,
    "r2": 0.25569305436052964,
    "I1": 0.031887199591513114,
    "I2": 0.05086984812807257,
    "Ir": 0.0,
    "gr": 6.0,
    "b1": 0.0,
    "b2": 0.0,
    "cf1": 0.0,
    "cf2": 0.0,
    "g": 9.81,
    "tl1": 10.0,
    "tl2": 10.0,
}

#: Torque limit of the actuated joint in the simulation stage [Nm].
SIMULATION_TORQUE_LIMIT = 6.0


class ModelParams(NamedTuple):
    """Physical parameters of the double pendulum (a JAX pytree).

    Lengths in m, masses in kg, inertias about the joint axes in kg m^2,
    damping ``b`` in Nm s/rad, Coulomb friction ``cf`` in Nm, gravity in m/s^2.
    ``actuation`` is the diagonal of ``B``; ``torque_limit`` [Nm] per joint.
    """

    m1: Any
    m2: Any
    l1: Any
    l2: Any
    r1: Any
    r2: Any
    I1: Any
    I2: Any
    Ir: Any
    gr: Any
    b1: Any
    b2: Any
    cf1: Any
    cf2: Any
    g: Any
    actuation: Any  # (2,)
    torque_limit: Any  # (2,)

    def as_floats(self) -> ModelParams:
        """The same parameters as Python floats (for the ``math`` namespace)."""
        vals = [float(v) for v in self[:15]]
        return ModelParams(
            *vals,
            actuation=tuple(float(a) for a in np.asarray(self.actuation)),
            torque_limit=tuple(float(a) for a in np.asarray(self.torque_limit)),
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain, YAML-friendly dict (official keys plus actuation and limits)."""
        d = {k: float(v) for k, v in zip(self._fields[:15], self[:15], strict=True)}
        d["actuation"] = [float(a) for a in np.asarray(self.actuation)]
        d["torque_limit"] = [float(a) for a in np.asarray(self.torque_limit)]
        return d


def check_robot(robot: str) -> str:
    """Return ``robot`` if it is a known robot name, else raise a helpful error."""
    if robot not in ROBOTS:
        raise ValueError(f"unknown robot {robot!r}: choose one of {', '.join(sorted(ROBOTS))}")
    return robot


def default_torque_limit(robot: str) -> tuple[float, float]:
    """Simulation-stage torque limits: 6 Nm on the actuated joints, 0 elsewhere."""
    act = ROBOTS[check_robot(robot)]
    return (SIMULATION_TORQUE_LIMIT * act[0], SIMULATION_TORQUE_LIMIT * act[1])


def make_params(
    robot: str = "pendubot",
    model: dict[str, float] | None = None,
    torque_limit: tuple[float, float] | list[float] | None = None,
    dtype: Any = None,
) -> ModelParams:
    """Build model parameters for a robot.

    Args:
        robot: ``pendubot`` | ``acrobot`` | ``double_pendulum``; sets ``B``.
        model: parameters in the official key spelling (``MODEL_KEYS``);
            missing keys come from the competition model. ``tl1``/``tl2`` are
            the hardware limits of the model file and are *not* the controller
            limits: those come from ``torque_limit``.
        torque_limit: per-joint limits [Nm]; default 6 Nm on actuated joints.
        dtype: NumPy dtype of the array fields (default float64).
    """
    check_robot(robot)
    values = dict(COMPETITION_MODEL)
    if model:
        unknown = sorted(set(model) - set(MODEL_KEYS))
        if unknown:
            raise ValueError(
                f"unknown model parameter(s) {unknown}: valid keys are {', '.join(MODEL_KEYS)}"
            )
        values.update({k: float(v) for k, v in model.items()})
    if torque_limit is None:
        torque_limit = default_torque_limit(robot)
    limit = np.asarray(torque_limit, dtype=dtype or np.float64)
    if limit.shape != (2,) or np.any(limit < 0):
        raise ValueError(f"torque_limit must be two non-negative numbers, got {torque_limit!r}")
    return ModelParams(
        **{k: values[k] for k in MODEL_KEYS if k not in ("tl1", "tl2")},
        actuation=np.asarray(ROBOTS[robot], dtype=dtype or np.float64),
        torque_limit=limit,
    )


def drive_passive(params: ModelParams, limit: float) -> ModelParams:
    """``params`` with its passive joint driven too, within ``limit`` [Nm].

    The real robot's rules allow a small torque (0.5 N m) on the passive joint for its
    motor's friction; a controller that plans with it sees both joints actuated, the
    passive one limited to ``limit``. Raises ``ValueError`` for a model with no single
    passive joint, or a ``limit`` not below the active joint's.
    """
    act = np.asarray(params.actuation, dtype=float)
    passive = np.flatnonzero(act == 0.0)
    if len(passive) != 1:
        raise ValueError(f"drive_passive needs one passive joint, got actuation {act.tolist()}")
    j = int(passive[0])
    torque_limit = np.array(params.torque_limit, dtype=np.asarray(params.torque_limit).dtype)
    if not 0.0 < limit < torque_limit[1 - j]:
        raise ValueError(
            f"the passive joint's limit must lie between 0 and the active joint's "
            f"{float(torque_limit[1 - j]):g} N m, got {limit}"
        )
    torque_limit[j] = limit
    return params._replace(
        actuation=np.ones_like(np.asarray(params.actuation)), torque_limit=torque_limit
    )


def plant_params(model: dict[str, float] | None = None) -> ModelParams:
    """Parameters of the simulated plant: both joints may act, limits [6, 6].

    The simulation stage builds the plant this way so that the perturbation
    controller can drive both motors (SPEC section 2).
    """
    return make_params("double_pendulum", model, (SIMULATION_TORQUE_LIMIT, SIMULATION_TORQUE_LIMIT))


def load_model_parameters(path: str | Path) -> dict[str, float]:
    """Read an official ``model_parameters.yml`` (keys ``MODEL_KEYS``).

    Returns the dict of floats, ready for ``make_params(model=...)``.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"model parameter file {path} does not exist")
    with path.open() as f:
        raw = yaml.safe_load(f)
    if not isinstance(raw, dict):
        raise ValueError(f"{path}: expected a mapping of parameter names to numbers")
    unknown = sorted(set(raw) - set(MODEL_KEYS))
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {unknown}; valid keys: {', '.join(MODEL_KEYS)}")
    out = {}
    for k, v in raw.items():
        try:
            out[k] = float(v)  # PyYAML reads "1e-3" as a string
        except (TypeError, ValueError):
            raise ValueError(f"{path}: parameter {k!r} must be a number, got {v!r}") from None
    return out


# ---------------------------------------------------------------------------
# Component form: scalars or same-shaped arrays, any namespace ``xp``.
# ---------------------------------------------------------------------------


def coupling(p: ModelParams) -> Any:
    """``k = m2 l1 r2``: the coefficient of every ``cos q2`` / ``sin q2`` term."""
    return p.m2 * p.l1 * p.r2


def mass_terms(p: ModelParams, c2: Any) -> tuple[Any, Any, Any]:
    """Entries ``(M00, M01, M11)`` of the symmetric mass matrix, given ``cos q2``."""
    k = coupling(p)
    m00 = p.I1 + p.I2 + p.m2 * p.l1**2 + 2.0 * k * c2 + p.gr**2 * p.Ir + p.Ir
    m01 = p.I2 + k * c2 - p.gr * p.Ir
    m11 = p.I2 + p.gr**2 * p.Ir
    return m00, m01, m11


def coriolis_force_terms(p: ModelParams, s2: Any, dq1: Any, dq2: Any) -> tuple[Any, Any]:
    """``C(q, dq) dq`` given ``sin q2`` [Nm]."""
    k = coupling(p)
    return -k * s2 * (2.0 * dq1 * dq2 + dq2 * dq2), k * s2 * dq1 * dq1


def gravity_terms(p: ModelParams, q1: Any, q2: Any, xp: Any = jnp) -> tuple[Any, Any]:
    """Gravity vector ``G(q) = -dV/dq`` [Nm]."""
    s1 = xp.sin(q1)
    s12 = xp.sin(q1 + q2)
    g1 = -p.m2 * p.g * p.r2 * s12
    return -p.m1 * p.g * p.r1 * s1 - p.m2 * p.g * p.l1 * s1 + g1, g1


def gravity_jacobian_terms(p: ModelParams, q1: Any, q2: Any, xp: Any = jnp) -> tuple[Any, Any, Any]:
    """Symmetric ``dG/dq`` entries ``(d00, d01, d11)`` (``d01 = d10 = d11``)."""
    c1 = xp.cos(q1)
    c12 = xp.cos(q1 + q2)
    d11 = -p.m2 * p.g * p.r2 * c12
    return -p.m1 * p.g * p.r1 * c1 - p.m2 * p.g * p.l1 * c1 + d11, d11, d11


def gravity_from_trig(
    p: ModelParams, s1: Any, c1: Any, s2: Any, c2: Any
) -> tuple[Any, Any, Any, Any]:
    """``G`` and ``dG/dq`` from ``sin``/``cos`` of ``q1`` and ``q2``, without more trigonometry.

    Returns ``(G0, G1, d00, d11)``: ``G1 = dG0/dq2 ... `` see ``gravity_terms`` and
    ``gravity_jacobian_terms`` (``d01 = d10 = d11``). Uses the angle-sum formulas
    for ``q1 + q2``, which saves two transcendental evaluations per call in the
    variational integrator's inner loop.
    """
    s12 = s1 * c2 + c1 * s2
    c12 = c1 * c2 - s1 * s2
    a = (p.m1 * p.r1 + p.m2 * p.l1) * p.g
    b = p.m2 * p.g * p.r2
    return -a * s1 - b * s12, -b * s12, -a * c1 - b * c12, -b * c12


def friction_terms(
    p: ModelParams, dq1: Any, dq2: Any, xp: Any = jnp, coulomb: bool = True
) -> tuple[Any, Any]:
    """Viscous plus smoothed Coulomb friction ``F(dq) = b dq + cf atan(100 dq)``.

    ``coulomb=False`` leaves the Coulomb term out at trace time (exact when
    ``cf1 = cf2 = 0``, as in the competition model), which saves two ``atan``.
    """
    if not coulomb:
        return p.b1 * dq1, p.b2 * dq2
    atan = math.atan if xp is math else xp.arctan
    return p.b1 * dq1 + p.cf1 * atan(100.0 * dq1), p.b2 * dq2 + p.cf2 * atan(100.0 * dq2)


def friction_derivative_terms(
    p: ModelParams, dq1: Any, dq2: Any, coulomb: bool = True
) -> tuple[Any, Any]:
    """Diagonal of ``dF/d(dq)`` (``coulomb`` as in ``friction_terms``)."""
    if not coulomb:
        return p.b1, p.b2
    return (
        p.b1 + p.cf1 * 100.0 / (1.0 + (100.0 * dq1) ** 2),
        p.b2 + p.cf2 * 100.0 / (1.0 + (100.0 * dq2) ** 2),
    )


def solve2(m00: Any, m01: Any, m11: Any, b0: Any, b1: Any) -> tuple[Any, Any]:
    """Solve the symmetric 2x2 system ``[[m00, m01], [m01, m11]] y = b``."""
    det = m00 * m11 - m01 * m01
    return (m11 * b0 - m01 * b1) / det, (m00 * b1 - m01 * b0) / det


def generalized_force_terms(
    p: ModelParams, q1: Any, q2: Any, dq1: Any, dq2: Any, u1: Any, u2: Any, xp: Any = jnp,
    coulomb: bool = True,
) -> tuple[Any, Any]:  # fmt: skip
    """Right-hand side ``B u + G - C dq - F`` [Nm]."""
    s2 = xp.sin(q2)
    cv1, cv2 = coriolis_force_terms(p, s2, dq1, dq2)
    g1, g2 = gravity_terms(p, q1, q2, xp)
    f1, f2 = friction_terms(p, dq1, dq2, xp, coulomb)
    a1, a2 = p.actuation
    return a1 * u1 + g1 - cv1 - f1, a2 * u2 + g2 - cv2 - f2


def acceleration_terms(
    p: ModelParams, q1: Any, q2: Any, dq1: Any, dq2: Any, u1: Any, u2: Any, xp: Any = jnp,
    coulomb: bool = True,
) -> tuple[Any, Any]:  # fmt: skip
    """Joint accelerations ``ddq = M^-1 (B u + G - C dq - F)`` [rad/s^2]."""
    m00, m01, m11 = mass_terms(p, xp.cos(q2))
    r1, r2 = generalized_force_terms(p, q1, q2, dq1, dq2, u1, u2, xp, coulomb)
    return solve2(m00, m01, m11, r1, r2)


def potential_energy_terms(p: ModelParams, q1: Any, q2: Any, xp: Any = jnp) -> Any:
    """``V = -m1 g r1 cos q1 - m2 g (l1 cos q1 + r2 cos(q1 + q2))`` [J]."""
    c1 = xp.cos(q1)
    return -p.m1 * p.g * p.r1 * c1 - p.m2 * p.g * (p.l1 * c1 + p.r2 * xp.cos(q1 + q2))


def kinetic_energy_terms(p: ModelParams, q2: Any, dq1: Any, dq2: Any, xp: Any = jnp) -> Any:
    """``0.5 dq^T M(q) dq`` [J]."""
    m00, m01, m11 = mass_terms(p, xp.cos(q2))
    return 0.5 * (m00 * dq1 * dq1 + 2.0 * m01 * dq1 * dq2 + m11 * dq2 * dq2)


def ee_height_terms(p: ModelParams, q1: Any, q2: Any, xp: Any = jnp) -> Any:
    """End-effector height above the fixed joint [m] (negative when hanging)."""
    return -p.l1 * xp.cos(q1) - p.l2 * xp.cos(q1 + q2)


def xdot_terms(
    p: ModelParams, q1: Any, q2: Any, dq1: Any, dq2: Any, u1: Any, u2: Any, xp: Any = jnp,
    coulomb: bool = True,
) -> tuple[Any, Any, Any, Any]:  # fmt: skip
    """State derivative ``(dq1, dq2, ddq1, ddq2)``."""
    a1, a2 = acceleration_terms(p, q1, q2, dq1, dq2, u1, u2, xp, coulomb)
    return dq1, dq2, a1, a2


# ---------------------------------------------------------------------------
# Array form (JAX): x of shape (..., 4), u of shape (..., 2).
# ---------------------------------------------------------------------------


def _split(x: Any) -> tuple[Any, Any, Any, Any]:
    x = jnp.asarray(x)
    if x.shape[-1:] != (4,):
        raise ValueError(
            f"state must have shape (..., 4) = [q1, q2, dq1, dq2], got shape {x.shape}"
        )
    return x[..., 0], x[..., 1], x[..., 2], x[..., 3]


def _split_u(u: Any) -> tuple[Any, Any]:
    u = jnp.asarray(u)
    if u.shape[-1:] != (2,):
        raise ValueError(f"torque must have shape (..., 2) = [tau1, tau2], got shape {u.shape}")
    return u[..., 0], u[..., 1]


def _sym2(m00: Any, m01: Any, m11: Any) -> Any:
    m00, m01, m11 = jnp.broadcast_arrays(m00, m01, m11)
    return jnp.stack([jnp.stack([m00, m01], -1), jnp.stack([m01, m11], -1)], -2)


def mass_matrix(p: ModelParams, x: Any) -> Any:
    """Mass matrix ``M(q)`` of shape ``(..., 2, 2)`` [kg m^2]; ``x`` is ``(..., 4)``."""
    _, q2, _, _ = _split(x)
    return _sym2(*mass_terms(p, jnp.cos(q2)))


def coriolis_matrix(p: ModelParams, x: Any) -> Any:
    """Coriolis matrix ``C(q, dq)`` of shape ``(..., 2, 2)``."""
    _, q2, dq1, dq2 = _split(x)
    ks2 = coupling(p) * jnp.sin(q2)
    zero = jnp.zeros_like(ks2)
    row0 = jnp.stack([-2.0 * ks2 * dq2, -ks2 * dq2], -1)
    row1 = jnp.stack([ks2 * dq1, zero], -1)
    return jnp.stack([row0, row1], -2)


def gravity_vector(p: ModelParams, x: Any) -> Any:
    """Gravity vector ``G(q)`` of shape ``(..., 2)`` [Nm]."""
    q1, q2, _, _ = _split(x)
    return jnp.stack(gravity_terms(p, q1, q2), -1)


def friction(p: ModelParams, x: Any) -> Any:
    """Friction torques ``F(dq)`` of shape ``(..., 2)`` [Nm]."""
    _, _, dq1, dq2 = _split(x)
    return jnp.stack(friction_terms(p, dq1, dq2), -1)


def forward_dynamics(p: ModelParams, x: Any, u: Any) -> Any:
    """State derivative ``xdot`` of shape ``(..., 4)``; torques are not clipped."""
    q1, q2, dq1, dq2 = _split(x)
    u1, u2 = _split_u(u)
    return jnp.stack(xdot_terms(p, q1, q2, dq1, dq2, u1, u2), -1)


def kinetic_energy(p: ModelParams, x: Any) -> Any:
    """Kinetic energy [J], shape ``(...)``."""
    _, q2, dq1, dq2 = _split(x)
    return kinetic_energy_terms(p, q2, dq1, dq2)


def potential_energy(p: ModelParams, x: Any) -> Any:
    """Potential energy [J] (zero at the joint height), shape ``(...)``."""
    q1, q2, _, _ = _split(x)
    return potential_energy_terms(p, q1, q2)


def total_energy(p: ModelParams, x: Any) -> Any:
    """Kinetic plus potential energy [J], shape ``(...)``."""
    return kinetic_energy(p, x) + potential_energy(p, x)


def forward_kinematics(p: ModelParams, x: Any) -> Any:
    """``[elbow_x, elbow_y, ee_x, ee_y]`` [m], shape ``(..., 4)``, y up from the joint."""
    q1, q2, _, _ = _split(x)
    ex, ey = p.l1 * jnp.sin(q1), -p.l1 * jnp.cos(q1)
    return jnp.stack([ex, ey, ex + p.l2 * jnp.sin(q1 + q2), ey - p.l2 * jnp.cos(q1 + q2)], -1)


def ee_height(p: ModelParams, x: Any) -> Any:
    """End-effector height [m], shape ``(...)``."""
    q1, q2, _, _ = _split(x)
    return ee_height_terms(p, q1, q2)
