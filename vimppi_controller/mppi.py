"""MPPI with any registered rollout integrator: one jitted call per control step.

``Planner`` holds what is fixed at compile time (sample count, horizon, the
integrator, detector and warm-start functions, which joints are actuated).
Everything that may change at run time is a pytree argument: ``MPPIParams``
(model, cost weights, temperature, noise, limits, warm-start weights) and
``MPPIState`` (nominal sequence, PRNG key, previous call). The step is::

    u, state, info = planner.plan(params, state, x, t)

1. Shift the nominal sequence by the measured time since the last call,
   ``(t - t_prev) / mppi_dt`` grid cells, with linear re-interpolation.
2. Run the disturbance detector; at the first call or on a detection, re-seed
   the nominal sequence with the warm-start generator.
3. Sample ``K`` noise sequences on the actuated joints (optionally on a few
   knots, interpolated over the horizon), clip the perturbed torques to the limits
   (the passive joint stays exactly 0), roll them out.
4. Weigh by ``softmax(-S / lambda)`` and add the weighted *clipped* noise, the
   one that was actually rolled out, optionally smoothed along time. ``lambda``
   is fixed (``params.lam``), or, with ``Planner(adaptive_temperature=True)``,
   found per call by bisection in ``log lambda`` so that the effective sample
   size meets a target (``adaptive_temperature``).
5. A plan that is not finite is rejected: the previous plan (shifted) is kept,
   counted in ``state.n_invalid`` and reported in ``info.valid``.

Robust rollouts: ``params.draws`` may hold one model parameter set per sample
(``model_draws``); sample ``k`` is then rolled out with set ``k``, while the
detector, the warm start and the returned prediction ``info.X`` use the nominal
``params.model``.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from vimppi_controller import (
    costs,
    detectors,
    fastmath,
    integrators,
    model_draws,
    noise,
    warm_start,
)
from vimppi_controller.model import ModelParams
from vimppi_controller.packing import TreePacker

#: Bisection steps of the adaptive temperature in ``log lambda``. From the default
#: bounds ``[1e-3, 1e9]`` (a bracket of 27.6 in ``log lambda``) 20 steps leave a
#: bracket of 2.6e-5. Measured at K = 1024 on normal, log-normal, exponential,
#: two-cluster, very large and partly non-finite costs, targets 2 to 700: the ESS
#: lands within 6e-5 of the target (relative; float32 and float64), 16 steps within
#: 1.5e-3; each step costs about 2-3 us on this CPU. The tests allow 1 %.
TEMPERATURE_BISECTIONS = 20


class MPPIParams(NamedTuple):
    """Run-time parameters (a pytree: new values do not recompile)."""

    model: ModelParams
    cost: costs.CostParams
    lam: Any  # () temperature
    sigma: Any  # (2,) noise std per joint [Nm] (0 on passive joints)
    threshold: Any  # () detector threshold
    warm: Any  # warm-start pytree (AR-EAPO actor) or ()
    # adaptive temperature (``TemperatureParams``), read only when the planner was
    # built with ``adaptive_temperature=True``; () otherwise
    temperature: Any = ()
    # per-sample model draws ``{key: (scale (K,), offset (K,))}`` (``model_draws``); ()
    # or {}: every sample uses ``model``
    draws: Any = ()


class TemperatureParams(NamedTuple):
    """Target and bounds of the adaptive temperature (a pytree: new values do not recompile)."""

    ess_target: Any  # () target effective sample size, 1 < ess_target < K
    lam_min: Any  # () lower bound of lambda (> 0)
    lam_max: Any  # () upper bound of lambda (> lam_min)


class MPPIState(NamedTuple):
    """Controller state carried between calls."""

    U: Any  # (H, 2) nominal torques on the grid t_prev + i * mppi_dt [Nm]
    key: Any  # PRNG key, split on every call
    t_prev: Any  # () time of the previous call [s]
    x_prev: Any  # (4,) state measured at the previous call
    u_prev: Any  # (2,) torque returned at the previous call [Nm]
    started: Any  # () bool, False before the first call
    n_calls: Any  # () int32
    n_detections: Any  # () int32
    n_invalid: Any  # () int32, plans rejected for non-finite values
    bank: Any = None  # (bank length,) normals of the noise bank (None: no bank)


class PlanInfo(NamedTuple):
    """Diagnostics of one control step."""

    cost_min: Any  # ()
    cost_mean: Any  # () over finite samples
    ess: Any  # () effective sample size 1 / sum(w^2)
    lam: Any  # () temperature the weights used (the fixed one, or the adaptive choice)
    nan_count: Any  # () samples with a non-finite cost
    detected: Any  # () bool, a disturbance was detected at this call
    valid: Any  # () bool, the new plan was accepted
    X: Any  # (H + 1, 4) predicted states of the returned plan
    U: Any  # (H, 2) the returned plan


def shift_sequence(U: Any, shift: Any) -> Any:
    """Re-interpolate ``U`` (``(H, n)`` on a unit grid) at ``i + shift``.

    Linear interpolation between grid points; beyond the last point the last
    value is held. ``shift`` is in grid cells (elapsed time / ``mppi_dt``) and
    may be fractional, zero or larger than ``H``.
    """
    H = U.shape[0]
    pos = jnp.arange(H, dtype=U.dtype) + jnp.maximum(shift, 0.0).astype(U.dtype)
    pos = jnp.minimum(pos, H - 1)
    i0 = jnp.floor(pos).astype(jnp.int32)
    i1 = jnp.minimum(i0 + 1, H - 1)
    frac = (pos - i0.astype(U.dtype))[:, None]
    return U[i0] * (1.0 - frac) + U[i1] * frac


def mppi_weights(S: Any, lam: Any) -> tuple[Any, Any]:
    """Softmax weights ``w = exp(-(S - min S) / lambda) / sum`` of costs ``S`` ``(K,)``.

    Non-finite costs get weight 0. Returns ``(w, finite)``; ``w`` sums to 1
    whenever at least one cost is finite (else it is all NaN: the caller rejects
    such a plan).
    """
    finite = jnp.isfinite(S)
    S = jnp.where(finite, S, jnp.inf)
    w = jax.nn.softmax(-(S - jnp.min(S)) / lam)
    return jnp.where(finite, w, 0.0), finite


def effective_sample_size(w: Any) -> Any:
    """``1 / sum(w^2)`` of normalised weights ``w`` ``(K,)``: 1 (one sample) to ``K`` (uniform)."""
    return 1.0 / jnp.sum(w * w)


def adaptive_temperature(
    S: Any, temperature: TemperatureParams, steps: int = TEMPERATURE_BISECTIONS
) -> Any:
    """The temperature whose ``mppi_weights(S, lambda)`` have the target effective sample size.

    ESS grows monotonically with ``lambda`` (from 1 towards the number of finite
    costs), so the target is bracketed by bisection in ``log lambda`` between
    ``lam_min`` and ``lam_max``, ``steps`` times. Returns the upper end of the final
    bracket, whose ESS is at least the target (up to rounding) and within about 1 %
    of it with the default ``steps``. It returns ``lam_max`` when even that is too
    cold (fewer finite costs than the target, or a huge cost spread) and
    ``lam_min`` when even that meets the target (e.g. all costs equal). Non-finite
    costs have weight 0 at every ``lambda``.

    Args:
        S: ``(K,)`` costs.
        temperature: target and bounds.
        steps: bisection steps (static).

    Returns:
        ``()`` temperature in ``[lam_min, lam_max]``.
    """
    dtype = S.dtype
    target = jnp.asarray(temperature.ess_target, dtype)
    lo = jnp.log(jnp.asarray(temperature.lam_min, dtype))
    hi = jnp.log(jnp.asarray(temperature.lam_max, dtype))

    def body(_: Any, bracket: tuple[Any, Any]) -> tuple[Any, Any]:
        lo, hi = bracket
        mid = 0.5 * (lo + hi)
        w, _ = mppi_weights(S, jnp.exp(mid))
        too_cold = effective_sample_size(w) < target
        return jnp.where(too_cold, mid, lo), jnp.where(too_cold, hi, mid)

    lam_min = jnp.asarray(temperature.lam_min, dtype)
    lam_max = jnp.asarray(temperature.lam_max, dtype)
    _, top = jax.lax.fori_loop(0, steps, body, (lo, hi))
    # exactly lam_max when the bracket never closed from above (exp(log(x)) rounds)
    return jnp.where(top == hi, lam_max, jnp.clip(jnp.exp(top), lam_min, lam_max))


def smooth_sequence(dU: Any, window: int) -> Any:
    """Centred moving average along time of ``dU`` ``(H, n)``; edges use fewer points."""
    if window <= 1:
        return dU
    kernel = jnp.ones(window, dU.dtype)
    ones = jnp.ones(dU.shape[0], dU.dtype)
    norm = jnp.convolve(ones, kernel, mode="same")
    cols = [jnp.convolve(dU[:, j], kernel, mode="same") / norm for j in range(dU.shape[1])]
    return jnp.stack(cols, -1)


def _jit(fn: Callable[..., Any], compiler_options: dict[str, Any]) -> Callable[..., Any]:
    """``jax.jit(fn)`` with XLA ``compiler_options`` when the back end is the CPU.

    The options are XLA CPU settings (``fastmath.CODEGEN``); another back end, or a
    JAX that cannot take them (``supported_compiler_options``), compiles with its
    defaults.
    """
    options = supported_compiler_options(compiler_options)
    if not options:
        return jax.jit(fn)
    return jax.jit(fn, compiler_options=options)


_SUPPORTED: dict[tuple[tuple[str, Any], ...], dict[str, Any]] = {}


def supported_compiler_options(compiler_options: dict[str, Any]) -> dict[str, Any]:
    """``compiler_options`` if this JAX and XLA accept them on the CPU back end, else ``{}``.

    Tried once per process on a one-line function: ``jax.jit`` takes
    ``compiler_options`` from JAX 0.4.36 on, and an XLA that does not know an option
    refuses the compilation. When they are refused the step compiles with XLA's
    defaults (the same results, slower) and a warning says why.
    """
    key = tuple(sorted(compiler_options.items()))
    if not key or jax.default_backend() != "cpu":
        return {}
    if key not in _SUPPORTED:
        try:
            probe = jax.jit(lambda x: x + 1.0, compiler_options=compiler_options)
            probe.lower(jnp.zeros(2, jnp.float32)).compile()
            _SUPPORTED[key] = dict(compiler_options)
        except Exception as err:  # an older jax.jit (TypeError) or an unknown XLA option
            warnings.warn(
                f"the control step compiles with XLA's default settings: this JAX/XLA "
                f"refused mppi.codegen's options ({type(err).__name__}: "
                f"{str(err).splitlines()[0] if str(err) else err!r}); set mppi.codegen: xla "
                "to silence this",
                RuntimeWarning,
                stacklevel=3,
            )
            _SUPPORTED[key] = {}
    return _SUPPORTED[key]


#: static settings -> (jitted plan, jitted rollout), shared by equal planners
_COMPILED: dict[tuple[Any, ...], tuple[Callable[..., Any], Callable[..., Any]]] = {}


class Planner:
    """Compile-time settings and the jitted ``plan`` function.

    Args:
        samples: K.
        horizon: H.
        mppi_dt: rollout step [s].
        actuated: indices of the actuated joints (noise is drawn only there).
        integrator: rollout integrator name; ``integrator_options`` its options
            (both kept as attributes).
        detector: detector name (``detectors.DETECTORS``).
        warm_start_name: warm-start generator name (``warm_start.warm_start_names()``).
        smoothing_window: moving-average window of the update (1: none).
        rollout_unroll: horizon steps per iteration of the rollout loop; 0 unrolls
            the whole horizon (on XLA CPU 1.4-2.8x faster than a loop, whose
            per-iteration overhead dominates, at about 3x the compile time).
        adaptive_temperature: find ``lambda`` per call for the target ESS of
            ``params.temperature`` (``adaptive_temperature``) instead of using the
            fixed ``params.lam``. Static: with ``False`` the step is today's
            fixed-temperature computation.
        noise_knots: 0 (default): independent noise on every horizon step. ``n``
            (2 to H): noise drawn on ``n`` evenly spaced knots and interpolated onto
            the horizon (``noise_interpolation``: ``zero``, ``linear`` or ``cubic``;
            ``noise.interpolation_matrix``): ``H / n`` times fewer normals and
            smoother perturbations, another sampling distribution.
        noise_bank: 0 (default): every call draws its normals. ``m`` (2 or more): a bank
            of ``m`` calls' normals lives in the state; each call reads one call's worth
            at a random offset, with a random sign, and redraws ``1 / m`` of a call's
            worth at a rotating position (the bank is renewed every ``m**2`` calls), so a
            call draws ``m`` times fewer normals. Within a call the samples stay
            independent standard normals; consecutive calls share about ``1 / m`` of
            them. Another sampling process than the paper's (README, VIMPPI controller).
        forecast: compute ``info.X``, the predicted states of the returned plan (one
            more single-sample rollout per call). ``False`` leaves ``info.X`` as
            ``None``; ``predict(model, state.x_prev, state.U)`` gives it on demand.
        codegen: XLA compiler options of the jitted step and rollout
            (``fastmath.CODEGEN``): ``fast`` (512-bit vectors, reassociation and
            contraction with NaN, infinity, division and function semantics kept) or
            ``xla`` (XLA's defaults). Applied on the CPU back end only. A step that
            evaluates ``atan`` (Coulomb friction in the rollouts, or the
            ``model_mismatch`` detector's prediction) keeps 256-bit vectors: XLA CPU's
            vectorised ``atan`` is wrong with 512-bit ones. The options in use are
            ``compiler_options``.
    """

    def __init__(
        self,
        *,
        samples: int,
        horizon: int,
        mppi_dt: float,
        actuated: tuple[int, ...],
        integrator: str = "variational",
        integrator_options: dict[str, Any] | None = None,
        detector: str = "call_gap",
        warm_start_name: str = "zero",
        smoothing_window: int = 1,
        rollout_unroll: int = 0,
        adaptive_temperature: bool = False,
        noise_knots: int = 0,
        noise_interpolation: str = "linear",
        noise_bank: int = 0,
        forecast: bool = True,
        codegen: str = "fast",
    ) -> None:
        if samples < 1 or horizon < 1:
            raise ValueError(f"samples and horizon must be >= 1, got {samples}, {horizon}")
        if not actuated:
            raise ValueError("at least one joint must be actuated")
        self.samples = int(samples)
        self.horizon = int(horizon)
        self.mppi_dt = float(mppi_dt)
        self.actuated = tuple(int(i) for i in actuated)
        self.smoothing_window = int(smoothing_window)
        if rollout_unroll < 0:
            raise ValueError(
                f"rollout_unroll must be >= 0 (0: the whole horizon), got {rollout_unroll}"
            )
        self.unroll = min(int(rollout_unroll), self.horizon) or self.horizon
        self.adaptive_temperature = bool(adaptive_temperature)
        self.noise_knots = int(noise_knots)
        self.noise_interpolation = str(noise_interpolation)
        if self.noise_knots and not 2 <= self.noise_knots <= self.horizon:
            raise ValueError(
                f"noise_knots must be 0 (noise on every step) or between 2 and the horizon "
                f"({self.horizon}), got {noise_knots}"
            )
        #: (H, knots) interpolation of the knot noise onto the horizon (None: no knots)
        self.knot_matrix = (
            noise.interpolation_matrix(self.noise_knots, self.horizon, self.noise_interpolation)
            if self.noise_knots
            else None
        )
        self.noise_bank = int(noise_bank)
        if self.noise_bank < 0 or self.noise_bank == 1:
            raise ValueError(
                f"noise_bank must be 0 (draw every call) or at least 2, got {noise_bank}"
            )
        self.forecast = bool(forecast)
        self.codegen = str(codegen)
        options = integrator_options or {}
        # Coulomb friction (on unless switched off) and the model_mismatch detector's
        # RK4 prediction call atan
        atan = bool(options.get("coulomb", True)) or detector == "model_mismatch"
        #: the XLA compiler options of the jitted functions (before the support check)
        self.compiler_options = fastmath.get_codegen(self.codegen, atan=atan)
        self.integrator = integrator
        self.integrator_options: dict[str, Any] = dict(options)
        self.step: Callable[..., Any] = integrators.get_component_step(integrator, **options)
        # the warm start rolls one state at a time: the array form of the same integrator
        self.array_step = integrators.get_integrator(integrator, **options)
        self.detect = detectors.get_detector(detector)
        self.warm = warm_start.make_generator(warm_start_name, self.array_step, self.mppi_dt)
        self.settings = (
            self.samples, self.horizon, self.mppi_dt, self.actuated, integrator,
            tuple(sorted(options.items())), detector, warm_start_name, self.smoothing_window,
            self.unroll, self.adaptive_temperature, self.noise_knots,
            self.noise_interpolation if self.noise_knots else "", self.forecast,
            self.noise_bank, self.codegen,
        )  # fmt: skip
        # Planners with the same static settings share one compiled step: a
        # leaderboard builds a controller per run and compiles only once.
        if self.settings not in _COMPILED:
            _COMPILED[self.settings] = (
                _jit(self._plan, self.compiler_options),
                _jit(self._rollout, self.compiler_options),
            )
        self.plan, self.rollout = _COMPILED[self.settings]

    def initial_state(self, seed: int, dtype: Any = jnp.float32) -> MPPIState:
        """State before the first call (its nominal plan is replaced by the warm start)."""
        z = jnp.zeros((), dtype)
        i0 = jnp.zeros((), jnp.int32)
        return MPPIState(
            U=jnp.zeros((self.horizon, 2), dtype),
            key=jax.random.PRNGKey(seed),
            t_prev=z,
            x_prev=jnp.zeros(4, dtype),
            u_prev=jnp.zeros(2, dtype),
            started=jnp.asarray(False),
            n_calls=i0,
            n_detections=i0,
            n_invalid=i0,
            bank=self.initial_bank(jax.random.PRNGKey(seed), dtype) if self.noise_bank else None,
        )

    # -- noise bank --------------------------------------------------------------
    def bank_layout(self) -> tuple[int, int, int]:
        """``(normals per call, refresh chunk, bank length)`` of the noise bank: the chunk
        is ``ceil(per call / m)``, the bank ``m**2`` chunks (at least ``m`` calls' worth)."""
        m = self.noise_bank
        per_call = (self.noise_knots or self.horizon) * len(self.actuated) * self.samples
        chunk = -(-per_call // m)
        return per_call, chunk, m * m * chunk

    def initial_bank(self, key: Any, dtype: Any) -> Any:
        """A full bank of standard normals (drawn once, at the start and each reset)."""
        return jax.random.normal(jax.random.fold_in(key, 1), (self.bank_layout()[2],), dtype)

    def bank_noise(self, bank: Any, key: Any) -> Any:
        """One call's normals ``(steps, n_act, K)``: a contiguous stretch of ``bank`` at a
        uniformly random offset, times a random sign."""
        per_call, _, length = self.bank_layout()
        k_off, k_sign = jax.random.split(key)
        offset = jax.random.randint(k_off, (), 0, length - per_call + 1)
        sign = jnp.where(jax.random.bernoulli(k_sign), 1.0, -1.0).astype(bank.dtype)
        eps = jax.lax.dynamic_slice(bank, (offset,), (per_call,)) * sign
        steps = self.noise_knots or self.horizon
        return eps.reshape(steps, len(self.actuated), self.samples)

    def refresh_bank(self, bank: Any, key: Any, n_calls: Any) -> Any:
        """``bank`` with chunk ``n_calls mod m**2`` redrawn."""
        _, chunk, _ = self.bank_layout()
        fresh = jax.random.normal(key, (chunk,), bank.dtype)
        position = (n_calls % (self.noise_bank * self.noise_bank)) * chunk
        return jax.lax.dynamic_update_slice(bank, fresh, (position,))

    # -- pieces ------------------------------------------------------------------
    def _rollout(self, model: ModelParams, x0: Any, V: Any) -> tuple[Any, Any, Any, Any]:
        """States ``x_1 .. x_H`` of torque sequences ``V`` ``(H, 2, K)``.

        Returns the components ``(q1, q2, dq1, dq2)``, each ``(H, K)``
        (structure of arrays: each component a contiguous ``(K,)`` vector per step).
        """
        step = self.step
        dt = self.mppi_dt
        K = V.shape[-1]
        s0 = tuple(jnp.full((K,), x0[i], V.dtype) for i in range(4))

        def body(s: Any, v: Any) -> tuple[Any, Any]:
            sn = tuple(c.astype(V.dtype) for c in step(model, s, (v[0], v[1]), dt))
            return sn, sn

        _, xs = jax.lax.scan(body, s0, V, unroll=self.unroll)
        return xs

    def predict(self, model: ModelParams, x0: Any, U: Any) -> Any:
        """States ``x_0 .. x_H`` ``(H + 1, 4)`` of one sequence ``U`` ``(H, 2)``."""
        xs = self._rollout(model, x0, U[:, :, None])
        return jnp.concatenate([x0[None], jnp.stack([c[:, 0] for c in xs], -1)], 0)

    def sample_models(self, params: MPPIParams) -> ModelParams:
        """The model of the sampled rollouts: ``params.model`` with its draws applied.

        Without draws (``()`` or ``{}``) this is ``params.model`` itself; with draws
        the drawn leaves are ``(K,)`` (``model_draws.apply_draws``), which every
        component step broadcasts elementwise against the ``(K,)`` state components.
        """
        if not params.draws:
            return params.model
        for name, (scale, offset) in params.draws.items():
            if jnp.shape(scale) != (self.samples,) or jnp.shape(offset) != (self.samples,):
                raise ValueError(
                    f"model draws of {name!r} must have shape ({self.samples},) (one per "
                    f"sample), got {jnp.shape(scale)} and {jnp.shape(offset)}"
                )
        return model_draws.apply_draws(params.model, params.draws)

    def sample(self, params: MPPIParams, key: Any, U: Any, bank: Any = None) -> tuple[Any, Any]:
        """Clipped samples ``V`` ``(H, 2, K)`` around ``U`` ``(H, 2)`` and their noise ``V - U``.

        Noise is drawn only on the actuated joints, on every step or, with
        ``noise_knots``, on the knots and interpolated over the horizon; the passive
        joint's torque is exactly 0 (its limit mask is 0). With ``noise_bank`` the
        normals are read from ``bank`` (``bank_noise``).
        """
        n_act = len(self.actuated)
        steps = self.noise_knots or self.horizon
        if self.noise_bank:
            if bank is None:
                raise ValueError("this planner has a noise bank: pass the state's bank")
            eps = self.bank_noise(bank, key)
        else:
            # jax.random.normal's numbers bit for bit, its threefry hash fused (noise.py)
            eps = noise.normal(key, (steps, n_act, self.samples), U.dtype)
        if self.noise_knots:
            eps = noise.interpolate_knots(eps, self.knot_matrix)
        idx = jnp.asarray(self.actuated)
        dv = jnp.zeros((self.horizon, 2, self.samples), U.dtype)
        dv = dv.at[:, idx, :].set(eps * params.sigma[idx][None, :, None])
        lim = params.model.torque_limit[None, :, None]
        mask = params.model.actuation[None, :, None]
        V = jnp.clip(U[:, :, None] + dv, -lim, lim) * mask
        return V, V - U[:, :, None]

    def update(self, params: MPPIParams, S: Any, dV: Any, U0: Any) -> tuple[Any, Any, Any, Any]:
        """Weigh the costs ``S`` ``(K,)`` and add the weighted noise ``dV`` ``(H, 2, K)`` to ``U0``.

        Returns ``(U_new (H, 2), w (K,), finite (K,), lambda)``: the clipped new
        sequence, the weights (0 for non-finite costs), which costs were finite and
        the temperature used (``params.lam`` or the adaptive one).
        """
        model = params.model
        if self.adaptive_temperature:
            lam = adaptive_temperature(S, params.temperature)
        else:
            lam = params.lam
        w, finite = mppi_weights(S, lam)
        # the weighted sum over the samples as a matrix-vector product along their own
        # (contiguous) axis: an einsum over k made XLA transpose the (H, 2, K) noise
        # first (0.5 ms of a 4.1 ms step at 4096 x 20), a reduction fusion of the
        # product was slower than XLA's matrix-vector product (costs.sum_rows)
        kept = jnp.where(finite, dV, 0.0)
        dU = (kept.reshape(-1, kept.shape[-1]) @ w).reshape(kept.shape[:-1])
        dU = smooth_sequence(dU, self.smoothing_window)
        U_new = jnp.clip(U0 + dU, -model.torque_limit, model.torque_limit) * model.actuation
        return U_new, w, finite, lam

    def _plan(
        self, params: MPPIParams, state: MPPIState, x: Any, t: Any
    ) -> tuple[Any, MPPIState, PlanInfo]:
        dtype = state.U.dtype
        x = jnp.asarray(x, dtype)
        t = jnp.asarray(t, dtype)
        model = params.model
        lim = model.torque_limit
        mask = model.actuation

        elapsed = t - state.t_prev
        shifted = shift_sequence(state.U, elapsed / self.mppi_dt)
        U_shift = jnp.where(state.started, shifted, state.U)
        ctx = detectors.DetectorContext(
            model, params.threshold, state.t_prev, state.x_prev, state.u_prev
        )
        detected = state.started & self.detect(ctx, x, t)
        reseed = detected | ~state.started
        U0 = jax.lax.cond(
            reseed,
            lambda: self.warm(params.warm, model, x, U_shift).astype(dtype),
            lambda: U_shift,
        )
        U0 = jnp.clip(U0, -lim, lim) * mask

        key, sub = jax.random.split(state.key)
        bank = state.bank
        if self.noise_bank:
            sub, fresh = jax.random.split(sub)
            bank = self.refresh_bank(bank, fresh, state.n_calls)
        V, dV = self.sample(params, sub, U0, bank)
        xs = self._rollout(self.sample_models(params), x, V)
        S = costs.trajectory_cost(params.cost, xs, U0, V)
        U_new, w, finite, lam = self.update(params, S, dV, U0)
        S = jnp.where(finite, S, jnp.inf)
        s_min = jnp.min(S)

        valid = jnp.any(finite) & jnp.all(jnp.isfinite(U_new))
        U_out = jnp.where(valid, U_new, U_shift)
        u = U_out[0]
        X = self.predict(model, x, U_out) if self.forecast else None
        n_finite = jnp.maximum(jnp.sum(finite), 1)
        info = PlanInfo(
            cost_min=s_min,
            cost_mean=jnp.sum(jnp.where(finite, S, 0.0)) / n_finite,
            ess=effective_sample_size(w),
            lam=jnp.asarray(lam, dtype),
            nan_count=jnp.sum(~finite),
            detected=detected,
            valid=valid,
            X=X,
            U=U_out,
        )
        new_state = MPPIState(
            U=U_out,
            key=key,
            t_prev=t,
            x_prev=x,
            u_prev=u,
            started=jnp.asarray(True),
            n_calls=state.n_calls + 1,
            n_detections=state.n_detections + detected.astype(jnp.int32),
            n_invalid=state.n_invalid + (~valid).astype(jnp.int32),
            bank=bank,
        )
        return u, new_state, info


#: (planner settings, layouts) -> the jitted functions of a ``PackedPlan``
_PACKED: dict[tuple[Any, ...], tuple[Any, ...]] = {}


class PackedPlan:
    """``Planner.plan`` on packed arguments: the same step with few buffers in and out.

    A jitted call costs a fixed few microseconds per argument and result buffer; the
    plain ``plan`` takes 36 parameter and state buffers (and the measurement and time)
    and returns 18 at the default settings, about 40 us of a 0.6 ms call at 1024 x 20
    (README, "VIMPPI controller"). Here the parameters, the state and the diagnostics
    travel as one flat array per dtype (``packing.TreePacker``) and the measurement and
    time as one array, and the step computes exactly what ``plan`` computes (it
    unpacks, calls the same function and packs).

    ``step(P, S, xt) -> (u, S_new, I)``: ``P = pack_params(params)``,
    ``S = pack_state(state)``, ``xt`` ``(5,)`` ``[x, t]`` in the state's dtype;
    ``unpack_state(S_new)`` and ``unpack_info(I)`` give ``plan``'s state and
    ``PlanInfo`` (the diagnostics' layout is known once ``step`` has been traced, i.e.
    after its first call). Built for the parameter and state layout of its examples;
    planners with the same settings and layouts share the compiled functions.
    """

    def __init__(self, planner: Planner, params: MPPIParams, state: MPPIState) -> None:
        self.dtype = np.dtype(state.U.dtype)
        self.params_packer = TreePacker(params)
        self.state_packer = TreePacker(state)
        key = (planner.settings, self.params_packer.signature, self.state_packer.signature)
        if key not in _PACKED:
            pp, sp = self.params_packer, self.state_packer
            info_packer: dict[str, TreePacker] = {}

            def packed_plan(P: Any, S: Any, xt: Any) -> tuple[Any, Any, Any]:
                u, new_state, info = planner._plan(pp.unpack(P), sp.unpack(S), xt[:4], xt[4])
                # the diagnostics' layout from the traced step itself (no second trace)
                ip = info_packer.setdefault("info", TreePacker(info))
                return u, sp.pack(new_state), ip.pack(info)

            def unpack_info(groups: Any) -> Any:
                if "info" not in info_packer:
                    raise RuntimeError("unpack_info before the packed step's first call")
                return info_packer["info"].unpack(groups)

            _PACKED[key] = (
                _jit(packed_plan, planner.compiler_options),
                jax.jit(pp.pack),
                jax.jit(sp.pack),
                jax.jit(sp.unpack),
                jax.jit(unpack_info),
            )
        (self.step, self.pack_params, self.pack_state, self.unpack_state, self.unpack_info) = (
            _PACKED[key]
        )

    def measurement(self, x: Any, t: float) -> np.ndarray:
        """``xt`` ``(5,)``: state and time in the step's dtype (the casts ``plan`` makes)."""
        xt = np.empty(5, self.dtype)
        xt[:4] = x
        xt[4] = t
        return xt


def cast_tree(tree: Any, dtype: Any) -> Any:
    """Cast every floating leaf of a pytree to ``dtype`` (as JAX arrays).

    Floating leaves are cast on the host and transferred in one ``device_put``, not one
    dispatch per leaf (a model identified online is handed over every 0.1 s).
    """
    leaves, treedef = jax.tree_util.tree_flatten(tree)
    host = [np.asarray(leaf) for leaf in leaves]
    floating = [i for i, a in enumerate(host) if np.issubdtype(a.dtype, np.floating)]
    moved = jax.device_put([host[i].astype(dtype) for i in floating])
    out: list[Any] = list(moved)
    if len(floating) < len(leaves):
        out = [jnp.asarray(leaf) for leaf in leaves]
        for i, arr in zip(floating, moved, strict=True):
            out[i] = arr
    return jax.tree_util.tree_unflatten(treedef, out)


__all__ = [
    "TEMPERATURE_BISECTIONS",
    "MPPIParams",
    "MPPIState",
    "PackedPlan",
    "PlanInfo",
    "Planner",
    "TemperatureParams",
    "adaptive_temperature",
    "cast_tree",
    "effective_sample_size",
    "mppi_weights",
    "shift_sequence",
    "smooth_sequence",
]
