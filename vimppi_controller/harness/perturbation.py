"""The perturbation wrapper of the simulation stage (upstream ``GlobalPolicyTestingControllerV2``).

At construction the wrapper draws its schedule (SPEC section 3)::

    random_states = uniform(0, 2 pi, (10 n + 1, 4)) - pi;  random_states[:, 2:] *= 0
    reset_times   = linspace(T / (n + 1), T - T / (n + 1), n) + 2 (rand(n) - 0.5)

from ``numpy.random.RandomState(seed)`` in that order, which reproduces the
official wrapper created right after ``np.random.seed(seed)``. During a run it
enters *reset mode* at the first call with ``t >= reset_times[k]``: a PID
(kp 10, ki 0.1, kd 1.0, its own ``dt = 0.001``, no angle wrapping, output
clipped to the plant limits) drives the joints toward ``random_states[k]``,
with gravity compensation ``-G(x)`` added on both motors. Reset mode ends at the
first call where it has lasted more than ``reset_length``; that call already
goes to the wrapped controller. The wrapped controller is not called during
reset mode, so it sees a jump in ``t``. Only its ``get_control_output_(x, t)``
(the underscore hook) is called, as upstream does.

Quirks kept for bit-compatibility: the PID's error history (I and D terms) is
never cleared, so it carries over from one reset to the next (the first D term
of every reset is a large jump, clipped); the I term is ``ki * np.sum(errors) * dt``
with NumPy's pairwise summation.

Limit handling (off in the simulation stage; the hardware stage passes
``pos_limit=3.5 pi`` and ``vel_limit=20``): a state beyond the limits outside
reset mode starts an extra reset toward the next unused state of the pool
(states ``n ... 10 n``), and ``pid_pos_contribution_limit`` clips the PID's P
term. The upstream source of that newer behaviour was not available to us;
it only matters when limits are set.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vimppi_controller import model as m
from vimppi_controller.abstract_controller import AbstractController
from vimppi_controller.harness.simulator import FloatParams
from vimppi_controller.model import ModelParams

#: Simulation-stage settings.
N_DISTURBANCES = 15
RESET_LENGTH = 0.2
T_MAX = 60.0
PID_GAINS = (10.0, 0.1, 1.0)
PID_DT = 0.001


@dataclass(frozen=True)
class PerturbationSchedule:
    """The random part of a perturbation run.

    Attributes:
        reset_times: ``(n,)`` scheduled reset times [s].
        reset_states: ``(10 n + 1, 4)`` PID targets [rad, rad, rad/s, rad/s]
            (velocities are zero); reset ``k`` drives toward ``reset_states[k]``.
    """

    reset_times: np.ndarray
    reset_states: np.ndarray


def draw_schedule(
    seed: int | np.random.RandomState,
    n_disturbances: int = N_DISTURBANCES,
    t_max: float = T_MAX,
) -> PerturbationSchedule:
    """Draw the schedule in the official order.

    Args:
        seed: integer seed (a fresh ``RandomState(seed)``) or a ``RandomState``.
        n_disturbances: number of scheduled resets ``n``.
        t_max: run length ``T`` [s] the reset times are spread over.
    """
    if isinstance(seed, np.random.RandomState):
        rng = seed
    elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        rng = np.random.RandomState(int(seed))
    else:
        raise TypeError(f"seed must be an integer or a numpy RandomState, got {seed!r}")
    n = int(n_disturbances)
    if n < 0:
        raise ValueError(f"n_disturbances must be >= 0, got {n_disturbances!r}")
    states = rng.uniform(0.0, 2.0 * np.pi, (10 * n + 1, 4)) - np.pi
    states[:, 2:] *= 0.0  # zero velocities (keeps the sign of zero, as upstream)
    t_max = float(t_max)
    times = np.linspace(t_max / (n + 1), t_max - t_max / (n + 1), n) + 2.0 * (rng.rand(n) - 0.5)
    return PerturbationSchedule(reset_times=times, reset_states=states)


class ResetPID:
    """Upstream ``PointPIDController`` (``modulo_angles=False``) on floats.

    ``u_i = clip(kp e_i + ki sum(e_i) dt + kd (e_i[-1] - e_i[-2]) / dt)`` with
    ``e = goal[:2] - q``; the D term is zero until more than two errors are
    stored. The error history is kept until ``clear()``; the wrapper never
    clears it (upstream behaviour).
    """

    def __init__(
        self,
        kp: float = PID_GAINS[0],
        ki: float = PID_GAINS[1],
        kd: float = PID_GAINS[2],
        dt: float = PID_DT,
        torque_limit: Sequence[float] = (6.0, 6.0),
        pos_contribution_limit: Sequence[float] = (math.inf, math.inf),
    ) -> None:
        self.kp, self.ki, self.kd, self.dt = float(kp), float(ki), float(kd), float(dt)
        self.torque_limit = (float(torque_limit[0]), float(torque_limit[1]))
        self.pos_contribution_limit = (
            float(pos_contribution_limit[0]),
            float(pos_contribution_limit[1]),
        )
        self.goal = (math.pi, 0.0)
        self.clear()

    def clear(self) -> None:
        """Forget the error history (upstream ``init_``)."""
        self._e1 = np.empty(1024)
        self._e2 = np.empty(1024)
        self._n = 0

    @property
    def errors(self) -> np.ndarray:
        """Stored position errors ``(n, 2)`` [rad]."""
        return np.stack([self._e1[: self._n], self._e2[: self._n]], -1)

    def set_goal(self, x: Sequence[float]) -> None:
        """Target state ``[q1, q2, ...]``; only the angles are used."""
        self.goal = (float(x[0]), float(x[1]))

    def __call__(self, q1: float, q2: float) -> tuple[float, float]:
        """Torques ``(u1, u2)`` [Nm] for joint angles ``q1, q2`` [rad]."""
        e1 = self.goal[0] - q1
        e2 = self.goal[1] - q2
        n = self._n
        if n == len(self._e1):
            self._e1 = np.concatenate([self._e1, np.empty(n)])
            self._e2 = np.concatenate([self._e2, np.empty(n)])
        self._e1[n] = e1
        self._e2[n] = e2
        n += 1
        self._n = n
        l1, l2 = self.pos_contribution_limit
        p1 = min(max(self.kp * e1, -l1), l1)
        p2 = min(max(self.kp * e2, -l2), l2)
        # NumPy's pairwise sum over a contiguous buffer, as upstream's np.sum(list)
        i1 = self.ki * float(np.sum(self._e1[:n])) * self.dt
        i2 = self.ki * float(np.sum(self._e2[:n])) * self.dt
        if n > 2:
            d1 = self.kd * (e1 - float(self._e1[n - 2])) / self.dt
            d2 = self.kd * (e2 - float(self._e2[n - 2])) / self.dt
        else:
            d1 = d2 = 0.0
        t1, t2 = self.torque_limit
        return min(max(p1 + i1 + d1, -t1), t1), min(max(p2 + i2 + d2, -t2), t2)


class PerturbationWrapper(AbstractController):  # type: ignore[misc, valid-type]
    """Random resets around any controller: the simulation-stage protocol.

    Plugs into the simulator like the official wrapper: the simulator calls
    ``get_control_output(x, t)``; the wrapper calls the wrapped controller's
    ``get_control_output_(x, t)`` outside reset mode and forwards ``init_``,
    ``set_goal``, ``set_start``, ``reset_``, ``save_``, ``set_parameters``,
    ``get_forecast`` and ``get_init_trajectory``.

    Args:
        controller: the wrapped controller (an ``AbstractController``).
        seed: schedule seed (int or ``RandomState``); ignored if ``schedule``.
        schedule: a ready ``PerturbationSchedule`` instead of a seed.
        n_disturbances: scheduled resets (15 in the simulation stage).
        t_max: run length the reset times are spread over [s].
        reset_length: reset mode lasts until more than this has passed [s].
        params: plant model for the gravity compensation and the PID limits;
            default ``model.plant_params()`` (both motors, [6, 6] Nm).
        kp, ki, kd, pid_dt: PID gains and the PID's own time step [s].
        pos_limit: |q| [rad] beyond which a reset is forced (``None``: off).
        vel_limit: |dq| [rad/s] beyond which a reset is forced (``None``: off).
        pid_pos_contribution_limit: clip of the PID's P term per joint [Nm].
        shift_after_limit_reset: a limit-forced reset pushes every later scheduled
            reset back by ``reset_length`` (the time it took), as the ICRA 2025 wrapper
            does (SPEC section 10).
        goal: accepted for signature compatibility; unused, as upstream.
    """

    def __init__(
        self,
        controller: Any,
        seed: int | np.random.RandomState | None = None,
        *,
        schedule: PerturbationSchedule | None = None,
        n_disturbances: int = N_DISTURBANCES,
        t_max: float = T_MAX,
        reset_length: float = RESET_LENGTH,
        params: ModelParams | None = None,
        kp: float = PID_GAINS[0],
        ki: float = PID_GAINS[1],
        kd: float = PID_GAINS[2],
        pid_dt: float = PID_DT,
        pos_limit: float | None = None,
        vel_limit: float | None = None,
        pid_pos_contribution_limit: Sequence[float] = (math.inf, math.inf),
        shift_after_limit_reset: bool = False,
        goal: Sequence[float] = (math.pi, 0.0, 0.0, 0.0),
    ) -> None:
        super().__init__()
        if schedule is None:
            if seed is None:
                raise ValueError(
                    "give a seed (int) or a schedule: a perturbation run must be reproducible"
                )
            schedule = draw_schedule(seed, n_disturbances, t_max)
        self.controllers = controller
        self.schedule = schedule
        self.n_disturbances = len(schedule.reset_times)
        self.t_max = float(t_max)
        self.reset_length = float(reset_length)
        self.goal = np.asarray(goal, dtype=float)
        self.params = m.plant_params() if params is None else params
        self._grav_p = FloatParams(self.params)
        self.pos_limit = math.inf if pos_limit is None else float(pos_limit)
        self.vel_limit = math.inf if vel_limit is None else float(vel_limit)
        self._limits_on = self.pos_limit < math.inf or self.vel_limit < math.inf
        self.shift_after_limit_reset = bool(shift_after_limit_reset)
        self.pid_controller = ResetPID(
            kp, ki, kd, pid_dt, self._grav_p.torque_limit, pid_pos_contribution_limit
        )
        self._restart()

    def _restart(self) -> None:
        # the official wrapper appends inf so the schedule index never runs out
        self._times = [float(v) for v in self.schedule.reset_times] + [math.inf]
        self.reset_mode = False
        self.use_gravity_compensation = False
        self.reset_timer = 0.0
        self.reset_counter = 0  # resets started (index into reset_states)
        self.schedule_counter = 0  # scheduled resets started (index into reset_times)
        self._extra_counter = 0  # limit-forced resets started
        self.last_t = 0.0
        self._intervals: list[list[Any]] = []
        self.reset_causes: list[str] = []
        self.inner_latencies: list[float] = []
        self.pid_controller.clear()

    # -- what a run produces ---------------------------------------------------------
    @property
    def disturbance_intervals(self) -> list[tuple[float, float | None]]:
        """``(start, end)`` of every reset [s]: ``start`` is the first reset-mode
        call, ``end`` the first call back in the wrapped controller (``None``
        while a reset is still running)."""
        return [(a, b) for a, b in self._intervals]

    @disturbance_intervals.setter
    def disturbance_intervals(self, intervals: Sequence[Sequence[float | None]]) -> None:
        """Replace the recorded intervals. The official ``AbstractController.__init__``
        assigns ``[]`` here, so this name must accept assignment."""
        self._intervals = [[start, end] for start, end in intervals]

    # -- the control law -------------------------------------------------------------
    def _start_reset(self, target_index: int, t: float, cause: str) -> None:
        states = self.schedule.reset_states
        if target_index >= len(states):
            raise RuntimeError(
                f"the perturbation schedule has only {len(states)} reset states and all "
                "are used: the controller keeps violating the limits"
            )
        self.reset_mode = True
        self.pid_controller.set_goal(states[target_index])
        self.reset_counter += 1
        self.reset_timer = 0.0
        self.use_gravity_compensation = True
        self._intervals.append([t, None])
        self.reset_causes.append(cause)

    def _control(self, x: Any, t: float) -> tuple[float, float]:
        """Torques of this call as floats, without gravity compensation."""
        t = float(t)
        if not self.reset_mode:
            if t >= self._times[self.schedule_counter]:
                self._start_reset(self.schedule_counter, t, "schedule")
                self.schedule_counter += 1
            elif self._limits_on and (
                abs(x[0]) > self.pos_limit
                or abs(x[1]) > self.pos_limit
                or abs(x[2]) > self.vel_limit
                or abs(x[3]) > self.vel_limit
            ):
                self._start_reset(self.n_disturbances + self._extra_counter, t, "limit")
                self._extra_counter += 1
                if self.shift_after_limit_reset:
                    for k in range(self.schedule_counter, self.n_disturbances):
                        self._times[k] += self.reset_length
        if self.reset_mode and self.reset_timer > self.reset_length:
            self.reset_mode = False
            self.use_gravity_compensation = False
            self._intervals[-1][1] = t
        if self.reset_mode:
            u1, u2 = self.pid_controller(float(x[0]), float(x[1]))
            self.reset_timer += t - self.last_t
        else:
            c0 = time.perf_counter()
            u = self.controllers.get_control_output_(x, t)
            self.inner_latencies.append(time.perf_counter() - c0)
            u1 = float(u[0])
            u2 = float(u[1])
        self.last_t = t
        return u1, u2

    def get_control_output_(self, x: Any, t: float | None = None) -> np.ndarray:
        """Torques ``(2,)`` [Nm] before gravity compensation (upstream hook)."""
        return np.array(self._control(x, 0.0 if t is None else t))

    def control_output_floats(self, x: Any, t: float) -> tuple[float, float]:
        """``get_control_output`` as two floats (the simulator's fast path)."""
        u1, u2 = self._control(x, t)
        if self.use_gravity_compensation:
            g1, g2 = m.gravity_terms(self._grav_p, float(x[0]), float(x[1]), math)
            u1 = u1 - g1
            u2 = u2 - g2
        return u1, u2

    def get_control_output(self, x: Any, t: float | None = None) -> np.ndarray:
        """What the simulator calls: the hook plus ``-G(x)`` during reset mode.

        Equivalent to the official base-class path with an identity filter and
        no friction compensation (the simulation-stage wrapper's setup); the
        wrapper's own logs are not kept. Returns torques ``(2,)`` [Nm].
        """
        return np.array(self.control_output_floats(x, 0.0 if t is None else t))

    # -- forwarded hooks (upstream forwards exactly these) ---------------------------
    def init_(self) -> None:
        """Start a fresh run (counters, intervals, PID history) and init the wrapped one."""
        self._restart()
        self.controllers.init_()

    def set_parameters(self, controller_pars: Sequence[Any]) -> None:
        self.controllers.set_parameters(*controller_pars)

    def set_start(self, x: Any) -> None:
        self.controllers.set_start(x)

    def set_goal(self, x: Any) -> None:
        self.controllers.set_goal(x)

    def save_(self, save_dir: str | Path) -> None:
        self.controllers.save_(save_dir)

    def reset_(self) -> None:
        self.controllers.reset_()

    def get_forecast(self) -> Any:
        return self.controllers.get_forecast()

    def get_init_trajectory(self) -> Any:
        return self.controllers.get_init_trajectory()
