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
* **Delay compensation** (``delay`` [s]): the (filtered) measurement is predicted
  forward from ``t - d`` to ``t`` with the model and the torques sent in that window,
  each held from its call to the next (the plant's zero-order hold), so that the
  planner plans from an estimate of the present state.

Both predictions integrate the model with classic RK4, one step per piece of
constant torque, in Python floats (a handful of model evaluations per call, no
compilation). Before the first call, and across a gap in the call times longer
than ``reset_gap`` (a reset of the perturbation wrapper, a new episode), no
torque is known: the window is integrated with zero torque, which is what the
harness applies before the first call.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from typing import Any

import numpy as np

from vimppi_controller import model as m
from vimppi_controller.model import ModelParams

#: Names of ``estimator.velocity_filter``.
VELOCITY_FILTERS: tuple[str, ...] = ("none", "lowpass", "observer")


def noise_gain(gain: float) -> float:
    """Steady-state std ratio ``sqrt(g / (2 - g))`` of ``v = v + g (v_meas - v)`` for white noise."""
    return math.sqrt(gain / (2.0 - gain))


def rk4(p: ModelParams, x: Sequence[float], u: Sequence[float], h: float, coulomb: bool) -> list[float]:
    """One RK4 step of length ``h`` [s] of the model ``p`` (Python floats), torque ``u`` held."""

    def f(z: Sequence[float]) -> tuple[float, float, float, float]:
        return m.xdot_terms(p, z[0], z[1], z[2], z[3], u[0], u[1], math, coulomb)

    k1 = f(x)
    k2 = f([a + 0.5 * h * k for a, k in zip(x, k1, strict=True)])
    k3 = f([a + 0.5 * h * k for a, k in zip(x, k2, strict=True)])
    k4 = f([a + h * k for a, k in zip(x, k3, strict=True)])
    return [
        a + h / 6.0 * (b + 2.0 * c + 2.0 * d + e)
        for a, b, c, d, e in zip(x, k1, k2, k3, k4, strict=True)
    ]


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


class StateEstimator:
    """Velocity filter and delay compensation for one controller (see the module docstring).

    Args:
        params: the controller's model.
        delay: measurement delay to compensate [s] (0: none).
        velocity_filter: ``none`` | ``lowpass`` | ``observer``.
        velocity_gain: blend gain ``g`` in ``(0, 1]`` per call (1: the measurement).
        reset_gap: a call gap longer than this [s] (or time running backwards) starts afresh.
    """

    def __init__(
        self,
        params: ModelParams,
        *,
        delay: float = 0.0,
        velocity_filter: str = "none",
        velocity_gain: float = 1.0,
        reset_gap: float = 0.02,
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
        if not reset_gap > 0.0:
            raise ValueError(f"reset_gap must be positive, got {reset_gap}")
        self.params = params.as_floats()
        self.coulomb = bool(self.params.cf1 != 0.0 or self.params.cf2 != 0.0)
        self.delay = float(delay)
        self.velocity_filter = velocity_filter
        self.gain = float(velocity_gain)
        self.reset_gap = float(reset_gap)
        # the observer looks one call interval further back than the delay window
        self.history = TorqueHistory(self.delay + self.reset_gap)
        self.reset()

    @property
    def active(self) -> bool:
        """False when the estimator passes measurements through unchanged."""
        return self.delay > 0.0 or (self.velocity_filter != "none" and self.gain < 1.0)

    def reset(self) -> None:
        self.history.clear()
        self._t_last: float | None = None  # time of the last call
        self._tau: float | None = None  # measurement time of the last filtered state
        self._x: list[float] | None = None  # the last filtered measurement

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
            self.reset()
        tau = t - self.delay
        if self.velocity_filter == "none" or self._x is None or self._tau is None:
            filtered = x
        else:
            if self.velocity_filter == "observer":
                prior = self.propagate(self._x, self._tau, tau)
            else:
                prior = self._x
            g = self.gain
            filtered = x[:2] + [prior[i] + g * (x[i] - prior[i]) for i in (2, 3)]
        self._x, self._tau, self._t_last = filtered, tau, t
        out = self.propagate(filtered, tau, t) if self.delay > 0.0 else filtered
        return np.asarray(out, dtype=float)

    def record(self, t: float, u: Any) -> None:
        """The torque ``u`` ``(2,)`` [Nm] returned at call time ``t``."""
        self.history.record(t, np.asarray(u, dtype=float))


__all__ = ["VELOCITY_FILTERS", "StateEstimator", "TorqueHistory", "noise_gain", "rk4"]
