"""The competitions' hardware control loop, run on the twin instead of the robot.

The real loop (upstream ``run_experiment`` of ``hardware_control_loop_tmotors.py``,
SPEC section 10) does, at every step ``k``::

    x   = the state from the previous step's motor replies
    u   = controller.get_control_output(x, t)        # t: sum of measured loop durations
    u   = clip(u, -tau_limit, tau_limit)             # the loop's safety clip, [6, 6] N m
    reply1 = motor1.send(u[0] + pulse[0])            # each send returns that motor's
    reply2 = motor2.send(u[1] + pulse[1])            #   angle, velocity and torque
    wait until the period has passed since the step started (a slow step makes it late)
    t  += the step's measured duration
    stop if |dq| > 25 rad/s or |q| > 4 pi            # the safety stop

:class:`HardwareLoop` does the same in continuous time on a :class:`TwinModel`:

* the step starts at ``s``; the controller's computation takes ``c`` seconds, either the
  measured wall time of the call (``latency=None``) or a configured number;
* motor 1 gets its command at ``s + c`` and replies ``comm_time`` later, motor 2 gets
  its command at that reply and replies ``comm_time`` after that;
* a motor's torque starts to move toward its new command ``transport_delay`` after the
  send and follows it with the first-order ``lag`` (:func:`lagged_rk4_step`);
* a reply reports the angle ``measurement_delay`` before the reply, quantised as the
  driver reports it, and the velocity from the twin's velocity source: the backward
  difference of the reported angles over the logged step times (IROS 2024) or the
  motor's quantised, saturated estimate (ICRA 2025);
* the next step starts at ``s + max(period, c + 2 comm_time)``;
* between events the plant is integrated with RK4 in sub-steps of at most
  ``max_substep`` seconds.

The trajectory is recorded as the loop records it (row 0: the replies before the loop;
row ``k``: the replies of step ``k`` and the time at its end; ``tau_con[k]``: the
command computed from row ``k``), which is the official ``trajectory.csv`` layout.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vimppi_controller.twin.model import TwinModel, lagged_rk4_step, quantise

#: The ICRA 2025 loop's limits (``leaderboard_score_run.py``): torque clip [N m], safety
#: stop on the measured state.
LOOP_TORQUE_LIMIT = (6.0, 6.0)
SAFETY_VELOCITY_LIMIT = 25.0
SAFETY_POSITION_LIMIT = 4.0 * math.pi
#: Columns of the official hardware ``trajectory.csv`` (IROS 2024 records).
TRAJECTORY_COLUMNS: tuple[str, ...] = (
    "time", "pos_meas1", "pos_meas2", "vel_meas1", "vel_meas2",
    "pos_filt1", "pos_filt2", "vel_filt1", "vel_filt2",
    "tau_con1", "tau_con2", "tau_fric1", "tau_fric2",
    "tau_meas1", "tau_meas2", "tau_pert1", "tau_pert2",
)  # fmt: skip


@dataclass(frozen=True)
class LoopSettings:
    """How the loop runs (the twin says how the robot behaves).

    Attributes:
        period: the controller's period [s] (the entry's ``dt``).
        t_final: run length [s] (the loop runs ``while t < t_final``).
        latency: the controller's computation time [s]; ``None`` charges the measured
            wall time of every call.
        torque_limit: the loop's safety clip per motor [N m].
        safety_velocity_limit, safety_position_limit: the safety stop on the measured
            state [rad/s, rad]; ``inf`` turns it off.
        max_substep: longest RK4 sub-step of the plant [s].
    """

    period: float
    t_final: float = 60.0
    latency: float | None = None
    torque_limit: tuple[float, float] = LOOP_TORQUE_LIMIT
    safety_velocity_limit: float = SAFETY_VELOCITY_LIMIT
    safety_position_limit: float = SAFETY_POSITION_LIMIT
    max_substep: float = 5e-4

    def __post_init__(self) -> None:
        if not (self.period > 0 and math.isfinite(self.period)):
            raise ValueError(f"period must be a positive number of seconds, got {self.period!r}")
        if not self.t_final > 0:
            raise ValueError(f"t_final must be positive, got {self.t_final!r}")
        if self.latency is not None and not (self.latency >= 0 and math.isfinite(self.latency)):
            raise ValueError(
                f"latency must be None (measured) or seconds >= 0, got {self.latency!r}"
            )
        if not self.max_substep > 0:
            raise ValueError(f"max_substep must be positive, got {self.max_substep!r}")

    def to_dict(self) -> dict[str, Any]:
        return {
            "period": self.period,
            "t_final": self.t_final,
            "latency": "measured" if self.latency is None else self.latency,
            "torque_limit": list(self.torque_limit),
            "safety_velocity_limit": self.safety_velocity_limit,
            "safety_position_limit": self.safety_position_limit,
            "max_substep": self.max_substep,
        }


@dataclass
class LoopResult:
    """A run of the loop, in the official ``trajectory.csv`` layout plus the truth.

    Attributes:
        T: ``(N,)`` loop time stamps [s] (row 0 is 0, row ``k`` the end of step ``k``).
        X_meas: ``(N, 4)`` the motor replies (angles, velocities) of each row.
        U_con: ``(N, 2)`` the command computed from each row (after the loop's clip).
        U_meas: ``(N, 2)`` the torque each reply reports (the applied torque at the reply).
        U_pert: ``(N, 2)`` the pulse sent with each row's command.
        X_true: ``(N, 4)`` the plant's state at each row's time stamp.
        latencies_s: the computation time charged for every call [s].
        call_wall_s: the measured wall time of every call [s].
        late_steps: how many steps overran the period.
        safety_stop: time of the safety stop [s] (``None``: none).
        wall_s: wall time of the whole run [s].
    """

    T: np.ndarray
    X_meas: np.ndarray
    U_con: np.ndarray
    U_meas: np.ndarray
    U_pert: np.ndarray
    X_true: np.ndarray
    latencies_s: np.ndarray
    call_wall_s: np.ndarray
    late_steps: int
    safety_stop: float | None
    wall_s: float
    events: dict[str, Any] = field(default_factory=dict)

    def write_trajectory(self, path: str | Path) -> Path:
        """The official hardware ``trajectory.csv`` (``%.18e``, no filter, no friction)."""
        n = len(self.T)
        zeros = np.zeros((n, 2))
        filt = np.vstack([np.zeros((1, 4)), self.X_meas[:-1]])  # the loop's filter-input log
        data = np.column_stack(
            [self.T, self.X_meas, filt, self.U_con, zeros, self.U_meas, self.U_pert]
        )
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savetxt(path, data, delimiter=",", header=",".join(TRAJECTORY_COLUMNS), comments="")
        return path


class _Plant:
    """The twin's plant between events: state, torques, targets and a short history."""

    def __init__(self, twin: TwinModel, x0: Sequence[float], max_substep: float) -> None:
        self.p = twin.float_params()
        self.lag = twin.actuation.lag
        self.scale = twin.actuation.torque_scale
        self.t = 0.0
        self.x = tuple(float(v) for v in x0)
        self.tau = (0.0, 0.0)
        self.target = [0.0, 0.0]
        self.h = float(max_substep)
        self.hist_t: list[float] = [0.0]
        self.hist_x: list[tuple[float, float, float, float]] = [self.x]

    def advance(self, t_end: float) -> None:
        """Integrate to ``t_end`` in equal sub-steps of at most ``max_substep``."""
        span = t_end - self.t
        if span <= 0.0:
            return
        n = max(1, math.ceil(span / self.h - 1e-9))
        h = span / n
        target = (self.target[0] * self.scale[0], self.target[1] * self.scale[1])
        for _ in range(n):
            self.x, self.tau = lagged_rk4_step(self.p, self.x, self.tau, target, self.lag, h)
            self.t += h
            self.hist_t.append(self.t)
            self.hist_x.append(self.x)
        if len(self.hist_t) > 4096:
            del self.hist_t[:-256]
            del self.hist_x[:-256]

    def state_at(self, t: float) -> tuple[float, float, float, float]:
        """The state at a past time ``t <= self.t`` (cubic Hermite between sub-steps)."""
        if t >= self.t:
            return self.x
        ts = self.hist_t
        i = len(ts) - 1
        while i > 0 and ts[i - 1] > t:
            i -= 1
        if i == 0:
            return self.hist_x[0]
        t0, t1 = ts[i - 1], ts[i]
        x0, x1 = self.hist_x[i - 1], self.hist_x[i]
        h = t1 - t0
        s = (t - t0) / h
        h00 = 2 * s**3 - 3 * s**2 + 1
        h10 = s**3 - 2 * s**2 + s
        h01 = -2 * s**3 + 3 * s**2
        h11 = s**3 - s**2
        q1 = h00 * x0[0] + h10 * h * x0[2] + h01 * x1[0] + h11 * h * x1[2]
        q2 = h00 * x0[1] + h10 * h * x0[3] + h01 * x1[1] + h11 * h * x1[3]
        return (q1, q2, x0[2] + s * (x1[2] - x0[2]), x0[3] + s * (x1[3] - x0[3]))


class HardwareLoop:
    """The hardware loop on a twin (see the module docstring).

    Args:
        twin: the robot.
        settings: period, latency, limits, run length.
        pulses: optional ``(2, M)`` torque pulses added to the sent command, entry
            ``int(t / pulse_dt)`` at loop time ``t`` (the IROS 2024 perturbations).
        pulse_dt: time step of ``pulses`` [s].
    """

    def __init__(
        self,
        twin: TwinModel,
        settings: LoopSettings,
        pulses: np.ndarray | None = None,
        pulse_dt: float = 0.002,
    ) -> None:
        self.twin = twin
        self.settings = settings
        self.pulses = None if pulses is None else np.asarray(pulses, dtype=float)
        if self.pulses is not None and (self.pulses.ndim != 2 or self.pulses.shape[0] != 2):
            raise ValueError(f"pulses must have shape (2, M), got {self.pulses.shape}")
        self.pulse_dt = float(pulse_dt)

    def _pulse(self, t: float) -> tuple[float, float]:
        if self.pulses is None:
            return 0.0, 0.0
        k = int(t / self.pulse_dt)
        if k >= self.pulses.shape[1]:
            return 0.0, 0.0
        return float(self.pulses[0, k]), float(self.pulses[1, k])

    def run(
        self,
        controller: Any,
        x0: Sequence[float] = (0.0, 0.0, 0.0, 0.0),
        progress: Callable[[float], None] | None = None,
    ) -> LoopResult:
        """Run ``controller`` (``get_control_output(x, t)``) from rest at ``x0``."""
        tw, st = self.twin, self.settings
        sens, act = tw.sensing, tw.actuation
        comm = tw.timing.comm_time
        pq, vq, vr = sens.position_quantum, sens.velocity_quantum, sens.velocity_range
        backward = sens.velocity == "backward_difference"
        exact_vel = sens.velocity == "exact"
        plant = _Plant(tw, x0, st.max_substep)
        lim1, lim2 = st.torque_limit
        get = controller.get_control_output
        clock = time.perf_counter

        def reply(t_reply: float, joint: int) -> tuple[float, float, float]:
            xs = plant.state_at(t_reply - sens.measurement_delay)
            q = quantise(xs[joint], pq)
            v = xs[2 + joint]
            if not exact_vel:
                v = quantise(min(max(v, -vr), vr), vq)
            return q, v, plant.tau[joint]

        # row 0: the replies before the loop (the loop's enable and zero commands)
        q1, v1, m1 = reply(0.0, 0)
        q2, v2, m2 = reply(0.0, 1)
        Ts = [0.0]
        Xm = [(q1, q2, v1, v2)]
        Um = [(m1, m2)]
        Uc: list[tuple[float, float]] = []
        Up: list[tuple[float, float]] = []
        Xt = [plant.x]
        lat: list[float] = []
        walls: list[float] = []
        late = 0
        stop: float | None = None
        t = 0.0  # the loop's clock: the sum of step durations
        wall0 = clock()
        next_report = 0.5
        while t < st.t_final:
            x = np.array(Xm[-1])
            c0 = clock()
            u = get(x, t)
            wall = clock() - c0
            u1 = min(max(float(u[0]), -lim1), lim1)
            u2 = min(max(float(u[1]), -lim2), lim2)
            c = wall if st.latency is None else st.latency
            walls.append(wall)
            lat.append(c)
            p1, p2 = self._pulse(t)
            Uc.append((u1, u2))
            Up.append((p1, p2))
            send1 = t + c
            send2 = send1 + comm
            # motor 1: its torque moves after the transport delay; its reply at send1 + comm
            events = sorted(
                [
                    (send1 + act.transport_delay, 0, u1 + p1),
                    (send2 + act.transport_delay, 1, u2 + p2),
                ]
            )
            r1 = send1 + comm
            r2 = send2 + comm
            # integrate through the replies and the torque changes, in time order
            pending = [(r1, "r1"), (r2, "r2")] + [(e[0], e) for e in events]
            pending.sort(key=lambda item: item[0])
            replies: dict[str, tuple[float, float, float]] = {}
            for when, what in pending:
                plant.advance(when)
                if what == "r1":
                    replies["r1"] = reply(when, 0)
                elif what == "r2":
                    replies["r2"] = reply(when, 1)
                else:
                    plant.target[what[1]] = what[2]
            duration = max(st.period, c + 2.0 * comm)
            if c + 2.0 * comm > st.period:
                late += 1
            t_next = t + duration
            plant.advance(t_next)
            q1, vm1, m1 = replies["r1"]
            q2, vm2, m2 = replies["r2"]
            if backward:
                dt_row = t_next - Ts[-1]
                vm1 = (q1 - Xm[-1][0]) / dt_row
                vm2 = (q2 - Xm[-1][1]) / dt_row
            t = t_next
            Ts.append(t)
            Xm.append((q1, q2, vm1, vm2))
            Um.append((m1, m2))
            Xt.append(plant.x)
            if progress is not None and t >= next_report:
                progress(t)
                next_report += 0.5
            if (
                abs(q1) > st.safety_position_limit
                or abs(q2) > st.safety_position_limit
                or abs(vm1) > st.safety_velocity_limit
                or abs(vm2) > st.safety_velocity_limit
            ):
                stop = t
                break
        # the official writer keeps index - 1 rows: the last step's replies are dropped and
        # every row keeps the command computed from it
        return LoopResult(
            T=np.asarray(Ts[:-1]),
            X_meas=np.asarray(Xm[:-1]),
            U_con=np.asarray(Uc),
            U_meas=np.asarray(Um[:-1]),
            U_pert=np.asarray(Up),
            X_true=np.asarray(Xt[:-1]),
            latencies_s=np.asarray(lat),
            call_wall_s=np.asarray(walls),
            late_steps=late,
            safety_stop=stop,
            wall_s=clock() - wall0,
        )
