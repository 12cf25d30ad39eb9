"""Friction compensation: the torque that cancels the joints' friction, added to a plan.

The real joints have viscous and Coulomb friction ``F_i(dq) = b_i dq_i + cf_i s(dq_i)``.
Adding ``F_hat(dq)`` to the planned torque makes the plant behave like a frictionless one,
which is what MPPI plans with when its model has no friction. On the passive joint the
rules allow exactly this (up to 0.5 N m, SPEC section 10); on the active joint it is
added to the plan and then clipped to the joint's limit.

``s`` is a smoothed sign: ``tanh(dq / smoothing)``. A measured velocity is quantised
(0.011 rad/s from the motors) and noisy, so a sharp sign near standstill would flip the
compensation from ``+cf`` to ``-cf`` on noise; ``smoothing`` [rad/s] sets the velocity
below which the compensation fades out.

Pure floats, no JAX: this runs once per control call, after the plan.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class FrictionCompensation:
    """Per-joint friction estimates and the limit of the compensation torque.

    Attributes:
        cf: Coulomb friction per joint [N m] (0: none).
        b: viscous friction per joint [N m s/rad].
        smoothing: velocity scale of the smoothed sign [rad/s].
        limit: largest compensation torque per joint [N m] (the passive joint's 0.5).
    """

    cf: tuple[float, float]
    b: tuple[float, float]
    smoothing: float
    limit: tuple[float, float]

    def torque(self, dq1: float, dq2: float) -> tuple[float, float]:
        """The compensation torques ``F_hat(dq)`` clipped to ``limit`` [N m]."""
        out = []
        for cf, b, lim, v in zip(self.cf, self.b, self.limit, (dq1, dq2), strict=True):
            c = cf * math.tanh(v / self.smoothing) + b * v
            out.append(min(max(c, -lim), lim))
        return out[0], out[1]

    def apply(
        self, u: Sequence[float], x: Sequence[float], torque_limit: Sequence[float]
    ) -> tuple[float, float]:
        """``u`` plus the compensation for the state ``x``, clipped to ``torque_limit``."""
        c1, c2 = self.torque(float(x[2]), float(x[3]))
        l1, l2 = float(torque_limit[0]), float(torque_limit[1])
        return (
            min(max(float(u[0]) + c1, -l1), l1),
            min(max(float(u[1]) + c2, -l2), l2),
        )
