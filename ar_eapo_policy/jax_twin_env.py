"""The ICRA 2025 hardware stage on the calibrated twin, as a vectorised JAX environment.

Scheme ``twin_icra2025`` of ``EnvConfig``: what a policy meets on the real robot, as
far as the twin (``vimppi_controller.twin``, ``configs/twin/<robot>.yaml``) knows it.
Pure functions on ``n`` environments with an explicit leading axis, as
``ar_eapo_policy.jax_env`` (whose observation scaling, reward and schedule it reuses).

* Plant: the twin's fitted rigid-body model with its friction ``b dq + cf atan(100 dq)``
  and motor inertia ``Ir``. At every run start each environment draws the twin's
  uncertain plant and actuation values (:data:`DRAWN`: ``cf1, cf2, b1, b2, Ir`` and the
  torque ``lag``) from ``normal(fitted, sigma * randomisation_scale)``, clipped at 0
  from below as :meth:`TwinModel.draw` does; the physics take them as ``(n,)`` arrays
  (``ModelParams`` fields broadcast against the states).
* Actuation: the applied torque follows the command with the twin's first-order lag,
  integrated as :func:`vimppi_controller.twin.model.lagged_rk4_step` does (the exact
  response at the RK4 stage times), in ``ceil(dt / 0.5 ms)`` equal sub-steps per control
  period (the hardware loop's ``max_substep``). The command is clipped to the loop's
  6 N m per motor.
* Delay: the controller sees the motors' replies of the previous step, so the state it
  acts on is one period old (below). In the twin's loop the time from a motor's
  measurement to its torque starting to move is ``period + E`` with ``E = transport_delay
  + measurement_delay - comm_time`` (the controller's computation time cancels);
  ``E`` is 0.015 ms for the pendubot twin and -0.335 ms for the acrobot twin (whose
  fitted transport delay is ~1e-18 s), so this environment neglects it: the one-period
  age stands for the whole delay, and ``transport_delay`` is not drawn (a draw would
  not change these physics). For the acrobot the environment's delay is 0.335 ms
  longer than the twin's.
* Action ``(n, 2)`` in ``[-1, 1]``: torque ``a_i * limit_i`` on joint ``i``, the limit
  ``max_torque`` on the actuated joint and ``passive_torque`` on the passive one, as
  the official hardware AR-EAPO policy drives the robot.
* Sensing: the observation is ``jax_env.observation`` of the state the motors replied
  with at the previous control step (its age one period): angles on the driver's grid
  (``position_quantum``), velocities the motor's estimate saturated at
  ``velocity_range`` and quantised to ``velocity_quantum`` (``motor_estimate``).
* Episodes: the ICRA 2025 protocol as runs of ``run_seconds`` (60 s) from rest, with
  ``n_disturbances`` (10) scheduled resets at ``linspace(T/(n+1), T - T/(n+1), n) +
  U(-1, 1)`` and a limit reset whenever the measured ``|q| > 3.5 pi`` or ``|dq| > 20
  rad/s`` (which pushes the later resets back by ``reset_length``). A reset is the
  hardware wrapper's (``harness.perturbation.PerturbationWrapper`` with the
  ``twin.protocols.ResetSettings``): for ``reset_phase_steps(reset_length, dt)`` control
  periods the reset PID (kp 2, ki 0, kd 0.3, its own dt 0.001 s, the position term
  capped at 3 N m, error history kept over the run) plus the gravity compensation of
  model_1.0 drives both motors toward a random state (angles ``U(-pi, pi)``,
  velocities 0), through the same sensing and actuation. A reset ends the episode (a
  truncation) and the next one starts where the reset left the pendulum; with
  ``limit_reset: continue`` a limit reset is instead reported as a transition through
  the reset phase (``StepResult.through``, its phase's reward and periods), which the
  trainer charges to the policy that caused it. The loop's
  safety stop (measured ``|dq| > 25`` or ``|q| > 4 pi``) ends the run. The reward is
  the existing schemes' on the true state, with ``R`` on both joints' torques.

Physics in the state's dtype (float64 with JAX's x64 mode on, as the trainer runs).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp

from ar_eapo_policy import jax_env
from ar_eapo_policy.env import ACTUATED_JOINT, EnvConfig
from vimppi_controller import model as m
from vimppi_controller.model import ModelParams
from vimppi_controller.twin.loop import (
    LOOP_TORQUE_LIMIT,
    SAFETY_POSITION_LIMIT,
    SAFETY_VELOCITY_LIMIT,
    LoopSettings,
)
from vimppi_controller.twin.model import MODEL_1_0, TwinModel, load_twin, rk4_stage_step
from vimppi_controller.twin.model import quantise as quantise_float
from vimppi_controller.twin.protocols import ResetSettings

SCHEME = "twin_icra2025"
#: The twin's uncertain values drawn per run: ``TwinDraw`` field -> twin parameter.
DRAWN: dict[str, str] = {
    "cf1": "plant.cf1",
    "cf2": "plant.cf2",
    "b1": "plant.b1",
    "b2": "plant.b2",
    "Ir": "plant.Ir",
    "lag": "actuation.lag",
}
#: Twin uncertainty keys this environment knows and does not draw (see the module
#: docstring: the delay is the one-period age of the observation).
NOT_DRAWN = ("actuation.transport_delay",)
#: The ICRA 2025 reset wrapper (``twin.protocols.icra2025_hardware``).
RESETS = ResetSettings()
#: Longest RK4 sub-step of the plant [s] (the hardware loop's).
MAX_SUBSTEP = LoopSettings(period=1.0).max_substep
#: Environments whose reset phase is computed together (as ``jax_env.RESET_SLOTS``).
RESET_SLOTS = 4


class TwinDraw(NamedTuple):
    """The drawn twin values, ``(n,)`` each (or scalars): friction ``cf`` [N m], damping
    ``b`` [N m s/rad], motor inertia ``Ir`` [kg m^2], torque lag [s]."""

    cf1: Any
    cf2: Any
    b1: Any
    b2: Any
    Ir: Any
    lag: Any


class TwinParams(NamedTuple):
    """The twin as a pytree (the ``p`` argument of :func:`reset` and :func:`step`).

    Attributes:
        plant: the twin's fitted plant (both motors, [6, 6] N m), scalars.
        gravity: model_1.0, whose gravity the reset wrapper compensates.
        fitted: the fitted values of :data:`DRAWN`.
        sigma: their one-sigma spreads times ``randomisation_scale``.
        position_quantum, velocity_quantum: the motors' resolution [rad, rad/s].
        velocity_readings: ``(2,)`` the lowest and highest velocity a reply reports
            (``quantise(-+velocity_range)``) [rad/s].
    """

    plant: ModelParams
    gravity: ModelParams
    fitted: TwinDraw
    sigma: TwinDraw
    position_quantum: Any
    velocity_quantum: Any
    velocity_readings: Any


class TwinEnvState(NamedTuple):
    """State of ``n`` environments (a pytree).

    Attributes:
        x: ``(n, 4)`` true states at the next control call [rad, rad, rad/s, rad/s].
        x_meas: ``(n, 4)`` what the next call sees: the replies of the previous step.
        tau: ``(n, 2)`` applied torques (the lag's state) [N m].
        draw: the run's drawn twin values, ``(n,)`` each.
        t: ``(n,)`` loop time of the next call since the run started [s].
        steps, ep_return: ``(n,)`` policy steps and return of the current episode.
        reset_times: ``(n, k)`` scheduled reset times of the run [s] (shifted by the
            limit resets); reset_index: ``(n,)`` int32 scheduled resets started.
        pid_sum, pid_last: ``(n, 2)`` the reset PID's error sum and last error [rad];
            pid_count: ``(n,)`` int32 errors it has stored in the run.
    """

    x: Any
    x_meas: Any
    tau: Any
    draw: TwinDraw
    t: Any
    steps: Any
    ep_return: Any
    reset_times: Any
    reset_index: Any
    pid_sum: Any
    pid_last: Any
    pid_count: Any


# ---------------------------------------------------------------------------
# The twin as parameters
# ---------------------------------------------------------------------------


def twin_for(cfg: EnvConfig) -> TwinModel:
    """The twin of ``cfg``: ``cfg.twin`` (a YAML path or shipped name) or the robot's own.

    Raises a ``ConfigError`` for an unknown twin, a ``ValueError`` for a twin whose
    sensing or uncertainty this environment cannot represent.
    """
    twin = load_twin(cfg.twin or cfg.robot)
    if twin.sensing.velocity != "motor_estimate":
        raise ValueError(
            f"twin {twin.name!r} reports velocities as {twin.sensing.velocity!r}; the "
            "twin_icra2025 scheme implements the ICRA 2025 loop's motor_estimate only: set "
            "sensing.velocity: motor_estimate in the twin's YAML"
        )
    unknown = sorted(set(twin.uncertainty) - set(DRAWN.values()) - set(NOT_DRAWN))
    if unknown:
        raise ValueError(
            f"twin {twin.name!r} has uncertainty on {unknown}, which the twin_icra2025 "
            f"scheme does not draw (it draws {', '.join(DRAWN.values())}): drop them from "
            "its uncertainty or train on another twin"
        )
    return twin


def twin_params(cfg: EnvConfig, twin: TwinModel | None = None, dtype: Any = None) -> TwinParams:
    """:class:`TwinParams` of ``twin`` (default :func:`twin_for`) as JAX arrays."""
    twin = twin or twin_for(cfg)
    dtype = dtype or jax_env.physics_dtype()

    def arr(v: Any) -> Any:
        return jnp.asarray(v, dtype)

    plant = ModelParams(*(arr(v) for v in twin.plant_params()))
    gravity = ModelParams(*(arr(v) for v in m.plant_params(dict(MODEL_1_0))))
    scale = cfg.randomisation_scale
    fitted = TwinDraw(**{f: arr(twin.value(k)) for f, k in DRAWN.items()})
    sigma = TwinDraw(**{f: arr(scale * twin.uncertainty.get(k, 0.0)) for f, k in DRAWN.items()})
    s = twin.sensing
    # the saturated readings by the numpy twin's arithmetic: velocity_range / quantum is a
    # half-integer (the driver's grid), so quantise(+-range) sits on a rounding edge that
    # a compiled division may fall on either side of
    readings = [quantise_float(-s.velocity_range, s.velocity_quantum),
                quantise_float(s.velocity_range, s.velocity_quantum)]  # fmt: skip
    return TwinParams(
        plant, gravity, fitted, sigma, arr(s.position_quantum), arr(s.velocity_quantum),
        arr(readings),
    )  # fmt: skip


def draw_values(tp: TwinParams, key: Any, n: int) -> TwinDraw:
    """``n`` draws of :data:`DRAWN`: ``max(0, fitted + sigma N(0, 1))``, ``(n,)`` each."""
    keys = jax.random.split(key, len(DRAWN))
    return TwinDraw(
        *(
            jnp.maximum(0.0, f + s * jax.random.normal(k, (n,), f.dtype))
            for f, s, k in zip(tp.fitted, tp.sigma, keys, strict=True)
        )
    )


def env_plant(tp: TwinParams, draw: TwinDraw) -> ModelParams:
    """The plant of each environment: the fitted one with the drawn friction, damping and
    motor inertia (fields of shape ``(n,)``, broadcast by ``model.xdot_terms``)."""
    return tp.plant._replace(cf1=draw.cf1, cf2=draw.cf2, b1=draw.b1, b2=draw.b2, Ir=draw.Ir)


# ---------------------------------------------------------------------------
# Physics, actuation, sensing
# ---------------------------------------------------------------------------


def lagged_rk4_step(
    p: ModelParams, x: Any, tau: Any, target: Any, lag: Any, h: float
) -> tuple[Any, Any]:
    """:func:`vimppi_controller.twin.model.lagged_rk4_step` in JAX, on batches.

    The applied torque follows ``target`` as ``tau(s) = target + (tau0 - target)
    exp(-s / lag)`` at the RK4 stage times ``0, h/2, h``; ``lag = 0`` applies ``target``
    at once. ``x``: ``(..., 4)``; ``tau``, ``target``: ``(..., 2)`` [N m]; ``lag``:
    ``(...)`` or scalar [s]; ``h``: step [s]. Returns ``(x_next, tau_next)``.
    """
    lag = jnp.asarray(lag, x.dtype)
    positive = lag > 0.0
    e_half = jnp.where(positive, jnp.exp(-0.5 * h / jnp.where(positive, lag, 1.0)), 0.0)
    e_full = e_half * e_half
    t1, t2 = target[..., 0], target[..., 1]
    d1, d2 = tau[..., 0] - t1, tau[..., 1] - t2
    u0 = (jnp.where(positive, tau[..., 0], t1), jnp.where(positive, tau[..., 1], t2))
    uh = (t1 + d1 * e_half, t2 + d2 * e_half)
    u1 = (t1 + d1 * e_full, t2 + d2 * e_full)
    xs = (x[..., 0], x[..., 1], x[..., 2], x[..., 3])
    x_next = jnp.stack(rk4_stage_step(p, xs, u0, uh, u1, h, jnp), -1)
    return x_next, jnp.stack(u1, -1)


def substeps(dt: float) -> int:
    """RK4 sub-steps per control period: the hardware loop's ``ceil(dt / max_substep)``."""
    return max(1, math.ceil(dt / MAX_SUBSTEP - 1e-9))


def plant_period(
    cfg: EnvConfig, p: ModelParams, x: Any, tau: Any, command: Any, lag: Any
) -> tuple[Any, Any]:
    """One control period of the plant: the command ``(n, 2)`` clipped to the loop's 6 N m,
    the torque lagging toward it, :func:`substeps` equal lagged RK4 steps.
    Returns ``(x, tau)`` at the period's end."""
    lim = jnp.asarray(LOOP_TORQUE_LIMIT, x.dtype)
    target = jnp.clip(command, -lim, lim)
    n_sub = substeps(cfg.dt)
    h = cfg.dt / n_sub

    def body(_: int, c: tuple[Any, Any]) -> tuple[Any, Any]:
        return lagged_rk4_step(p, c[0], c[1], target, lag, h)

    return jax.lax.fori_loop(0, n_sub, body, (x, tau))


def quantise(value: Any, quantum: Any) -> Any:
    """:func:`vimppi_controller.twin.model.quantise` in JAX: the driver's grid
    ``quantum (k + 1/2)``; ``quantum = 0`` leaves ``value`` unchanged."""
    q = jnp.where(quantum > 0.0, quantum, 1.0)
    return jnp.where(quantum > 0.0, q * (jnp.floor(value / q + 0.5) - 0.5), value)


def sense(tp: TwinParams, x: Any) -> Any:
    """The motors' replies ``(..., 4)`` of states ``(..., 4)``: quantised angles, the
    velocity estimate saturated at ``velocity_range`` and quantised (as the twin's
    ``quantise(clip(v, +-range))``: the quantised value clipped to the saturated readings)."""
    q = quantise(x[..., :2], tp.position_quantum)
    lo, hi = tp.velocity_readings[0], tp.velocity_readings[1]
    v = jnp.clip(quantise(x[..., 2:], tp.velocity_quantum), lo, hi)
    return jnp.concatenate([q, v], -1)


def joint_limits(cfg: EnvConfig) -> tuple[float, float]:
    """Torque [N m] of action 1 per joint: ``max_torque`` on the actuated joint,
    ``passive_torque`` on the passive one."""
    limits = [cfg.passive_torque, cfg.passive_torque]
    limits[ACTUATED_JOINT[cfg.robot]] = cfg.max_torque
    return limits[0], limits[1]


def torques(cfg: EnvConfig, action: Any) -> Any:
    """Joint torques ``(n, 2)`` [N m] of actions ``(n, 2)`` in ``[-1, 1]``."""
    return action * jnp.asarray(joint_limits(cfg), action.dtype)


def reward(cfg: EnvConfig, x_next: Any, tau: Any) -> Any:
    """``-reward_scale (xe^T diag(Q) xe + R |tau|^2)`` ``(n,)``: ``jax_env.reward``'s state
    cost with the torque cost on both joints (``tau``: ``(n, 2)`` commanded [N m])."""
    state_part = jax_env.reward(cfg, x_next, jnp.zeros_like(x_next[..., 0]))
    return state_part - cfg.reward_scale * cfg.R * jnp.sum(tau * tau, -1)


def observe(cfg: EnvConfig, state: TwinEnvState) -> Any:
    """The observation ``(n, 4)`` float32 of the next call: of the measured state."""
    return jax_env.observation(state.x_meas, cfg.max_velocity)


# ---------------------------------------------------------------------------
# The ICRA 2025 reset wrapper
# ---------------------------------------------------------------------------


def reset_pid(
    tp: TwinParams, x_meas: Any, goal: Any, pid: tuple[Any, Any, Any]
) -> tuple[Any, tuple[Any, Any, Any]]:
    """One call of the hardware reset wrapper: PID plus model_1.0's gravity compensation.

    As ``harness.perturbation.ResetPID`` with the ICRA 2025 settings (:data:`RESETS`):
    ``e = goal - q``; ``u = clip(clip(kp e, +-3) + ki sum(e) pid_dt + kd (e - e_prev) /
    pid_dt, +-6)`` (D term 0 until more than two errors are stored), then ``u - G(q)``.
    ``x_meas``: ``(n, 4)`` what the wrapper is given; ``goal``: ``(n, 2)`` [rad];
    ``pid``: ``(sum, last, count)``. Returns the command ``(n, 2)`` and the PID's memory.
    """
    r = RESETS
    s, last, count = pid
    e = goal - x_meas[..., :2]
    count = count + 1
    s = s + e
    cap = jnp.asarray(r.pid_pos_contribution_limit, e.dtype)
    p_term = jnp.clip(r.kp * e, -cap, cap)
    d_term = jnp.where((count > 2)[:, None], r.kd * (e - last) / r.pid_dt, 0.0)
    lim = jnp.asarray(tuple(tp.gravity.torque_limit), e.dtype)
    u = jnp.clip(p_term + r.ki * s * r.pid_dt + d_term, -lim, lim)
    g1, g2 = m.gravity_terms(tp.gravity, x_meas[..., 0], x_meas[..., 1], jnp)
    return jnp.stack([u[:, 0] - g1, u[:, 1] - g2], -1), (s, e, count)


def reset_phase(
    cfg: EnvConfig,
    tp: TwinParams,
    draw: TwinDraw,
    x: Any,
    x_meas: Any,
    tau: Any,
    goal: Any,
    pid: tuple[Any, Any, Any],
) -> tuple[Any, Any, Any, tuple[Any, Any, Any], Any]:
    """A whole reset: ``reset_phase_steps(reset_length, dt)`` control periods of
    :func:`reset_pid`, each through the twin's sensing and actuation.

    Arrays of ``m`` environments (any ``m``); returns ``(x, x_meas, tau, pid)`` at the
    first call after the reset, and the reward of the phase's states summed over its
    periods ``(m,)`` (the state cost only: the reset's torques are not the policy's).
    """
    p = env_plant(tp, draw)
    n_steps = jax_env.reset_phase_steps(cfg.reset_length, cfg.dt)
    no_torque = jnp.zeros_like(x[..., :2])

    def body(_: int, c: tuple[Any, ...]) -> tuple[Any, ...]:
        x, x_meas, tau, pid, total = c
        command, pid = reset_pid(tp, x_meas, goal, pid)
        x_meas = sense(tp, x)
        x, tau = plant_period(cfg, p, x, tau, command, draw.lag)
        return x, x_meas, tau, pid, total + reward(cfg, x, no_torque)

    zero = jnp.zeros_like(x[..., 0])
    x, x_meas, tau, pid, total = jax.lax.fori_loop(0, n_steps, body, (x, x_meas, tau, pid, zero))
    return x, x_meas, tau, pid, total


def _reset_phases(
    cfg: EnvConfig, tp: TwinParams, state: TwinEnvState, due: Any, key: Any
) -> tuple[TwinEnvState, Any]:
    """:func:`reset_phase` on the environments where ``due`` (``(n,)`` bool), each toward
    a random target (angles ``U(-pi, pi)``), gathered into :data:`RESET_SLOTS` slots.
    Returns the state and each phase's summed state reward ``(n,)`` (0 where not due)."""
    n = cfg.n_envs
    slots = min(RESET_SLOTS, n)
    goal = jax.random.uniform(key, (n, 2), state.x.dtype, -math.pi, math.pi)

    def body(c: tuple[Any, Any, Any]) -> tuple[Any, Any, Any]:
        st, pending, phase_reward = c
        idx = jnp.nonzero(pending, size=slots, fill_value=n)[0]
        take = jnp.minimum(idx, n - 1)
        draw = TwinDraw(*(v[take] for v in st.draw))
        pid = (st.pid_sum[take], st.pid_last[take], st.pid_count[take])
        x, xm, tau, (s, last, count), total = reset_phase(
            cfg, tp, draw, st.x[take], st.x_meas[take], st.tau[take], goal[take], pid
        )

        def put(a: Any, v: Any) -> Any:
            return a.at[idx].set(v, mode="drop")  # idx n (empty slot): dropped

        st = st._replace(
            x=put(st.x, x),
            x_meas=put(st.x_meas, xm),
            tau=put(st.tau, tau),
            pid_sum=put(st.pid_sum, s),
            pid_last=put(st.pid_last, last),
            pid_count=put(st.pid_count, count),
        )
        return st, pending.at[idx].set(False, mode="drop"), put(phase_reward, total)

    zero = jnp.zeros(n, state.x.dtype)
    state, _, phase_reward = jax.lax.while_loop(lambda c: jnp.any(c[1]), body, (state, due, zero))
    return state, phase_reward


# ---------------------------------------------------------------------------
# Reset and step
# ---------------------------------------------------------------------------


def _dtype(tp: TwinParams) -> Any:
    return tp.plant.m1.dtype


def _new_runs(cfg: EnvConfig, tp: TwinParams, key: Any, n: int) -> tuple[Any, Any, Any, TwinDraw]:
    """Fresh runs: states near rest ``(n, 4)``, their replies, the schedules ``(n, k)``
    and the draws."""
    dtype = _dtype(tp)
    k_rest, k_times, k_draw = jax.random.split(key, 3)
    x = jax_env.rest_states(cfg, k_rest, n, dtype)
    times = jax_env.draw_reset_times(cfg, k_times, n, dtype)
    return x, times, sense(tp, x), draw_values(tp, k_draw, n)


def reset(cfg: EnvConfig, tp: TwinParams, key: Any) -> tuple[TwinEnvState, Any]:
    """Start ``cfg.n_envs`` environments, each at a uniformly random time of its first run
    (the resets before it spent: at a random reset target, at rest), so the runs are out
    of phase. Returns the state and the observations ``(n, 4)``."""
    n = cfg.n_envs
    dtype = _dtype(tp)
    k_run, k_phase, k_target = jax.random.split(key, 3)
    x, times, _, draw = _new_runs(cfg, tp, k_run, n)
    t, index, x = jax_env.start_out_of_phase(cfg, times, x, k_phase, k_target)
    zeros_i = jnp.zeros(n, jnp.int32)
    state = TwinEnvState(
        x=x,
        x_meas=sense(tp, x),
        tau=jnp.zeros((n, 2), dtype),
        draw=draw,
        t=t,
        steps=zeros_i,
        ep_return=jnp.zeros(n, dtype),
        reset_times=times,
        reset_index=index,
        pid_sum=jnp.zeros((n, 2), dtype),
        pid_last=jnp.zeros((n, 2), dtype),
        pid_count=zeros_i,
    )
    return state, observe(cfg, state)


def step(
    cfg: EnvConfig, tp: TwinParams, state: TwinEnvState, action: Any, key: Any
) -> tuple[TwinEnvState, jax_env.StepResult]:
    """One control period of all environments, with automatic reset of ended episodes.

    ``action``: ``(n, 2)`` in ``[-1, 1]``; the policy saw ``observe(cfg, state)``.
    Returns the new state and a ``jax_env.StepResult`` (``perturbed``: the episode ended
    by a scheduled or a limit reset).
    """
    n = cfg.n_envs
    dtype = state.x.dtype
    action = action.astype(dtype)
    tau_cmd = torques(cfg, action)
    p = env_plant(tp, state.draw)
    x_meas = sense(tp, state.x)  # the replies the next call sees
    x, tau = plant_period(cfg, p, state.x, state.tau, tau_cmd, state.draw.lag)
    r = reward(cfg, x, tau_cmd)
    steps = state.steps + 1
    ep_return = state.ep_return + r
    t = state.t + cfg.dt
    terminal_obs = jax_env.observation(x_meas, cfg.max_velocity)
    x_reached = x

    k_trunc, k_run, k_target = jax.random.split(key, 3)
    q_abs, v_abs = jnp.abs(x_meas[:, :2]), jnp.abs(x_meas[:, 2:])
    safety_stop = jnp.any(q_abs > SAFETY_POSITION_LIMIT, 1) | jnp.any(
        v_abs > SAFETY_VELOCITY_LIMIT, 1
    )
    new_run = (
        (steps >= cfg.max_steps)
        | (jax.random.uniform(k_trunc, (n,), dtype) < cfg.random_truncation_probability)
        | (t >= cfg.run_seconds)
        | safety_stop
    )
    k = cfg.n_disturbances
    next_time = jax_env.next_reset_time(state.reset_times, state.reset_index)
    scheduled = (~new_run) & (t >= next_time) & (state.reset_index < k)
    beyond = jnp.any(q_abs > RESETS.pos_limit, 1) | jnp.any(v_abs > RESETS.vel_limit, 1)
    limit = (~new_run) & (~scheduled) & beyond
    perturb = scheduled | limit
    done = new_run | perturb

    later = jnp.arange(k)[None, :] >= state.reset_index[:, None]
    shift = RESETS.reset_length if RESETS.shift_after_limit_reset else 0.0
    reset_times = jnp.where(limit[:, None] & later, state.reset_times + shift, state.reset_times)
    st = state._replace(x=x, x_meas=x_meas, tau=tau, reset_times=reset_times)
    st, phase_reward = jax.lax.cond(
        jnp.any(perturb),
        lambda s: _reset_phases(cfg, tp, s, perturb, k_target),
        lambda s: (s, jnp.zeros(n, dtype)),
        st,
    )
    n_phase = jax_env.reset_phase_steps(cfg.reset_length, cfg.dt)
    t = jnp.where(perturb, t + n_phase * cfg.dt, t)
    reset_index = jnp.where(scheduled, st.reset_index + 1, st.reset_index)

    # new runs: near rest, torques 0, a fresh schedule and draw, the PID's memory cleared
    def start_runs(s: TwinEnvState) -> TwinEnvState:
        x0, times, xm0, draw = _new_runs(cfg, tp, k_run, n)
        sel = new_run[:, None]
        return s._replace(
            x=jnp.where(sel, x0, s.x),
            x_meas=jnp.where(sel, xm0, s.x_meas),
            tau=jnp.where(sel, 0.0, s.tau),
            draw=TwinDraw(*(jnp.where(new_run, a, b) for a, b in zip(draw, s.draw, strict=True))),
            reset_times=jnp.where(sel, times, s.reset_times),
            pid_sum=jnp.where(sel, 0.0, s.pid_sum),
            pid_last=jnp.where(sel, 0.0, s.pid_last),
            pid_count=jnp.where(new_run, 0, s.pid_count),
        )

    st = jax.lax.cond(jnp.any(new_run), start_runs, lambda s: s, st)
    st = st._replace(
        t=jnp.where(new_run, 0.0, t),
        reset_index=jnp.where(new_run, 0, reset_index),
        steps=jnp.where(done, 0, steps),
        ep_return=jnp.where(done, 0.0, ep_return),
    )
    obs = jnp.where(done[:, None], observe(cfg, st), terminal_obs)
    pl = tp.plant
    up = m.ee_height_terms(pl, x_reached[..., 0], x_reached[..., 1], jnp) > 0.9 * (pl.l1 + pl.l2)
    return st, jax_env.StepResult(
        obs=obs,
        reward=r,
        done=done,
        terminal_obs=terminal_obs,
        episode_return=ep_return,
        episode_length=steps,
        perturbed=perturb,
        up=up,
        through=limit if cfg.limit_reset == "continue" else jnp.zeros(n, bool),
        through_reward=jnp.where(limit, phase_reward, 0.0),
        through_periods=jnp.where(limit, n_phase, 0).astype(jnp.int32),
    )


def fitted_draw(tp: TwinParams, n: int) -> TwinDraw:
    """The fitted values as a draw of ``n`` environments (no randomisation)."""
    return TwinDraw(*(jnp.full((n,), v) for v in tp.fitted))
