"""Swing-up environment for AR-EAPO training, built on the project's model.

The environment follows the upstream AR-EAPO training environment
(RealAIGym ``double_pendulum``, ``examples/reinforcement_learning/AR_EAPO``):

* dynamics: the competition model (``vimppi_controller.model``) with motor
  inertia, damping and Coulomb friction 0; one classic RK4 step of ``dt``
  (0.01 s) per environment step, the torque held over the step, the state kept
  unbounded (angles never wrapped, velocities never clipped in the state);
* action ``a`` in ``[-1, 1]`` (shape ``(1,)``), torque ``max_torque * a`` on the
  actuated joint (pendubot: joint 1, acrobot: joint 2), 0 on the other;
* reward on the *next* state ``x'``::

      r = -reward_scale * (xe^T diag(Q) xe + R tau^2),
      xe = [q1' mod 2pi, wrap(q2') , dq1', dq2'] - [pi, 0, 0, 0]

  with ``q1`` wrapped to ``[0, 2pi)`` and ``q2`` to ``[-pi, pi)``;
* observation ``[(q1 mod 2pi - pi)/pi, (q2 mod 2pi - pi)/pi,
  clip(dq1, +-vmax)/vmax, clip(dq2, +-vmax)/vmax]`` (as the official
  controller scales it);
* episodes: start at ``reset_noise * N(0, 1)`` per state component, truncated
  after ``max_steps`` steps or, at every step, with probability
  ``random_truncation_probability``; never terminated (upstream has no
  termination, not even on high velocities).

Two implementations share the same array functions: ``SwingUpEnv`` (one
gymnasium environment, for ``DummyVecEnv`` and tests) and ``SwingUpVecEnv`` (a
NumPy-vectorised stable-baselines3 ``VecEnv`` of ``n_envs`` environments, much
faster than ``DummyVecEnv`` on a CPU).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, fields
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecNormalize

from vimppi_controller.model import ModelParams, check_robot, make_params, xdot_terms

#: Upright goal ``[pi, 0, 0, 0]`` [rad, rad, rad/s, rad/s].
GOAL = np.array([np.pi, 0.0, 0.0, 0.0])

#: Index of the actuated joint per robot.
ACTUATED_JOINT = {"pendubot": 0, "acrobot": 1}

#: Episode schemes (``EnvConfig.scheme``): ``ar_eapo_policy.jax_env`` implements the first
#: two, ``ar_eapo_policy.jax_twin_env`` ``twin_icra2025``; the NumPy environments below
#: only ``official``.
SCHEMES = ("official", "simulation_v3", "twin_icra2025")
#: Schemes whose action drives both joints (``(2,)``: action ``i`` drives joint ``i``, the
#: passive one within ``EnvConfig.passive_torque``); the others drive the actuated joint
#: only (``(1,)``).
PER_JOINT_SCHEMES = ("twin_icra2025",)

#: ``EnvConfig.limit_reset``: how the JAX trainer treats a limit reset, and the schemes
#: that have limit resets.
LIMIT_RESET_MODES = ("truncate", "continue")
LIMIT_RESET_SCHEMES = ("twin_icra2025",)


@dataclass(frozen=True)
class EnvConfig:
    """Settings of the swing-up environment (upstream AR-EAPO training values).

    Attributes:
        robot: ``pendubot`` or ``acrobot``.
        dt: integration step per environment step [s].
        max_torque: torque of action 1.0 on the actuated joint [Nm].
        max_velocity: velocity scale of the observation ``vmax`` [rad/s].
        max_steps: episode length before truncation [steps].
        Q: reward weights on ``xe`` (4 numbers).
        R: reward weight on the torque squared.
        reward_scale: factor of the (negative) quadratic cost.
        random_truncation_probability: per-step probability of ending an episode.
        reset_noise: standard deviation of the start state around rest.
        n_envs: number of parallel environments.
        norm_obs: wrap the environments in ``VecNormalize`` (observations only).
        vectorized: use ``SwingUpVecEnv`` (True) or ``DummyVecEnv`` of
            ``SwingUpEnv`` (False); the stable-baselines3 trainer only.
        scheme: how episodes start and end: ``official`` (the upstream training:
            near rest, truncated after ``max_steps`` or at random) or
            ``simulation_v3`` (the simulation stage's 60 s runs with their random
            resets, see ``ar_eapo_policy.jax_env``; the JAX trainer only).
        n_disturbances: resets per run (``simulation_v3``).
        run_seconds: length of a run [s] (``simulation_v3``).
        reset_length: the reset phase lasts until more than this has passed [s]
            (``simulation_v3``, ``twin_icra2025``).
        passive_torque: torque of action 1.0 on the passive joint [Nm]
            (``twin_icra2025``: the 2-D action of the hardware policies; the rules
            allow 0.5).
        randomisation_scale: factor of the twin's one-sigma spreads in the per-run draws
            of its uncertain parameters (``twin_icra2025``; 0: the fitted twin).
        twin: the twin to train on, a YAML path or a shipped name (``twin_icra2025``;
            ``None``: ``configs/twin/<robot>.yaml``).
        limit_reset: what the JAX trainer makes of a limit reset (``twin_icra2025``,
            whose loop resets the robot when ``|q| > 3.5 pi`` or ``|dq| > 20 rad/s``):
            ``truncate`` (the episode ends as a timeout, bootstrapped from the state
            before the reset, so the policy never pays for one) or ``continue`` (the
            reset is a transition the policy caused: the step's reward adds the cost of
            the states of the reset phase net of the average reward, and the next value
            is that of the state after the reset).
    """

    robot: str = "pendubot"
    dt: float = 0.01
    max_torque: float = 6.0
    max_velocity: float = 20.0
    max_steps: int = 1000
    Q: tuple[float, float, float, float] = (50.0, 50.0, 4.0, 2.0)
    R: float = 1.0
    reward_scale: float = 0.001
    random_truncation_probability: float = 0.001
    reset_noise: float = 0.01
    n_envs: int = 64
    norm_obs: bool = True
    vectorized: bool = True
    scheme: str = "official"
    n_disturbances: int = 15
    run_seconds: float = 60.0
    reset_length: float = 0.2
    passive_torque: float = 0.5
    randomisation_scale: float = 1.0
    twin: str | None = None
    limit_reset: str = "truncate"

    @property
    def action_dim(self) -> int:
        """Size of the action: 2 for :data:`PER_JOINT_SCHEMES`, else 1."""
        return 2 if self.scheme in PER_JOINT_SCHEMES else 1

    def __post_init__(self) -> None:
        if self.scheme not in SCHEMES:
            raise ValueError(
                f"unknown env.scheme {self.scheme!r}: choose one of {', '.join(SCHEMES)}"
            )
        if self.n_disturbances < 0 or not self.run_seconds > 0 or not self.reset_length > 0:
            raise ValueError(
                "n_disturbances must be non-negative, run_seconds and reset_length positive"
            )
        if self.robot not in ACTUATED_JOINT:
            check_robot(self.robot)
            raise ValueError(
                f"AR-EAPO trains an underactuated robot: robot must be one of "
                f"{sorted(ACTUATED_JOINT)}, got {self.robot!r}"
            )
        object.__setattr__(self, "Q", tuple(float(q) for q in self.Q))
        if len(self.Q) != 4 or any(q < 0 for q in self.Q):
            raise ValueError(f"Q must be 4 non-negative numbers, got {self.Q!r}")
        for name in ("dt", "max_torque", "max_velocity"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)!r}")
        if self.max_steps < 1 or self.n_envs < 1:
            raise ValueError("max_steps and n_envs must be at least 1")
        if not 0.0 <= self.random_truncation_probability < 1.0:
            raise ValueError(
                "random_truncation_probability must be in [0, 1), got "
                f"{self.random_truncation_probability!r}"
            )
        if self.R < 0 or self.reward_scale < 0 or self.reset_noise < 0:
            raise ValueError("R, reward_scale and reset_noise must be non-negative")
        for name in ("passive_torque", "randomisation_scale"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ValueError(f"{name} must be a number, got {value!r}")
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be finite and >= 0, got {value!r}")
        if self.passive_torque > self.max_torque:
            raise ValueError(
                f"passive_torque ({self.passive_torque!r} Nm) must not exceed max_torque "
                f"({self.max_torque!r} Nm); the rules allow 0.5 Nm on the passive joint"
            )
        if self.limit_reset not in LIMIT_RESET_MODES:
            raise ValueError(
                f"unknown env.limit_reset {self.limit_reset!r}: choose one of "
                f"{', '.join(LIMIT_RESET_MODES)}"
            )
        if self.limit_reset != "truncate" and self.scheme not in LIMIT_RESET_SCHEMES:
            raise ValueError(
                f"env.limit_reset {self.limit_reset!r} needs limit resets: only scheme "
                f"{', '.join(LIMIT_RESET_SCHEMES)} has them; leave it 'truncate' for "
                f"scheme {self.scheme!r}"
            )
        if self.twin is not None and not (isinstance(self.twin, str) and self.twin.strip()):
            raise ValueError(
                f"twin must be a twin YAML path or a shipped twin name (pendubot, acrobot), "
                f"or null for the robot's own, got {self.twin!r}"
            )

    def to_dict(self) -> dict[str, Any]:
        """Plain, YAML-friendly dict."""
        d = asdict(self)
        d["Q"] = list(self.Q)
        return d

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))


def env_params(cfg: EnvConfig) -> ModelParams:
    """Model parameters of the training plant as Python floats (``xp=math`` ready).

    The competition model (motor inertia, damping and friction already 0),
    ``B`` of the robot, torque limit ``max_torque`` on the actuated joint.
    """
    limit = [0.0, 0.0]
    limit[ACTUATED_JOINT[cfg.robot]] = cfg.max_torque
    return make_params(cfg.robot, torque_limit=limit).as_floats()


# ---------------------------------------------------------------------------
# Array functions: x of shape (..., 4), torques of shape (...); NumPy or floats.
# ---------------------------------------------------------------------------


def torques(cfg: EnvConfig, action: Any) -> tuple[Any, Any]:
    """Joint torques ``(tau1, tau2)`` [Nm] for actions in ``[-1, 1]`` of shape ``(...)``."""
    tau = cfg.max_torque * np.asarray(action, dtype=np.float64)
    zero = np.zeros_like(tau)
    return (tau, zero) if ACTUATED_JOINT[cfg.robot] == 0 else (zero, tau)


def rk4_components(
    p: ModelParams, s: tuple[Any, Any, Any, Any], u1: Any, u2: Any, dt: float, xp: Any = np
) -> tuple[Any, Any, Any, Any]:
    """One classic RK4 step with the torque held, on state components ``s``.

    ``s = (q1, q2, dq1, dq2)`` as floats (``xp=math``) or same-shaped arrays
    (``xp=numpy``). Uses the project's ``xdot_terms`` (the equations are not
    repeated here).
    """

    def f(z: tuple[Any, ...]) -> tuple[Any, ...]:
        return xdot_terms(p, z[0], z[1], z[2], z[3], u1, u2, xp)

    k1 = f(s)
    k2 = f(tuple(a + 0.5 * dt * k for a, k in zip(s, k1, strict=True)))
    k3 = f(tuple(a + 0.5 * dt * k for a, k in zip(s, k2, strict=True)))
    k4 = f(tuple(a + dt * k for a, k in zip(s, k3, strict=True)))
    q1, q2, v1, v2 = (
        a + dt / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
        for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4, strict=True)
    )
    return q1, q2, v1, v2


def rk4_step(p: ModelParams, x: np.ndarray, u1: Any, u2: Any, dt: float) -> np.ndarray:
    """``rk4_components`` on states ``x`` of shape ``(..., 4)`` -> ``(..., 4)``."""
    x = np.asarray(x, dtype=np.float64)
    s = (x[..., 0], x[..., 1], x[..., 2], x[..., 3])
    return np.stack(rk4_components(p, s, u1, u2, dt, np), -1)


def observation(x: np.ndarray, max_velocity: float) -> np.ndarray:
    """Scaled observation of states ``x`` ``(..., 4)`` -> ``(..., 4)`` in ``[-1, 1]``.

    ``[(q1 mod 2pi - pi)/pi, (q2 mod 2pi - pi)/pi, clip(dq1)/vmax, clip(dq2)/vmax]``.
    """
    x = np.asarray(x, dtype=np.float64)
    two_pi = 2.0 * np.pi
    q = (np.mod(x[..., :2], two_pi) - np.pi) / np.pi
    v = np.clip(x[..., 2:], -max_velocity, max_velocity) / max_velocity
    return np.concatenate([q, v], -1)


def state_error(x: np.ndarray) -> np.ndarray:
    """Reward error ``xe`` ``(..., 4)``: ``q1`` wrapped to ``[0, 2pi)``, ``q2`` to
    ``[-pi, pi)``, minus the goal ``[pi, 0, 0, 0]``."""
    x = np.asarray(x, dtype=np.float64)
    two_pi = 2.0 * np.pi
    q1 = np.mod(x[..., 0], two_pi)
    q2 = np.mod(x[..., 1] + np.pi, two_pi) - np.pi
    return np.stack([q1, q2, x[..., 2], x[..., 3]], -1) - GOAL


def reward(cfg: EnvConfig, x_next: np.ndarray, action: Any) -> np.ndarray:
    """Reward ``-scale (xe^T diag(Q) xe + R tau^2)`` of shape ``(...)``.

    ``x_next``: state after the step ``(..., 4)``; ``action``: in ``[-1, 1]``, ``(...)``.
    """
    xe = state_error(x_next)
    tau = cfg.max_torque * np.asarray(action, dtype=np.float64)
    cost = np.sum(np.asarray(cfg.Q) * xe * xe, -1) + cfg.R * tau * tau
    return -cfg.reward_scale * cost


def _action_space() -> gym.spaces.Box:
    return gym.spaces.Box(-1.0, 1.0, (1,), np.float64)


def _observation_space() -> gym.spaces.Box:
    return gym.spaces.Box(-1.0, 1.0, (4,), np.float64)


# ---------------------------------------------------------------------------
# Environments
# ---------------------------------------------------------------------------


class SwingUpEnv(gym.Env):
    """One swing-up environment (gymnasium API); see the module docstring.

    ``self.x`` is the unwrapped state ``[q1, q2, dq1, dq2]``; ``info`` after a
    step holds ``x`` (a copy of it) and ``tau`` (the applied torques [Nm]).
    """

    metadata = {"render_modes": []}  # noqa: RUF012

    def __init__(self, config: EnvConfig | None = None) -> None:
        super().__init__()
        self.cfg = config or EnvConfig()
        self.params = env_params(self.cfg)
        self.observation_space = _observation_space()
        self.action_space = _action_space()
        self.x = np.zeros(4)
        self._steps = 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed, options=options)
        self._steps = 0
        self.x = self.np_random.standard_normal(4) * self.cfg.reset_noise
        return observation(self.x, self.cfg.max_velocity), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = float(np.asarray(action, dtype=np.float64).reshape(-1)[0])
        u1, u2 = torques(self.cfg, a)
        s = tuple(float(v) for v in self.x)
        self.x = np.array(rk4_components(self.params, s, float(u1), float(u2), self.cfg.dt, math))
        r = float(reward(self.cfg, self.x, a))
        self._steps += 1
        truncated = bool(
            self._steps >= self.cfg.max_steps
            or self.np_random.random() < self.cfg.random_truncation_probability
        )
        info = {"x": self.x.copy(), "tau": np.array([float(u1), float(u2)])}
        return observation(self.x, self.cfg.max_velocity), r, False, truncated, info


class SwingUpVecEnv(VecEnv):
    """``n_envs`` swing-up environments stepped together with NumPy.

    Behaves like ``DummyVecEnv`` of ``SwingUpEnv`` wrapped in a ``Monitor``:
    automatic reset, ``terminal_observation`` and ``TimeLimit.truncated`` in the
    infos of finished environments, ``episode`` statistics (``r``, ``l``, ``t``).
    ``self.x`` holds the states ``(n_envs, 4)``.
    """

    def __init__(self, config: EnvConfig | None = None, seed: int | None = None) -> None:
        self.cfg = config or EnvConfig()
        self.render_mode = None
        super().__init__(self.cfg.n_envs, _observation_space(), _action_space())
        self.params = env_params(self.cfg)
        self._rng = np.random.default_rng(seed)
        n = self.num_envs
        self.x = np.zeros((n, 4))
        self._steps = np.zeros(n, dtype=np.int64)
        self._ep_return = np.zeros(n)
        self._actions = np.zeros(n)
        self._t0 = time.time()

    # -- VecEnv API -----------------------------------------------------------

    def seed(self, seed: int | None = None) -> list[int | None]:
        self._rng = np.random.default_rng(seed)
        return [seed] * self.num_envs

    def reset(self) -> np.ndarray:
        n = self.num_envs
        self.x = self._rng.standard_normal((n, 4)) * self.cfg.reset_noise
        self._steps[:] = 0
        self._ep_return[:] = 0.0
        return observation(self.x, self.cfg.max_velocity)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1)[:, 0]

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        cfg = self.cfg
        a = self._actions
        u1, u2 = torques(cfg, a)
        self.x = rk4_step(self.params, self.x, u1, u2, cfg.dt)
        rewards = reward(cfg, self.x, a)
        self._steps += 1
        self._ep_return += rewards
        trunc = (self._steps >= cfg.max_steps) | (
            self._rng.random(self.num_envs) < cfg.random_truncation_probability
        )
        obs = observation(self.x, cfg.max_velocity)
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        done_idx = np.flatnonzero(trunc)
        if done_idx.size:
            elapsed = round(time.time() - self._t0, 6)
            for i in done_idx:
                infos[i] = {
                    "terminal_observation": obs[i].copy(),
                    "TimeLimit.truncated": True,
                    "episode": {
                        "r": float(self._ep_return[i]),
                        "l": int(self._steps[i]),
                        "t": elapsed,
                    },
                }
            k = done_idx.size
            self.x[done_idx] = self._rng.standard_normal((k, 4)) * cfg.reset_noise
            self._steps[done_idx] = 0
            self._ep_return[done_idx] = 0.0
            obs[done_idx] = observation(self.x[done_idx], cfg.max_velocity)
        return obs, rewards.astype(np.float32), trunc.copy(), infos

    def close(self) -> None:
        pass

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [getattr(self, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self, attr_name, value)

    def env_method(
        self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any
    ) -> list[Any]:
        raise NotImplementedError("SwingUpVecEnv has no per-environment methods")

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False] * len(self._indices(indices))

    def _indices(self, indices: Any) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)


def make_vec_env(cfg: EnvConfig, seed: int | None = None, training: bool = True) -> VecEnv:
    """The training environments: ``SwingUpVecEnv`` (or ``DummyVecEnv`` of
    monitored ``SwingUpEnv``), wrapped in ``VecNormalize`` (observations only,
    ``gamma`` 1) when ``cfg.norm_obs``."""
    if cfg.scheme != "official":
        raise ValueError(
            f"env.scheme {cfg.scheme!r} is implemented by the JAX environment only: "
            "train with trainer: jax (ar_eapo_policy.jax_env)"
        )
    if cfg.vectorized:
        venv: VecEnv = SwingUpVecEnv(cfg, seed=seed)
    else:
        from stable_baselines3.common.monitor import Monitor

        venv = DummyVecEnv([lambda: Monitor(SwingUpEnv(cfg)) for _ in range(cfg.n_envs)])
        venv.seed(seed)
    if cfg.norm_obs:
        venv = VecNormalize(venv, training=training, norm_obs=True, norm_reward=False, gamma=1.0)
    return venv
