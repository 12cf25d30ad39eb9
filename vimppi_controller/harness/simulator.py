"""Fixed-step RK4 simulator, faithful to the RealAIGym simulation stage.

The official ``Simulator.simulate`` (SPEC section 3) does, per step::

    x_meas = x                                   # no noise, no delay
    u      = controller.get_control_output(x=x_meas, t=t)
    u      = last_u + 1.0 * (u - last_u)         # motor responsiveness 1
    u      = clip(u, -torque_limit, torque_limit)
    x      = x + dt * rk4(x, u)                  # torque held over the step
    t     += dt                                  # floats accumulate
    record(t, x, u)

while ``t < t_final``. This module reproduces that loop on Python floats (the
model's component functions with ``xp=math``), which is far faster than NumPy
for a single state, and keeps the same operation order, so a step agrees with
the official one to the last bit or two (see ``tests/test_harness_replay.py``).
``t`` accumulates ``t += dt`` exactly as upstream, so the time column and the
disturbance intervals carry the same float round-off (e.g. 3.965999999999785).

The recorded torque is the applied one (after the motor model and clipping):
that is what the official harness writes into the ``tau_con`` columns.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vimppi_controller import model as m
from vimppi_controller.harness.conditions import Conditions
from vimppi_controller.model import ModelParams

#: Simulation-stage time step [s].
DT = 0.002
#: Simulation-stage duration [s].
T_FINAL = 60.0
#: Start state of every simulation-stage run: hanging at rest.
X0 = (0.0, 0.0, 0.0, 0.0)

State = tuple[float, float, float, float]


class FloatParams:
    """The fields of a ``ModelParams`` as plain floats in ``__slots__``.

    Attribute access on a slotted object is faster than on a ``NamedTuple``,
    which matters when the model's component functions run on single floats
    (about a quarter of the cost of an RK4 step). The physics stays in
    ``model.py``: this is only a container with the same attribute names.
    """

    __slots__ = ModelParams._fields

    def __init__(self, params: ModelParams) -> None:
        p = params.as_floats()
        for name in ModelParams._fields:
            setattr(self, name, getattr(p, name))

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={getattr(self, k)!r}" for k in self.__slots__)
        return f"FloatParams({inner})"


def rk4_step(
    p: ModelParams | FloatParams, x: Sequence[float], u1: float, u2: float, dt: float
) -> State:
    """One classic RK4 step on Python floats, in the official operation order.

    Args:
        p: model parameters as floats (``FloatParams(params)`` is fastest, or
            ``params.as_floats()``).
        x: state ``[q1, q2, dq1, dq2]`` in ``[rad, rad, rad/s, rad/s]``.
        u1, u2: torques [Nm], held over the step (not clipped here).
        dt: step [s].

    Returns:
        The next state as a 4-tuple of floats. Upstream computes
        ``x + dt * (k1 + 2 (k2 + k3) + k4) / 6`` with stages at ``x + (dt/2) k``;
        the same order is kept here.
    """
    f = m.xdot_terms
    q1, q2, v1, v2 = x
    h = 0.5 * dt
    a1, a2, a3, a4 = f(p, q1, q2, v1, v2, u1, u2, math)
    b1, b2, b3, b4 = f(p, q1 + h * a1, q2 + h * a2, v1 + h * a3, v2 + h * a4, u1, u2, math)
    c1, c2, c3, c4 = f(p, q1 + h * b1, q2 + h * b2, v1 + h * b3, v2 + h * b4, u1, u2, math)
    d1, d2, d3, d4 = f(p, q1 + dt * c1, q2 + dt * c2, v1 + dt * c3, v2 + dt * c4, u1, u2, math)
    return (
        q1 + dt * ((a1 + 2.0 * (b1 + c1) + d1) / 6.0),
        q2 + dt * ((a2 + 2.0 * (b2 + c2) + d2) / 6.0),
        v1 + dt * ((a3 + 2.0 * (b3 + c3) + d3) / 6.0),
        v2 + dt * ((a4 + 2.0 * (b4 + c4) + d4) / 6.0),
    )


@dataclass(frozen=True)
class SimulationResult:
    """A simulated trajectory.

    Attributes:
        T: time points ``(N,)`` [s], ``T[0] = t0``; 30001 for a 60 s run.
        X: true states ``(N, 4)`` at ``T`` [rad, rad, rad/s, rad/s].
        U: applied torques ``(N - 1, 2)`` [Nm]; ``U[i]`` acts from ``T[i]`` to
            ``T[i + 1]`` (the official ``tau_con`` columns of the simulation
            stage, where measured state and commanded torque equal these).
        wall_s: wall-clock duration of the loop [s].
        call_latencies_s: wall time of each ``controller.get_control_output``
            call [s] (``(N - 1,)`` when the controller is called at every step).
        X_meas: ``(N - 1, 4)`` states the controller was given (after delay and
            noise), ``None`` under ideal conditions (then equal to ``X[:-1]``).
        U_con: ``(N - 1, 2)`` torques the controller returned, ``None`` under
            ideal conditions (then equal to ``U``).
    """

    T: np.ndarray
    X: np.ndarray
    U: np.ndarray
    wall_s: float
    call_latencies_s: np.ndarray
    X_meas: np.ndarray | None = None
    U_con: np.ndarray | None = None

    @property
    def n_steps(self) -> int:
        """Number of integration steps (``len(U)``)."""
        return len(self.U)


class Simulator:
    """The simulation-stage plant: RK4 at ``dt``, torques clipped to the plant limits.

    Args:
        params: plant parameters; default ``model.plant_params()`` (both motors,
            limits [6, 6], as the simulation stage builds its plant).
        dt: integration step [s] (0.002 in the simulation stage).
    """

    def __init__(self, params: ModelParams | None = None, dt: float = DT) -> None:
        if not dt > 0.0:
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        self.params = m.plant_params() if params is None else params
        self._p = FloatParams(self.params)
        self.dt = float(dt)
        self.torque_limit = tuple(float(v) for v in self._p.torque_limit)

    def step(self, x: Sequence[float], u: Sequence[float]) -> np.ndarray:
        """One step from ``x`` (4,) with torque ``u`` (2,) clipped to the limits."""
        t1, t2 = self.torque_limit
        u1 = min(max(float(u[0]), -t1), t1)
        u2 = min(max(float(u[1]), -t2), t2)
        return np.array(rk4_step(self._p, tuple(float(v) for v in x), u1, u2, self.dt))

    def simulate(
        self,
        controller: Any,
        t_final: float = T_FINAL,
        x0: Sequence[float] = X0,
        t0: float = 0.0,
        progress: bool | Callable[[float], None] = False,
        conditions: Conditions | None = None,
        control_every: int = 1,
    ) -> SimulationResult:
        """Run ``controller`` from ``(t0, x0)`` while ``t < t_final``.

        Args:
            controller: anything with ``get_control_output(x, t)`` returning two
                torques [Nm] (our controllers, the perturbation wrapper, official
                ``double_pendulum`` controllers); ``None`` applies zero torque.
                It is called with keywords ``x=`` (a fresh ``(4,)`` float array)
                and ``t=`` (float seconds), exactly as the official simulator does.
                A controller may also offer ``control_output_floats(x, t)``
                returning the same two torques as Python floats; the simulator
                then calls that instead (the perturbation wrapper does, to save
                the array round trip).
            t_final: end time [s].
            x0: start state ``(4,)``.
            t0: start time [s].
            progress: ``True`` shows a tqdm bar over simulated time; a callable
                receives the simulated time every 500 steps.
            conditions: measurement delay and noise, motor response, torque
                noise and pulses, applied in the official order (see
                ``harness.conditions``); ``None`` is the ideal plant.
            control_every: call the controller every this many steps and hold
                its command in between (a control period of ``control_every * dt``,
                e.g. 5 x 0.001 s for the hardware stage's 200 Hz loop); the
                measurement is taken at the call, the motor model, torque noise,
                clip and pulses act at every step.

        Returns:
            The trajectory (``SimulationResult``).
        """
        every = int(control_every)
        if every < 1 or every != control_every:
            raise ValueError(f"control_every must be a positive integer, got {control_every!r}")
        x = tuple(float(v) for v in x0)
        if len(x) != 4:
            raise ValueError(f"x0 must be [q1, q2, dq1, dq2], got {x0!r}")
        cond = conditions if conditions is not None else Conditions()
        ideal = cond.ideal
        p = self._p
        dt = self.dt
        t1, t2 = self.torque_limit
        get = None if controller is None else controller.get_control_output
        if controller is not None and not callable(get):
            raise TypeError("controller must have a get_control_output(x, t) method")
        # optional fast path (the perturbation wrapper): the same torques as two floats
        fast = getattr(controller, "control_output_floats", None)

        # imperfections (all inactive under ideal conditions)
        ur = float(cond.u_responsiveness)
        n_steps = max(0, math.ceil((t_final - t0) / dt) + 2)
        meas_noise, u_noise = cond.noise(n_steps)
        lag = cond.delay_steps(dt)
        vel_only = cond.delay_mode == "vel"
        pert = cond.perturbation
        n_pert = 0 if pert is None else pert.shape[1]
        pert1 = None if pert is None else pert[0].tolist()
        pert2 = None if pert is None else pert[1].tolist()
        Xm: list[tuple[float, float, float, float]] = []
        Uc: list[tuple[float, float]] = []

        bar, report = _progress(progress, t0, t_final)
        Ts = [float(t0)]
        Xs = [x]
        Us: list[tuple[float, float]] = []
        lat: list[float] = []
        clock = time.perf_counter
        last1 = last2 = 0.0
        c1 = c2 = 0.0
        xm = x
        t = float(t0)
        checked = False
        wall0 = clock()
        i = 0
        try:
            while t < t_final:
                if i % every:  # between controller calls: the command is held
                    if not ideal:
                        Xm.append(xm)
                        Uc.append((c1, c2))
                else:
                    xm = x
                    if not ideal:
                        if lag:
                            old = Xs[max(-(lag + 1), -len(Xs))]
                            xm = (x[0], x[1], old[2], old[3]) if vel_only else old
                        if meas_noise is not None:
                            n = meas_noise[i]
                            xm = (xm[0] + n[0], xm[1] + n[1], xm[2] + n[2], xm[3] + n[3])
                        Xm.append(xm)
                    if fast is not None:
                        xa = np.array(xm)
                        c0 = clock()
                        c1, c2 = fast(xa, t)
                        lat.append(clock() - c0)
                    elif get is None:
                        c1 = c2 = 0.0
                        lat.append(0.0)
                    else:
                        xa = np.array(xm)
                        c0 = clock()
                        u = get(x=xa, t=t)
                        lat.append(clock() - c0)
                        if not checked:
                            _check_torque(u)
                            checked = True
                        c1 = float(u[0])
                        c2 = float(u[1])
                    if not ideal:
                        Uc.append((c1, c2))
                # official motor model (responsiveness), torque noise, the plant limits
                u1 = last1 + ur * (c1 - last1)
                u2 = last2 + ur * (c2 - last2)
                if u_noise is not None:
                    u1 += float(u_noise[i, 0])
                    u2 += float(u_noise[i, 1])
                u1 = min(max(u1, -t1), t1)
                u2 = min(max(u2, -t2), t2)
                if pert1 is not None:  # pulses act after the clip, at index int(t / dt)
                    k = int(t / dt)
                    if k < n_pert:
                        u1 += pert1[k]
                        u2 += pert2[k]
                x = rk4_step(p, x, u1, u2, dt)
                t += dt
                Ts.append(t)
                Xs.append(x)
                Us.append((u1, u2))
                last1, last2 = u1, u2
                i += 1
                if report is not None and i % 500 == 0:
                    report(t)
        finally:
            if bar is not None:
                bar.update(max(0.0, min(t, t_final) - t0 - bar.n))
                bar.close()
        wall = clock() - wall0
        return SimulationResult(
            T=np.asarray(Ts),
            X=np.asarray(Xs, dtype=float).reshape(-1, 4),
            U=np.asarray(Us, dtype=float).reshape(-1, 2),
            wall_s=wall,
            call_latencies_s=np.asarray(lat),
            X_meas=None if ideal else np.asarray(Xm, dtype=float).reshape(-1, 4),
            U_con=None if ideal else np.asarray(Uc, dtype=float).reshape(-1, 2),
        )


def _check_torque(u: Any) -> None:
    shape = np.shape(u)
    if shape != (2,):
        raise ValueError(
            "get_control_output(x, t) must return two torques [tau1, tau2] in Nm "
            f"(shape (2,)), got shape {shape}"
        )


def _progress(
    progress: bool | Callable[[float], None], t0: float, t_final: float
) -> tuple[Any, Callable[[float], None] | None]:
    if callable(progress):
        return None, progress
    if not progress:
        return None, None
    from tqdm import tqdm

    bar = tqdm(
        total=round(t_final - t0, 6),
        unit="sim s",
        bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s [{elapsed}<{remaining}]",
    )

    def report(t: float) -> None:
        bar.update(min(t, t_final) - t0 - bar.n)

    return bar, report
