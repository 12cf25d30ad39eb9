"""``VIMPPIController``: MPPI behind the official ``AbstractController`` API.

The only stateful, NumPy-facing layer: it holds the planner, its pytree
parameters and state, converts measurements and times, counts detections and
rejected plans, and writes its resolved config. ``init()`` compiles the jitted
step before time starts, so the first real call is as fast as any other.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from vimppi_controller import compile_cache, costs, detectors, model, model_draws, warm_start
from vimppi_controller.abstract_controller import AbstractController
from vimppi_controller.compensation import FrictionCompensation
from vimppi_controller.config import (
    ConfigError,
    EstimatorConfig,
    MPPIConfig,
    VIMPPIConfig,
    load_config,
)
from vimppi_controller.estimation import StateEstimator
from vimppi_controller.identification import ModelIdentifier
from vimppi_controller.mppi import (
    MPPIParams,
    MPPIState,
    PackedPlan,
    PlanInfo,
    Planner,
    TemperatureParams,
    cast_tree,
)
from vimppi_controller.spin_guard import SpinGuard, energy_scale
from vimppi_controller.stabilizer import LQRStabilizer

CONFIG_FILE = "vimppi_config.yaml"
STATS_FILE = "vimppi_stats.json"


def _dtype(name: str) -> Any:
    if name == "float64" and not jax.config.jax_enable_x64:
        raise ValueError(
            "dtype float64 needs JAX's x64 mode: call jax.config.update('jax_enable_x64', True) "
            "in your script before building the controller, or use dtype float32"
        )
    return jnp.float64 if name == "float64" else jnp.float32


class VIMPPIController(AbstractController):  # type: ignore[misc, valid-type]
    """MPPI with variational (or any registered) rollouts as a RealAIGym controller.

    Args:
        config: a validated ``VIMPPIConfig`` (default: the paper's Table I for
            the pendubot).
    """

    def __init__(self, config: VIMPPIConfig | None = None) -> None:
        super().__init__()
        # before the first compile: a later process with the same code and settings
        # loads the compiled step instead of compiling it (``compile_cache``)
        self.compile_cache = compile_cache.enable()
        self.config = config or VIMPPIConfig()
        cfg = self.config
        self.robot = cfg.robot
        self.dtype = _dtype(cfg.dtype)
        model_values = (
            model.load_model_parameters(cfg.model) if isinstance(cfg.model, str) else cfg.model
        )
        self.model_params = model.make_params(cfg.robot, model_values, cfg.torque_limit)
        if cfg.passive_torque > 0.0:  # plan, stabilise and command the passive joint too
            self.model_params = model.drive_passive(self.model_params, cfg.passive_torque)
        #: friction compensation added to every command (None: off)
        self.compensation: FrictionCompensation | None = None
        comp = cfg.compensation
        if comp.enabled:
            self.compensation = FrictionCompensation(
                cf=comp.cf, b=comp.b, smoothing=comp.smoothing, limit=comp.limit
            )
            if comp.model_friction == "remove":  # plan as if the compensated part were gone
                p = self.model_params
                self.model_params = p._replace(
                    cf1=max(0.0, float(p.cf1) - comp.cf[0]),
                    cf2=max(0.0, float(p.cf2) - comp.cf[1]),
                    b1=max(0.0, float(p.b1) - comp.b[0]),
                    b2=max(0.0, float(p.b2) - comp.b[1]),
                )
        actuation = np.asarray(self.model_params.actuation)
        actuated = tuple(int(i) for i in np.flatnonzero(actuation))
        m = cfg.mppi
        options = m.integrator_options()
        draws = cfg.model_draws
        # Coulomb terms are traced only when the model has them (competition model: cf = 0)
        # or when they are drawn per sample
        drawn_friction = any(k in draws.absolute for k in model_draws.COULOMB_KEYS)
        ident = cfg.identification
        identified_friction = ident.enabled and "coulomb" in ident.parameters
        options["coulomb"] = bool(
            self.model_params.cf1 != 0.0
            or self.model_params.cf2 != 0.0
            or drawn_friction
            or identified_friction
        )
        self.planner = Planner(
            samples=m.samples,
            horizon=m.horizon,
            mppi_dt=m.mppi_dt,
            actuated=actuated,
            integrator=m.integrator,
            integrator_options=options,
            detector=cfg.detector.name,
            warm_start_name=cfg.warm_start.name,
            smoothing_window=m.smoothing_window,
            rollout_unroll=m.rollout_unroll,
            adaptive_temperature=m.ess_target > 0.0,
            noise_knots=m.noise_knots,
            noise_interpolation=m.noise_interpolation,
            noise_bank=m.noise_bank,
            forecast=False,  # get_forecast() predicts on demand
            codegen=m.codegen,
        )
        #: per-sample model draws {key: (scale (K,), offset (K,))}, {} when off
        self.model_draws: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        if draws.enabled:
            try:
                model_draws.check_physical(self.model_params, draws.relative, draws.absolute)
                self.model_draws = model_draws.draw(
                    draws.relative, draws.absolute, m.samples, draws.draw_seed
                )
                model_draws.check_mass_matrix(self.model_params, self.model_draws)
            except ValueError as err:
                raise ConfigError(f"model_draws: {err}") from None
        sigma = np.asarray(m.sigma, dtype=float) * actuation
        inv_sigma2 = np.divide(actuation, sigma**2, out=np.zeros(2), where=sigma > 0)
        warm = warm_start.load_warm_params(
            cfg.warm_start.name, cfg.robot, cfg.warm_start.policy, cfg.warm_start.vmax, self.dtype
        )
        self.params: MPPIParams = cast_tree(
            MPPIParams(
                model=self.model_params,
                cost=costs.CostParams(
                    goal=np.asarray(cfg.goal, dtype=float),
                    Q=np.asarray(m.Q, dtype=float),
                    R=np.asarray(m.R, dtype=float),
                    P=np.asarray(m.P, dtype=float),
                    terminal_coeff=m.terminal_coeff,
                    gamma=m.gamma,
                    inv_sigma2=inv_sigma2,
                    bounds=_bounds(m),
                    energy=_energy_params(self.model_params, m.energy_weight),
                ),
                lam=m.lambda_,
                sigma=sigma,
                threshold=cfg.detector.threshold,
                warm=warm,
                temperature=(
                    TemperatureParams(m.ess_target, m.lambda_min, m.lambda_max)
                    if m.ess_target > 0.0
                    else ()
                ),
                draws=self.model_draws or (),
            ),
            self.dtype,
        )
        self.state = self.planner.initial_state(m.seed, self.dtype)
        self.last_info = None
        #: the step on packed arguments that ``get_control_output`` calls (``PackedPlan``)
        self.packed = PackedPlan(self.planner, self.params, self.state)
        self._t_internal = 0.0
        self._compiled = False
        self.compile_s = 0.0
        st = cfg.stabilizer
        self.stabilizer: LQRStabilizer | None = None
        if st.name == "lqr":
            try:
                self.stabilizer = LQRStabilizer(
                    self.model_params, cfg.goal, Q=st.lqr_Q, R=st.lqr_R,
                    R_passive=st.lqr_R_passive if cfg.passive_torque > 0.0 else None,
                    enter=st.enter, leave=st.leave,
                )  # fmt: skip
            except (ValueError, np.linalg.LinAlgError) as err:
                raise ConfigError(f"stabilizer: {err}") from None
        #: damping on the actuated joint while the pendulum spins (None: off)
        self.spin_guard: SpinGuard | None = None
        sg = cfg.spin_guard
        if sg.enabled:
            try:
                self.spin_guard = SpinGuard(
                    self.model_params, energy=sg.energy, release=sg.release, damping=sg.damping
                )
            except ValueError as err:
                raise ConfigError(f"spin_guard: {err}") from None
        #: the velocity filter and delay compensation in front of the planner (None: off)
        self.estimator: StateEstimator | None = None
        est = cfg.estimator
        if est != EstimatorConfig():  # the default passes measurements through: build nothing
            estimator = StateEstimator(
                self.model_params, delay=est.delay, velocity_filter=est.velocity_filter,
                velocity_gain=est.velocity_gain, position_gain=est.position_gain,
                reset_gap=est.reset_gap,
                delay_estimate=est.delay_estimate, delay_max=est.delay_max,
                delay_step=est.delay_step, delay_memory=est.delay_memory, dtype=self.dtype,
            )  # fmt: skip
            self.estimator = estimator if estimator.active else None
        #: online model identification (None: off); it reads the estimator's measurements
        self.identifier: ModelIdentifier | None = None
        if ident.enabled:
            self.identifier = ModelIdentifier(
                self.model_params, parameters=ident.parameters, window=ident.window,
                residual_std=ident.residual_std, gate=ident.gate, min_speed=ident.min_speed,
                prior_relative=ident.prior_relative, prior_motor=ident.prior_motor,
                prior_damping=ident.prior_damping, prior_coulomb=ident.prior_coulomb,
            )  # fmt: skip
            if self.estimator is None:  # a pass-through estimator keeps the torque history
                self.estimator = StateEstimator(self.model_params, reset_gap=est.reset_gap)
        self._ident_prev: tuple[float, float] | None = None  # (t, tau) of the last update
        self._ident_pushed = (-math.inf, 0)  # (time, rows) of the last model handed on
        self._detect = jax.jit(self.planner.detect)
        self._predict: Any = None  # jitted planner.predict, built by the first get_forecast()
        self._reset_switch_counters()

    # -- parameters, state and diagnostics, packed between calls ------------------------
    # The step runs on packed arrays (``PackedPlan``); the pytrees are unpacked when read
    # and packed again at the next call after one was assigned.
    @property
    def params(self) -> MPPIParams:
        """Run-time parameters of the step (assigning new ones does not recompile)."""
        return self._params

    @params.setter
    def params(self, value: MPPIParams) -> None:
        self._params = value
        self._params_packed: Any = None

    @property
    def state(self) -> MPPIState:
        """The planner's state carried between calls."""
        if self._state is None:
            self._state = self.packed.unpack_state(self._state_packed)
        return self._state

    @state.setter
    def state(self, value: MPPIState) -> None:
        self._state: MPPIState | None = value
        self._state_packed: Any = None

    @property
    def last_info(self) -> PlanInfo | None:
        """Diagnostics of the last MPPI step (None before the first)."""
        if self._info is None and self._info_packed is not None:
            self._info = self.packed.unpack_info(self._info_packed)
        return self._info

    @last_info.setter
    def last_info(self, value: PlanInfo | None) -> None:
        self._info: PlanInfo | None = value
        self._info_packed: Any = None

    def _plan(self, xs: np.ndarray, t: float) -> Any:
        """One MPPI step from ``xs`` at ``t``: the planned torque ``(2,)`` (a JAX array)."""
        pk = self.packed
        if self._params_packed is None:
            self._params_packed = pk.pack_params(self._params)
        if self._state_packed is None:
            self._state_packed = pk.pack_state(self.state)
        u, self._state_packed, self._info_packed = pk.step(
            self._params_packed, self._state_packed, pk.measurement(xs, t)
        )
        self._state = None
        self._info = None
        return u

    # -- lifecycle -------------------------------------------------------------------
    def init_(self) -> None:
        """Compile the control step (once), then start from a fresh state."""
        if not self._compiled:
            start = time.perf_counter()
            # the packed step that real calls use, and the (un)packing around it
            self._plan(np.zeros(4), 0.0)
            jax.block_until_ready((self.state, self.last_info))
            jax.block_until_ready(self.packed.pack_state(self.state))
            if self.stabilizer is not None and self.config.detector.name == "model_mismatch":
                ctx = detectors.DetectorContext(
                    self.params.model, self.params.threshold, self.state.t_prev,
                    self.state.x_prev, self.state.u_prev,
                )  # fmt: skip
                jax.block_until_ready(self._detect(ctx, self.state.x_prev, self.state.t_prev))
            self.compile_s = time.perf_counter() - start
            self._compiled = True
        self.reset_()

    def reset_(self) -> None:
        """Forget the plan and the call history; the noise sequence restarts from the seed.

        The stabiliser's switch starts inactive and its counters at 0.
        """
        self.state = self.planner.initial_state(self.config.mppi.seed, self.dtype)
        self.last_info = None
        self._t_internal = 0.0
        if self.estimator is not None:
            self.estimator.reset()
        if self.identifier is not None:
            self.identifier.reset()
            self._ident_prev = None
            self._ident_pushed = (-math.inf, 0)
            self._use_model(self.model_params)
        self._reset_switch_counters()

    def _use_model(self, params: model.ModelParams) -> None:
        """Plan, stabilise and estimate with ``params`` (same robot, limits and dtype)."""
        values = params.as_floats()
        new = self.model_params._replace(**{k: getattr(values, k) for k in values._fields[:15]})
        self.params = self.params._replace(model=cast_tree(new, self.dtype))
        if self.stabilizer is not None:
            # the LQR keeps the configured Coulomb friction: its linearisation's slope at
            # rest (100 cf, the smoothed friction's) would turn a small identification
            # error into a large fictitious damping (a pendubot run with cf1 identified at
            # -0.014 N m balanced with the gains of -1.4 N m s of damping, and fell)
            base = self.model_params
            self.stabilizer.set_model(new._replace(cf1=base.cf1, cf2=base.cf2))
        if self.estimator is not None:
            self.estimator.set_model(new)
        if self.spin_guard is not None:
            self.spin_guard.set_model(new)

    def _identify(self, t: float) -> None:
        """Feed the estimator's last measurement to the identifier; hand its model on."""
        assert self.identifier is not None and self.estimator is not None
        meas = self.estimator.measurement
        if meas is None:
            return
        tau, x = meas
        prev = self._ident_prev
        self._ident_prev = (t, tau)
        gap = prev is None or not 0.0 <= t - prev[0] <= self.estimator.reset_gap
        # a gap in the calls, or the compensated delay changed: the window starts afresh
        if gap or abs((tau - prev[1]) - (t - prev[0])) > 1e-6:
            self.identifier.restart()
        pieces = [] if prev is None else self.estimator.history.pieces(prev[1], tau)
        self.identifier.update(tau, x, pieces)
        t_pushed, rows = self._ident_pushed
        interval = self.config.identification.update_interval
        if self.identifier.rows > rows and t - t_pushed >= interval - 1e-9:
            self._use_model(self.identifier.model())
            self._ident_pushed = (t, self.identifier.rows)

    def _reset_switch_counters(self) -> None:
        if self.stabilizer is not None:
            self.stabilizer.reset()
        self._calls = 0  # every call (with a stabiliser; MPPI's own count is state.n_calls)
        self._stab_calls = 0  # calls whose torque came from the stabiliser
        self._stab_entries = 0  # MPPI -> stabiliser switches
        self._own_detections = 0  # disturbances seen while MPPI was not called (skip)
        self._mppi_stale = False  # skip: MPPI's state predates the last stabiliser call
        self._prev: tuple[float, np.ndarray, np.ndarray] | None = None  # (t, x, u) applied
        if self.spin_guard is not None:
            self.spin_guard.reset()
        self._guard_calls = 0  # calls whose torque came from the spin guard
        self._guard_entries = 0  # times the spin guard took over
        self._guard_stale = False  # MPPI's plan predates the guard's last call

    def set_goal(self, x: Any) -> None:
        """Goal state ``[q1, q2, dq1, dq2]``; a new value does not recompile."""
        goal = np.asarray(x, dtype=float)
        if goal.shape != (4,):
            raise ValueError(f"goal must have shape (4,) = [q1, q2, dq1, dq2], got {goal.shape}")
        if self.stabilizer is not None:
            self.stabilizer.set_goal(goal)  # re-linearised at the new goal
        cost = self.params.cost._replace(goal=jnp.asarray(goal, self.dtype))
        self.params = self.params._replace(cost=cost)

    def set_start(self, x: Any) -> None:
        """Start state: accepted for the API; MPPI plans from the measured state."""
        self.start = np.asarray(x, dtype=float)

    # -- control ---------------------------------------------------------------------
    def get_control_output_(self, x: Any, t: float | None = None) -> np.ndarray:
        """Torques ``(2,)`` [Nm] for the measured state ``x`` ``(4,)`` at time ``t`` [s].

        ``t`` is the harness time (simulation) or wall-clock time (hardware);
        ``None`` advances an internal clock by ``controller_dt``. With an ``estimator``
        configured, MPPI and the stabiliser see its estimate (filtered velocities, the
        measurement predicted over the delay) instead of ``x``.
        """
        xs = np.asarray(x, dtype=float)
        if xs.shape != (4,):
            raise ValueError(
                f"state must have shape (4,) = [q1, q2, dq1, dq2], got shape {xs.shape}"
            )
        if t is None:
            t = self._t_internal
            self._t_internal += self.config.controller_dt
        if not self._compiled:
            self.init_()
        t = float(t)
        if self.estimator is not None:
            xs = self.estimator.estimate(xs, t)
        if self.identifier is not None:
            self._identify(t)
        if self.spin_guard is not None and self._guarded(xs):
            u_out = self.spin_guard.torque(xs)
        elif self.stabilizer is not None:
            u_out = self._switched_output(xs, t)
        else:
            u = self._plan(xs, t)
            # a writable copy: the official get_control_output adds the compensation
            # torques in place, and np.asarray of a float64 JAX array is a read-only view
            u_out = np.array(u, dtype=float)
        u_model = u_out  # the torque the controller's model sees acting
        if self.compensation is not None:
            u_out = np.array(
                self.compensation.apply(u_out, xs, self.model_params.torque_limit), dtype=float
            )
            if self.config.compensation.model_friction == "keep":
                u_model = u_out
        if self.estimator is not None:
            self.estimator.record(t, u_model)
        return u_out

    def _guarded(self, xs: np.ndarray) -> bool:
        """Whether the spin guard holds this call; when it lets go, MPPI starts afresh.

        MPPI is not called while the guard holds. Its first call after the guard lets
        go is treated as a first call (the plan re-seeded by the warm start, no
        detection counted), and the stabiliser's switch decides afresh.
        """
        guard = self.spin_guard
        assert guard is not None
        was_active = guard.active
        if guard.update(xs):
            self._guard_calls += 1
            self._guard_entries += int(not was_active)
            self._guard_stale = True
            self._prev = None  # the stabiliser's disturbance test starts afresh too
            return True
        if self._guard_stale:
            self.state = self.state._replace(started=jnp.asarray(False))
            if self.stabilizer is not None:
                self.stabilizer.reset()
            self._guard_stale = False
        return False

    def _disturbed(self, x: np.ndarray, t: float) -> bool:
        """The configured detector on the previous call's time, state and *applied* torque."""
        if self._prev is None:
            return False
        t_prev, x_prev, u_prev = self._prev
        if self.config.detector.name == "call_gap":  # the same test as in the jitted step
            return bool(t - t_prev > self.config.detector.threshold)
        ctx = detectors.DetectorContext(
            self.params.model, self.params.threshold,
            jnp.asarray(t_prev, self.dtype), jnp.asarray(x_prev, self.dtype),
            jnp.asarray(u_prev, self.dtype),
        )  # fmt: skip
        return bool(self._detect(ctx, jnp.asarray(x, self.dtype), jnp.asarray(t, self.dtype)))

    def _switched_output(self, xs: np.ndarray, t: float) -> np.ndarray:
        """One call with the stabiliser configured (``stabilizer.name: lqr``).

        A detected disturbance (the perturbation wrapper's reset: a gap in ``t``)
        resets the switch, so the decision is made afresh from the new state
        against ``enter``. While the stabiliser holds, MPPI either keeps planning
        from the measured state (``while_active: plan``; its record of the applied
        torque is the stabiliser's, for the ``model_mismatch`` detector) or is not
        called (``skip``; when the stabiliser lets go, MPPI's plan is re-seeded by
        the warm start, as at a first call, without counting a detection).
        """
        stab = self.stabilizer
        assert stab is not None
        self._calls += 1
        detected = self._disturbed(xs, t)
        if detected:
            stab.reset()
        was_active = stab.switch.active
        active = stab.update(xs)
        self._stab_entries += int(active and not was_active)
        skip = self.config.stabilizer.while_active == "skip"
        if active:
            u = stab.torque(xs)
            self._stab_calls += 1
            if skip:
                self._own_detections += int(detected)
                self._mppi_stale = True
            else:
                self._plan(xs, t)
                self.state = self.state._replace(u_prev=jnp.asarray(u, self.dtype))
        else:
            if self._mppi_stale:
                # re-seed from the warm start; a disturbance here is counted by us
                self._own_detections += int(detected)
                self.state = self.state._replace(started=jnp.asarray(False))
                self._mppi_stale = False
            u = np.array(self._plan(xs, t), dtype=float)
        self._prev = (t, xs.copy(), u.copy())
        return u

    # -- diagnostics -----------------------------------------------------------------
    @property
    def n_detections(self) -> int:
        """Disturbances detected since the last reset."""
        return int(self.state.n_detections) + self._own_detections

    @property
    def n_invalid(self) -> int:
        """Plans rejected because they were not finite (the previous plan was kept)."""
        return int(self.state.n_invalid)

    @property
    def n_calls(self) -> int:
        """Control calls since the last reset (those the stabiliser or spin guard handled too)."""
        own = self._calls if self.stabilizer is not None else int(self.state.n_calls)
        return own + self._guard_calls

    def stats(self) -> dict[str, Any]:
        """Counters and the last step's diagnostics as plain numbers."""
        out: dict[str, Any] = {
            "calls": self.n_calls,
            "detections": self.n_detections,
            "invalid_plans": self.n_invalid,
            "compile_s": self.compile_s,
        }
        if self.estimator is not None:
            out["estimated_delay_s" if self.estimator.delay_estimator else "delay_s"] = (
                self.estimator.delay
            )
        if self.identifier is not None:
            out["identification"] = self.identifier.describe()
        if self.spin_guard is not None:
            out.update(spin_guard_calls=self._guard_calls, spin_guard_entries=self._guard_entries)
        if self.stabilizer is not None:
            out.update(
                mppi_calls=int(self.state.n_calls),
                stabilizer_calls=self._stab_calls,
                stabilizer_fraction=self._stab_calls / max(self._calls, 1),
                stabilizer_entries=self._stab_entries,
                stabilizer_active=bool(self.stabilizer.switch.active),
            )
        if self.last_info is not None:
            info = self.last_info
            out.update(
                cost_min=float(info.cost_min),
                cost_mean=float(info.cost_mean),
                ess=float(info.ess),
                lam=float(info.lam),
                nan_count=int(info.nan_count),
            )
        return out

    def get_forecast(self) -> tuple[list, list, list]:
        """Predicted ``(T (H+1,), X (H+1, 4), U (H, 2))`` of the current plan."""
        if self.last_info is None:
            return [], [], []
        H = self.planner.horizon
        t0 = float(self.state.t_prev)
        T = t0 + self.planner.mppi_dt * np.arange(H + 1)
        X = self.last_info.X
        if X is None:  # the step leaves the prediction out: roll the plan out now
            if self._predict is None:
                self._predict = jax.jit(self.planner.predict)
            X = self._predict(self.params.model, self.state.x_prev, self.last_info.U)
        return T, np.asarray(X, dtype=float), np.asarray(self.last_info.U, float)

    def get_init_trajectory(self) -> tuple[list, list, list]:
        """No precomputed reference trajectory: MPPI plans online."""
        return [], [], []

    def save_(self, save_dir: str | Path) -> None:
        """Write the resolved config (``vimppi_config.yaml``) and the counters."""
        save_dir = Path(save_dir)
        (save_dir / CONFIG_FILE).write_text(self.config.to_yaml())
        (save_dir / STATS_FILE).write_text(json.dumps(self.stats(), indent=1) + "\n")


# ---------------------------------------------------------------------------
# Registry factories
# ---------------------------------------------------------------------------


def build_vimppi(
    robot: str,
    variant: str,
    *,
    config: str | None = None,
    overrides: Sequence[str] = (),
    policy: str | None = None,
    seed: int | None = None,
) -> VIMPPIController:
    """A controller for ``robot`` from its config (or ``config``), a variant and overrides.

    ``seed`` (a run's seed) replaces the config's sampling seed so that every run
    of a leaderboard draws its own, reproducible noise; ``policy`` sets the
    AR-EAPO warm-start policy.
    """
    model.check_robot(robot)
    extra = list(overrides)
    if policy is not None:
        extra.append(f"warm_start.policy={policy}")
    if seed is not None:
        extra.append(f"mppi.seed={int(seed)}")
    cfg = load_config(config, robot=robot, variant=variant, overrides=extra)
    controller = VIMPPIController(cfg)
    controller.set_goal(np.array([math.pi, 0.0, 0.0, 0.0]))
    return controller


def make_vimppi(robot: str, **kw: Any) -> VIMPPIController:
    """``vimppi``: variational rollouts (the config's integrator)."""
    return build_vimppi(robot, "vimppi", **kw)


def make_emppi(robot: str, **kw: Any) -> VIMPPIController:
    """``emppi``: explicit-Euler rollouts."""
    return build_vimppi(robot, "emppi", **kw)


def make_imppi(robot: str, **kw: Any) -> VIMPPIController:
    """``imppi``: velocity-implicit Euler rollouts."""
    return build_vimppi(robot, "imppi", **kw)


def make_ifmppi(robot: str, **kw: Any) -> VIMPPIController:
    """``ifmppi``: implicit-fast (no Coriolis derivative) rollouts."""
    return build_vimppi(robot, "ifmppi", **kw)


def make_rk4mppi(robot: str, **kw: Any) -> VIMPPIController:
    """``rk4mppi``: RK4 rollouts."""
    return build_vimppi(robot, "rk4mppi", **kw)


def make_vimppi_ar_eapo(robot: str, **kw: Any) -> VIMPPIController:
    """``vimppi-ar-eapo``: variational rollouts, AR-EAPO warm start."""
    return build_vimppi(robot, "vimppi-ar-eapo", **kw)


def make_imppi_ar_eapo(robot: str, **kw: Any) -> VIMPPIController:
    """``imppi-ar-eapo``: velocity-implicit Euler rollouts, AR-EAPO warm start (a row of
    the paper's comparison of warm starts)."""
    return build_vimppi(robot, "imppi-ar-eapo", **kw)


def make_vimppi_robust(robot: str, *, config: str | None = None, **kw: Any) -> VIMPPIController:
    """``vimppi-robust``: the robot's robust configuration, ``configs/<robot>_robust.yaml``.

    VIMPPI swings up; an LQR holds the top; the estimator filters the velocities and
    compensates a measurement delay (issue 12, ``results/robustness_v2/README.md``).
    """
    return build_vimppi(robot, "vimppi", config=config or f"{robot}_robust", **kw)


def make_vimppi_efficient(robot: str, *, config: str | None = None, **kw: Any) -> VIMPPIController:
    """``vimppi-efficient``: the robot's configuration ``configs/<robot>_efficient.yaml``.

    Table I tuned for the performance leaderboard (simulation_v2's RealAI score: swing-up
    time, energy, torque cost, torque smoothness, velocity cost) by ``scripts/tune.py``
    (``results/tuning/<robot>_performance/``): a gentle swing-up, an LQR holding the top.
    """
    return build_vimppi(robot, "vimppi", config=config or f"{robot}_efficient", **kw)


def _energy_params(params: Any, weight: float) -> tuple[Any, ...]:
    """``CostParams.energy`` for the model ``params``: ``()`` while ``weight`` is 0."""
    if weight <= 0.0:
        return ()
    down, up = energy_scale(params)
    return (weight, params.as_floats(), down, up)


def _bounds(m: MPPIConfig) -> tuple[float, float, float, float] | tuple[()]:
    """``CostParams.bounds`` of the config: ``()`` while both bounds are off."""
    if m.velocity_bound_weight <= 0.0 and m.angle_bound_weight <= 0.0:
        return ()
    return (m.velocity_bound, m.velocity_bound_weight, m.angle_bound, m.angle_bound_weight)
