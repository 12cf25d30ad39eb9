"""AR-EAPO actors: observation scaling, a NumPy policy and a pure JAX actor.

The policy maps a state ``x = [q1, q2, dq1, dq2]`` [rad, rad, rad/s, rad/s] to
the torques ``u = [tau1, tau2]`` [Nm], as the official AR-EAPO controller does:

1. scale: ``obs = [(q1 mod 2pi - pi)/pi, (q2 mod 2pi - pi)/pi,
   clip(dq1, +-vmax)/vmax, clip(dq2, +-vmax)/vmax]`` (``mod`` with the sign of the
   divisor, so angles land in ``[0, 2pi)`` before the shift);
2. normalise (VecNormalize): ``clip((obs - mean) / sqrt(var + eps), +-clip_obs)``;
3. actor: the hidden layers, then ``action_net``; the deterministic action is
   ``tanh`` of its output (squashed-Gaussian policies, the official ones) or the
   output clipped to ``[-1, 1]`` (plain Gaussian SB3 policies);
4. torque, by the action's size:

   * 1-D (the V3 and IROS 2024 policies, the project's own): ``torque_limit *
     action`` on the actuated joint (pendubot: joint 1, acrobot: joint 2), exactly 0
     on the passive joint;
   * 2-D (the official ICRA 2025 hardware policies): ``torque_limits * action``,
     action ``i`` driving joint ``i`` with the per-joint limits ``[torque_limit,
     passive_torque_limit]`` (pendubot) or ``[passive_torque_limit, torque_limit]``
     (acrobot), as upstream's ``NumbaJITController`` runs them with ``max_torque``
     and ``torque_compensation`` (deployed: 6 and 0.5 N m).

``vmax`` is not stored in the policy files: it is a setting, and the official
simulation stage used :data:`V3_SIMULATION_VMAX` (30 rad/s) for the V3 policies
(the older IROS 2024 ones were trained and run at 20 rad/s, the ICRA 2025 hardware
entry ran its policies at 25 rad/s on the pendubot and 20 on the acrobot). The
velocity clip of step 1 is what the hardware entry runs too: its
``clip_velocity=False`` selects the branch of upstream's code that clips.

:class:`ArEapoPolicy` is the NumPy face. Its arithmetic is a setting, ``dtype``:

* ``"float64"``: pure NumPy float64 at call time (tens of microseconds per state),
  the exact function of the file's weights;
* ``"float32"``: upstream's arithmetic, as the official ``AR_EAPOController``
  runs it through SB3's ``predict``: the float64 observation rounded to float32,
  the layers in torch float32 on one ``(1, 4)`` sample (torch's CPU kernels),
  ``tanh``, then SB3's ``unscale_action`` (``fl32(a + 1) - 1``) and the torque in
  float64. It reproduces the upstream controller's torques bit for bit when torch
  runs the same kernels (tested with MKL's SSE4.2 code path forced), and to
  float32 rounding (< 1e-4 Nm) with any other kernel. That is the 1-D policies'
  float32. For a 2-D (hardware) policy ``"float32"`` is the arithmetic of
  upstream's ``NumbaJITController`` instead, the controller that runs those files:
  the observation scaled and normalised in float64, rounded to float32, the layers
  as float32 BLAS vector-matrix products (``np.dot`` of a ``(4,)`` sample, the
  routine Numba's ``np.dot`` calls too) with float32 ReLU, ``tanh`` in float32, then
  the float64 product with the per-joint limits (no SB3 ``unscale_action``); NumPy
  only, no torch. On the project machine it gives a Numba compilation of the
  deployed steps to 7e-7 Nm (the BLAS products are the same bits; NumPy's float32
  ``tanh`` and libm's ``tanhf``, which Numba calls, differ by one float32 ulp).
  Float32 kernels differ between CPUs and BLAS builds, so the tests bound it by
  measurement (``tests/test_ar_eapo_hardware_policy.py``).

:func:`jax_actor_action` with :class:`JaxActorParams` is the float64 function in
JAX (in the params' dtype), for states of shape ``(4,)`` or ``(..., 4)``, under
``jit``, ``vmap`` and inside ``lax.scan``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from ar_eapo_policy.loader import (
    HARDWARE_PASSIVE_TORQUE_LIMIT,
    LoadedPolicy,
    load_policy,
)

#: Actuated joint of each robot an AR-EAPO policy can drive.
ACTUATED_JOINT: dict[str, int] = {"pendubot": 0, "acrobot": 1}
#: Velocity scale the official simulation stage used for the V3 policies [rad/s].
V3_SIMULATION_VMAX = 30.0
#: Torque limit of the actuated joint in the simulation stage [Nm].
DEFAULT_TORQUE_LIMIT = 6.0
#: Limit of a 2-D policy's action on the passive joint unless set [Nm]: the ICRA 2025
#: hardware entry's ``torque_compensation``.
DEFAULT_PASSIVE_TORQUE_LIMIT = HARDWARE_PASSIVE_TORQUE_LIMIT
#: Arithmetic of :class:`ArEapoPolicy` (see the module docstring).
DTYPES: tuple[str, ...] = ("float32", "float64")

#: Hidden activations, in the order of ``JaxActorParams.activation`` codes.
HIDDEN_ACTIVATIONS: tuple[str, ...] = ("relu", "tanh", "elu")

_TWO_PI = 2.0 * math.pi


def _np_activation(name: str, h: np.ndarray) -> np.ndarray:
    """Hidden activation in place on ``h`` (NumPy)."""
    if name == "relu":
        return np.maximum(h, 0.0, out=h)
    if name == "tanh":
        return np.tanh(h, out=h)
    return np.where(h > 0.0, h, np.expm1(np.minimum(h, 0.0)))  # elu, alpha 1


def check_robot(robot: str) -> str:
    """Return ``robot`` if an AR-EAPO policy can drive it, else raise a helpful error."""
    if robot not in ACTUATED_JOINT:
        raise ValueError(
            f"unknown robot {robot!r} for an AR-EAPO policy: choose one of "
            f"{', '.join(sorted(ACTUATED_JOINT))} (one actuated joint)"
        )
    return robot


def check_vmax(vmax: Any) -> float:
    """``vmax`` [rad/s] as a float if finite and positive, else a helpful error."""
    try:
        value = float(vmax)
    except (TypeError, ValueError):
        raise ValueError(f"vmax must be a number of rad/s, got {vmax!r}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(
            f"vmax must be finite and > 0 rad/s, got {vmax!r} (the official simulation "
            f"stage used {V3_SIMULATION_VMAX} for the V3 policies)"
        )
    return value


def check_torque_limit(torque_limit: Any, name: str = "torque_limit") -> float:
    """``torque_limit`` [Nm] as a float if finite and >= 0, else a helpful error naming ``name``."""
    try:
        value = float(torque_limit)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number of Nm, got {torque_limit!r}") from None
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f"{name} must be finite and >= 0 Nm, got {torque_limit!r}")
    return value


def joint_torque_limits(
    robot: str, action_dim: int, torque_limit: float, passive_torque_limit: float
) -> np.ndarray:
    """Per-joint limits ``(2,)`` [Nm] of a policy's action: the torque at action 1.

    1-D: ``torque_limit`` on the actuated joint, 0 on the passive one. 2-D: action
    ``i`` drives joint ``i``, ``torque_limit`` on the actuated joint and
    ``passive_torque_limit`` on the passive one (upstream's ``[max_torque,
    torque_compensation]`` for the pendubot, ``[torque_compensation, max_torque]``
    for the acrobot).
    """
    limits = np.full(2, float(passive_torque_limit) if action_dim == 2 else 0.0)
    limits[ACTUATED_JOINT[check_robot(robot)]] = float(torque_limit)
    return limits


def check_dtype(dtype: Any) -> str:
    """``"float32"`` or ``"float64"`` (a NumPy dtype of those is accepted), else a helpful error."""
    try:
        name = np.dtype(dtype).name if not isinstance(dtype, str) else dtype.strip().lower()
    except TypeError:
        name = str(dtype)
    if name not in DTYPES:
        raise ValueError(
            f"dtype must be one of {', '.join(DTYPES)}, got {dtype!r} (float32: upstream's "
            "torch arithmetic, float64: the exact NumPy actor)"
        )
    return name


def _check_state(x: Any) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    if x.ndim == 0 or x.shape[-1] != 4:
        raise ValueError(
            f"state must have shape (4,) or (..., 4) [q1, q2, dq1, dq2], got shape {x.shape}"
        )
    return x


def scale_observation(x: Any, vmax: float) -> np.ndarray:
    """Scaled observation of states ``x`` ``(..., 4)``, each entry in ``[-1, 1]``.

    ``[(q1 mod 2pi - pi)/pi, (q2 mod 2pi - pi)/pi, clip(dq, +-vmax)/vmax]``.
    """
    x = _check_state(x)
    vmax = check_vmax(vmax)
    obs = np.empty_like(x)
    obs[..., :2] = (np.mod(x[..., :2], _TWO_PI) - math.pi) / math.pi
    obs[..., 2:] = np.clip(x[..., 2:], -vmax, vmax) / vmax
    return obs


class JaxActorParams(NamedTuple):
    """The actor as a JAX pytree; every field is an array (passing new values recompiles nothing).

    Fields (``L`` layers, ``n_0 = 4`` and ``n_L`` the action size, 1 or 2):

    - ``weights``: tuple of ``L`` arrays ``(n_{i-1}, n_i)``; a layer is ``h @ w + b``;
    - ``biases``: tuple of ``L`` arrays ``(n_i,)``;
    - ``obs_mean``, ``obs_var``: ``(4,)`` VecNormalize statistics;
    - ``obs_eps``, ``clip_obs``: ``()``;
    - ``vmax``: ``()`` velocity scale [rad/s];
    - ``torque_limit``: ``()`` [Nm] for a 1-D action; ``(2,)`` per-joint limits
      for a 2-D action (:func:`joint_torque_limits`);
    - ``actuation``: ``(2,)``, 1 on the joints the action drives (1-D: the actuated
      joint only; 2-D: both), 0 elsewhere;
    - ``activation``: ``()`` int32, hidden activation, an index into
      :data:`HIDDEN_ACTIVATIONS` (0 ReLU, 1 tanh, 2 ELU); applied with
      ``lax.switch``, so only the chosen one runs (when ``params`` is not itself
      batched under ``vmap``);
    - ``squash_output``: ``()`` bool, action ``tanh(out)`` (else ``clip(out, -1, 1)``).

    The number of layers is part of the tree structure: another depth compiles anew.
    """

    weights: tuple[Any, ...]
    biases: tuple[Any, ...]
    obs_mean: Any
    obs_var: Any
    obs_eps: Any
    clip_obs: Any
    vmax: Any
    torque_limit: Any
    actuation: Any
    activation: Any
    squash_output: Any


def jax_scale_observation(params: JaxActorParams, x: Any) -> Any:
    """Scaled and normalised observation ``(..., 4)`` of states ``x`` ``(..., 4)`` (JAX)."""
    q = x[..., :2]
    dq = x[..., 2:]
    obs = jnp.concatenate(
        [
            (jnp.mod(q, _TWO_PI) - math.pi) / math.pi,
            jnp.clip(dq, -params.vmax, params.vmax) / params.vmax,
        ],
        axis=-1,
    )
    obs = (obs - params.obs_mean) / jnp.sqrt(params.obs_var + params.obs_eps)
    return jnp.clip(obs, -params.clip_obs, params.clip_obs)


def jax_actor_action(params: JaxActorParams, x: Any) -> Any:
    """Deterministic torques ``u`` ``(..., 2)`` [Nm] of states ``x`` ``(..., 4)``.

    A pure function of arrays: works on one state ``(4,)`` -> ``(2,)``, on batches
    ``(..., 4)`` -> ``(..., 2)``, under ``jit``/``vmap`` and inside ``lax.scan``.
    The passive joint's torque is exactly 0 for a 1-D action; a 2-D action gives
    ``torque_limit * tanh(out)`` per joint. Computed in the dtype of ``params``
    (see :meth:`ArEapoPolicy.jax_params`).
    """
    x = jnp.asarray(x)
    h = jax_scale_observation(params, x)
    branches = (
        lambda z: jnp.maximum(z, 0.0),
        jnp.tanh,
        lambda z: jnp.where(z > 0.0, z, jnp.expm1(jnp.minimum(z, 0.0))),
    )
    for w, b in zip(params.weights[:-1], params.biases[:-1], strict=True):
        h = jax.lax.switch(params.activation, branches, h @ w + b)
    out = h @ params.weights[-1] + params.biases[-1]  # (..., 1) or (..., 2)
    a = jnp.where(params.squash_output, jnp.tanh(out), jnp.clip(out, -1.0, 1.0))
    return jnp.where(params.actuation > 0.0, params.torque_limit * a, 0.0)


class ArEapoPolicy:
    """A loaded AR-EAPO policy for one robot: ``policy(x) -> u``.

    ``policy(x)`` takes ``x`` of shape ``(4,)`` [rad, rad, rad/s, rad/s] (or
    ``(..., 4)``) and returns the torques ``(2,)`` (or ``(..., 2)``) [Nm], float64
    arrays, computed in the arithmetic ``dtype`` names (the weights are the
    file's float32 values).

    Args:
        loaded: the files, from :func:`ar_eapo_policy.loader.load_policy`.
        robot: ``"pendubot"`` (joint 1 actuated) or ``"acrobot"`` (joint 2).
        vmax: velocity scale of the observation [rad/s], explicit because the
            files do not store it (:data:`V3_SIMULATION_VMAX` for the official V3
            policies in the simulation stage; 25 / 20 for the ICRA 2025 hardware
            policies of the pendubot / acrobot).
        torque_limit: torque of the actuated joint at action 1 [Nm].
        passive_torque_limit: torque of the passive joint at action 1 [Nm], for a
            2-D (hardware) policy only; ``None``: :data:`DEFAULT_PASSIVE_TORQUE_LIMIT`
            (0.5, as deployed) for a 2-D policy, 0 for a 1-D one, which has no
            output for the passive joint (a positive value is an error there).
        dtype: ``"float64"`` (exact NumPy actor) or ``"float32"`` (the arithmetic of
            the upstream controller that runs the file: SB3's torch float32 for a
            1-D policy, needs torch; the ``NumbaJITController``'s float32 BLAS for a
            2-D one; see the module docstring). A batch ``(..., 4)`` in float32 is
            evaluated state by state, so it equals the single-state calls.
    """

    def __init__(
        self,
        loaded: LoadedPolicy,
        robot: str,
        *,
        vmax: float,
        torque_limit: float = DEFAULT_TORQUE_LIMIT,
        passive_torque_limit: float | None = None,
        dtype: str = "float64",
    ) -> None:
        self.loaded = loaded
        self.robot = check_robot(robot)
        self.vmax = check_vmax(vmax)
        self.torque_limit = check_torque_limit(torque_limit)
        self.dtype = check_dtype(dtype)
        self.actuated_joint = ACTUATED_JOINT[self.robot]
        actor = loaded.actor
        #: Size of the action: 1 (actuated joint only) or 2 (one torque per joint).
        self.action_dim = actor.action_dim
        self.passive_torque_limit = _resolve_passive_limit(
            passive_torque_limit, self.action_dim, loaded
        )
        #: Torque per joint at action 1 [Nm], shape ``(2,)`` (:func:`joint_torque_limits`).
        self.torque_limits = joint_torque_limits(
            self.robot, self.action_dim, self.torque_limit, self.passive_torque_limit
        )
        norm = loaded.obs_norm
        self._weights = tuple(np.asarray(w, dtype=np.float64) for w in actor.weights)
        self._biases = tuple(np.asarray(b, dtype=np.float64) for b in actor.biases)
        if actor.hidden_activation not in HIDDEN_ACTIVATIONS:
            raise ValueError(
                f"hidden activation {actor.hidden_activation!r} is not supported: "
                f"choose one of {', '.join(HIDDEN_ACTIVATIONS)}"
            )
        self._activation = actor.hidden_activation
        self._squash = actor.squash_output
        self._mean = np.asarray(norm.mean, dtype=np.float64)
        self._std = np.sqrt(np.asarray(norm.var, dtype=np.float64) + norm.epsilon)
        self._clip = float(norm.clip_obs)
        # single-state fast path: torch layout (out, in), C-contiguous for gemv, with
        # preallocated hidden buffers and the normalisation as Python floats
        self._rows = tuple(np.ascontiguousarray(w.T) for w in self._weights[:-1])
        self._buffers = tuple(np.empty(w.shape[0]) for w in self._rows)
        self._last_row = np.ascontiguousarray(self._weights[-1][:, 0])
        self._last_bias = float(self._biases[-1][0])
        self._mean_f = tuple(float(v) for v in self._mean)
        self._std_f = tuple(float(v) for v in self._std)
        self._torch: Any = None
        self._blas32: Any = None
        if self.action_dim != 1:  # the 2-D fast path: the whole last layer
            self._last_rows = np.ascontiguousarray(self._weights[-1].T)
            self._last_biases = np.asarray(self._biases[-1])
            if self.dtype == "float32":
                self._blas32 = _BlasFloat32Actor(self._weights, self._biases, self._activation)
        elif self.dtype == "float32":
            self._torch = _TorchFloat32Actor(self._weights, self._biases, self._activation)

    @classmethod
    def from_path(
        cls,
        path: str | Path,
        robot: str,
        *,
        vmax: float,
        torque_limit: float = DEFAULT_TORQUE_LIMIT,
        passive_torque_limit: float | None = None,
        vec_normalize: str | Path | None = None,
        dtype: str = "float64",
        trust_pickles: bool = False,
    ) -> ArEapoPolicy:
        """Load the policy at ``path`` (a folder or a ``model.zip``, see ``load_policy``).

        ``trust_pickles``: let SB3 decode the zip's pickles (runs their code; only
        for trusted files), see :func:`ar_eapo_policy.loader.load_actor_network`.
        """
        check_robot(robot)
        check_vmax(vmax)
        check_torque_limit(torque_limit)
        if passive_torque_limit is not None:
            check_torque_limit(passive_torque_limit, "passive_torque_limit")
        check_dtype(dtype)
        loaded = load_policy(path, vec_normalize=vec_normalize, trust_pickles=trust_pickles)
        return cls(
            loaded,
            robot,
            vmax=vmax,
            torque_limit=torque_limit,
            passive_torque_limit=passive_torque_limit,
            dtype=dtype,
        )

    @property
    def path(self) -> Path:
        """The policy's ``model.zip``."""
        return self.loaded.model_path

    def observation(self, x: Any) -> np.ndarray:
        """Scaled and normalised observation ``(..., 4)`` fed to the network."""
        obs = scale_observation(x, self.vmax)
        return np.clip((obs - self._mean) / self._std, -self._clip, self._clip)

    def action(self, x: Any) -> np.ndarray:
        """Deterministic action in ``[-1, 1]``, ``(..., action_dim)``, of states ``(..., 4)``."""
        if self._torch is not None:
            x = _check_state(x)
            flat = x.reshape(-1, 4)
            a = np.array([self._single_action(xi) for xi in flat], dtype=np.float64)
            return a.reshape(*x.shape[:-1], 1)
        if self._blas32 is not None:
            x = _check_state(x)
            flat = x.reshape(-1, 4)
            a = np.array([self._single_action_vector(xi) for xi in flat], dtype=np.float64)
            return a.reshape(*x.shape[:-1], self.action_dim)
        h = self.observation(x)
        for w, b in zip(self._weights[:-1], self._biases[:-1], strict=True):
            h = _np_activation(self._activation, h @ w + b)
        out = h @ self._weights[-1] + self._biases[-1]
        return np.tanh(out) if self._squash else np.clip(out, -1.0, 1.0)

    def __call__(self, x: Any) -> np.ndarray:
        """Torques ``(2,)`` [Nm] of a state ``(4,)`` (or ``(..., 2)`` of ``(..., 4)``)."""
        x = np.asarray(x, dtype=np.float64)
        u: np.ndarray
        if self.action_dim != 1:  # action i drives joint i
            if x.shape == (4,):
                return self.torque_limits * self._single_action_vector(x)
            return self.torque_limits * self.action(x)
        if x.shape == (4,):
            u = np.zeros(2)
            u[self.actuated_joint] = self.torque_limit * self._single_action(x)
            return u
        a = self.action(x)
        u = np.zeros((*a.shape[:-1], 2))
        u[..., self.actuated_joint] = self.torque_limit * a[..., 0]
        return u

    def _single_action(self, x: np.ndarray) -> float:
        """Action in ``[-1, 1]`` of one state ``(4,)``: the same arithmetic as
        :meth:`action`, with the 4-value scaling in Python floats (faster than
        NumPy calls on tiny arrays) and gemv into preallocated buffers."""
        obs = self._single_observation(x)
        if self._torch is not None:
            return self._torch.action(obs, self._squash)
        h = np.array(obs)
        for w, b, buf in zip(self._rows, self._biases, self._buffers, strict=False):
            np.dot(w, h, out=buf)
            buf += b
            h = _np_activation(self._activation, buf)
        out = float(np.dot(self._last_row, h)) + self._last_bias
        if math.isnan(out):
            return out
        return math.tanh(out) if self._squash else min(max(out, -1.0), 1.0)

    def _single_observation(self, x: np.ndarray) -> list[float]:
        """Scaled and normalised observation of one state ``(4,)``, as 4 Python floats
        (the arithmetic of :meth:`observation`, in float64)."""
        q1, q2, dq1, dq2 = x.tolist()
        v, c = self.vmax, self._clip
        raw = (
            (q1 % _TWO_PI - math.pi) / math.pi,
            (q2 % _TWO_PI - math.pi) / math.pi,
            min(max(dq1, -v), v) / v,
            min(max(dq2, -v), v) / v,
        )
        return [
            min(max((o - m) / s, -c), c)
            for o, m, s in zip(raw, self._mean_f, self._std_f, strict=True)
        ]

    def _single_action_vector(self, x: np.ndarray) -> np.ndarray:
        """Action ``(action_dim,)`` in ``[-1, 1]`` of one state ``(4,)``, for a 2-D policy:
        the arithmetic of :meth:`action` (float64), or the deployed float32 one."""
        obs = self._single_observation(x)
        if self._blas32 is not None:
            return self._blas32.action(obs, self._squash)
        h = np.array(obs)
        for w, b, buf in zip(self._rows, self._biases, self._buffers, strict=False):
            np.dot(w, h, out=buf)
            buf += b
            h = _np_activation(self._activation, buf)
        out = self._last_rows @ h + self._last_biases
        return np.tanh(out) if self._squash else np.clip(out, -1.0, 1.0)

    def jax_params(self, dtype: Any = None) -> JaxActorParams:
        """This policy as :class:`JaxActorParams`.

        ``dtype``: float dtype of the arrays; ``None`` gives JAX's default float
        (float32, or float64 when ``jax_enable_x64`` is on).
        """
        if dtype is None:
            dtype = jnp.result_type(float)

        def arr(v: Any) -> Any:
            return jnp.asarray(v, dtype=dtype)

        actuation = np.zeros(2)
        actuation[self.actuated_joint] = 1.0
        torque_limit: Any = self.torque_limit
        if self.action_dim != 1:  # per-joint limits, both joints driven
            actuation[:] = 1.0
            torque_limit = self.torque_limits
        norm = self.loaded.obs_norm
        return JaxActorParams(
            weights=tuple(arr(w) for w in self._weights),
            biases=tuple(arr(b) for b in self._biases),
            obs_mean=arr(norm.mean),
            obs_var=arr(norm.var),
            obs_eps=arr(norm.epsilon),
            clip_obs=arr(norm.clip_obs),
            vmax=arr(self.vmax),
            torque_limit=arr(torque_limit),
            actuation=arr(actuation),
            activation=jnp.asarray(HIDDEN_ACTIVATIONS.index(self._activation), dtype=jnp.int32),
            squash_output=jnp.asarray(self._squash),
        )

    def settings(self) -> dict[str, Any]:
        """Plain settings (for YAML): policy files, robot, vmax, torque limit, dtype,
        whether the zip's pickles were trusted, and which official file it is (or ``None``).

        A 2-D policy adds ``passive_torque_limit`` after ``torque_limit``; a 1-D
        policy's settings are those of earlier versions (so are its runs' fingerprints).
        """
        known = self.loaded.known
        out: dict[str, Any] = {
            "policy": str(self.loaded.model_path),
            "vec_normalize": str(self.loaded.vec_normalize_path),
            "robot": self.robot,
            "vmax": self.vmax,
            "torque_limit": self.torque_limit,
        }
        if self.action_dim != 1:
            out["passive_torque_limit"] = self.passive_torque_limit
        out.update(
            {
                "dtype": self.dtype,
                "trust_pickles": bool(self.loaded.info.get("trust_pickles", False)),
                "known_policy": None if known is None else known.label,
            }
        )
        return out

    def __repr__(self) -> str:
        sizes = "x".join(str(s) for s in self.loaded.actor.hidden_sizes)
        passive = (
            f", passive_torque_limit={self.passive_torque_limit}" if self.action_dim != 1 else ""
        )
        return (
            f"ArEapoPolicy({self.robot}, {self.loaded.file_format} {sizes} "
            f"{self.loaded.actor.hidden_activation}, {self.action_dim}-D action, "
            f"vmax={self.vmax}, torque_limit={self.torque_limit}{passive}, "
            f"dtype={self.dtype}, path={self.loaded.model_path})"
        )


def _resolve_passive_limit(value: Any, action_dim: int, loaded: LoadedPolicy) -> float:
    """The passive joint's limit [Nm] of a policy: checked, defaulted, refused for 1-D."""
    if action_dim == 1:
        if value is not None and check_torque_limit(value, "passive_torque_limit") > 0.0:
            raise ValueError(
                f"passive_torque_limit {value!r} Nm for {loaded.model_path}: this policy has "
                "a 1-D action, the actuated joint's torque only, so it cannot drive the "
                "passive joint (only the 2-D ICRA 2025 hardware policies do); drop the "
                "setting or set it to 0"
            )
        return 0.0
    if value is None:
        known = loaded.known
        if known is not None and known.action_dim == action_dim:
            return known.passive_torque_limit
        if "passive_torque" in loaded.training:  # what the project's trainer trained it with
            return check_torque_limit(loaded.training["passive_torque"], "passive_torque")
        return DEFAULT_PASSIVE_TORQUE_LIMIT
    return check_torque_limit(value, "passive_torque_limit")


class _BlasFloat32Actor:
    """The actor layers in float32 as upstream's ``NumbaJITController`` evaluates them.

    Weights in the ``(in, out)`` layout that controller copies them to
    (``weight.T``, contiguous), biases float32. One call: the float64 observation
    rounded to float32, then per layer ``np.dot(h, w) + b`` in float32 (a BLAS
    ``sgemv`` on a ``(4,)`` sample, the routine Numba's ``np.dot`` calls as well)
    with the hidden activation in float32 (ReLU in the hardware files, the only one
    that controller knows), ``tanh`` in float32, returned as float64 for the
    float64 product with the per-joint limits.
    """

    def __init__(
        self, weights: tuple[np.ndarray, ...], biases: tuple[np.ndarray, ...], activation: str
    ) -> None:
        self._layers = tuple(
            (np.ascontiguousarray(w, dtype=np.float32), np.ascontiguousarray(b, dtype=np.float32))
            for w, b in zip(weights, biases, strict=True)
        )
        self._activation = activation
        self._zero = np.float32(0.0)

    def action(self, obs: list[float], squash: bool) -> np.ndarray:
        """Action ``(n_out,)`` (float64 values of float32 numbers) of one observation."""
        h = np.asarray(obs, dtype=np.float64).astype(np.float32)
        last = len(self._layers) - 1
        for i, (w, b) in enumerate(self._layers):
            h = np.dot(h, w) + b
            if i < last:
                if self._activation == "relu":
                    h = np.maximum(h, self._zero)
                elif self._activation == "tanh":
                    h = np.tanh(h)
                else:
                    h = np.where(h > self._zero, h, np.expm1(np.minimum(h, self._zero)))
        a = np.tanh(h) if squash else np.clip(h, np.float32(-1.0), np.float32(1.0))
        return a.astype(np.float64)


class _TorchFloat32Actor:
    """The actor layers in torch float32, run as SB3's ``predict`` runs them upstream.

    Weights in ``nn.Linear``'s layout ``(out, in)``, contiguous, so that
    ``torch.nn.functional.linear`` on a ``(1, n_in)`` sample selects the kernel
    SB3's policy network uses; no autograd (the tensors require no gradient).
    Each call runs on one torch thread (the thread count is restored after it):
    on a busy 2-core machine a 2-thread ``(1, 256) x (256, 256)`` product took
    7 ms instead of 33 us, and the thread count does not change a one-sample
    result (tested).
    """

    def __init__(
        self, weights: tuple[np.ndarray, ...], biases: tuple[np.ndarray, ...], activation: str
    ) -> None:
        import torch

        self._torch = torch
        self._linear = torch.nn.functional.linear
        self._layers = tuple(
            (
                torch.from_numpy(np.ascontiguousarray(w.T, dtype=np.float32)),
                torch.from_numpy(np.ascontiguousarray(b, dtype=np.float32)),
            )
            for w, b in zip(weights, biases, strict=True)
        )
        self._hidden = {
            "relu": torch.relu,
            "tanh": torch.tanh,
            "elu": torch.nn.functional.elu,
        }[activation]

    def action(self, obs: list[float], squash: bool) -> float:
        """Action of one normalised float64 observation (4 floats), as upstream computes it.

        ``squash``: ``tanh`` then SB3's ``unscale_action`` for the bounds [-1, 1]
        (``-1 + 0.5 * (a + 1) * 2`` with ``a + 1`` rounded to float32, as NumPy does
        for a float32 action); else the mean action clipped to [-1, 1] (SB3's
        ``predict`` for a plain Gaussian policy).
        """
        torch = self._torch
        threads = torch.get_num_threads()
        if threads != 1:
            torch.set_num_threads(1)
        try:
            h = torch.tensor([obs], dtype=torch.float32)  # SB3: normalize_obs(...).astype(f32)
            last = len(self._layers) - 1
            for i, (w, b) in enumerate(self._layers):
                h = self._linear(h, w, b)
                if i < last:
                    h = self._hidden(h)
            out = float((torch.tanh(h) if squash else h)[0, 0].item())
        finally:
            if threads != 1:
                torch.set_num_threads(threads)
        if squash:
            return float(np.float32(out) + np.float32(1.0)) * 0.5 * 2.0 - 1.0
        if math.isnan(out):
            return out
        return min(max(out, -1.0), 1.0)
