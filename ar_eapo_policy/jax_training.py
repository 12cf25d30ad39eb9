"""The JAX trainer's run loop: checkpoints, resume, SB3 export, progress.

``JaxTrainer`` owns one run: the compiled iteration of
``ar_eapo_policy.jax_algorithm`` (rollout + update, one ``jit`` call per
``n_envs * n_steps`` steps), the trainer state, the step count and the wall time.

Files it writes (names shared with the stable-baselines3 trainer, so
``ar_eapo_policy.loader`` and ``training.resolve_resume`` read both)::

    checkpoints/model_<steps>_steps.zip          SB3 zip of AREAPO (policy weights, rho)
    checkpoints/vec_normalize_<steps>_steps.pkl  pickled VecNormalize (observation stats)
    checkpoints/trainer_<steps>_steps.npz        the whole trainer state (resume point:
                                                 networks, Adam, environments, PRNG key)

``trainer_*.npz`` older than the last ``KEEP_TRAINER_CHECKPOINTS`` are deleted (they
are 3x the policy's size and only the latest is needed to resume); the SB3 zips stay.
A run resumed from an SB3 zip alone (no ``trainer_*.npz`` beside it) starts from its
weights, statistics and averages with a fresh Adam and fresh environments.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import re
from pathlib import Path
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from ar_eapo_policy import jax_algorithm as ja
from ar_eapo_policy import jax_env

TRAINER_FILE_RE = re.compile(r"trainer_(\d+)_steps\.npz$")
KEEP_TRAINER_CHECKPOINTS = 2


def trainer_checkpoint_path(directory: str | Path, steps: int) -> Path:
    """The trainer-state file of the checkpoint at ``steps``."""
    return Path(directory) / f"trainer_{steps}_steps.npz"


def latest_trainer_checkpoint(directory: str | Path) -> Path | None:
    """The ``trainer_<steps>_steps.npz`` with the most steps in ``directory`` (or ``None``)."""
    d = Path(directory)
    found = sorted(
        (int(mt.group(1)), p)
        for p in d.glob("trainer_*_steps.npz")
        if (mt := TRAINER_FILE_RE.search(p.name))
    )
    return found[-1][1] if found else None


class JaxTrainer:
    """One AR-EAPO run with the JAX environment and update.

    Args:
        config: the run's ``TrainConfig`` (``ar_eapo_policy.training``).
    """

    def __init__(self, config: Any) -> None:
        ja.check_batching(config.env, config.algorithm)
        jax_env.check_scheme(config.env.scheme)
        self.config = config
        self.plant = ja.env_params(config.env)
        self.state = ja.init_state(config.env, config.policy, self.plant, config.seed or 0)
        self.num_timesteps = 0
        self.wall_offset = 0.0
        self._iteration = jax.jit(
            functools.partial(ja.iteration, config.env, config.algorithm, config.policy)
        )
        self._act = jax.jit(
            lambda params, rms, obs: ja.deterministic_action(
                params, ja.normalize(rms, obs), config.policy.activation
            )
        )

    @property
    def steps_per_iteration(self) -> int:
        return self.config.env.n_envs * self.config.algorithm.n_steps

    # -- running -----------------------------------------------------------------

    def step(self) -> dict[str, Any]:
        """One iteration; returns its metrics as NumPy values / floats."""
        self.state, metrics = self._iteration(self.plant, self.state)
        self.num_timesteps += self.steps_per_iteration
        out: dict[str, Any] = {}
        for k, v in jax.device_get(metrics).items():
            out[k] = float(v) if np.ndim(v) == 0 else np.asarray(v)
        return out

    def deterministic_action(self, x: Any) -> np.ndarray:
        """The trained policy's action in ``[-1, 1]`` for states ``(B, 4)`` (raw, unnormalised):
        the same function the saved SB3 files hold; ``(B,)``, or ``(B, 2)`` for a per-joint
        action."""
        dtype = ja.physics_dtype(self.plant)
        obs = jax_env.observation(jnp.asarray(x, dtype), self.config.env.max_velocity)
        return np.asarray(self._act(self.state.params, self.state.rms, obs))

    # -- files -------------------------------------------------------------------

    def save_trainer_state(self, path: Path, wall_time_s: float) -> None:
        leaves = jax.tree_util.tree_leaves(self.state)
        arrays = {f"leaf_{i}": np.asarray(v) for i, v in enumerate(leaves)}
        meta = {"num_timesteps": self.num_timesteps, "wall_time_s": wall_time_s}
        tmp = path.with_suffix(".tmp.npz")
        np.savez(tmp, meta=json.dumps(meta), **arrays)
        tmp.replace(path)

    def load_trainer_state(self, path: Path) -> None:
        """Restore a ``trainer_*.npz`` written by a run with the same config shapes."""
        template, treedef = jax.tree_util.tree_flatten(self.state)
        with np.load(path) as data:
            meta = json.loads(str(data["meta"]))
            n = sum(1 for k in data.files if k.startswith("leaf_"))
            if n != len(template):
                raise ValueError(
                    f"{path} holds {n} arrays, this config's trainer state has {len(template)}: "
                    "resume with the config the run was started with"
                )
            leaves = []
            for i, ref in enumerate(template):
                v = data[f"leaf_{i}"]
                if v.shape != ref.shape:
                    raise ValueError(
                        f"{path}: array {i} has shape {v.shape}, this config expects "
                        f"{ref.shape}: resume with the config the run was started with"
                    )
                leaves.append(jnp.asarray(v, ref.dtype))
        self.state = jax.tree_util.tree_unflatten(treedef, leaves)
        self.num_timesteps = int(meta["num_timesteps"])
        self.wall_offset = float(meta["wall_time_s"])

    def load_sb3(self, model_path: Path, vec_path: Path) -> None:
        """Start from an SB3 zip's weights, averages and step count and its observation
        statistics (fresh Adam and environments)."""
        from stable_baselines3.common.save_util import load_from_zip_file

        from ar_eapo_policy.loader import load_obs_normalization

        data, params, _ = load_from_zip_file(model_path, device="cpu", print_system_info=False)
        weights = ja.from_sb3_state_dict(params["policy"], self.config.policy)
        norm = load_obs_normalization(vec_path)
        dtype = self.state.rms.mean.dtype
        rms = ja.RunningStats(
            jnp.asarray(norm.mean, dtype),
            jnp.asarray(norm.var, dtype),
            jnp.asarray(norm.count or ja.RMS_EPS, dtype),
        )
        av = ja.Averages(
            *(jnp.asarray(float(data.get(k, 0.0)), dtype) for k in ("rho_r", "rho_e", "rho_trace"))
        )
        env_cfg = self.config.env
        if ja.action_size(weights) != env_cfg.action_dim:
            raise ValueError(
                f"{model_path} has a {ja.action_size(weights)}-D action, env.scheme "
                f"{env_cfg.scheme!r} a {env_cfg.action_dim}-D one: start from a policy "
                "trained with the same action"
            )
        obs = ja.env_module(env_cfg).observe(env_cfg, self.state.env)
        self.state = self.state._replace(
            params=weights,
            opt=ja.adam_init(weights),
            rms=rms,
            averages=av,
            last_obs=ja.normalize(rms, obs),
        )
        self.num_timesteps = int(data.get("num_timesteps", 0))
        self.wall_offset = float(data.get("wall_time_s", 0.0))

    def export_sb3(self, model_path: Path, vec_path: Path, wall_time_s: float) -> None:
        """Save the policy as stable-baselines3 does: an ``AREAPO`` zip and a pickled
        ``VecNormalize`` (what ``ar_eapo_policy.loader.load_policy`` reads)."""
        import torch
        from stable_baselines3.common.vec_env import VecNormalize

        from ar_eapo_policy.algorithm import AREAPO
        from ar_eapo_policy.env import SwingUpVecEnv

        cfg = self.config
        env_cfg = dataclasses.replace(cfg.env, scheme="official", limit_reset="truncate")
        venv = SwingUpVecEnv(env_cfg)
        if cfg.env.action_dim != 1:  # the saved spaces: the per-joint action of the scheme
            import gymnasium as gym

            venv.action_space = gym.spaces.Box(-1.0, 1.0, (cfg.env.action_dim,), np.float64)
        vec = VecNormalize(venv, training=False, norm_obs=True, norm_reward=False, gamma=1.0)
        rms = jax.device_get(self.state.rms)
        vec.obs_rms.mean = np.asarray(rms.mean, np.float64)
        vec.obs_rms.var = np.asarray(rms.var, np.float64)
        vec.obs_rms.count = float(rms.count)
        model = AREAPO.from_config(vec, cfg.algorithm, cfg.policy, seed=cfg.seed)
        state = {k: torch.as_tensor(v) for k, v in ja.to_sb3_state_dict(self.state.params).items()}
        model.policy.load_state_dict(state)
        av = jax.device_get(self.state.averages)
        model.rho_r, model.rho_e, model.rho_trace = (float(v) for v in av)
        model.num_timesteps = self.num_timesteps
        model.wall_time_s = wall_time_s  # type: ignore[attr-defined]
        model.save(model_path)
        vec.save(str(vec_path))
