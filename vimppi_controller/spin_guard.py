"""A way out of a spin: damp the actuated joint while the pendulum has far more energy than the top.

MPPI's rollouts step at ``mppi_dt`` (0.02 s). Once a joint spins at a few hundred
rad/s it turns several radians per rollout step, the plan no longer describes the
plant, and in the competition model (no damping, no friction) nothing else takes
the energy out: a run can spin for the rest of the minute (results/leaderboard_paper,
the tuned acrobot config's seed 3). The guard measures the pendulum's energy on the
normalised scale

    e = (E - E_down) / (E_up - E_down)

(0 hanging at rest, 1 upright at rest; ``E`` kinetic plus potential energy of the
controller's model) and, while ``e`` exceeds ``energy``, replaces MPPI's torque by
viscous damping on the actuated joint, ``tau = -damping * dq``, clipped to the
torque limit. That torque always removes energy (``dE/dt = tau dq <= 0`` with the
model's own friction only adding to it), so the spin ends; the guard lets go when
``e`` has fallen below ``release`` (``release < energy``: a hysteresis), with the
energy of a reset, and MPPI starts a fresh plan from there. ``release`` must not be
much lower: the damping drains a spin in about a second, but then leaves the
pendulum turning over as one rigid body (the actuated joint nearly still, ``e``
near 2), whose energy it removes only slowly.

A swing-up needs ``e`` near 1, the random resets of simulation_v3 leave the acrobot
at up to ``e`` 4-6 (12 in one recovered run), a spin reaches hundreds; a ceiling
of about 8-10 separates them. Off (``energy: 0``) by default.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from vimppi_controller import model as m
from vimppi_controller.model import ModelParams
from vimppi_controller.stabilizer import actuated_joint


def energy_scale(params: ModelParams) -> tuple[float, float]:
    """``(E_down, E_up)`` [J]: the energy hanging and upright at rest."""
    p = params.as_floats()
    down = float(m.potential_energy_terms(p, 0.0, 0.0, np))
    up = float(m.potential_energy_terms(p, math.pi, 0.0, np))
    if not up > down:
        raise ValueError(f"the model's upright energy {up} J is not above its hanging one {down} J")
    return down, up


class SpinGuard:
    """Damping on the actuated joint while the normalised energy is above ``energy``.

    Args:
        params: the controller's model (energy, actuated joint, torque limit).
        energy: engage when the normalised energy ``e`` exceeds it (> 1).
        release: hand back to MPPI when ``e`` falls below it (``1 <= release < energy``).
        damping: gain [N m s] of ``tau = -damping * dq`` on the actuated joint (> 0).
    """

    def __init__(self, params: ModelParams, energy: float, release: float, damping: float) -> None:
        if not (math.isfinite(energy) and energy > 1.0):
            raise ValueError(f"energy must be above 1 (the upright at rest), got {energy}")
        if not (math.isfinite(release) and 1.0 <= release < energy):
            raise ValueError(
                f"release must be at least 1 and below energy ({energy}), got {release}"
            )
        if not (math.isfinite(damping) and damping > 0.0):
            raise ValueError(f"damping must be a positive number [N m s], got {damping}")
        self.energy = float(energy)
        self.release = float(release)
        self.damping = float(damping)
        self.set_model(params)
        self.active = False

    def set_model(self, params: ModelParams) -> None:
        """Measure the energy with ``params`` (an identified model, say)."""
        self.params = params.as_floats()
        self.joint = actuated_joint(params)
        self.limit = float(np.asarray(params.torque_limit, dtype=float)[self.joint])
        self.e_down, self.e_up = energy_scale(params)

    def reset(self) -> None:
        self.active = False

    def normalized_energy(self, x: Any) -> float:
        """``(E - E_down) / (E_up - E_down)`` of the state ``[q1, q2, dq1, dq2]``."""
        q1, q2, dq1, dq2 = (float(v) for v in np.asarray(x, dtype=float))
        p = self.params
        e = m.potential_energy_terms(p, q1, q2, np) + m.kinetic_energy_terms(p, q2, dq1, dq2, np)
        return (float(e) - self.e_down) / (self.e_up - self.e_down)

    def update(self, x: Any) -> bool:
        """Engage or let go after seeing the state ``x``; returns ``self.active``.

        A state whose energy is not finite leaves the guard as it was.
        """
        e = self.normalized_energy(x)
        if math.isfinite(e):
            self.active = e >= self.release if self.active else e > self.energy
        return self.active

    def torque(self, x: Any) -> np.ndarray:
        """``(2,)`` [Nm]: ``-damping * dq`` on the actuated joint, clipped; 0 on the other."""
        u = np.zeros(2)
        dq = float(np.asarray(x, dtype=float)[2 + self.joint])
        u[self.joint] = min(max(-self.damping * dq, -self.limit), self.limit)
        return u
