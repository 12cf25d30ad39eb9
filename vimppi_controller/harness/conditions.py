"""What happens between the plant and the controller: noise, delay, motor response, pulses.

The official ``Simulator.controller_step`` (``simulation/simulation.py`` of the
RealAIGym ``double_pendulum`` package) does, per step of ``dt``::

    x_meas = x_values[max(-n_delay, -len)]    # delay "posvel" (n_delay = int(delay/dt) + 1);
                                               # "vel": only the velocities are delayed
    x_meas = normal(x_meas, meas_noise_sigmas) # measurement noise
    u      = controller.get_control_output(x=x_meas, t=t)
    nu     = last + u_responsiveness * (u - last)   # last: the previously *applied* torque
    nu     = normal(nu, u_noise_sigmas)              # torque noise
    nu     = clip(nu, -torque_limit, torque_limit)   # the plant's limits
    nu    += perturbation[:, int(t / dt)]            # torque pulses, after the clip
    x      = x + dt * rk4(x, nu);  t += dt;  record(t, x, nu)

``Conditions`` describes one such setting as frozen data; the simulator
(``Simulator.simulate(..., conditions=...)``) applies it in exactly that
order. Upstream draws its noise from NumPy's unseeded global generator; here
every random part comes from ``noise_seed`` (a ``numpy.random.Generator``), so a
run can be reproduced and resumed. ``Conditions()`` is the ideal plant of the
simulation stage (no noise, no delay, responsiveness 1, no pulses).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: Delay modes of the official simulator.
DELAY_MODES: tuple[str, ...] = ("None", "vel", "posvel")


def _floats(values: Sequence[float], n: int, name: str) -> tuple[float, ...]:
    out = tuple(float(v) for v in np.asarray(values, dtype=float).reshape(-1))
    if len(out) != n:
        raise ValueError(f"{name} needs {n} values, got {values!r}")
    if any(not math.isfinite(v) or v < 0.0 for v in out):
        raise ValueError(f"{name} must be finite and non-negative, got {values!r}")
    return out


@dataclass(frozen=True)
class Conditions:
    """Imperfections of one simulated run (all off by default).

    Attributes:
        meas_noise_sigmas: std of Gaussian noise on the measured
            ``[q1, q2, dq1, dq2]`` ``(4,)`` [rad, rad, rad/s, rad/s].
        delay: measurement delay [s]; the controller sees the state
            ``int(delay / dt)`` steps old (the oldest recorded one early on).
        delay_mode: ``"None"``, ``"vel"`` (only velocities delayed) or ``"posvel"``.
        u_noise_sigmas: std of Gaussian noise on the applied torques ``(2,)`` [Nm].
        u_responsiveness: motor response factor: applied torque
            ``last + u_responsiveness (u - last)``.
        perturbation: ``(2, M)`` torque pulses [Nm] added after the clip, one
            column per simulation step (``int(t / dt)``); ``None`` for none.
        noise_seed: seed of the generator for the noise; required when a
            noise sigma is non-zero.
    """

    meas_noise_sigmas: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)
    delay: float = 0.0
    delay_mode: str = "None"
    u_noise_sigmas: tuple[float, ...] = (0.0, 0.0)
    u_responsiveness: float = 1.0
    perturbation: np.ndarray | None = field(default=None, compare=False, repr=False)
    noise_seed: int | None = None

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "meas_noise_sigmas", _floats(self.meas_noise_sigmas, 4, "meas_noise_sigmas")
        )
        object.__setattr__(
            self, "u_noise_sigmas", _floats(self.u_noise_sigmas, 2, "u_noise_sigmas")
        )
        if self.delay_mode not in DELAY_MODES:
            raise ValueError(
                f"unknown delay_mode {self.delay_mode!r}: choose one of {', '.join(DELAY_MODES)}"
            )
        if not (math.isfinite(self.delay) and self.delay >= 0.0):
            raise ValueError(f"delay must be a non-negative number of seconds, got {self.delay!r}")
        if not math.isfinite(self.u_responsiveness):
            raise ValueError(f"u_responsiveness must be finite, got {self.u_responsiveness!r}")
        if self.perturbation is not None:
            pert = np.array(self.perturbation, dtype=float)  # a copy: frozen below
            if pert.ndim != 2 or pert.shape[0] != 2 or not np.all(np.isfinite(pert)):
                raise ValueError(
                    f"perturbation must be a finite (2, steps) array, got shape {pert.shape}"
                )
            pert.setflags(write=False)
            object.__setattr__(self, "perturbation", pert)
        if self.noisy and self.noise_seed is None:
            raise ValueError(
                "noise needs an explicit noise_seed, so that the run can be reproduced"
            )

    @property
    def noisy(self) -> bool:
        """Whether any noise sigma is non-zero."""
        return any(self.meas_noise_sigmas) or any(self.u_noise_sigmas)

    @property
    def ideal(self) -> bool:
        """No noise, no delay, responsiveness 1, no pulses: the simulation stage's plant."""
        return (
            not self.noisy
            and (self.delay_mode == "None" or self.delay == 0.0)
            and self.u_responsiveness == 1.0
            and self.perturbation is None
        )

    def delay_steps(self, dt: float) -> int:
        """Steps between the state the controller sees and the current one (0: none)."""
        if self.delay_mode == "None":
            return 0
        return int(self.delay / dt)

    def noise(self, steps: int) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Pre-drawn noise for ``steps`` steps: ``(steps, 4)`` measurement, ``(steps, 2)`` torque.

        ``None`` where the sigmas are all zero. The measurement noise is drawn
        first, then the torque noise, from ``numpy.random.default_rng(noise_seed)``.
        """
        if not self.noisy:
            return None, None
        rng = np.random.default_rng(self.noise_seed)
        meas = rng.standard_normal((steps, 4)) * np.asarray(self.meas_noise_sigmas)
        torque = rng.standard_normal((steps, 2)) * np.asarray(self.u_noise_sigmas)
        return (
            meas if any(self.meas_noise_sigmas) else None,
            torque if any(self.u_noise_sigmas) else None,
        )


def gaussian_pulses(
    t_final: float,
    dt: float,
    mu: Any,
    sigma: Any,
    amplitude: Any,
) -> np.ndarray:
    """Torque pulses ``(2, M)`` [Nm]: per joint a sum of ``a exp(-(t - mu)^2 / (2 sigma^2))``.

    ``t = arange(0, t_final, dt)`` (``M`` steps, as the official
    ``get_gaussian_perturbation_array``); ``mu``, ``sigma``, ``amplitude`` are
    ``(2, n)`` [s, s, Nm].
    """
    t = np.arange(0.0, t_final, dt)
    mu, sigma, amplitude = (
        np.asarray(a, dtype=float).reshape(2, -1) for a in (mu, sigma, amplitude)
    )
    out = np.zeros((2, len(t)))
    for j in range(2):
        pulses = [
            amplitude[j, i] * np.exp(-np.power(t - mu[j, i], 2.0) / (2 * sigma[j, i] ** 2.0))
            for i in range(mu.shape[1])
        ]
        if pulses:
            out[j] = np.sum(pulses, axis=0)
    return out


def random_pulses(
    rng: np.random.Generator,
    t_final: float,
    dt: float,
    n_per_joint: int = 3,
    min_t_dist: float = 1.0,
    sigma_minmax: Sequence[float] = (0.05, 0.1),
    amplitude_minmax: Sequence[float] = (0.5, 5.0),
) -> tuple[np.ndarray, dict[str, list[list[float]]]]:
    """Random pulses as the official ``get_random_gauss_perturbation_array`` draws them.

    ``2 n`` centres at least ``min_t_dist`` apart (each ``min_t_dist + U(0, 1) w``
    after the previous, ``w = (t_final - (2n + 1) min_t_dist) / 2n``), shuffled and
    split over the two joints; widths uniform in ``sigma_minmax`` [s]; amplitudes
    uniform in ``+-(amplitude_minmax[1] - amplitude_minmax[0])`` pushed away from
    zero by ``amplitude_minmax[0]`` [Nm]. Same distribution, drawn from ``rng``.

    Returns:
        ``(pulses (2, M), {"mu", "sigma", "amplitude"})`` (the latter ``(2, n)`` lists).
    """
    n = 2 * int(n_per_joint)
    wiggle = (t_final - (n + 1) * min_t_dist) / n
    mu: list[float] = []
    for i in range(n):
        start = min_t_dist if i == 0 else mu[-1] + min_t_dist
        mu.append(start + rng.random() * wiggle)
    mu_arr = np.asarray(mu)
    rng.shuffle(mu_arr)
    mu_arr = mu_arr.reshape(2, int(n_per_joint))
    lo, hi = float(sigma_minmax[0]), float(sigma_minmax[1])
    sigma = lo + rng.random((2, int(n_per_joint))) * (hi - lo)
    a_lo, a_hi = float(amplitude_minmax[0]), float(amplitude_minmax[1])
    amp = rng.uniform(-(a_hi - a_lo), a_hi - a_lo, size=(2, int(n_per_joint)))
    amp += a_lo * np.sign(amp)
    pulses = gaussian_pulses(t_final, dt, mu_arr, sigma, amp)
    return pulses, {"mu": mu_arr.tolist(), "sigma": sigma.tolist(), "amplitude": amp.tolist()}
