"""State estimation in front of the planner: a velocity filter, then delay compensation.

The robot's velocity estimates are noisy and its measurements arrive late: the
state measured at a call of time ``t`` is the state of time ``t - d``. Both pieces
here work on the controller's own model and on the torques it has already sent,
so they need nothing the controller does not have:

* **Velocity filter** (``velocity_filter``), run on the measurement stream, at the
  measurement times ``tau = t - d``. Positions are taken as measured (encoders);
  the velocities are blended with a gain ``g`` per call (``velocity_gain``):

  - ``lowpass``: ``v = v_prev + g (v_meas - v_prev)``, the first-order filter of the
    official ``lowpass`` hook on the velocities only. Its lag is about
    ``(1 - g) / g`` calls.
  - ``observer``: the previous estimate is first predicted over the call interval
    with the model and the torque that acted then, ``v_pred``; then
    ``v = v_pred + g (v_meas - v_pred)``. On an exact model this has no lag; the
    noise is reduced as by the low-pass filter.

  For white measurement noise both reduce its standard deviation by
  ``sqrt(g / (2 - g))`` (0.23 at ``g = 0.1``).

  The observer can also read the velocity off the positions (``position_gain``
  ``k``): over one interval ``h`` of roughly constant acceleration, the measured
  position's departure ``e = q_meas - q_pred`` from the prediction is ``h`` times
  the error of the previous velocity estimate, up to ``h^2 / 2`` times the model's
  acceleration error, and ``v_pred`` carries that same error. So
  ``v_pred + e / h`` is the velocity to within ``h / 2`` times the acceleration
  error (0.01 rad/s for 10 rad/s^2 at 2 ms), whatever the velocity noise. With
  ``k = 1`` the prior is corrected by the full ``e / h`` before the measured
  velocity is blended in at ``g``, so the noise left is about ``g`` times the
  measurement's (not ``sqrt(g / (2 - g))``), and a small ``g`` costs no lag; ``k < 1``
  trusts noisy positions less (a position noise of ``s`` becomes about ``k s / h``).
  The correction is skipped for an interval over which the compensated delay
  changed (the prediction would span a different time than the measurements do).
* **Delay compensation** (``delay`` [s]): the (filtered) measurement is predicted
  forward from ``t - d`` to ``t`` with the model and the torques sent in that window,
  each held from its call to the next (the plant's zero-order hold), so that the
  planner plans from an estimate of the present state.

* **Delay estimation** (``delay_estimate``): the delay is found online among
  candidates ``0, delay_step, ..., delay_max``. For each candidate ``d_j`` the
  velocity change between two measurements is predicted with the torque that
  acted ``d_j`` earlier (trapezoidal accelerations of the model, which are affine
  in the torque, so all candidates cost one model evaluation), and the squared
  prediction errors are summed with a forgetting time of ``delay_memory``; the
  candidate with the smallest sum is the delay compensated. The raw measurements
  are used (not the filtered ones), so a delay hides neither behind the filter
  nor behind noise, which averages out over the memory. Old evidence is forgotten
  only while new evidence comes in (the candidates' predictions differ: a
  changing torque), so a long steady balance does not wash out what the swing-up
  showed, and a reset of the perturbation wrapper keeps the estimate. A slow motor
  response shows up as a delay too, and is compensated as one.

Both predictions integrate the model with classic RK4, one step per piece of
constant torque: the observer's one call interval in Python floats, the delay
prediction (up to ``delay / call period`` pieces) as one jitted scan in the
controller's dtype. Before the first call, and across a gap in the call times longer
than ``reset_gap`` (a reset of the perturbation wrapper), no torque is known: the
window is integrated with zero torque, which is what the harness applies before the
first call.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from vimppi_controller import integrators
from vimppi_controller import model as m
from vimppi_controller.model import ModelParams
from vimppi_controller.stabilizer import wrap_angle

#: The delay prediction's pieces are padded to a multiple of this (one compile per size).
PIECE_BUCKET = 16
#: Tolerance [s] on call times when looking up the torque acting at a time.
TIME_TOL = 1e-6
#: Spread [rad/s] of the candidates' predicted velocity changes at which the delay
#: estimate forgets at its full rate (``delay_memory``); less spread, slower forgetting.
EXCITATION = 0.01
#: Names of ``estimator.velocity_filter``.
VELOCITY_FILTERS: tuple[str, ...] = ("none", "lowpass", "observer")


def noise_gain(gain: float) -> float:
    """Steady-state std ratio ``sqrt(g / (2 - g))`` of ``v += g (v_meas - v)``, white noise."""
    return math.sqrt(gain / (2.0 - gain))


def rk4(
    p: ModelParams, x: Sequence[float], u: Sequence[float], h: float, coulomb: bool
) -> list[float]:
    """One RK4 step of length ``h`` [s] of the model ``p`` (Python floats), torque ``u`` held."""
    return list(integrators.rk4_terms(p, tuple(x), tuple(u), h, math, coulomb))


class TorqueHistory:
    """The torques sent, each from its call time on (a zero-order hold), over a time window.

    ``pieces(t0, t1)`` returns ``[(u, h), ...]``: the torque acting and for how long,
    covering ``[t0, t1]`` in order. Before the first recorded call the torque is 0.
    """

    def __init__(self, window: float) -> None:
        self.window = float(window)
        self._calls: deque[tuple[float, tuple[float, float]]] = deque()

    def clear(self) -> None:
        self._calls.clear()

    def record(self, t: float, u: Sequence[float]) -> None:
        """Torque ``u`` ``(2,)`` [Nm] sent at ``t`` [s]; calls older than the window are dropped."""
        self._calls.append((float(t), (float(u[0]), float(u[1]))))
        # keep the last call before t - window: it is the torque acting at the window's start
        while len(self._calls) > 1 and self._calls[1][0] <= t - self.window:
            self._calls.popleft()

    def torques_at(self, times: np.ndarray) -> np.ndarray:
        """The torques ``(J, 2)`` acting at ``times`` ``(J,)`` (0 before the first call)."""
        if not self._calls:
            return np.zeros((len(times), 2))
        tc = np.fromiter((c[0] for c in self._calls), float, len(self._calls))
        uc = np.array([(0.0, 0.0)] + [c[1] for c in self._calls])
        return uc[np.searchsorted(tc, times, side="right")]

    def pieces(self, t0: float, t1: float) -> list[tuple[tuple[float, float], float]]:
        out: list[tuple[tuple[float, float], float]] = []
        if t1 <= t0:
            return out
        start, u = t0, (0.0, 0.0)
        for tc, uc in self._calls:
            if tc <= t0:
                u = uc
                continue
            if tc >= t1:
                break
            out.append((u, tc - start))
            start, u = tc, uc
        out.append((u, t1 - start))
        return [(u, h) for u, h in out if h > 0.0]


def acceleration_affine(
    p: ModelParams, x: Sequence[float], coulomb: bool
) -> tuple[np.ndarray, np.ndarray]:
    """``ddq = a0 + G u`` at the state ``x``: ``a0`` ``(2,)`` [rad/s^2] and ``G`` ``(2, 2)``.

    The model's accelerations are affine in the torque: ``M^-1 (B u + rest)``.
    """
    q1, q2, v1, v2 = (float(v) for v in x)
    a0 = m.acceleration_terms(p, q1, q2, v1, v2, 0.0, 0.0, math, coulomb)
    m00, m01, m11 = m.mass_terms(p, math.cos(q2))
    b1, b2 = p.actuation
    c0 = m.solve2(m00, m01, m11, b1, 0.0)
    c1 = m.solve2(m00, m01, m11, 0.0, b2)
    return np.asarray(a0, dtype=float), np.array([[c0[0], c1[0]], [c0[1], c1[1]]])


class Propagator:
    """RK4 through pieces of constant torque as one jitted scan (the delay prediction).

    The model is baked into the compiled function; the pieces ``(u (N, 2), h (N,))``
    are padded with ``h = 0`` steps (which RK4 leaves exact) to a multiple of
    ``PIECE_BUCKET``, so each size compiles once.
    """

    def __init__(self, params: ModelParams, coulomb: bool, dtype: Any) -> None:
        self.dtype = np.dtype(dtype)
        step = integrators.get_integrator("rk4", coulomb=coulomb)
        model = jax.tree_util.tree_map(lambda v: jnp.asarray(v, dtype), params)

        def run(x0: Any, us: Any, hs: Any) -> Any:
            def body(x: Any, uh: tuple[Any, Any]) -> tuple[Any, None]:
                return step(model, x, uh[0], uh[1]), None

            return jax.lax.scan(body, x0, (us, hs))[0]

        self._run = jax.jit(run)

    def compile(self, n: int) -> None:
        """Compile the size that ``n`` pieces are padded to (before time starts)."""
        self(np.zeros(4), [((0.0, 0.0), 0.0)] * max(n, 1))

    def __call__(
        self, x: Sequence[float], pieces: Sequence[tuple[tuple[float, float], float]]
    ) -> np.ndarray:
        n = -(-len(pieces) // PIECE_BUCKET) * PIECE_BUCKET
        us = np.zeros((n, 2), self.dtype)
        hs = np.zeros(n, self.dtype)
        for i, (u, h) in enumerate(pieces):
            us[i] = u
            hs[i] = h
        # NumPy arrays of the right dtype: jnp.asarray would cost more than the scan
        out = self._run(np.asarray(x, self.dtype), us, hs)
        return np.asarray(out, dtype=float)


class DelayEstimator:
    """Which measurement delay explains the measured velocity changes best.

    Args:
        params: the controller's model (Python floats).
        candidates: the delays considered [s], ascending.
        memory: forgetting time of the summed squared errors [s].
        coulomb: whether the model's Coulomb terms are evaluated.
    """

    def __init__(
        self, params: ModelParams, candidates: Sequence[float], memory: float, coulomb: bool
    ) -> None:
        self.params = params
        self.candidates = np.asarray(candidates, dtype=float)
        self.memory = float(memory)
        self.coulomb = coulomb
        self.reset()

    def reset(self) -> None:
        """Forget all evidence."""
        self.errors = np.zeros(len(self.candidates))
        self.updates = 0
        self.restart()

    def restart(self) -> None:
        """Forget the previous measurement (a gap in the calls), keep the evidence."""
        self._prev: tuple[float, np.ndarray, np.ndarray, np.ndarray] | None = None

    @property
    def delay(self) -> float:
        """The current estimate [s] (the smallest candidate before any evidence)."""
        return float(self.candidates[int(np.argmin(self.errors))])

    def update(self, x: Sequence[float], t: float, history: TorqueHistory) -> float:
        """Feed the raw measurement ``x`` ``(4,)`` of call time ``t``; returns the estimate [s]."""
        x = np.asarray(x, dtype=float)
        a0, G = acceleration_affine(self.params, x, self.coulomb)
        if self._prev is not None:
            t0, x0, a00, G0 = self._prev
            h = t - t0
            if h > 0.0:
                # the torque that acted over the interval if the delay were d_j (the hold
                # of the torque sent at or before t0 - d_j; TIME_TOL absorbs the rounding
                # of accumulated call times)
                U = history.torques_at(t0 - self.candidates + TIME_TOL)  # (J, 2)
                pred = 0.5 * h * ((a00 + a0)[None, :] + U @ (G0 + G).T)  # (J, 2)
                err = np.sum((x[2:] - x0[2:] - pred) ** 2, axis=1)
                # forget only as fast as new evidence comes in: while the candidates
                # predict alike (a steady torque: balancing) the old evidence is kept
                spread = float(np.max(pred.max(axis=0) - pred.min(axis=0)))
                weight = min(1.0, (spread / EXCITATION) ** 2)
                self.errors = self.errors * math.exp(-weight * h / self.memory) + err
                self.updates += 1
        self._prev = (float(t), x, a0, G)
        return self.delay


class StateEstimator:
    """Velocity filter and delay compensation for one controller (see the module docstring).

    Args:
        params: the controller's model.
        delay: measurement delay to compensate [s] (0: none); with ``delay_estimate``
            the value used until the first estimate.
        velocity_filter: ``none`` | ``lowpass`` | ``observer``.
        velocity_gain: blend gain ``g`` in ``(0, 1]`` per call (1: the measurement).
        position_gain: ``k`` in ``[0, 1]``: the observer's prior velocity corrected by
            ``k`` times the position innovation over the interval (0: none; needs
            ``velocity_filter='observer'``).
        reset_gap: a call gap longer than this [s] (or time running backwards) starts afresh.
        delay_estimate: estimate the delay online (``DelayEstimator``) among
            ``0, delay_step, ..., delay_max`` [s], forgetting over ``delay_memory`` [s].
        dtype: JAX dtype of the delay prediction (``Propagator``; the filters run in
            Python floats).
    """

    def __init__(
        self,
        params: ModelParams,
        *,
        delay: float = 0.0,
        velocity_filter: str = "none",
        velocity_gain: float = 1.0,
        position_gain: float = 0.0,
        reset_gap: float = 0.02,
        delay_estimate: bool = False,
        delay_max: float = 0.05,
        delay_step: float = 0.002,
        delay_memory: float = 1.0,
        dtype: Any = jnp.float32,
    ) -> None:
        if velocity_filter not in VELOCITY_FILTERS:
            raise ValueError(
                f"unknown velocity filter {velocity_filter!r}: choose one of "
                f"{', '.join(VELOCITY_FILTERS)}"
            )
        if not (math.isfinite(delay) and delay >= 0.0):
            raise ValueError(f"delay must be a non-negative number of seconds, got {delay}")
        if not 0.0 < velocity_gain <= 1.0:
            raise ValueError(f"velocity_gain must lie in (0, 1], got {velocity_gain}")
        if not 0.0 <= position_gain <= 1.0:
            raise ValueError(f"position_gain must lie in [0, 1], got {position_gain}")
        if position_gain > 0.0 and velocity_filter != "observer":
            raise ValueError(
                f"position_gain corrects the observer's prediction: it needs velocity_filter "
                f"'observer', not {velocity_filter!r}"
            )
        if not reset_gap > 0.0:
            raise ValueError(f"reset_gap must be positive, got {reset_gap}")
        if delay_estimate and not (delay_step > 0.0 and delay_max >= delay and delay_memory > 0):
            raise ValueError(
                "delay estimation needs delay_step > 0, delay_memory > 0 and delay_max >= delay, "
                f"got {delay_step}, {delay_memory}, {delay_max} (delay {delay})"
            )
        self.params = params.as_floats()
        self.coulomb = bool(self.params.cf1 != 0.0 or self.params.cf2 != 0.0)
        self.delay = float(delay)
        self.velocity_filter = velocity_filter
        self.gain = float(velocity_gain)
        self.position_gain = float(position_gain)
        self.reset_gap = float(reset_gap)
        self.delay_estimator: DelayEstimator | None = None
        window = self.delay
        if delay_estimate:
            n = math.floor(delay_max / delay_step + 1e-9)
            self.delay_estimator = DelayEstimator(
                self.params, [delay_step * i for i in range(n + 1)], delay_memory, self.coulomb
            )
            window = delay_max
        self.initial_delay = self.delay
        #: the jitted delay prediction, compiled for the pieces of a 2 ms loop (None
        #: without a delay: the observer's one interval runs in Python floats)
        self.propagator: Propagator | None = None
        if window > 0.0:
            self.propagator = Propagator(self.params, self.coulomb, dtype)
            self.propagator.compile(math.ceil(window / 0.002) + 2)
        # the observer looks one call interval further back than the delay window
        self.history = TorqueHistory(window + self.reset_gap)
        self.reset()

    @property
    def active(self) -> bool:
        """False when the estimator passes measurements through unchanged."""
        return (
            self.delay > 0.0
            or self.delay_estimator is not None
            or (self.velocity_filter != "none" and self.gain < 1.0)
            or self.position_gain > 0.0
        )

    def reset(self) -> None:
        """Start afresh (the controller's ``reset``): the delay estimate too."""
        if self.delay_estimator is not None:
            self.delay_estimator.reset()
            self.delay = self.initial_delay
        self.restart()

    def restart(self) -> None:
        """After a gap in the calls: forget the measurements and torques, keep the delay."""
        self.history.clear()
        if self.delay_estimator is not None:
            self.delay_estimator.restart()
        self._t_last: float | None = None  # time of the last call
        self._tau: float | None = None  # measurement time of the last filtered state
        self._x: list[float] | None = None  # the last filtered measurement

    def set_model(self, params: ModelParams) -> None:
        """Predict with ``params`` from now on (the observer and the delay estimate; the
        delay prediction's compiled model stays the one it was built with)."""
        self.params = params.as_floats()
        if self.delay_estimator is not None:
            self.delay_estimator.params = self.params

    @property
    def measurement(self) -> tuple[float, list[float]] | None:
        """``(tau, x)``: the last filtered measurement and its time (before the delay
        prediction); ``None`` before the first call after a (re)start."""
        if self._tau is None or self._x is None:
            return None
        return self._tau, self._x

    def propagate(self, x: Sequence[float], t0: float, t1: float) -> list[float]:
        """The model's state at ``t1`` from ``x`` at ``t0`` under the torques sent."""
        z = [float(v) for v in x]
        for u, h in self.history.pieces(t0, t1):
            z = rk4(self.params, z, u, h, self.coulomb)
        return z

    def estimate(self, x: Any, t: float) -> np.ndarray:
        """The state estimate ``(4,)`` at call time ``t`` from the measurement ``x`` ``(4,)``."""
        x = [float(v) for v in np.asarray(x, dtype=float)]
        t = float(t)
        if self._t_last is not None and not 0.0 <= t - self._t_last <= self.reset_gap:
            self.restart()
        if self.delay_estimator is not None:
            self.delay_estimator.update(x, t, self.history)
            if self.delay_estimator.updates:
                self.delay = self.delay_estimator.delay
        tau = t - self.delay
        if self.velocity_filter == "none" or self._x is None or self._tau is None:
            filtered = x
        else:
            if self.velocity_filter == "observer":
                prior = self.propagate(self._x, self._tau, tau)
                h = tau - self._tau
                assert self._t_last is not None
                if self.position_gain > 0.0 and h > 0.0 and abs(h - (t - self._t_last)) < TIME_TOL:
                    k = self.position_gain / h
                    dv = [k * wrap_angle(x[i] - prior[i]) for i in (0, 1)]
                    prior = [*prior[:2], prior[2] + dv[0], prior[3] + dv[1]]
            else:
                prior = self._x
            g = self.gain
            filtered = x[:2] + [prior[i] + g * (x[i] - prior[i]) for i in (2, 3)]
        self._x, self._tau, self._t_last = filtered, tau, t
        if tau < t:  # a delay (fixed or estimated) > 0: the propagator exists
            assert self.propagator is not None
            return self.propagator(filtered, self.history.pieces(tau, t))
        return np.asarray(filtered, dtype=float)

    def record(self, t: float, u: Any) -> None:
        """The torque ``u`` ``(2,)`` [Nm] returned at call time ``t``."""
        self.history.record(t, np.asarray(u, dtype=float))


__all__ = [
    "VELOCITY_FILTERS",
    "DelayEstimator",
    "Propagator",
    "StateEstimator",
    "TorqueHistory",
    "acceleration_affine",
    "noise_gain",
    "rk4",
]
