"""Vectorised swing-up environment in JAX for AR-EAPO training.

Pure functions on a batch of ``n`` environments (explicit leading axis, no
``vmap``), so that a whole rollout compiles into one ``lax.scan`` and the rare
reset phase (below) runs as a real conditional, not as a masked select in every
step. The physics are the project's (``vimppi_controller.model.xdot_terms``),
integrated with the harness's classic RK4 step (the operation order of
``vimppi_controller.harness.simulator.rk4_step``).

What the environment does (``EnvConfig`` in ``ar_eapo_policy.env`` holds the
numbers; they are the official AR-EAPO training values, SPEC section 6):

* action ``a`` in ``[-1, 1]`` (``(n,)``), torque ``max_torque * a`` on the
  actuated joint and 0 on the passive one, held over one RK4 step of ``dt``;
* reward on the next state ``x'``: ``-reward_scale (xe^T diag(Q) xe + R tau^2)``
  with ``xe = [q1' mod 2pi, wrap(q2'), dq1', dq2'] - [pi, 0, 0, 0]``;
* observation ``[(q1 mod 2pi - pi)/pi, (q2 mod 2pi - pi)/pi, clip(dq1)/vmax,
  clip(dq2)/vmax]`` (normalisation, VecNormalize's, is the trainer's business);
* no termination; every episode end is a truncation (the trainer bootstraps it).

Two reset schemes (``EnvConfig.scheme``):

``official``
    The upstream training: every episode starts at ``reset_noise * N(0, 1)``
    around rest and is truncated after ``max_steps`` steps or, at each step, with
    probability ``random_truncation_probability``.

``simulation_v3``
    The evaluation protocol of the simulation stage (SPEC section 3), as
    episodes. Each environment plays *runs* of ``run_seconds`` (60 s) that start
    near rest. A run has ``n_disturbances`` (15) resets at the upstream times
    ``linspace(T/(n+1), T - T/(n+1), n) + U(-1, 1)``; at each, the harness's reset
    phase takes over: the upstream PID (kp 10, ki 0.1, kd 1, its own dt 0.001,
    error history kept over the run's resets), plus gravity compensation, torque
    clipped to the plant's [6, 6] Nm, drives both joints toward a random state
    (angles ``U(-pi, pi)``, velocities 0) for 101 harness steps of 0.002 s (the
    harness's reset mode lasts until more than ``reset_length`` has passed: 100 or
    101 steps there, as its float time rounds). The
    policy is not asked during the phase. A reset ends the episode (truncation:
    the policy is not to blame for it) and the next episode starts where the
    reset phase left the pendulum, which is what the policy meets in the
    leaderboard. ``max_steps`` and ``random_truncation_probability`` end a run
    early (a new one starts near rest); set the probability to 0 for the protocol
    alone. At construction each environment starts at a random point of its first
    run (from a random rest state), so the ``n`` runs are out of phase.

Physics run in the dtype of the state: float64 when JAX's x64 mode is on (the
trainer's script turns it on), else float32. Observations are float32.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from ar_eapo_policy.env import ACTUATED_JOINT, SCHEMES, EnvConfig
from vimppi_controller import model as m
from vimppi_controller.model import ModelParams

#: The harness's step and the reset PID's own step [s] (simulation stage).
HARNESS_DT = 0.002
PID_DT = 0.001
#: Reset PID gains ``(kp, ki, kd)`` of the simulation stage.
PID_GAINS = (10.0, 0.1, 1.0)
#: Torque limit of the plant during the reset phase (both motors) [Nm].
PLANT_TORQUE_LIMIT = 6.0

_TWO_PI = 2.0 * math.pi


def physics_dtype() -> Any:
    """float64 when JAX's x64 mode is on, else float32."""
    return jax.dtypes.canonicalize_dtype(np.float64)


class EnvState(NamedTuple):
    """State of ``n`` environments (a pytree).

    Attributes:
        x: ``(n, 4)`` unwrapped states [rad, rad, rad/s, rad/s].
        t: ``(n,)`` time since the run (``official``: the episode) started [s].
        steps: ``(n,)`` int32 policy steps in the current episode.
        ep_return: ``(n,)`` sum of rewards in the current episode.
        reset_times: ``(n, k)`` reset times of the current run [s] (``k = 0`` for
            ``official``).
        reset_index: ``(n,)`` int32 index of the next reset.
        pid_sum: ``(n, 2)`` sum of the reset PID's position errors over the run [rad].
        pid_last: ``(n, 2)`` last position error of the reset PID [rad].
        pid_count: ``(n,)`` int32 number of errors the PID has stored in the run.
    """

    x: Any
    t: Any
    steps: Any
    ep_return: Any
    reset_times: Any
    reset_index: Any
    pid_sum: Any
    pid_last: Any
    pid_count: Any


class StepResult(NamedTuple):
    """What one step of ``n`` environments returns.

    Attributes:
        obs: ``(n, 4)`` float32 observation after the step (of the new episode's
            first state where an episode ended).
        reward: ``(n,)`` reward of the step.
        done: ``(n,)`` bool, the episode ended (always a truncation).
        terminal_obs: ``(n, 4)`` float32 observation of the state the step
            reached, before any reset (the bootstrap state where ``done``).
        episode_return: ``(n,)`` return of the episode that ended (where ``done``).
        episode_length: ``(n,)`` int32 length of the episode that ended.
        perturbed: ``(n,)`` bool, the episode ended by a reset phase.
        up: ``(n,)`` bool, the end-effector of the state the step reached is above
            the competition's line ``0.9 (l1 + l2)``.
        through: ``(n,)`` bool, the episode ended by a reset that the trainer sees
            through (``EnvConfig.limit_reset`` ``continue``): not a timeout, ``obs`` is
            the next state, reached ``through_periods`` periods later.
        through_reward: ``(n,)`` the summed state reward of the limit reset's phase
            (0 elsewhere).
        through_periods: ``(n,)`` int32 control periods of the limit reset's phase
            (0 elsewhere).
    """

    obs: Any
    reward: Any
    done: Any
    terminal_obs: Any
    episode_return: Any
    episode_length: Any
    perturbed: Any
    up: Any
    through: Any
    through_reward: Any
    through_periods: Any


def check_scheme(scheme: str) -> str:
    """Return ``scheme`` if known, else raise an error listing the valid ones."""
    if scheme not in SCHEMES:
        raise ValueError(f"unknown env.scheme {scheme!r}: choose one of {', '.join(SCHEMES)}")
    return scheme


def plant(dtype: Any = None) -> ModelParams:
    """The training plant as JAX arrays: the competition model (friction and motor
    inertia 0), both joints able to act (the passive one gets 0 from the policy,
    both get the reset PID's torque), limits [6, 6] Nm."""
    dtype = dtype or physics_dtype()
    p = m.plant_params()
    return ModelParams(*(jnp.asarray(v, dtype) for v in p))


def reset_phase_steps(reset_length: float, dt: float = HARNESS_DT) -> int:
    """Harness steps of one reset phase: the harness's reset mode runs until its timer
    exceeds ``reset_length``, which is 101 steps of 0.002 s for 0.2 s in exact arithmetic
    (the harness's float-accumulated time makes it 100 or 101, run by run)."""
    return math.floor(reset_length / dt + 1e-9) + 1


# ---------------------------------------------------------------------------
# Physics, reward, observation: batches of states (..., 4).
# ---------------------------------------------------------------------------


def rk4_step(p: ModelParams, x: Any, u1: Any, u2: Any, dt: float) -> Any:
    """One classic RK4 step, torque held, in the harness's operation order.

    ``x``: ``(..., 4)``; ``u1``, ``u2``: torques [Nm] of shape ``(...)``. Returns
    ``(..., 4)``. Torques are not clipped here.
    """
    f = m.xdot_terms
    q1, q2, v1, v2 = x[..., 0], x[..., 1], x[..., 2], x[..., 3]
    h = 0.5 * dt
    a1, a2, a3, a4 = f(p, q1, q2, v1, v2, u1, u2, jnp)
    b1, b2, b3, b4 = f(p, q1 + h * a1, q2 + h * a2, v1 + h * a3, v2 + h * a4, u1, u2, jnp)
    c1, c2, c3, c4 = f(p, q1 + h * b1, q2 + h * b2, v1 + h * b3, v2 + h * b4, u1, u2, jnp)
    d1, d2, d3, d4 = f(p, q1 + dt * c1, q2 + dt * c2, v1 + dt * c3, v2 + dt * c4, u1, u2, jnp)
    return jnp.stack(
        [
            q1 + dt * ((a1 + 2.0 * (b1 + c1) + d1) / 6.0),
            q2 + dt * ((a2 + 2.0 * (b2 + c2) + d2) / 6.0),
            v1 + dt * ((a3 + 2.0 * (b3 + c3) + d3) / 6.0),
            v2 + dt * ((a4 + 2.0 * (b4 + c4) + d4) / 6.0),
        ],
        -1,
    )


def torques(cfg: EnvConfig, action: Any) -> tuple[Any, Any]:
    """Joint torques ``(tau1, tau2)`` [Nm] of actions in ``[-1, 1]`` (shape ``(...)``)."""
    tau = cfg.max_torque * action
    zero = jnp.zeros_like(tau)
    return (tau, zero) if ACTUATED_JOINT[cfg.robot] == 0 else (zero, tau)


def observation(x: Any, max_velocity: float) -> Any:
    """Scaled observation ``(..., 4)`` float32 of states ``(..., 4)``."""
    q = (jnp.mod(x[..., :2], _TWO_PI) - math.pi) / math.pi
    v = jnp.clip(x[..., 2:], -max_velocity, max_velocity) / max_velocity
    return jnp.concatenate([q, v], -1).astype(jnp.float32)


def reward(cfg: EnvConfig, x_next: Any, action: Any) -> Any:
    """``-reward_scale (xe^T diag(Q) xe + R tau^2)`` of shape ``(...)``."""
    e1 = jnp.mod(x_next[..., 0], _TWO_PI) - math.pi
    e2 = jnp.mod(x_next[..., 1] + math.pi, _TWO_PI) - math.pi
    q = cfg.Q
    tau = cfg.max_torque * action
    cost = (
        q[0] * e1 * e1
        + q[1] * e2 * e2
        + q[2] * x_next[..., 2] ** 2
        + q[3] * x_next[..., 3] ** 2
        + cfg.R * tau * tau
    )
    return -cfg.reward_scale * cost


# ---------------------------------------------------------------------------
# The reset phase of the simulation stage
# ---------------------------------------------------------------------------


def reset_phase(
    p: ModelParams,
    x: Any,
    target: Any,
    pid_sum: Any,
    pid_last: Any,
    pid_count: Any,
    n_steps: int,
) -> tuple[Any, Any, Any, Any]:
    """The harness's reset mode: ``n_steps`` harness steps of PID plus gravity compensation.

    Per step: ``e = target - q``; ``u = clip(kp e + ki sum(e) pid_dt + kd (e -
    e_prev) / pid_dt)`` (D term 0 until more than two errors are stored; the
    history spans the run, as upstream), ``u <- clip(u - G(q), +-6)`` (gravity
    compensation, then the plant's limit), one RK4 step of 0.002 s.

    Args:
        p: plant parameters (``plant()``).
        x: ``(n, 4)`` states; ``target``: ``(n, 2)`` target angles [rad].
        pid_sum, pid_last: ``(n, 2)``; ``pid_count``: ``(n,)`` the PID's memory.
        n_steps: harness steps (``reset_phase_steps``).

    Returns ``(x, pid_sum, pid_last, pid_count)`` after the phase.
    """
    kp, ki, kd = PID_GAINS
    lim = PLANT_TORQUE_LIMIT

    def body(_: int, carry: tuple[Any, ...]) -> tuple[Any, ...]:
        x, s, last, count = carry
        e = target - x[..., :2]
        count = count + 1
        s = s + e
        d = jnp.where((count > 2)[:, None], kd * (e - last) / PID_DT, 0.0)
        u = jnp.clip(kp * e + ki * s * PID_DT + d, -lim, lim)
        g1, g2 = m.gravity_terms(p, x[..., 0], x[..., 1], jnp)
        u1 = jnp.clip(u[:, 0] - g1, -lim, lim)
        u2 = jnp.clip(u[:, 1] - g2, -lim, lim)
        return rk4_step(p, x, u1, u2, HARNESS_DT), s, e, count

    return jax.lax.fori_loop(0, n_steps, body, (x, pid_sum, pid_last, pid_count))


# ---------------------------------------------------------------------------
# Reset and step
# ---------------------------------------------------------------------------


#: Environments whose reset phase is computed together: the phase costs 101 RK4 steps, so
#: it runs on the few environments being reset (gathered into this many slots, more
#: rounds if more are due at once), not on the whole batch.
RESET_SLOTS = 4


def _reset_phases(
    cfg: EnvConfig, p: ModelParams, x: Any, pid: tuple[Any, Any, Any], due: Any, key: Any
) -> tuple[Any, tuple[Any, Any, Any]]:
    """Run the reset phase on the environments where ``due`` (``(n,)`` bool), each
    toward a random target (angles ``U(-pi, pi)``); the others are unchanged."""
    n = cfg.n_envs
    slots = min(RESET_SLOTS, n)
    target = jax.random.uniform(key, (n, 2), x.dtype, -math.pi, math.pi)
    n_phase = reset_phase_steps(cfg.reset_length)

    def body(c: tuple[Any, ...]) -> tuple[Any, ...]:
        x, (s, last, count), pending = c
        idx = jnp.nonzero(pending, size=slots, fill_value=n)[0]
        take = jnp.minimum(idx, n - 1)
        xr, sr, lr, cr = reset_phase(
            p, x[take], target[take], s[take], last[take], count[take], n_phase
        )
        put = idx  # n (out of range) for empty slots: dropped
        return (
            x.at[put].set(xr, mode="drop"),
            (
                s.at[put].set(sr, mode="drop"),
                last.at[put].set(lr, mode="drop"),
                count.at[put].set(cr, mode="drop"),
            ),
            pending.at[put].set(False, mode="drop"),
        )

    x, pid, _ = jax.lax.while_loop(lambda c: jnp.any(c[2]), body, (x, pid, due))
    return x, pid


def _n_resets(cfg: EnvConfig) -> int:
    return 0 if cfg.scheme == "official" else cfg.n_disturbances


def draw_reset_times(cfg: EnvConfig, key: Any, n: int, dtype: Any) -> Any:
    """Reset times ``(n, k)`` of fresh runs: ``linspace(T / (k + 1), T - T / (k + 1), k)
    + U(-1, 1)`` (``k`` the scheme's resets per run, none for ``official``)."""
    k = _n_resets(cfg)
    T = cfg.run_seconds
    base = jnp.linspace(T / (k + 1), T - T / (k + 1), k, dtype=dtype)
    return base + 2.0 * (jax.random.uniform(key, (n, k), dtype) - 0.5)


def rest_states(cfg: EnvConfig, key: Any, n: int, dtype: Any) -> Any:
    """States ``(n, 4)`` near rest (``reset_noise`` spread): where a run starts."""
    return cfg.reset_noise * jax.random.normal(key, (n, 4), dtype)


def start_out_of_phase(
    cfg: EnvConfig, times: Any, x: Any, k_phase: Any, k_target: Any
) -> tuple[Any, Any, Any]:
    """Fresh runs moved to a uniformly random time of themselves, so the environments are
    out of phase: ``(t (n,), index of the next reset (n,), x (n, 4))``, an environment
    past a reset at a random reset target (angles ``U(-pi, pi)``, at rest)."""
    n, dtype = x.shape[0], x.dtype
    t = jax.random.uniform(k_phase, (n,), dtype, 0.0, cfg.run_seconds)
    index = jnp.sum(times < t[:, None], axis=1).astype(jnp.int32)
    q = jax.random.uniform(k_target, (n, 2), dtype, -math.pi, math.pi)
    x = jnp.where((index > 0)[:, None], jnp.concatenate([q, jnp.zeros_like(q)], 1), x)
    return t, index, x


def next_reset_time(reset_times: Any, reset_index: Any) -> Any:
    """The time ``(n,)`` of each environment's next reset (``inf`` after the last)."""
    n = reset_times.shape[0]
    return jnp.take_along_axis(
        jnp.concatenate([reset_times, jnp.full((n, 1), jnp.inf, reset_times.dtype)], 1),
        reset_index[:, None],
        1,
    )[:, 0]


def reset(cfg: EnvConfig, p: ModelParams, key: Any) -> tuple[EnvState, Any]:
    """Start ``cfg.n_envs`` environments; returns the state and the observations ``(n, 4)``.

    ``official``: every environment near rest. ``simulation_v3``: each at a
    uniformly random time of its first run, at a random reset target (angles
    ``U(-pi, pi)``, velocities 0), with the resets before that time spent.
    """
    check_scheme(cfg.scheme)
    if cfg.scheme not in ("official", "simulation_v3"):
        raise ValueError(
            f"env.scheme {cfg.scheme!r} is implemented by ar_eapo_policy.jax_twin_env, not "
            "jax_env: use jax_algorithm.env_module(cfg)"
        )
    n = cfg.n_envs
    dtype = p.m1.dtype
    k_rest, k_times, k_phase, k_target = jax.random.split(key, 4)
    x = rest_states(cfg, k_rest, n, dtype)
    times = draw_reset_times(cfg, k_times, n, dtype)
    t = jnp.zeros(n, dtype)
    index = jnp.zeros(n, jnp.int32)
    if cfg.scheme == "simulation_v3":
        t, index, x = start_out_of_phase(cfg, times, x, k_phase, k_target)
    zeros_i = jnp.zeros(n, jnp.int32)
    state = EnvState(
        x=x,
        t=t,
        steps=zeros_i,
        ep_return=jnp.zeros(n, dtype),
        reset_times=times,
        reset_index=index,
        pid_sum=jnp.zeros((n, 2), dtype),
        pid_last=jnp.zeros((n, 2), dtype),
        pid_count=zeros_i,
    )
    return state, observation(x, cfg.max_velocity)


def observe(cfg: EnvConfig, state: EnvState) -> Any:
    """The observation ``(n, 4)`` float32 of the environments' current states."""
    return observation(state.x, cfg.max_velocity)


def step(
    cfg: EnvConfig, p: ModelParams, state: EnvState, action: Any, key: Any
) -> tuple[EnvState, StepResult]:
    """One policy step of all environments, with automatic reset of ended episodes.

    Args:
        cfg: the environment settings (static).
        p: plant parameters (``plant()``), a pytree argument.
        state: the environments' state.
        action: ``(n,)`` actions in ``[-1, 1]``.
        key: PRNG key of this step.
    """
    n = cfg.n_envs
    dtype = state.x.dtype
    action = action.astype(dtype)
    u1, u2 = torques(cfg, action)
    x = rk4_step(p, state.x, u1, u2, cfg.dt)
    r = reward(cfg, x, action)
    steps = state.steps + 1
    ep_return = state.ep_return + r
    t = state.t + cfg.dt
    terminal_obs = observation(x, cfg.max_velocity)
    x_reached = x

    k_trunc, k_rest, k_times, k_target = jax.random.split(key, 4)
    new_run = (steps >= cfg.max_steps) | (
        jax.random.uniform(k_trunc, (n,), dtype) < cfg.random_truncation_probability
    )
    if cfg.scheme == "official":
        perturb = jnp.zeros(n, bool)
    else:
        new_run = new_run | (t >= cfg.run_seconds)
        k = _n_resets(cfg)
        next_time = next_reset_time(state.reset_times, state.reset_index)
        perturb = (~new_run) & (t >= next_time) & (state.reset_index < k)
    done = new_run | perturb

    pid = (state.pid_sum, state.pid_last, state.pid_count)
    reset_index = state.reset_index
    if cfg.scheme == "simulation_v3":
        x, pid = jax.lax.cond(
            jnp.any(perturb),
            lambda a: _reset_phases(cfg, p, a[0], a[1], perturb, k_target),
            lambda a: a,
            (x, pid),
        )
        t = jnp.where(perturb, t + reset_phase_steps(cfg.reset_length) * HARNESS_DT, t)
        reset_index = jnp.where(perturb, reset_index + 1, reset_index)

    # new runs: near rest, a fresh schedule, the PID's memory cleared (drawn only when due)
    def start_runs(a: tuple[Any, ...]) -> tuple[Any, ...]:
        x, t, times, index, (s, last, count) = a
        sel = new_run[:, None]
        return (
            jnp.where(sel, rest_states(cfg, k_rest, n, dtype), x),
            jnp.where(new_run, 0.0, t),
            jnp.where(sel, draw_reset_times(cfg, k_times, n, dtype), times),
            jnp.where(new_run, 0, index),
            (jnp.where(sel, 0.0, s), jnp.where(sel, 0.0, last), jnp.where(new_run, 0, count)),
        )

    x, t, reset_times, reset_index, pid = jax.lax.cond(
        jnp.any(new_run), start_runs, lambda a: a, (x, t, state.reset_times, reset_index, pid)
    )
    pid_sum, pid_last, pid_count = pid

    new_state = EnvState(
        x=x,
        t=t,
        steps=jnp.where(done, 0, steps),
        ep_return=jnp.where(done, 0.0, ep_return),
        reset_times=reset_times,
        reset_index=reset_index,
        pid_sum=pid_sum,
        pid_last=pid_last,
        pid_count=pid_count,
    )
    obs = jnp.where(done[:, None], observation(x, cfg.max_velocity), terminal_obs)
    return new_state, StepResult(
        obs=obs,
        reward=r,
        done=done,
        terminal_obs=terminal_obs,
        episode_return=ep_return,
        episode_length=steps,
        perturbed=perturb,
        up=m.ee_height_terms(p, x_reached[..., 0], x_reached[..., 1], jnp) > 0.9 * (p.l1 + p.l2),
        through=jnp.zeros(n, bool),  # no limit resets in these schemes
        through_reward=jnp.zeros(n, r.dtype),
        through_periods=jnp.zeros(n, jnp.int32),
    )
