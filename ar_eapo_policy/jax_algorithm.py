"""AR-EAPO in JAX: one compiled program per rollout and update.

The same algorithm as ``ar_eapo_policy.algorithm.AREAPO`` (stable-baselines3), step
for step, written as pure functions so that a whole iteration (``n_steps`` steps of
``n_envs`` environments, the differential GAE, the average-reward updates and
``n_epochs`` of minibatch updates) is one ``jax.jit`` call with no Python in the loop:

* rollout: the squashed Gaussian actor samples ``a = tanh(g)``, ``g ~ N(mu, std)``
  (``std = softplus(log_std_net)``, its log clamped to ``[-20, 2]``); log-probability
  as SB3's ``SquashedDiagGaussianDistribution`` (``- log(1 - a^2 + 1e-6)``);
  observations normalised as SB3's ``VecNormalize`` (running mean and variance
  updated with every raw batch, ``clip((o - mean) / sqrt(var + 1e-8), +-10)``);
  timeouts bootstrapped with both critics' values of the terminal observation;
* entropy reward ``tau * (-log pi)``; GAE(``gae_lambda``) on ``r - rho_r`` and
  GAE(``e_lambda``) on ``h - rho_e``, gamma 1; ``rho += beta * mean(A)`` with the
  unbiased constant step ``beta = step / o``, ``o <- o + step (1 - o)``;
* update: per epoch a random permutation cut into minibatches; the policy loss is
  PPO's clipped surrogate on ``A_r + A_e`` normalised per minibatch (``std`` with
  Bessel's correction, as torch), the log-probability of the stored action
  recomputed through ``atanh`` of the action clamped to ``1 - eps(float32)`` (SB3's
  ``TanhBijector.inverse``); critics ``vf_coef (MSE(V, G_r) + c2 MSE(V_e, G_e))``;
  gradients clipped to ``max_grad_norm`` (torch's ``clip_grad_norm_``) and Adam
  with torch's update rule (``eps`` 1e-5, SB3's default for these policies).

Networks are float32 (weights ``(in, out)``); parameter names follow the SB3
modules (``pi``/``vf`` hidden layers = ``mlp_extractor.policy_net``/``value_net``,
``action``, ``log_std``, ``value``, ``entropy`` heads), and :func:`to_sb3_state_dict`
writes them in SB3's layout, so a policy trained here is saved as an SB3 zip.
"""

from __future__ import annotations

import itertools
import math
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from ar_eapo_policy import jax_env, jax_twin_env
from ar_eapo_policy.algorithm import AlgorithmConfig, PolicyConfig
from ar_eapo_policy.env import EnvConfig
from vimppi_controller.model import ModelParams

#: Adam's ``eps`` of SB3's actor-critic policies (``ActorCriticPolicy``).
ADAM_EPS = 1e-5
ADAM_BETAS = (0.9, 0.999)
#: SB3's squashed Gaussian: ``log(1 - tanh^2 + EPS)`` and ``log std`` clamp.
SQUASH_EPS = 1e-6
LOG_STD_MIN, LOG_STD_MAX = -20.0, 2.0
#: VecNormalize's defaults.
NORM_EPS = 1e-8
CLIP_OBS = 10.0
RMS_EPS = 1e-4

_ACTIVATIONS = {"relu": jax.nn.relu, "tanh": jnp.tanh, "elu": jax.nn.elu}
_F32 = jnp.float32


# ---------------------------------------------------------------------------
# Networks
# ---------------------------------------------------------------------------


def init_params(key: Any, policy: PolicyConfig, action_dim: int = 1) -> dict[str, Any]:
    """Network parameters as SB3 initialises them (orthogonal init, SB3's gains).

    Hidden layers gain ``sqrt(2)``, ``action`` 0.01, ``value`` and ``entropy`` 1,
    biases 0; ``log_std`` weights ``N(0, 0.01)`` and bias
    ``log(expm1(exp(log_std_init)))``, so the standard deviation starts at
    ``exp(log_std_init)`` everywhere. ``action_dim``: outputs of the ``action`` and
    ``log_std`` heads (``EnvConfig.action_dim``: 1, or 2 for a per-joint action).
    """

    def dense(k: Any, n_in: int, n_out: int, gain: float) -> tuple[Any, Any]:
        w = jax.nn.initializers.orthogonal(scale=gain)(k, (n_in, n_out), _F32)
        return w, jnp.zeros(n_out, _F32)

    keys = iter(jax.random.split(key, len(policy.pi) + len(policy.vf) + 4))

    def tower(sizes: tuple[int, ...]) -> list[tuple[Any, Any]]:
        dims = (4, *sizes)
        return [dense(next(keys), a, b, math.sqrt(2.0)) for a, b in itertools.pairwise(dims)]

    latent_pi, latent_vf = policy.pi[-1], policy.vf[-1]
    log_std_bias = float(np.log(np.expm1(np.exp(policy.log_std_init))))
    return {
        "pi": tower(policy.pi),
        "vf": tower(policy.vf),
        "action": dense(next(keys), latent_pi, action_dim, 0.01),
        "log_std": (
            0.01 * jax.random.normal(next(keys), (latent_pi, action_dim), _F32),
            jnp.full(action_dim, log_std_bias, _F32),
        ),
        "value": dense(next(keys), latent_vf, 1, 1.0),
        "entropy": dense(next(keys), latent_vf, 1, 1.0),
    }


def _tower(layers: list[tuple[Any, Any]], h: Any, activation: str) -> Any:
    act = _ACTIVATIONS[activation]
    for w, b in layers:
        h = act(h @ w + b)
    return h


def action_size(params: dict[str, Any]) -> int:
    """Size of the action the parameters' ``action`` head gives."""
    return int(params["action"][0].shape[1])


def actor(params: dict[str, Any], obs: Any, activation: str) -> tuple[Any, Any]:
    """Mean and log standard deviation of the pre-tanh Gaussian: ``(B,)`` each for a 1-D
    action, ``(B, d)`` for a ``d``-D one."""
    h = _tower(params["pi"], obs, activation)
    w = jnp.concatenate([params["action"][0], params["log_std"][0]], 1)
    b = jnp.concatenate([params["action"][1], params["log_std"][1]])
    out = h @ w + b
    d = action_size(params)
    if d == 1:
        mean, pre_std = out[:, 0], out[:, 1]
    else:
        mean, pre_std = out[:, :d], out[:, d:]
    log_std = jnp.clip(jnp.log(jax.nn.softplus(pre_std)), LOG_STD_MIN, LOG_STD_MAX)
    return mean, log_std


def critic(params: dict[str, Any], obs: Any, activation: str) -> tuple[Any, Any]:
    """Differential values of the reward and of the entropy reward, ``(B,)`` each."""
    h = _tower(params["vf"], obs, activation)
    w = jnp.concatenate([params["value"][0], params["entropy"][0]], 1)
    b = jnp.concatenate([params["value"][1], params["entropy"][1]])
    out = h @ w + b
    return out[:, 0], out[:, 1]


def deterministic_action(params: dict[str, Any], obs: Any, activation: str) -> Any:
    """``tanh(mean)``: the action ``(B,)`` (``(B, d)``) the saved policy plays, of
    normalised observations."""
    return jnp.tanh(actor(params, obs, activation)[0])


def squashed_log_prob(mean: Any, log_std: Any, g: Any, a: Any) -> Any:
    """Log-probability of ``a = tanh(g)`` under the squashed Gaussian (SB3's formula)."""
    normal = -((g - mean) ** 2) / (2.0 * jnp.exp(2.0 * log_std)) - log_std
    normal = normal - math.log(math.sqrt(2.0 * math.pi))
    return normal - jnp.log(1.0 - a * a + SQUASH_EPS)


def joint_log_prob(log_prob: Any) -> Any:
    """Log-probability ``(B,)`` of whole actions: the per-component ones ``(B, d)``
    summed (SB3's ``sum_independent_dims``); a 1-D action's ``(B,)`` as it is."""
    return log_prob if log_prob.ndim == 1 else jnp.sum(log_prob, -1)


def atanh_clamped(a: Any) -> Any:
    """SB3's ``TanhBijector.inverse``: ``atanh`` of ``a`` clamped to ``+-(1 - eps)``."""
    eps = float(np.finfo(np.float32).eps)
    a = jnp.clip(a, -1.0 + eps, 1.0 - eps)
    return 0.5 * (jnp.log1p(a) - jnp.log1p(-a))


# ---------------------------------------------------------------------------
# Adam and gradient clipping with torch's arithmetic
# ---------------------------------------------------------------------------


class AdamState(NamedTuple):
    mu: Any
    nu: Any
    count: Any  # int32 scalar


def adam_init(params: Any) -> AdamState:
    def zeros() -> Any:
        return jax.tree_util.tree_map(jnp.zeros_like, params)

    return AdamState(zeros(), zeros(), jnp.zeros((), jnp.int32))


def clip_grad_norm(grads: Any, max_norm: float) -> tuple[Any, Any]:
    """``torch.nn.utils.clip_grad_norm_``: scale by ``min(1, max / (norm + 1e-6))``."""
    leaves = jax.tree_util.tree_leaves(grads)
    norm = jnp.sqrt(sum(jnp.sum(g * g) for g in leaves))
    coef = jnp.minimum(max_norm / (norm + 1e-6), 1.0)
    return jax.tree_util.tree_map(lambda g: g * coef, grads), norm


def adam_step(params: Any, grads: Any, state: AdamState, lr: float) -> tuple[Any, AdamState]:
    """``torch.optim.Adam`` without weight decay:
    ``p -= lr / bc1 * m / (sqrt(v) / sqrt(bc2) + eps)``."""
    b1, b2 = ADAM_BETAS
    count = state.count + 1
    t = count.astype(_F32)
    mu = jax.tree_util.tree_map(lambda m, g: b1 * m + (1.0 - b1) * g, state.mu, grads)
    nu = jax.tree_util.tree_map(lambda v, g: b2 * v + (1.0 - b2) * g * g, state.nu, grads)
    bc1 = 1.0 - b1**t
    bc2 = 1.0 - b2**t

    def upd(p: Any, m: Any, v: Any) -> Any:
        return p - (lr / bc1) * m / (jnp.sqrt(v) / jnp.sqrt(bc2) + ADAM_EPS)

    return jax.tree_util.tree_map(upd, params, mu, nu), AdamState(mu, nu, count)


# ---------------------------------------------------------------------------
# Observation normalisation (VecNormalize's RunningMeanStd)
# ---------------------------------------------------------------------------


class RunningStats(NamedTuple):
    mean: Any  # (4,)
    var: Any  # (4,)
    count: Any  # scalar


def rms_init(dtype: Any) -> RunningStats:
    return RunningStats(jnp.zeros(4, dtype), jnp.ones(4, dtype), jnp.asarray(RMS_EPS, dtype))


def rms_update(rms: RunningStats, batch: Any) -> RunningStats:
    """SB3's ``RunningMeanStd.update`` with a batch ``(B, 4)`` (parallel variance formula)."""
    batch = batch.astype(rms.mean.dtype)
    b_mean = jnp.mean(batch, 0)
    b_var = jnp.var(batch, 0)
    b_count = batch.shape[0]
    delta = b_mean - rms.mean
    tot = rms.count + b_count
    mean = rms.mean + delta * b_count / tot
    m2 = rms.var * rms.count + b_var * b_count + delta**2 * rms.count * b_count / tot
    return RunningStats(mean, m2 / tot, tot)


def normalize(rms: RunningStats, obs: Any) -> Any:
    """``clip((obs - mean) / sqrt(var + 1e-8), +-10)`` as float32."""
    out = jnp.clip((obs - rms.mean) / jnp.sqrt(rms.var + NORM_EPS), -CLIP_OBS, CLIP_OBS)
    return out.astype(_F32)


# ---------------------------------------------------------------------------
# Trainer state and one iteration
# ---------------------------------------------------------------------------


class Averages(NamedTuple):
    rho_r: Any
    rho_e: Any
    trace: Any


class TrainState(NamedTuple):
    """Everything a run carries from one iteration to the next (a pytree)."""

    params: dict[str, Any]
    opt: AdamState
    env: Any  # jax_env.EnvState or jax_twin_env.TwinEnvState
    last_obs: Any  # (n, 4) normalised float32
    last_starts: Any  # (n,) bool
    rms: RunningStats
    averages: Averages
    key: Any  # raw uint32 PRNG key


class Rollout(NamedTuple):
    obs: Any
    actions: Any
    rewards: Any
    starts: Any
    values: Any
    log_probs: Any
    entropy_rewards: Any
    entropy_values: Any
    raw_rewards: Any
    dones: Any
    episode_returns: Any
    episode_lengths: Any
    perturbed: Any
    up: Any


#: The JAX environment module of each scheme (``reset``, ``step``, ``observe``).
ENV_MODULES: dict[str, Any] = {
    "official": jax_env,
    "simulation_v3": jax_env,
    jax_twin_env.SCHEME: jax_twin_env,
}


def env_module(env_cfg: EnvConfig) -> Any:
    """The module that implements ``env_cfg.scheme`` (:data:`ENV_MODULES`)."""
    try:
        return ENV_MODULES[env_cfg.scheme]
    except KeyError:
        raise ValueError(
            f"unknown env.scheme {env_cfg.scheme!r}: choose one of {', '.join(ENV_MODULES)}"
        ) from None


def env_params(env_cfg: EnvConfig) -> Any:
    """The ``p`` pytree of the scheme's environment: the competition plant
    (``jax_env.plant()``) or the twin (``jax_twin_env.twin_params``)."""
    if env_module(env_cfg) is jax_twin_env:
        return jax_twin_env.twin_params(env_cfg)
    return jax_env.plant()


def physics_dtype(p: Any) -> Any:
    """The dtype of the environment's physics: that of the ``p`` pytree's arrays."""
    return jax.tree_util.tree_leaves(p)[0].dtype


def init_state(env_cfg: EnvConfig, policy: PolicyConfig, p: ModelParams, seed: int) -> TrainState:
    """A fresh run: initial networks, Adam, environments reset, statistics updated with the
    first observations (as ``VecNormalize.reset`` does)."""
    key = jax.random.PRNGKey(seed)
    k_params, k_env, key = jax.random.split(key, 3)
    params = init_params(k_params, policy, env_cfg.action_dim)
    env_state, obs = env_module(env_cfg).reset(env_cfg, p, k_env)
    dtype = physics_dtype(p)
    rms = rms_update(rms_init(dtype), obs)
    zero = jnp.zeros((), dtype)
    return TrainState(
        params=params,
        opt=adam_init(params),
        env=env_state,
        last_obs=normalize(rms, obs),
        last_starts=jnp.ones(env_cfg.n_envs, bool),
        rms=rms,
        averages=Averages(zero, zero, zero),
        key=key,
    )


def _rollout(
    env_cfg: EnvConfig,
    alg: AlgorithmConfig,
    activation: str,
    p: ModelParams,
    state: TrainState,
    key: Any,
) -> tuple[TrainState, Rollout, Any]:
    params = state.params
    rho_r = state.averages.rho_r.astype(_F32)

    def body(carry: tuple[Any, ...], k: Any) -> tuple[tuple[Any, ...], Rollout]:
        env_state, last_obs, last_starts, rms = carry
        k_act, k_env = jax.random.split(k)
        mean, log_std = actor(params, last_obs, activation)
        value, entropy_value = critic(params, last_obs, activation)
        g = mean + jnp.exp(log_std) * jax.random.normal(k_act, mean.shape, _F32)
        a = jnp.tanh(g)
        log_prob = joint_log_prob(squashed_log_prob(mean, log_std, g, a))
        env_state, out = env_module(env_cfg).step(env_cfg, p, env_state, a, k_env)
        rms = rms_update(rms, out.obs)
        obs = normalize(rms, out.obs)
        # timeouts (every other episode end): bootstrap with the terminal observation's
        # values. A reset seen through (``out.through``) is a transition instead: to the
        # state after it, its phase's rewards net of the average added (the GAE takes
        # off one period's average, the phase's periods are taken off here).
        timeout = out.done & ~out.through
        v_end, ve_end = jax.lax.cond(
            jnp.any(timeout),
            lambda o: critic(params, normalize(rms, o), activation),
            lambda o: (jnp.zeros(o.shape[0], _F32), jnp.zeros(o.shape[0], _F32)),
            out.terminal_obs,
        )
        reward = out.reward.astype(_F32)
        phase = out.through_reward.astype(_F32) - rho_r * out.through_periods.astype(_F32)
        record = Rollout(
            obs=last_obs,
            actions=a,
            rewards=reward + jnp.where(timeout, v_end, 0.0) + jnp.where(out.through, phase, 0.0),
            starts=last_starts,
            values=value,
            log_probs=log_prob,
            entropy_rewards=alg.tau * (-log_prob) + jnp.where(timeout, ve_end, 0.0),
            entropy_values=entropy_value,
            raw_rewards=reward,
            dones=out.done,
            episode_returns=out.episode_return,
            episode_lengths=out.episode_length,
            perturbed=out.perturbed,
            up=out.up,
        )
        return (env_state, obs, timeout, rms), record

    keys = jax.random.split(key, alg.n_steps)
    (env_state, last_obs, last_starts, rms), roll = jax.lax.scan(
        body, (state.env, state.last_obs, state.last_starts, state.rms), keys
    )
    last_values = critic(params, last_obs, activation)
    new_state = state._replace(env=env_state, last_obs=last_obs, last_starts=last_starts, rms=rms)
    return new_state, roll, last_values


def differential_gae(
    rewards: Any, values: Any, starts: Any, last_values: Any, last_dones: Any, lam: float
) -> tuple[Any, Any]:
    """SB3's GAE with gamma 1 on rewards already reduced by the average.

    ``rewards``, ``values``, ``starts``: ``(T, n)``; ``last_values``, ``last_dones``:
    ``(n,)``. Returns advantages and returns ``(T, n)``.
    """
    next_values = jnp.concatenate([values[1:], last_values[None]], 0)
    next_non_terminal = 1.0 - jnp.concatenate([starts[1:], last_dones[None]], 0).astype(_F32)
    delta = rewards + next_values * next_non_terminal - values

    def body(gae: Any, inp: tuple[Any, Any]) -> tuple[Any, Any]:
        d, nnt = inp
        gae = d + lam * nnt * gae
        return gae, gae

    init = jnp.zeros_like(last_values)
    _, adv = jax.lax.scan(body, init, (delta, next_non_terminal), reverse=True)
    return adv, adv + values


def _average_step(alg: AlgorithmConfig, trace: Any) -> tuple[Any, Any]:
    if not alg.use_trace:
        return jnp.asarray(alg.r_step_size, trace.dtype), trace
    trace = trace + alg.r_step_size * (1.0 - trace)
    return alg.r_step_size / trace, trace


class Batch(NamedTuple):
    obs: Any
    actions: Any
    old_log_probs: Any
    advantages: Any
    returns: Any
    entropy_advantages: Any
    entropy_returns: Any


def losses(
    params: dict[str, Any], batch: Batch, alg: AlgorithmConfig, activation: str
) -> tuple[Any, dict[str, Any]]:
    """The AR-EAPO loss of one minibatch and its parts (``algorithm.AREAPO.train``)."""
    mean, log_std = actor(params, batch.obs, activation)
    log_prob = joint_log_prob(
        squashed_log_prob(mean, log_std, atanh_clamped(batch.actions), batch.actions)
    )
    values, entropy_values = critic(params, batch.obs, activation)
    adv = batch.advantages + batch.entropy_advantages
    if alg.normalize_advantage and adv.shape[0] > 1:
        adv = (adv - jnp.mean(adv)) / (jnp.std(adv, ddof=1) + 1e-8)
    log_ratio = log_prob - batch.old_log_probs
    ratio = jnp.exp(log_ratio)
    clip = alg.clip_range
    surrogate = jnp.minimum(adv * ratio, adv * jnp.clip(ratio, 1.0 - clip, 1.0 + clip))
    policy_loss = -jnp.mean(surrogate)
    value_loss = jnp.mean((batch.returns - values) ** 2)
    entropy_value_loss = jnp.mean((batch.entropy_returns - entropy_values) ** 2)
    loss = policy_loss + alg.vf_coef * (value_loss + alg.c2 * entropy_value_loss)
    stats = {
        "policy_loss": policy_loss,
        "value_loss": value_loss,
        "entropy_value_loss": entropy_value_loss,
        "clip_fraction": jnp.mean((jnp.abs(ratio - 1.0) > clip).astype(_F32)),
        "approx_kl": jax.lax.stop_gradient(jnp.mean(ratio - 1.0 - log_ratio)),
    }
    return loss, stats


def _update(
    alg: AlgorithmConfig, activation: str, state: TrainState, data: Batch, key: Any
) -> tuple[TrainState, dict[str, Any]]:
    n = data.obs.shape[0]
    n_batches = n // alg.batch_size
    grad_fn = jax.grad(losses, has_aux=True)

    def minibatch(carry: tuple[Any, Any], idx: Any) -> tuple[tuple[Any, Any], dict[str, Any]]:
        params, opt = carry
        batch = jax.tree_util.tree_map(lambda v: v[idx], data)
        grads, stats = grad_fn(params, batch, alg, activation)
        grads, _ = clip_grad_norm(grads, alg.max_grad_norm)
        params, opt = adam_step(params, grads, opt, alg.learning_rate)
        return (params, opt), stats

    keys = jax.random.split(key, alg.n_epochs)
    perms = jax.vmap(lambda k: jax.random.permutation(k, n))(keys)
    idx = perms[:, : n_batches * alg.batch_size].reshape(-1, alg.batch_size)
    (params, opt), stats = jax.lax.scan(minibatch, (state.params, state.opt), idx)
    return state._replace(params=params, opt=opt), jax.tree_util.tree_map(jnp.mean, stats)


def iteration(
    env_cfg: EnvConfig,
    alg: AlgorithmConfig,
    policy: PolicyConfig,
    p: ModelParams,
    state: TrainState,
) -> tuple[TrainState, dict[str, Any]]:
    """One rollout of ``n_steps x n_envs`` steps and its update (jit with the configs static).

    Returns the new state and the iteration's metrics: ``mean_reward`` (raw reward
    per step), ``mean_entropy`` (``-log pi`` per step), ``rho_r``, ``rho_e``, the loss
    means, ``explained_variance``, and the rollout's ``dones``, ``episode_returns``,
    ``episode_lengths``, ``perturbed`` ``(n_steps, n_envs)`` for the episode statistics.
    """
    key, k_roll, k_update = jax.random.split(state.key, 3)
    state = state._replace(key=key)
    state, roll, (last_v, last_ve) = _rollout(env_cfg, alg, policy.activation, p, state, k_roll)
    av = state.averages
    mean_reward = jnp.mean(roll.raw_rewards)
    mean_entropy = jnp.mean(-roll.log_probs)
    rho_r, rho_e, trace = av.rho_r, av.rho_e, av.trace
    if not alg.use_advantage:
        beta, trace = _average_step(alg, trace)
        rho_r = rho_r + beta * (mean_reward - rho_r)
        rho_e = rho_e + beta * (alg.tau * mean_entropy - rho_e)
    last_dones = state.last_starts  # the rollout's last step ended in a timeout
    adv, ret = differential_gae(
        roll.rewards - rho_r.astype(_F32), roll.values, roll.starts, last_v, last_dones,
        alg.gae_lambda,
    )  # fmt: skip
    e_adv, e_ret = differential_gae(
        roll.entropy_rewards - rho_e.astype(_F32), roll.entropy_values, roll.starts, last_ve,
        last_dones, alg.e_lambda,
    )  # fmt: skip
    if alg.use_advantage:
        beta, trace = _average_step(alg, trace)
        rho_r = rho_r + beta * jnp.mean(adv)
        rho_e = rho_e + beta * jnp.mean(e_adv)
    state = state._replace(averages=Averages(rho_r, rho_e, trace))

    def flat(v: Any) -> Any:
        return v.reshape(-1, *v.shape[2:])

    data = Batch(
        obs=flat(roll.obs),
        actions=flat(roll.actions),
        old_log_probs=flat(roll.log_probs),
        advantages=flat(adv),
        returns=flat(ret),
        entropy_advantages=flat(e_adv),
        entropy_returns=flat(e_ret),
    )
    state, stats = _update(alg, policy.activation, state, data, k_update)
    var_ret = jnp.var(ret)
    explained = jnp.where(var_ret == 0, jnp.nan, 1.0 - jnp.var(ret - roll.values) / var_ret)
    metrics = {
        "mean_reward": mean_reward,
        "mean_entropy": mean_entropy,
        "rho_r": rho_r,
        "rho_e": rho_e,
        **stats,
        "explained_variance": explained,
        "up_fraction": jnp.mean(roll.up.astype(_F32)),
        "dones": roll.dones,
        "episode_returns": roll.episode_returns,
        "episode_lengths": roll.episode_lengths,
        "perturbed": roll.perturbed,
    }
    return state, metrics


def check_batching(env_cfg: EnvConfig, alg: AlgorithmConfig) -> None:
    """The JAX update cuts each epoch into whole minibatches: they must divide the rollout."""
    n = env_cfg.n_envs * alg.n_steps
    if n % alg.batch_size:
        raise ValueError(
            f"the JAX trainer needs algorithm.batch_size ({alg.batch_size}) to divide "
            f"env.n_envs * algorithm.n_steps = {n}"
        )


# ---------------------------------------------------------------------------
# SB3 layout
# ---------------------------------------------------------------------------


def to_sb3_state_dict(params: dict[str, Any]) -> dict[str, np.ndarray]:
    """The parameters under ``AREAPOPolicy``'s ``state_dict`` names, torch layout ``(out, in)``."""
    out: dict[str, np.ndarray] = {}
    for tower, prefix in (("pi", "mlp_extractor.policy_net"), ("vf", "mlp_extractor.value_net")):
        for i, (w, b) in enumerate(params[tower]):
            out[f"{prefix}.{2 * i}.weight"] = np.asarray(w, np.float32).T.copy()
            out[f"{prefix}.{2 * i}.bias"] = np.asarray(b, np.float32).copy()
    for head, name in (
        ("action", "action_net"),
        ("log_std", "log_std_net"),
        ("value", "value_net"),
        ("entropy", "entropy_net"),
    ):
        w, b = params[head]
        out[f"{name}.weight"] = np.asarray(w, np.float32).T.copy()
        out[f"{name}.bias"] = np.asarray(b, np.float32).copy()
    return out


def from_sb3_state_dict(state: dict[str, Any], policy: PolicyConfig) -> dict[str, Any]:
    """Inverse of :func:`to_sb3_state_dict` (tensors or arrays)."""

    def arr(key: str) -> Any:
        v = state[key]
        v = v.detach().cpu().numpy() if hasattr(v, "detach") else np.asarray(v)
        return jnp.asarray(v, _F32)

    def layer(name: str) -> tuple[Any, Any]:
        return arr(f"{name}.weight").T, arr(f"{name}.bias")

    return {
        "pi": [layer(f"mlp_extractor.policy_net.{2 * i}") for i in range(len(policy.pi))],
        "vf": [layer(f"mlp_extractor.value_net.{2 * i}") for i in range(len(policy.vf))],
        "action": layer("action_net"),
        "log_std": layer("log_std_net"),
        "value": layer("value_net"),
        "entropy": layer("entropy_net"),
    }
