"""A stabiliser near the top: LQR on the model linearised at the goal, with a hysteresis switch.

Most RealAIGym entries balance this way (the official ``CombinedController``): a
swing-up controller far from the goal, a linear-quadratic regulator inside its
region of attraction. Here the swing-up controller is VIMPPI; this module holds the
pieces that do not depend on it, as pure functions of the model parameters:

* ``linearize(params, goal)``: ``xdot ~= A (x - goal) + B (u - u_eq)`` at an
  equilibrium ``goal`` (velocities 0), from the same component physics as the
  rollouts (``model.mass_terms``, ``gravity_jacobian_terms``,
  ``friction_derivative_terms``); ``A (4, 4)``, ``B (4, n)`` for the ``n`` actuated
  joints (1 on the underactuated robots; 2 when the controller also drives the passive
  joint within its small limit, ``VIMPPIConfig.passive_torque``);
* ``lqr_gain(A, B, Q, R)``: the continuous-time Riccati solution ``S (4, 4)`` and the
  gain ``K (n, 4)`` of ``u = u_eq - K e``;
* ``wrap_error(x, goal)``: the error with both angle errors wrapped into ``[-pi, pi)``
  (the harness never wraps: a run may have turned several times);
* ``Hysteresis``: enter the stabiliser when ``e^T S e < enter``, leave it when
  ``e^T S e > leave`` (``leave > enter``), so that noise on the boundary does not
  make the two controllers alternate;
* ``LQRStabilizer``: all of it for one robot and goal, returning torques ``(2,)``
  [Nm] clipped to the limits, an unactuated joint exactly 0.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from vimppi_controller import model as m
from vimppi_controller.model import ModelParams

#: Largest ``|rhs|`` [Nm] of ``M ddq = G + B u_eq - F`` accepted as an equilibrium.
EQUILIBRIUM_TOL = 1e-6


def actuated_joints(params: ModelParams) -> tuple[int, ...]:
    """Indices of the joints ``params`` drives (``actuation`` non-zero), in order."""
    return tuple(int(i) for i in np.flatnonzero(np.asarray(params.actuation, dtype=float)))


def actuated_joint(params: ModelParams) -> int:
    """Index of the main actuated joint (0: pendubot, 1: acrobot).

    The only actuated joint of an underactuated robot, or, when the controller also
    drives the passive joint within a smaller limit (``VIMPPIConfig.passive_torque``),
    the joint with the larger torque limit. Raises ``ValueError`` for a model with no
    actuated joint, or two with equal limits (the fully actuated double pendulum).
    """
    act = actuated_joints(params)
    limit = np.asarray(params.torque_limit, dtype=float)
    if len(act) == 2 and limit[0] != limit[1]:
        return int(np.argmax(limit))
    if len(act) != 1:
        raise ValueError(
            "the LQR stabiliser needs one actuated joint (pendubot or acrobot), or a passive "
            "joint driven within a smaller limit than the active one; got actuation "
            f"{np.asarray(params.actuation).tolist()} with limits {limit.tolist()}"
        )
    return int(act[0])


def equilibrium_torque(params: ModelParams, goal: Sequence[float]) -> float:
    """Torque [Nm] on the main actuated joint that holds ``goal`` at rest (0 at the upright).

    Raises ``ValueError`` when ``goal`` has non-zero velocities or cannot be held
    with the main joint alone (the passive joint's gravity torque is not 0; a passive
    joint the controller drives within its small limit holds no load at the goal either).
    """
    p = params.as_floats()
    q1, q2, dq1, dq2 = (float(v) for v in goal)
    if dq1 != 0.0 or dq2 != 0.0:
        raise ValueError(f"the LQR goal must be at rest (dq = 0), got velocities {dq1}, {dq2}")
    g = m.gravity_terms(p, q1, q2, math)
    j = actuated_joint(params)
    u_eq = -g[j] / p.actuation[j]
    residual = abs(g[1 - j])
    if residual > EQUILIBRIUM_TOL:
        raise ValueError(
            f"goal {list(goal)} is not an equilibrium of the {['pendubot', 'acrobot'][j]}: "
            f"the passive joint feels {residual:.3g} Nm of gravity there; use the upright "
            "[pi, 0, 0, 0] or another rest state with the passive link balanced"
        )
    return float(u_eq)


def linearize(params: ModelParams, goal: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """``A (4, 4)``, ``B (4, n)`` of ``d(x - goal)/dt = A (x - goal) + B (u_a - u_eq)``.

    Exact first-order terms at an equilibrium ``goal`` (float64): with ``dq = 0``
    and ``G + B u_eq - F(0) = 0`` the Coriolis terms and the derivative of
    ``M^-1`` drop out, leaving ``A = [[0, I], [M^-1 dG/dq, -M^-1 dF/d(dq)]]``
    and ``B = [0; M^-1 b_a]`` with ``b_a`` the actuated columns of ``B``, in the order
    of ``actuated_joints``.
    """
    equilibrium_torque(params, goal)  # validates the goal
    p = params.as_floats()
    q1, q2 = float(goal[0]), float(goal[1])
    m00, m01, m11 = m.mass_terms(p, math.cos(q2))
    M = np.array([[m00, m01], [m01, m11]])
    d00, d01, d11 = m.gravity_jacobian_terms(p, q1, q2, math)
    dG = np.array([[d00, d01], [d01, d11]])
    f1, f2 = m.friction_derivative_terms(p, 0.0, 0.0, coulomb=p.cf1 != 0.0 or p.cf2 != 0.0)
    dF = np.diag([float(f1), float(f2)])
    Minv = np.linalg.inv(M)
    A = np.zeros((4, 4))
    A[0, 2] = A[1, 3] = 1.0
    A[2:, :2] = Minv @ dG
    A[2:, 2:] = -Minv @ dF
    joints = actuated_joints(params)
    B = np.zeros((4, len(joints)))
    for col, j in enumerate(joints):
        b = np.zeros(2)
        b[j] = p.actuation[j]
        B[2:, col] = Minv @ b
    return A, B


def lqr_gain(
    A: np.ndarray, B: np.ndarray, Q: Sequence[float], R: float | Sequence[float]
) -> tuple[np.ndarray, np.ndarray]:
    """Continuous-time LQR gain ``K (n, 4)`` and Riccati solution ``S (4, 4)``.

    ``u = -K e`` minimises ``int (e' Q e + u' R u) dt`` for ``de/dt = A e + B u``.

    ``Q``: the four diagonal weights on ``[q1, q2, dq1, dq2]`` errors; ``R`` the weight
    on each of the ``n`` columns of ``B`` [1/Nm^2] (one number for one input). ``S``
    solves the algebraic Riccati equation: from the stable eigenvectors of the 8 x 8
    Hamiltonian (a fraction of a millisecond, so a model identified online can be
    re-linearised often), or, when that solution's residual is not at rounding level,
    SciPy's Schur-method ``solve_continuous_are``.
    """
    Qm = np.diag(np.asarray(Q, dtype=float))
    Rm = np.diag(np.broadcast_to(np.asarray(R, dtype=float), (B.shape[1],)))
    S = _riccati_eigenvectors(A, B, Qm, Rm)
    if S is None:
        import scipy.linalg  # here, not at import: configs import this module's names

        S = scipy.linalg.solve_continuous_are(A, B, Qm, Rm)
    S = 0.5 * (S + S.T)
    K = np.linalg.solve(Rm, B.T @ S)
    return K, S


#: The Riccati residual accepted from the eigenvector solution, relative to its terms.
RICCATI_TOL = 1e-7


def _riccati_eigenvectors(
    A: np.ndarray, B: np.ndarray, Qm: np.ndarray, Rm: np.ndarray
) -> np.ndarray | None:
    """``S = V2 V1^-1`` of the Hamiltonian's stable invariant subspace ``[V1; V2]``;
    ``None`` when the spectrum does not split or the residual is not small."""
    n = A.shape[0]
    G = B @ np.linalg.solve(Rm, B.T)
    H = np.block([[A, -G], [-Qm, -A.T]])
    w, V = np.linalg.eig(H)
    stable = w.real < 0.0
    if int(stable.sum()) != n:
        return None
    V1, V2 = V[:n, stable], V[n:, stable]
    try:
        S = np.linalg.solve(V1.T, V2.T).T.real  # V2 V1^-1
    except np.linalg.LinAlgError:
        return None
    S = 0.5 * (S + S.T)
    AS, SGS = A.T @ S, S @ G @ S
    residual = AS + AS.T - SGS + Qm
    scale = max(float(np.abs(AS).max()), float(np.abs(SGS).max()), float(np.abs(Qm).max()))
    if not np.abs(residual).max() <= RICCATI_TOL * scale:
        return None
    return S


def wrap_angle(a: float) -> float:
    """``a`` wrapped into ``[-pi, pi)`` [rad]."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def wrap_error(x: Sequence[float], goal: Sequence[float]) -> np.ndarray:
    """``x - goal`` ``(4,)`` with both angle errors wrapped into ``[-pi, pi)``.

    For the upright goal this is the official ``wrap_angles_top`` error: ``q1 mod
    2 pi`` around ``pi`` and ``q2`` wrapped around 0, whatever the number of turns.
    """
    return np.array(
        [
            wrap_angle(float(x[0]) - float(goal[0])),
            wrap_angle(float(x[1]) - float(goal[1])),
            float(x[2]) - float(goal[2]),
            float(x[3]) - float(goal[3]),
        ]
    )


class Hysteresis:
    """Two-threshold switch on a scalar ``v`` (here ``e^T S e``).

    Inactive: becomes active when ``v < enter``. Active: becomes inactive when
    ``v > leave`` (``leave > enter``) or ``v`` is not finite. ``reset()`` makes
    it inactive (a new run, or a detected disturbance: the next ``update``
    decides from the new state against ``enter``).
    """

    def __init__(self, enter: float, leave: float) -> None:
        if not 0.0 < enter < leave:
            raise ValueError(f"need 0 < enter < leave, got enter {enter}, leave {leave}")
        self.enter = float(enter)
        self.leave = float(leave)
        self.active = False

    def reset(self) -> None:
        self.active = False

    def update(self, v: float) -> bool:
        """The new state after seeing ``v``; returns ``self.active``."""
        if not math.isfinite(v):
            self.active = False
        elif self.active:
            self.active = not v > self.leave
        else:
            self.active = v < self.enter
        return self.active


class LQRStabilizer:
    """LQR at ``goal`` for ``params``'s actuated joint(s), with its hysteresis switch.

    Args:
        params: the controller's model (its ``torque_limit`` clips the output).
        goal: an equilibrium ``[q1, q2, 0, 0]`` (default: upright).
        Q: diagonal state weights on ``[q1, q2, dq1, dq2]`` errors.
        R: weight on the main actuated torque.
        R_passive: weight on the passive joint's torque, needed when ``params`` drives
            it (``actuation`` 1 on both joints, the passive limit the smaller one).
        enter, leave: thresholds on ``e^T S e`` (``S`` the Riccati solution).
    """

    def __init__(
        self,
        params: ModelParams,
        goal: Sequence[float] = (math.pi, 0.0, 0.0, 0.0),
        *,
        Q: Sequence[float],
        R: float,
        R_passive: float | None = None,
        enter: float,
        leave: float,
    ) -> None:
        self.params = params
        self.joint = actuated_joint(params)
        #: the joints the gain drives (``actuated_joints``): the main one, and the
        #: passive one when the model drives it within its small limit
        self.joints = actuated_joints(params)
        self._index = np.asarray(self.joints)
        self.limits = np.asarray(params.torque_limit, dtype=float)[self._index]
        self.Q = tuple(float(q) for q in Q)
        self.R = float(R)
        if len(self.joints) == 2 and R_passive is None:
            raise ValueError("a stabiliser that drives the passive joint needs R_passive")
        self.R_passive = None if R_passive is None else float(R_passive)
        self.switch = Hysteresis(enter, leave)
        self.set_goal(goal)

    def set_model(self, params: ModelParams) -> None:
        """Re-linearise ``params`` (the same robot and torque limits) at the goal."""
        self.params = params
        self.set_goal(self.goal)

    def set_goal(self, goal: Sequence[float]) -> None:
        """Re-linearise and recompute the gain at a new equilibrium ``goal``."""
        goal = np.asarray(goal, dtype=float)
        self.u_eq = equilibrium_torque(self.params, goal)
        self.A, self.B = linearize(self.params, goal)
        R = [self.R if j == self.joint else self.R_passive for j in self.joints]
        self.K, self.S = lqr_gain(self.A, self.B, self.Q, R)
        self.goal = goal
        u_eq = np.zeros(2)
        u_eq[self.joint] = self.u_eq
        self._u_eq = u_eq[self._index]

    def value(self, x: Sequence[float]) -> float:
        """``e^T S e`` of the wrapped error of ``x`` ``(4,)``."""
        e = wrap_error(x, self.goal)
        return float(e @ self.S @ e)

    def torque(self, x: Sequence[float]) -> np.ndarray:
        """``(2,)`` [Nm]: ``u_eq - K e`` on the driven joints, clipped; 0 on an unactuated one."""
        e = wrap_error(x, self.goal)
        u = np.zeros(2)
        u[self._index] = np.clip(self._u_eq - self.K @ e, -self.limits, self.limits)
        return u

    def closed_loop_eigenvalues(self) -> np.ndarray:
        """Eigenvalues of ``A - B K`` ``(4,)`` (all with negative real part)."""
        return np.linalg.eigvals(self.A - self.B @ self.K)

    def reset(self) -> None:
        self.switch.reset()

    def update(self, x: Sequence[float]) -> bool:
        """Feed the state ``x`` to the switch; True when the stabiliser takes this call."""
        return self.switch.update(self.value(x))


#: Stabiliser names of the config's ``stabilizer.name``.
STABILIZERS: tuple[str, ...] = ("none", "lqr")
#: What MPPI does while the stabiliser holds (``stabilizer.while_active``).
WHILE_ACTIVE: tuple[str, ...] = ("plan", "skip")


def describe(stab: LQRStabilizer) -> dict[str, Any]:
    """The gain, the Riccati matrix and the closed-loop poles as plain lists (for reports)."""
    return {
        "K": stab.K[0].tolist() if stab.K.shape[0] == 1 else stab.K.tolist(),
        "S": stab.S.tolist(),
        "poles": [[float(v.real), float(v.imag)] for v in stab.closed_loop_eigenvalues()],
        "u_eq": stab.u_eq,
    }
