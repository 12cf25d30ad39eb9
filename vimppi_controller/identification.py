"""Online identification of the controller's model from the measured motion.

The model criterion of RealAIGym's robustness benchmark changes one physical parameter
of the plant (a mass distribution, an inertia, the motor inertia, a damping or a Coulomb
friction) while the controller keeps its nominal model; the real robot differs from any
nominal model in the same ways. The double pendulum's dynamics are linear in nine *base
parameters* (``BASE_PARAMETERS``), so they can be estimated by linear least squares from
the measured states and the torques sent, while the controller runs:

==========  =====================================  =====================
name        definition                             prior std (default)
==========  =====================================  =====================
``A``       ``I1 + m2 l1^2``                       25 % of the nominal
``I2``      ``I2`` (about the elbow axis)          25 %
``mr2``     ``m2 r2``                              25 %
``mr1g``    ``(m1 r1 + m2 l1) g``                  25 %
``Ir``      motor inertia                          ``1e-4`` kg m^2
``b1, b2``  viscous damping                        ``0.1`` N m s
``cf1, cf2``  Coulomb friction                     ``0.2`` N m
==========  =====================================  =====================

**Momentum form** (no accelerations are needed). With ``p = M(q) dq`` the generalised
momentum, Lagrange's equations read ``dp/dt = dL/dq + B u - F(dq)``, and both ``p`` and
the right-hand side minus ``B u`` are linear in the base parameters:
``p = P(q, dq) theta``, ``dp/dt = R(q, dq) theta + B u``. Over a window ``[a, b]`` of
measurements::

    (P(x_b) - P(x_a) - int_a^b R(x) dt) theta = int_a^b B u dt

two rows (one per joint; the passive joint's torque is exactly 0), with ``R`` integrated by
the trapezoid rule over the measurements and the torque exactly over the zero-order-hold
pieces. Velocity noise enters only through the window's two end points and the
integral, which averages it.

**Estimate.** A Gaussian prior around the controller's model, the rows weighted by
``1 / residual_std^2`` in information form (``Lambda theta = eta``), so the estimate is the
maximum a posteriori one and stays at the nominal model for the directions the motion
has not excited (a long balance at the top teaches nothing about friction). A row whose
residual exceeds ``gate`` standard deviations of its prediction is skipped: an unknown
external torque (a perturbation pulse, a push) must not be learnt as a model change.

**Back to physical parameters** (``physical``): lengths, masses, gravity and the gear
ratio stay nominal; ``I1``, ``I2``, ``r1``, ``r2``, ``Ir``, ``b``, ``cf`` take the values that
give exactly the identified base parameters, so the rollouts, the LQR and the observer
(which all take a ``ModelParams``) run on the identified dynamics without recompiling.
A set whose mass matrix is not positive definite for every ``q2`` is not used.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from vimppi_controller.model import ModelParams

#: The base parameters, in the order of ``theta``.
BASE_PARAMETERS: tuple[str, ...] = ("A", "I2", "mr2", "mr1g", "Ir", "b1", "b2", "cf1", "cf2")
#: Groups of base parameters that ``identification.parameters`` names.
GROUPS: dict[str, tuple[str, ...]] = {
    "inertia": ("A", "I2"),
    "mass": ("mr2", "mr1g"),
    "motor": ("Ir",),
    "damping": ("b1", "b2"),
    "coulomb": ("cf1", "cf2"),
}
#: Smallest ``det M`` relative to its nominal value accepted for an identified model.
MIN_DET_RATIO = 0.05


def base_parameters(p: ModelParams) -> np.ndarray:
    """``theta (9,)`` of the model ``p`` (``BASE_PARAMETERS`` order)."""
    f = p.as_floats()
    return np.array(
        [
            f.I1 + f.m2 * f.l1**2,
            f.I2,
            f.m2 * f.r2,
            (f.m1 * f.r1 + f.m2 * f.l1) * f.g,
            f.Ir,
            f.b1,
            f.b2,
            f.cf1,
            f.cf2,
        ]
    )


def physical(nominal: ModelParams, theta: Sequence[float]) -> ModelParams:
    """The model with ``nominal``'s lengths, masses, ``g``, ``gr`` and base parameters ``theta``."""
    f = nominal.as_floats()
    A, I2, mr2, mr1g, Ir, b1, b2, cf1, cf2 = (float(v) for v in theta)
    return f._replace(
        I1=A - f.m2 * f.l1**2,
        I2=I2,
        r2=mr2 / f.m2,
        r1=(mr1g / f.g - f.m2 * f.l1) / f.m1,
        Ir=Ir,
        b1=b1,
        b2=b2,
        cf1=cf1,
        cf2=cf2,
    )


def mass_matrix_det_range(p: ModelParams) -> tuple[float, float]:
    """``det M(q2)`` at ``cos q2 = +1`` and ``-1`` (its extremes; it is quadratic in ``cos q2``
    with a negative leading coefficient, so positive at both ends means positive for all)."""
    f = p.as_floats()
    k = f.m2 * f.l1 * f.r2
    out = []
    for c2 in (1.0, -1.0):
        m00 = f.I1 + f.I2 + f.m2 * f.l1**2 + 2.0 * k * c2 + (f.gr**2 + 1.0) * f.Ir
        m01 = f.I2 + k * c2 - f.gr * f.Ir
        m11 = f.I2 + f.gr**2 * f.Ir
        out.append(m00 * m11 - m01 * m01)
    return out[0], out[1]


def momentum_rows(p: ModelParams, x: Sequence[float]) -> np.ndarray:
    """``P (2, 9)`` with ``M(q) dq = P theta`` (``p``: lengths, ``g``, ``gr`` only)."""
    _, q2, d1, d2 = x
    c2 = math.cos(q2)
    l1, gr = p.l1, p.gr
    P = np.zeros((2, 9))
    P[0, 0] = d1
    P[0, 1] = P[1, 1] = d1 + d2
    P[0, 2] = l1 * c2 * (2.0 * d1 + d2)
    P[1, 2] = l1 * c2 * d1
    P[0, 4] = (gr**2 + 1.0) * d1 - gr * d2
    P[1, 4] = gr**2 * d2 - gr * d1
    return P


def force_rows(p: ModelParams, x: Sequence[float]) -> np.ndarray:
    """``R (2, 9)`` with ``dp/dt = R theta + B u`` (``dL/dq - F``, linear in ``theta``)."""
    q1, q2, d1, d2 = x
    s1, s2, s12 = math.sin(q1), math.sin(q2), math.sin(q1 + q2)
    l1, g = p.l1, p.g
    R = np.zeros((2, 9))
    R[0, 2] = -g * s12
    R[0, 3] = -s1
    R[1, 2] = -l1 * s2 * (d1 * d1 + d1 * d2) - g * s12
    R[0, 5] = -d1
    R[1, 6] = -d2
    R[0, 7] = -math.atan(100.0 * d1)
    R[1, 8] = -math.atan(100.0 * d2)
    return R


def prior_std(
    p: ModelParams, relative: float, motor: float, damping: float, coulomb: float
) -> np.ndarray:
    """Prior standard deviations ``(9,)``: ``relative`` of the nominal for the first four."""
    theta = base_parameters(p)
    return np.array(
        [relative * abs(v) for v in theta[:4]] + [motor, damping, damping, coulomb, coulomb]
    )


class ModelIdentifier:
    """Maximum a posteriori base parameters from windows of measurements (module docstring).

    Args:
        params: the controller's model (the prior mean; lengths, masses, ``g``, ``gr``
            stay as they are).
        parameters: the groups to identify (``GROUPS``); the others stay nominal.
        window: length of one regression window [s].
        residual_std: standard deviation of a row's residual [N m s] (velocity errors at
            the window's ends, unmodelled effects).
        gate: rows whose residual exceeds this many standard deviations are skipped.
        min_speed: windows in which no joint moves faster than this [rad/s] are not used
            (balancing at rest teaches little, and there velocity noise dominates the
            regressor: ``atan(100 dq)`` of noise is noise of order 1).
        prior_relative, prior_motor, prior_damping, prior_coulomb: prior standard
            deviations (``prior_std``).
    """

    def __init__(
        self,
        params: ModelParams,
        *,
        parameters: Sequence[str] = tuple(GROUPS),
        window: float = 0.05,
        residual_std: float = 0.005,
        gate: float = 4.0,
        min_speed: float = 0.5,
        prior_relative: float = 0.25,
        prior_motor: float = 1e-4,
        prior_damping: float = 0.1,
        prior_coulomb: float = 0.2,
    ) -> None:
        unknown = sorted(set(parameters) - set(GROUPS))
        if unknown:
            raise ValueError(
                f"unknown parameter group(s) {unknown}: choose from {', '.join(GROUPS)}"
            )
        if not parameters:
            raise ValueError("identification needs at least one parameter group")
        if not (window > 0.0 and residual_std > 0.0 and gate > 0.0 and min_speed >= 0.0):
            raise ValueError(
                f"window, residual_std and gate must be positive and min_speed non-negative, "
                f"got {window}, {residual_std}, {gate}, {min_speed}"
            )
        self.nominal = params.as_floats()
        self.actuation = np.asarray(self.nominal.actuation, dtype=float)
        names = {n for g in parameters for n in GROUPS[g]}
        #: indices of ``theta`` that are identified (the others are fixed at nominal)
        self.free = np.array([i for i, n in enumerate(BASE_PARAMETERS) if n in names])
        self.theta0 = base_parameters(self.nominal)
        std = prior_std(self.nominal, prior_relative, prior_motor, prior_damping, prior_coulomb)
        self.prior_info = np.diag(1.0 / std[self.free] ** 2)
        self.window = float(window)
        self.weight = 1.0 / float(residual_std) ** 2
        self.gate = float(gate)
        self.min_speed = float(min_speed)
        self._det0 = min(mass_matrix_det_range(self.nominal))
        self.reset()

    def reset(self) -> None:
        """Back to the prior (a new episode)."""
        self.info = self.prior_info.copy()
        self.eta = self.prior_info @ self.theta0[self.free]
        self.theta = self.theta0.copy()
        self.rows = 0  # rows used
        self.skipped = 0  # rows gated out
        self.still = 0  # windows without motion, not used
        self.restart()

    def restart(self) -> None:
        """Forget the open window (a gap in the measurements); keep what was learnt."""
        self._start: tuple[float, np.ndarray] | None = None
        self._last: tuple[float, np.ndarray, np.ndarray] | None = None
        self._int_r = np.zeros((2, 9))
        self._int_u = np.zeros(2)
        self._speed = 0.0  # the largest joint speed seen in the open window

    def update(
        self, tau: float, x: Sequence[float], pieces: Sequence[tuple[Sequence[float], float]]
    ) -> bool:
        """Add the measurement ``x`` of time ``tau`` [s]; ``pieces`` the torques since the last.

        Returns True when a window closed (``theta`` may have changed).
        """
        x = np.asarray(x, dtype=float)
        R = force_rows(self.nominal, x)
        if self._last is None or self._start is None:
            self._start, self._last = (tau, x), (tau, x, R)
            return False
        t_prev, _, R_prev = self._last
        h = tau - t_prev
        self._int_r += 0.5 * h * (R + R_prev)
        for u, dt in pieces:
            self._int_u += dt * np.asarray(u, dtype=float)
        self._last = (tau, x, R)
        self._speed = max(self._speed, abs(x[2]), abs(x[3]))
        if tau - self._start[0] < self.window - 1e-9:
            return False
        still = self._speed < self.min_speed
        phi = momentum_rows(self.nominal, x) - momentum_rows(self.nominal, self._start[1])
        phi -= self._int_r
        y = self.actuation * self._int_u
        self._start = (tau, x)
        self._int_r = np.zeros((2, 9))
        self._int_u = np.zeros(2)
        self._speed = max(abs(x[2]), abs(x[3]))
        if still:
            self.still += 1
            return False
        return self._add_rows(phi, y)

    def _add_rows(self, phi: np.ndarray, y: np.ndarray) -> bool:
        fixed = np.setdiff1d(np.arange(9), self.free)
        y = y - phi[:, fixed] @ self.theta0[fixed]
        A = phi[:, self.free]
        cov = np.linalg.inv(self.info)
        mean = self.theta[self.free]
        used = False
        for a, b in zip(A, y, strict=True):
            resid = b - a @ mean
            var = 1.0 / self.weight + a @ cov @ a
            if resid * resid > self.gate**2 * var:
                self.skipped += 1
                continue
            self.info += self.weight * np.outer(a, a)
            self.eta += self.weight * b * a
            self.rows += 1
            used = True
        if used:
            theta = self.theta0.copy()
            theta[self.free] = np.linalg.solve(self.info, self.eta)
            if (
                min(mass_matrix_det_range(physical(self.nominal, theta)))
                > MIN_DET_RATIO * self._det0
            ):
                self.theta = theta
        return used

    def model(self) -> ModelParams:
        """The identified model (Python floats; the nominal before any row)."""
        return physical(self.nominal, self.theta)

    def std(self) -> np.ndarray:
        """Posterior standard deviations ``(9,)`` (0 for the fixed parameters)."""
        out = np.zeros(9)
        out[self.free] = np.sqrt(np.diag(np.linalg.inv(self.info)))
        return out

    def describe(self) -> dict[str, Any]:
        """The identified base parameters and their posterior std, plain numbers."""
        std = self.std()
        return {
            "rows": self.rows,
            "skipped": self.skipped,
            "still": self.still,
            **{n: float(v) for n, v in zip(BASE_PARAMETERS, self.theta, strict=True)},
            **{f"{n}_std": float(s) for n, s in zip(BASE_PARAMETERS, std, strict=True)},
        }


__all__ = [
    "BASE_PARAMETERS",
    "GROUPS",
    "ModelIdentifier",
    "base_parameters",
    "force_rows",
    "mass_matrix_det_range",
    "momentum_rows",
    "physical",
    "prior_std",
]
