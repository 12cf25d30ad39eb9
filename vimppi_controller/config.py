"""VIMPPI configuration: YAML files -> frozen, validated dataclasses.

A config file is data only. Sections ``mppi``, ``detector``, ``warm_start``,
``stabilizer``, ``spin_guard``, ``estimator``, ``model_draws`` and ``identification``
map onto the dataclasses below; unknown keys, wrong types and bad names are errors
that say what is valid, and a YAML syntax error names the file and line.
A file may start from another one with ``extends: other.yaml`` (a path relative
to the file, or the file name of one of the project's configs) and change only
what differs, which is how the hardware stage and the warm-start variants are
written without copying whole files.

The project's configs are the repository's ``configs/*.yaml``; a wheel ships the
same files as package data (``vimppi_controller/configs/``), so names such as
``"pendubot"`` or ``"acrobot_hardware"`` resolve in any install.

Overrides from the command line are ``key=value`` strings: ``key`` is either a
dotted path (``mppi.samples=1024``) or a field name that is unique across the
sections (``samples=1024``, ``lambda=25``, ``integrator=euler``).
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Iterable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from vimppi_controller.detectors import DETECTORS
from vimppi_controller.estimation import VELOCITY_FILTERS
from vimppi_controller.fastmath import CODEGEN, TRIG
from vimppi_controller.identification import GROUPS as IDENTIFIED_GROUPS
from vimppi_controller.integrators import VARIATIONAL_GUESSES, check_integrator
from vimppi_controller.model import MODEL_KEYS, check_robot
from vimppi_controller.model_draws import check_ranges as check_draw_ranges
from vimppi_controller.noise import INTERPOLATIONS
from vimppi_controller.stabilizer import STABILIZERS, WHILE_ACTIVE
from vimppi_controller.warm_start import check_warm_start


def _find_config_dir() -> Path:
    """The folder of the project's YAML configs: the package data, else the checkout's.

    There is one copy, the repository's top-level ``configs/``. ``setup.py`` ships it
    as the package data ``vimppi_controller/configs/``, which a wheel or
    ``pip install .`` installs (found through ``importlib.resources``); a checkout
    or an editable install has no such folder inside the package and reads
    ``configs/`` beside it.
    """
    packaged = resources.files("vimppi_controller") / "configs"
    if isinstance(packaged, Path) and packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parents[1] / "configs"


#: Where the project's YAML files live (``configs/`` of the repository, shipped in the wheel).
CONFIG_DIR: Path = _find_config_dir()

#: Controller names of the paper -> overlay applied to the robot's config.
VARIANTS: dict[str, dict[str, Any]] = {
    "vimppi": {},
    "emppi": {"mppi": {"integrator": "euler"}},
    "imppi": {"mppi": {"integrator": "implicit"}},
    "ifmppi": {"mppi": {"integrator": "implicitfast"}},
    "rk4mppi": {"mppi": {"integrator": "rk4"}},
    "vimppi-ar-eapo": {"warm_start": {"name": "ar_eapo"}},
    "imppi-ar-eapo": {"mppi": {"integrator": "implicit"}, "warm_start": {"name": "ar_eapo"}},
}


class ConfigError(ValueError):
    """A configuration value or key is invalid; the message says how to fix it."""


@dataclasses.dataclass(frozen=True)
class MPPIConfig:
    """Sampling, cost and rollout settings (defaults: the paper's Table I).

    Attributes:
        samples: K, number of sampled control sequences.
        horizon: H, rollout steps.
        mppi_dt: rollout step and control-grid spacing [s].
        lambda_: temperature of the softmax weights (YAML key ``lambda``). With
            ``ess_target`` it no longer sets the weights, only ``gamma``.
        ess_target: 0 (default): the fixed temperature ``lambda``. A number with
            ``1 < ess_target < samples``: the target effective sample size
            ``1 / sum(w^2)`` [samples]; every call then finds the temperature by
            bisection in ``log lambda`` within ``[lambda_min, lambda_max]``
            (``mppi.adaptive_temperature``, ``mppi.TEMPERATURE_BISECTIONS`` steps,
            ESS within 1e-4 of the target) and reports it as ``lam`` in the plan's
            info and ``VIMPPIController.stats()``.
        lambda_min, lambda_max: bounds of the adaptive temperature (``0 <
            lambda_min < lambda_max``); the search returns a bound when the target
            lies beyond it (e.g. fewer finite costs than the target).
        alpha: ``gamma = lambda (1 - alpha)`` weighs the noise-coupling cost
            (``lambda`` the configured value, also with ``ess_target``).
        sigma: noise standard deviation per joint [Nm] (only actuated joints).
        Q: stage weights on the world-frame error ``[q1, q1+q2, dq1, dq2]``.
        R: control weights on the sampled torques.
        P: terminal weights, scaled by ``terminal_coeff``.
        velocity_bound, velocity_bound_weight, angle_bound, angle_bound_weight: soft
            bounds on the rollouts' raw joint velocities [rad/s] and unwrapped joint
            angles [rad] (``costs.bound_cost``): every rollout state adds ``weight *
            max(|x| - bound, 0)^2`` per joint. Each bound is off while its weight is 0
            (the default). The ICRA 2025 hardware loop resets the robot at ``|q| > 3.5 pi``
            or ``|dq| > 20 rad/s``: a stiff velocity bound a little inside keeps the plans
            clear of it, and a light angle bound near ``pi`` prefers the upright that
            winds no joint (the loop's resets unwind a wound joint at speed).
        energy_weight: weight of the energy term ``sum_i (e_i - 1)^2`` on the rollout
            states (``costs.energy_cost``; ``e`` the normalised energy of the configured
            model, 1 upright at rest); 0 (the default): off.
        integrator: rollout integrator name (see ``integrators.INTEGRATORS``).
        newton_steps, newton_tol, newton_guess: variational integrator options.
        trig: ``poly`` (the rollouts' branch-free polynomial ``sin``/``cos``,
            accurate to the dtype's rounding and faster on CPU) or ``xla``.
        noise_knots: 0 (default, the paper): independent noise on every horizon
            step. ``n`` (2 to ``horizon``): noise drawn on ``n`` evenly spaced knots
            and interpolated onto the horizon (``noise_interpolation``: ``zero``,
            ``linear`` or ``cubic``), as hydrax's spline MPPI: ``horizon / n`` times
            fewer normals and smoother perturbations, another sampling distribution
            (README, tuning hints).
        noise_bank: 0 (default, the paper): every call draws its normals. ``m`` (2 or
            more): a bank of ``m`` calls' normals, read at a random offset and sign, of
            which ``1 / m`` of a call's worth is redrawn per call: ``m`` times fewer
            normals per call, consecutive calls sharing about ``1 / m`` of them.
        smoothing_window: moving-average window applied to the update (1: none).
        rollout_unroll: horizon steps per rollout-loop iteration (0: the whole
            horizon, fastest on CPU at a few seconds more compile time).
        codegen: XLA compiler options of the control step on CPU
            (``fastmath.CODEGEN``): ``fast`` (default: 512-bit vectors where the CPU
            has them, floating-point reassociation and contraction that keep NaN,
            infinity, division and function semantics; results change at rounding
            level) or ``xla`` (XLA's defaults).
        seed: PRNG seed of the sampling noise.
    """

    samples: int = 4096
    horizon: int = 20
    mppi_dt: float = 0.02
    lambda_: float = 50.0
    ess_target: float = 0.0
    lambda_min: float = 1.0e-3
    lambda_max: float = 1.0e9
    alpha: float = 1.0
    sigma: tuple[float, float] = (0.2, 0.2)
    Q: tuple[float, float, float, float] = (10.0, 1.0, 0.1, 0.1)
    R: tuple[float, float] = (0.1, 0.1)
    P: tuple[float, float, float, float] = (5.0, 5.0, 2.0, 2.0)
    terminal_coeff: float = 1.0e6
    velocity_bound: float = 0.0
    velocity_bound_weight: float = 0.0
    angle_bound: float = 0.0
    angle_bound_weight: float = 0.0
    energy_weight: float = 0.0
    integrator: str = "variational"
    newton_steps: int = 1
    newton_tol: float = 0.0
    newton_guess: str = "euler"
    trig: str = "poly"
    noise_knots: int = 0
    noise_interpolation: str = "linear"
    noise_bank: int = 0
    smoothing_window: int = 1
    rollout_unroll: int = 0
    codegen: str = "fast"
    seed: int = 0

    def __post_init__(self) -> None:
        _positive(self, "samples", "horizon", "mppi_dt", "lambda_", "newton_steps")
        _positive(self, "smoothing_window")
        if self.rollout_unroll < 0:
            raise ConfigError(
                "mppi.rollout_unroll must be >= 0 (0: the whole horizon), "
                f"got {self.rollout_unroll}"
            )
        if not 0.0 <= self.alpha <= 1.0:
            raise ConfigError(f"mppi.alpha must lie in [0, 1], got {self.alpha}")
        lam_lo, lam_hi = self.lambda_min, self.lambda_max
        if not (math.isfinite(lam_lo) and math.isfinite(lam_hi) and 0.0 < lam_lo < lam_hi):
            raise ConfigError(
                "mppi.lambda_min and mppi.lambda_max must be finite with 0 < lambda_min < "
                f"lambda_max, got {lam_lo} and {lam_hi}"
            )
        if self.ess_target != 0.0 and not 1.0 < self.ess_target < self.samples:
            raise ConfigError(
                "mppi.ess_target must be 0 (off: the fixed lambda) or lie strictly between 1 "
                f"and samples ({self.samples}), got {self.ess_target}"
            )
        w_energy = self.energy_weight
        if not (math.isfinite(w_energy) and w_energy >= 0.0):
            raise ConfigError(
                f"mppi.energy_weight must be a finite number >= 0 (0: off), got {w_energy}"
            )
        for name in ("velocity_bound", "angle_bound"):
            value, weight = getattr(self, name), getattr(self, f"{name}_weight")
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(f"mppi.{name} must be a finite number >= 0, got {value}")
            if not (math.isfinite(weight) and weight >= 0.0):
                raise ConfigError(
                    f"mppi.{name}_weight must be a finite number >= 0 (0: off), got {weight}"
                )
        for name in ("sigma", "Q", "R", "P"):
            if any(v < 0 for v in getattr(self, name)):
                raise ConfigError(f"mppi.{name} must be non-negative, got {getattr(self, name)}")
        try:
            check_integrator(self.integrator)
        except ValueError as err:
            raise ConfigError(f"mppi.integrator: {err}") from None
        if self.newton_guess not in VARIATIONAL_GUESSES:
            raise ConfigError(
                f"mppi.newton_guess must be one of {', '.join(VARIATIONAL_GUESSES)}, "
                f"got {self.newton_guess!r}"
            )
        if self.noise_knots != 0 and not 2 <= self.noise_knots <= self.horizon:
            raise ConfigError(
                "mppi.noise_knots must be 0 (noise on every step) or between 2 and the horizon "
                f"({self.horizon}), got {self.noise_knots}"
            )
        if self.noise_bank < 0 or self.noise_bank == 1:
            raise ConfigError(
                "mppi.noise_bank must be 0 (every call draws its noise) or at least 2 (a bank "
                f"of that many calls' normals), got {self.noise_bank}"
            )
        if self.noise_interpolation not in INTERPOLATIONS:
            raise ConfigError(
                f"mppi.noise_interpolation must be one of {', '.join(INTERPOLATIONS)}, "
                f"got {self.noise_interpolation!r}"
            )
        if self.trig not in TRIG:
            raise ConfigError(f"mppi.trig must be one of {', '.join(TRIG)}, got {self.trig!r}")
        if self.codegen not in CODEGEN:
            raise ConfigError(
                f"mppi.codegen must be one of {', '.join(CODEGEN)}, got {self.codegen!r}"
            )

    @property
    def gamma(self) -> float:
        """``lambda (1 - alpha)``."""
        return self.lambda_ * (1.0 - self.alpha)

    def integrator_options(self) -> dict[str, Any]:
        """Options for ``integrators.get_integrator`` of the chosen integrator."""
        if self.integrator != "variational":
            return {"trig": self.trig}
        return {
            "newton_steps": self.newton_steps,
            "tol": self.newton_tol,
            "guess": self.newton_guess,
            "trig": self.trig,
        }


@dataclasses.dataclass(frozen=True)
class DetectorConfig:
    """Disturbance detector: decides when the plan is re-seeded by the warm start.

    Attributes:
        name: ``call_gap`` (the time since the last call exceeds ``threshold``: how
            the simulation stage's resets show), ``model_mismatch`` (a component of the
            measured state departs from the model's prediction from the previous call by
            more than ``threshold``; gaps over 0.5 s count too) or ``none``.
        threshold: [s] for ``call_gap``, [state units] for ``model_mismatch``.
    """

    name: str = "call_gap"
    threshold: float = 0.02

    def __post_init__(self) -> None:
        if self.name not in DETECTORS:
            raise ConfigError(
                f"unknown detector {self.name!r}: choose one of {', '.join(sorted(DETECTORS))}"
            )
        _positive(self, "threshold")


@dataclasses.dataclass(frozen=True)
class WarmStartConfig:
    """Warm-start generator used at the first call and after each detection.

    Attributes:
        name: ``zero`` (the paper's), ``keep`` (the time-shifted plan) or a generator
            a package registers (``ar_eapo``: the AR-EAPO policy rolled through the
            rollout model; ``vimppi_controller.warm_start``).
        policy: (``ar_eapo`` only) a ``model.zip`` or its folder, or the name of a
            policy the package ships under ``ar_eapo_policy/models/`` (``pendubot_twin``);
            ``None`` uses the project's own policy for the robot.
        vmax: the policy's velocity scale [rad/s]; ``None`` takes it from the
            policy's training config.
    """

    name: str = "zero"
    policy: str | None = None
    vmax: float | None = None

    def __post_init__(self) -> None:
        try:
            check_warm_start(self.name)
        except ValueError as err:
            raise ConfigError(str(err)) from None
        if self.vmax is not None and self.vmax <= 0:
            raise ConfigError(f"warm_start.vmax must be positive, got {self.vmax}")


@dataclasses.dataclass(frozen=True)
class StabilizerConfig:
    """A stabiliser near the goal that takes over from MPPI inside its region of attraction.

    ``name``: ``none`` (MPPI everywhere: the paper's configuration) or ``lqr``
    (continuous-time LQR on the controller's model linearised at the goal, on the
    actuated joint; ``vimppi_controller/stabilizer.py``).

    Attributes:
        lqr_Q: diagonal LQR weights on the wrapped error ``[q1, q2, dq1, dq2]``
            (named apart from ``mppi.Q`` so that bare overrides stay unambiguous).
        lqr_R: LQR weight on the actuated torque [1/Nm^2] (> 0).
        lqr_R_passive: LQR weight on the passive joint's torque [1/Nm^2] (> 0), used
            only when the controller drives that joint (``passive_torque`` > 0).
        enter: switch to the stabiliser when ``e^T S e < enter`` (``S`` the
            Riccati solution, ``e`` the wrapped error).
        leave: switch back to MPPI when ``e^T S e > leave`` (``leave > enter``).
        while_active: what MPPI does while the stabiliser holds: ``plan`` (keep
            planning from the measured state every call, so its plan is warm when
            the stabiliser lets go) or ``skip`` (no MPPI call: cheaper; the plan is
            re-seeded by the warm start when the stabiliser lets go).
    """

    name: str = "none"
    lqr_Q: tuple[float, float, float, float] = (1.0, 1.0, 0.1, 0.1)
    lqr_R: float = 1.0
    lqr_R_passive: float = 10.0
    enter: float = 1.0
    leave: float = 2.0
    while_active: str = "plan"

    def __post_init__(self) -> None:
        if self.name not in STABILIZERS:
            raise ConfigError(
                f"unknown stabilizer {self.name!r}: choose one of {', '.join(STABILIZERS)}"
            )
        if self.while_active not in WHILE_ACTIVE:
            raise ConfigError(
                f"stabilizer.while_active must be one of {', '.join(WHILE_ACTIVE)}, "
                f"got {self.while_active!r}"
            )
        Q = self.lqr_Q
        if any(not (math.isfinite(q) and q >= 0.0) for q in Q) or not any(Q):
            raise ConfigError(
                f"stabilizer.lqr_Q must be four finite, non-negative weights, not all 0, got {Q}"
            )
        if not (math.isfinite(self.lqr_R) and self.lqr_R > 0.0):
            raise ConfigError(f"stabilizer.lqr_R must be a positive number, got {self.lqr_R}")
        if not (math.isfinite(self.lqr_R_passive) and self.lqr_R_passive > 0.0):
            raise ConfigError(
                f"stabilizer.lqr_R_passive must be a positive number, got {self.lqr_R_passive}"
            )
        if not (math.isfinite(self.enter) and self.enter > 0.0):
            raise ConfigError(f"stabilizer.enter must be a positive number, got {self.enter}")
        if not (math.isfinite(self.leave) and self.leave > self.enter):
            raise ConfigError(
                f"stabilizer.leave must be larger than stabilizer.enter ({self.enter}) for the "
                f"switch's hysteresis, got {self.leave}"
            )


@dataclasses.dataclass(frozen=True)
class SpinGuardConfig:
    """Damping on the actuated joint while the pendulum spins (``vimppi_controller/spin_guard.py``).

    Attributes:
        energy: engage when the normalised energy ``(E - E_down) / (E_up - E_down)``
            (0 hanging at rest, 1 upright at rest) exceeds it; ``0``: off (the default).
        release: hand back to MPPI, with a fresh plan, when the energy falls below it
            (``1 <= release < energy``). Not much lower than a reset's energy (up to
            4-6 on the acrobot): damping the actuated joint of a pendulum that turns
            over as one rigid body (``e`` near 2) takes about a minute.
        damping: gain [N m s] of ``tau = -damping * dq`` on the actuated joint,
            clipped to the torque limit.
    """

    energy: float = 0.0
    release: float = 4.0
    damping: float = 1.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.energy) and (self.energy == 0.0 or self.energy > 1.0)):
            raise ConfigError(
                f"spin_guard.energy must be 0 (off) or above 1 (the upright at rest), "
                f"got {self.energy}"
            )
        if self.energy and not (math.isfinite(self.release) and 1.0 <= self.release < self.energy):
            raise ConfigError(
                f"spin_guard.release must be at least 1 and below spin_guard.energy "
                f"({self.energy}) for the guard's hysteresis, got {self.release}"
            )
        if not (math.isfinite(self.damping) and self.damping > 0.0):
            raise ConfigError(
                f"spin_guard.damping must be a positive number [N m s], got {self.damping}"
            )

    @property
    def enabled(self) -> bool:
        return self.energy > 0.0


@dataclasses.dataclass(frozen=True)
class EstimatorConfig:
    """State estimation in front of the planner (``vimppi_controller/estimation.py``).

    The defaults pass the measurement through unchanged (the paper's configuration).

    Attributes:
        delay: measurement delay to compensate [s]: the measured state is predicted
            forward over it with the controller's model and the torques already sent
            (0: none).
        velocity_filter: ``none``, ``lowpass`` (first-order filter on the measured
            velocities) or ``observer`` (the model predicts the velocities over each
            call interval, the measurement corrects them).
        velocity_gain: the filter's blend gain per call in ``(0, 1]`` (1: the
            measurement; white noise is reduced by ``sqrt(g / (2 - g))``).
        position_gain: ``k`` in ``[0, 1]`` (observer only): the predicted velocities are
            first corrected by ``k`` times the measured positions' departure from the
            prediction over the interval (the velocity read off the encoders; 0: off).
        reset_gap: a gap between calls longer than this [s] (a reset, a new episode)
            restarts the estimator from the measurement.
        delay_estimate: estimate the delay online instead (``delay`` is then the value
            used until the first estimate): the candidate among ``0, delay_step, ...,
            delay_max`` [s] whose torque history best predicts the measured velocity
            changes, errors forgotten over ``delay_memory`` [s].
    """

    delay: float = 0.0
    velocity_filter: str = "none"
    velocity_gain: float = 1.0
    position_gain: float = 0.0
    reset_gap: float = 0.02
    delay_estimate: bool = False
    delay_max: float = 0.05
    delay_step: float = 0.002
    delay_memory: float = 1.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.delay) and self.delay >= 0.0):
            raise ConfigError(
                f"estimator.delay must be a non-negative number of seconds, got {self.delay}"
            )
        if self.velocity_filter not in VELOCITY_FILTERS:
            raise ConfigError(
                f"unknown estimator.velocity_filter {self.velocity_filter!r}: choose one of "
                f"{', '.join(VELOCITY_FILTERS)}"
            )
        if not 0.0 < self.velocity_gain <= 1.0:
            raise ConfigError(
                f"estimator.velocity_gain must lie in (0, 1] (1: no filtering), "
                f"got {self.velocity_gain}"
            )
        if not 0.0 <= self.position_gain <= 1.0:
            raise ConfigError(
                f"estimator.position_gain must lie in [0, 1] (0: off), got {self.position_gain}"
            )
        if self.position_gain > 0.0 and self.velocity_filter != "observer":
            raise ConfigError(
                "estimator.position_gain corrects the observer's prediction: set "
                f"estimator.velocity_filter to observer (not {self.velocity_filter!r})"
            )
        if not (math.isfinite(self.reset_gap) and self.reset_gap > 0.0):
            raise ConfigError(f"estimator.reset_gap must be positive, got {self.reset_gap}")
        for name in ("delay_step", "delay_memory"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"estimator.{name} must be positive, got {value}")
        if not (math.isfinite(self.delay_max) and self.delay_max >= self.delay):
            raise ConfigError(
                f"estimator.delay_max must be at least estimator.delay ({self.delay}), "
                f"got {self.delay_max}"
            )
        if self.delay_estimate and self.delay_max / self.delay_step > 200:
            raise ConfigError(
                f"estimator.delay_max / delay_step gives {self.delay_max / self.delay_step:.0f} "
                "candidate delays: at most 200 (raise delay_step)"
            )


@dataclasses.dataclass(frozen=True)
class IdentificationConfig:
    """Online identification of the model (``vimppi_controller/identification.py``).

    Off by default. When on, the controller estimates the double pendulum's base
    parameters (the ``parameters`` groups: ``inertia``, ``mass``, ``motor``, ``damping``,
    ``coulomb``) by least squares on the measured motion and the torques it sent, with a
    Gaussian prior around its configured model, and every ``update_interval`` seconds
    hands the identified model to the MPPI rollouts, the LQR and the estimator. With the
    ``coulomb`` group the rollouts evaluate the Coulomb terms (about 1.5x the cost of a
    frictionless rollout).

    Attributes:
        enabled: identify online.
        parameters: the groups identified; the others keep the configured model.
        window: one regression window [s] (two rows of the momentum equations).
        residual_std: a row's residual standard deviation [N m s].
        gate: rows with a residual beyond this many standard deviations are skipped
            (unknown external torques).
        min_speed: windows in which no joint is faster than this [rad/s] are not used
            (at rest velocity noise dominates the regressor).
        prior_relative: prior std of the inertia and mass groups, relative to the model.
        prior_motor, prior_damping, prior_coulomb: prior std of the motor inertia
            [kg m^2], the dampings [N m s] and the Coulomb frictions [N m].
        update_interval: how often the identified model is handed on [s].
    """

    enabled: bool = False
    parameters: tuple[str, ...] = ("inertia", "mass", "motor", "damping", "coulomb")
    window: float = 0.05
    residual_std: float = 0.005
    gate: float = 4.0
    min_speed: float = 0.5
    prior_relative: float = 0.25
    prior_motor: float = 1e-4
    prior_damping: float = 0.1
    prior_coulomb: float = 0.2
    update_interval: float = 0.1

    def __post_init__(self) -> None:
        unknown = sorted(set(self.parameters) - set(IDENTIFIED_GROUPS))
        if unknown or not self.parameters:
            raise ConfigError(
                "identification.parameters must name at least one of "
                f"{', '.join(IDENTIFIED_GROUPS)}, "
                f"got {list(self.parameters)}"
            )
        _positive(
            self, "window", "residual_std", "gate", "prior_relative", "prior_motor",
            "prior_damping", "prior_coulomb", "update_interval",
            section="identification", finite=True,
        )  # fmt: skip
        if not (math.isfinite(self.min_speed) and self.min_speed >= 0.0):
            raise ConfigError(
                f"identification.min_speed must be non-negative, got {self.min_speed}"
            )


@dataclasses.dataclass(frozen=True)
class ModelDrawsConfig:
    """Robust rollouts: model parameters drawn per MPPI sample (``model_draws.py``).

    Off by default (both ranges empty: every sample uses the controller's model).
    When on, the controller draws, once when it is built, one parameter set per
    sample (K sets, sample 0 the nominal model), each parameter uniform on its
    range and independent of the others; sample ``k``'s rollouts use set ``k``,
    while the returned prediction, the warm start and the detector use the nominal
    model. The draws are factors and offsets applied to the nominal model.

    Attributes:
        relative: ``{key: [low, high]}`` multiplicative factor ranges, e.g.
            ``{m2: [0.75, 1.25]}`` (a parameter whose nominal value is 0 needs an
            absolute range).
        absolute: ``{key: [low, high]}`` additive offset ranges in the parameter's
            units, e.g. ``{Ir: [0.0, 1.0e-4], b1: [-0.1, 0.1], cf1: [-0.2, 0.2]}``.
            Coulomb friction draws (``cf1``, ``cf2``) switch the rollouts' Coulomb
            terms on.
        draw_seed: seed of the draws (a key's draws do not depend on the other
            keys). Named apart from ``mppi.seed`` so that the bare override
            ``seed=N`` keeps meaning the sampling seed.

    Keys are the model's parameter keys (``model_draws.DRAW_KEYS``: ``MODEL_KEYS``
    without ``tl1``/``tl2``), each in at most one of the two ranges, ``low <= high``.
    Ranges that could make a mass, length, inertia, the gear ratio or gravity
    non-positive (``Ir``: negative) are an error when the controller is built;
    nothing is clipped. Damping and Coulomb friction may be drawn negative.
    """

    relative: dict[str, tuple[float, float]] = dataclasses.field(default_factory=dict)
    absolute: dict[str, tuple[float, float]] = dataclasses.field(default_factory=dict)
    draw_seed: int = 0

    def __post_init__(self) -> None:
        try:
            check_draw_ranges(self.relative, self.absolute)
        except ValueError as err:
            raise ConfigError(f"model_draws: {err}") from None

    @property
    def enabled(self) -> bool:
        """Whether any parameter is drawn."""
        return bool(self.relative or self.absolute)


@dataclasses.dataclass(frozen=True)
class CompensationConfig:
    """Friction compensation added to every command (``vimppi_controller/compensation.py``).

    The torque ``cf_i tanh(dq_i / smoothing) + b_i dq_i`` per joint, clipped to ``limit``,
    is added to the plan (and the sum clipped to the joint's torque limit). On the
    passive joint of the real robot the rules allow up to 0.5 N m of it.

    Attributes:
        cf: Coulomb friction per joint [N m] (``[0, 0]``: off, the default).
        b: viscous friction per joint [N m s/rad].
        smoothing: velocity [rad/s] below which the Coulomb part fades out.
        limit: the compensation's limit per joint [N m].
        model_friction: ``keep`` plans with the model's friction as configured;
            ``remove`` plans with the compensated friction taken out of the model
            (the plant then looks frictionless to the plan where it is compensated).
    """

    cf: tuple[float, float] = (0.0, 0.0)
    b: tuple[float, float] = (0.0, 0.0)
    smoothing: float = 0.05
    limit: tuple[float, float] = (0.5, 0.5)
    model_friction: str = "keep"

    def __post_init__(self) -> None:
        for name in ("cf", "b", "limit"):
            values = getattr(self, name)
            if len(values) != 2 or not all(math.isfinite(v) and v >= 0 for v in values):
                raise ConfigError(
                    f"compensation.{name} must be two non-negative numbers, got {values}"
                )
        _positive(self, "smoothing", section="compensation")
        if self.model_friction not in ("keep", "remove"):
            raise ConfigError(
                f"compensation.model_friction must be 'keep' or 'remove', "
                f"got {self.model_friction!r}"
            )

    @property
    def enabled(self) -> bool:
        return any(v > 0 for v in (*self.cf, *self.b))


@dataclasses.dataclass(frozen=True)
class VIMPPIConfig:
    """Everything a ``VIMPPIController`` needs.

    Attributes:
        robot: ``pendubot`` | ``acrobot`` | ``double_pendulum``.
        model: official parameter keys (``m1``, ``l1``, ...) overriding the
            competition model, or a path to an official ``model_parameters.yml``.
        torque_limit: per-joint limits [Nm]; ``None``: 6 Nm on the actuated joint.
        passive_torque: limit [Nm] of a torque VIMPPI plans and commands on the passive
            joint (MPPI samples it, the LQR drives it, the rollouts apply it); 0 (the
            default): the passive joint stays unactuated, as the simulation stages
            require. The real robot's rules allow 0.5 N m there (for its motor's
            friction), as the official hardware AR-EAPO policy uses; its noise is
            ``mppi.sigma``'s passive entry, its LQR weight ``stabilizer.lqr_R_passive``.
        controller_dt: nominal controller period [s] (interpolation uses the
            measured time; this is the period a hardware loop is run at).
        dtype: ``float32`` (fast) or ``float64`` for the JAX computations.
        goal: goal state ``[q1, q2, dq1, dq2]``.
    """

    robot: str = "pendubot"
    model: dict[str, float] | str | None = None
    torque_limit: tuple[float, float] | None = None
    passive_torque: float = 0.0
    controller_dt: float = 0.002
    dtype: str = "float32"
    goal: tuple[float, float, float, float] = (math.pi, 0.0, 0.0, 0.0)
    mppi: MPPIConfig = dataclasses.field(default_factory=MPPIConfig)
    detector: DetectorConfig = dataclasses.field(default_factory=DetectorConfig)
    warm_start: WarmStartConfig = dataclasses.field(default_factory=WarmStartConfig)
    stabilizer: StabilizerConfig = dataclasses.field(default_factory=StabilizerConfig)
    spin_guard: SpinGuardConfig = dataclasses.field(default_factory=SpinGuardConfig)
    estimator: EstimatorConfig = dataclasses.field(default_factory=EstimatorConfig)
    model_draws: ModelDrawsConfig = dataclasses.field(default_factory=ModelDrawsConfig)
    identification: IdentificationConfig = dataclasses.field(default_factory=IdentificationConfig)
    compensation: CompensationConfig = dataclasses.field(default_factory=CompensationConfig)

    def __post_init__(self) -> None:
        try:
            check_robot(self.robot)
        except ValueError as err:
            raise ConfigError(str(err)) from None
        if self.dtype not in ("float32", "float64"):
            raise ConfigError(f"dtype must be 'float32' or 'float64', got {self.dtype!r}")
        _positive(self, "controller_dt")
        if isinstance(self.model, Mapping):
            bad = sorted(set(self.model) - set(MODEL_KEYS))
            if bad:
                raise ConfigError(
                    f"unknown model parameter(s) {bad}: valid keys are {', '.join(MODEL_KEYS)}"
                )
        if self.torque_limit is not None and any(v < 0 for v in self.torque_limit):
            raise ConfigError(f"torque_limit must be non-negative, got {self.torque_limit}")
        if not (math.isfinite(self.passive_torque) and self.passive_torque >= 0.0):
            raise ConfigError(
                f"passive_torque must be a non-negative number [N m], got {self.passive_torque}"
            )
        if self.passive_torque > 0.0 and self.robot not in ("pendubot", "acrobot"):
            raise ConfigError(
                f"passive_torque applies to the pendubot and the acrobot; the {self.robot} has "
                "no passive joint: set it to 0"
            )

    def to_dict(self) -> dict[str, Any]:
        """Plain dict in the YAML layout (``lambda`` spelled as in the files).

        The sections and keys added after the paper's configuration was fingerprinted
        (``stabilizer``, ``spin_guard``, ``estimator``, ``model_draws``, the
        adaptive-temperature keys) are left out while they are at their defaults, so that
        configuration resolves to the same dict (and the same leaderboard fingerprints) as
        before they existed.
        """
        out = _asdict(self)
        out["mppi"]["lambda"] = out["mppi"].pop("lambda_")
        if self.passive_torque == 0.0:
            del out["passive_torque"]
        for section in _SECTIONS_OMITTED_AT_DEFAULT:
            if getattr(self, section) == SECTIONS[section]():
                del out[section]
        for section, names in _OMITTED_AT_DEFAULT.items():
            if section not in out:
                continue
            default = SECTIONS[section]()
            for name in names:
                if getattr(getattr(self, section), name) == getattr(default, name):
                    del out[section][name]
        return out

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.to_dict(), sort_keys=False)


# ---------------------------------------------------------------------------
# Loading, merging, overriding
# ---------------------------------------------------------------------------

SECTIONS: dict[str, type] = {
    "mppi": MPPIConfig,
    "detector": DetectorConfig,
    "warm_start": WarmStartConfig,
    "stabilizer": StabilizerConfig,
    "spin_guard": SpinGuardConfig,
    "estimator": EstimatorConfig,
    "model_draws": ModelDrawsConfig,
    "identification": IdentificationConfig,
    "compensation": CompensationConfig,
}

#: Sections added after the paper's configuration was fingerprinted: ``to_dict``
#: leaves each out while it equals its default.
_SECTIONS_OMITTED_AT_DEFAULT: tuple[str, ...] = (
    "stabilizer", "spin_guard", "estimator", "model_draws", "identification", "compensation",
)  # fmt: skip
#: Keys added after the paper's configuration was fingerprinted: ``to_dict`` leaves
#: each out while it has its default value.
_OMITTED_AT_DEFAULT: dict[str, tuple[str, ...]] = {
    "mppi": (
        "ess_target",
        "lambda_min",
        "lambda_max",
        "noise_knots",
        "noise_interpolation",
        "noise_bank",
        "velocity_bound",
        "velocity_bound_weight",
        "angle_bound",
        "angle_bound_weight",
        "energy_weight",
    ),
    "estimator": ("position_gain",),
    "stabilizer": ("lqr_R_passive",),
}


def load_config(
    source: str | Path | Mapping[str, Any] | None = None,
    *,
    robot: str | None = None,
    variant: str | None = None,
    overrides: Iterable[str] = (),
) -> VIMPPIConfig:
    """Build a validated config.

    Args:
        source: a YAML path, a name in ``configs/`` (``"acrobot"``,
            ``"pendubot_hardware"``; the shipped package data in a non-editable
            install), a dict in the YAML layout, or ``None`` for
            ``configs/<robot>.yaml``.
        robot: robot name when ``source`` is ``None``; when both are given the
            file's robot must agree.
        variant: a controller name from ``VARIANTS`` (``emppi``, ...) whose
            overlay is applied after the file.
        overrides: ``key=value`` strings applied last.
    """
    if source is None:
        name = robot or "pendubot"
        check_robot(name)
        path = CONFIG_DIR / f"{name}.yaml"
        if not path.is_file():
            raise ConfigError(
                f"the {name}'s default config {path} is missing: the installed package is "
                "incomplete; reinstall vimppi (its wheel ships configs/*.yaml)"
            )
        data = _read_yaml(path)
    elif isinstance(source, Mapping):
        data = dict(source)
    else:
        data = _read_yaml(resolve_config_path(source))
    if robot is not None and data.get("robot", robot) != robot:
        raise ConfigError(
            f"config is for robot {data.get('robot')!r} but robot {robot!r} was requested"
        )
    data.setdefault("robot", robot or "pendubot")
    if variant is not None:
        if variant not in VARIANTS:
            raise ConfigError(
                f"unknown variant {variant!r}: choose one of {', '.join(sorted(VARIANTS))}"
            )
        data = _merge(data, VARIANTS[variant])
    for item in overrides:
        data = _merge(data, _parse_override(item))
    return from_dict(data)


def from_dict(data: Mapping[str, Any]) -> VIMPPIConfig:
    """Validate a dict in the YAML layout into a ``VIMPPIConfig``."""
    data = dict(data)
    data.pop("extends", None)
    kwargs: dict[str, Any] = {}
    for section, cls in SECTIONS.items():
        raw = data.pop(section, None) or {}
        if not isinstance(raw, Mapping):
            raise ConfigError(f"section {section!r} must be a mapping, got {raw!r}")
        raw = dict(raw)
        if section == "mppi" and "lambda" in raw:
            raw["lambda_"] = raw.pop("lambda")
        kwargs[section] = _build(cls, raw, section)
    kwargs.update(_convert_fields(VIMPPIConfig, data, "", skip=set(SECTIONS)))
    try:
        return VIMPPIConfig(**kwargs)
    except ConfigError:
        raise
    except (TypeError, ValueError) as err:
        raise ConfigError(str(err)) from None


def _build(cls: type, raw: dict[str, Any], section: str) -> Any:
    values = _convert_fields(cls, raw, f"{section}.")
    try:
        return cls(**values)
    except ConfigError:
        raise
    except (TypeError, ValueError) as err:
        raise ConfigError(f"{section}: {err}") from None


def _field_names(cls: type) -> list[str]:
    return [f.name for f in dataclasses.fields(cls)]


def _yaml_name(name: str) -> str:
    return "lambda" if name == "lambda_" else name


def _convert_fields(
    cls: type, raw: Mapping[str, Any], prefix: str, skip: set[str] | None = None
) -> dict[str, Any]:
    hints = typing.get_type_hints(cls)
    names = [n for n in _field_names(cls) if n not in (skip or set())]
    unknown = sorted(set(raw) - set(names))
    if unknown:
        valid = ", ".join(_yaml_name(n) for n in names + sorted(skip or ()))
        raise ConfigError(
            f"unknown key(s) {[prefix + k for k in unknown]}; valid keys here: {valid}"
        )
    return {k: coerce_value(v, hints[k], prefix + _yaml_name(k)) for k, v in raw.items()}


def coerce_value(value: Any, hint: Any, where: str) -> Any:
    """Convert a YAML value to the type hint ``hint``, or raise a ``ConfigError``.

    Handles ``bool``, ``int``, ``float`` (PyYAML's ``1e-3`` strings included),
    ``str``, optional types, fixed tuples (a scalar fills a pair), variable
    tuples ``tuple[X, ...]`` and ``dict[str, X]``; ``where`` names the key in
    the message. Shared by the VIMPPI and the AR-EAPO training configs.
    """
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return coerce_value(value, arg, where)
            except ConfigError as err:
                errors.append(str(err))
        raise ConfigError(errors[-1] if errors else f"{where}: invalid value {value!r}")
    if origin is tuple and len(args) == 2 and args[1] is Ellipsis:
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{where}: expected a list, got {value!r}")
        return tuple(coerce_value(v, args[0], f"{where}[{i}]") for i, v in enumerate(value))
    if origin is tuple:
        n = len(args)
        if isinstance(value, int | float | str) and not isinstance(value, bool) and n == 2:
            value = [value, value]  # a scalar means "the same for both joints"
        if not isinstance(value, list | tuple) or len(value) != n:
            raise ConfigError(f"{where}: expected a list of {n} numbers, got {value!r}")
        return tuple(coerce_value(v, args[0], where) for v in value)
    if origin is dict:
        if not isinstance(value, Mapping):
            raise ConfigError(f"{where}: expected a mapping, got {value!r}")
        return {str(k): coerce_value(v, args[1], f"{where}.{k}") for k, v in value.items()}
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {value!r}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int | str | float):
            raise ConfigError(f"{where}: expected an integer, got {value!r}")
        try:
            f = float(value)
        except ValueError:
            raise ConfigError(f"{where}: expected an integer, got {value!r}") from None
        if not f.is_integer():
            raise ConfigError(f"{where}: expected an integer, got {value!r}")
        return int(f)
    if hint is float:
        if isinstance(value, bool):
            raise ConfigError(f"{where}: expected a number, got {value!r}")
        try:
            return float(value)  # PyYAML reads "1e6" as a string
        except (TypeError, ValueError):
            raise ConfigError(f"{where}: expected a number, got {value!r}") from None
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, got {value!r}")
        return value
    raise ConfigError(f"{where}: unsupported value {value!r}")  # pragma: no cover


def _positive(obj: Any, *names: str, section: str = "", finite: bool = False) -> None:
    """Each of ``obj``'s fields ``names`` is > 0 (and finite with ``finite``); the message
    names the key as ``section.key`` when ``section`` is given."""
    for name in names:
        value = getattr(obj, name)
        if not value > 0 or (finite and not math.isfinite(value)):
            key = f"{section}.{_yaml_name(name)}" if section else _yaml_name(name)
            raise ConfigError(f"{key} must be positive, got {value!r}")


def _asdict(obj: Any) -> Any:
    if dataclasses.is_dataclass(obj):
        return {f.name: _asdict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, tuple):
        return [_asdict(v) for v in obj]
    if isinstance(obj, dict):
        return {k: _asdict(v) for k, v in obj.items()}
    return obj


def available_configs() -> list[str]:
    """Names of the project's configs (``configs/*.yaml`` without the suffix), sorted."""
    return sorted(p.stem for p in CONFIG_DIR.glob("*.yaml")) if CONFIG_DIR.is_dir() else []


def resolve_config_path(source: str | Path) -> Path:
    """``source`` if it is a file, else the project's config of that name.

    Raises a ``ConfigError`` listing the available names when it is neither.
    Shared by the VIMPPI and the AR-EAPO training configs.
    """
    path = Path(source).expanduser()
    if path.is_file():
        return path
    name = str(source)[: -len(".yaml")] if str(source).endswith(".yaml") else str(source)
    named = CONFIG_DIR / f"{name}.yaml"
    if "/" not in name and "\\" not in name and named.is_file():
        return named
    available = available_configs()
    hint = ""
    if path.stem in available:
        hint = f"; the project ships {path.stem!r}: pass that name to use it"
    raise ConfigError(
        f"config {str(source)!r} is neither a file nor a name in {CONFIG_DIR}"
        + (f" (available: {', '.join(available)})" if available else " (no configs found)")
        + hint
    )


def read_yaml_file(path: str | Path) -> Any:
    """Parse a YAML file; bad syntax is a ``ConfigError`` naming the file, line and column."""
    path = Path(path)
    try:
        with path.open(encoding="utf-8") as f:
            return yaml.safe_load(f)
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        where = f"{path}, line {mark.line + 1}, column {mark.column + 1}" if mark else f"{path}"
        context = ""
        if err.context and err.context_mark is not None:
            context = f" ({err.context} at line {err.context_mark.line + 1})"
        elif err.context:
            context = f" ({err.context})"
        raise ConfigError(f"{where}: invalid YAML{context}: {err.problem}") from None
    except yaml.YAMLError as err:
        raise ConfigError(f"{path}: invalid YAML: {' '.join(str(err).split())}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path} is not a text file: a config is YAML text") from None


def _read_yaml(path: Path, _seen: tuple[Path, ...] = ()) -> dict[str, Any]:
    """Read a config file and the chain of files it ``extends`` (merged, base first).

    ``extends: other.yaml`` is looked up beside the file, then among the
    project's configs, so a file of one's own can extend ``pendubot.yaml`` in a
    non-editable install too.
    """
    path = path.resolve()
    if path in _seen:
        raise ConfigError(f"{path}: 'extends' forms a cycle")
    data = read_yaml_file(path) or {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping at the top level")
    base = data.pop("extends", None)
    if base is None:
        return data
    if not isinstance(base, str):
        raise ConfigError(f"{path}: extends must be a file name, got {base!r}")
    base_path = Path(base) if Path(base).is_absolute() else path.parent / base
    if not base_path.is_file() and Path(base).name == base and (CONFIG_DIR / base).is_file():
        base_path = CONFIG_DIR / base  # a project config, named by its file name
    if not base_path.is_file():
        raise ConfigError(
            f"{path}: extends {base!r}, which does not exist ({base_path}; "
            f"project configs: {', '.join(available_configs())})"
        )
    return _merge(_read_yaml(base_path, (*_seen, path)), data)


def _merge(base: Mapping[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in top.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def _parse_override(item: str) -> dict[str, Any]:
    if "=" not in item:
        raise ConfigError(f"override {item!r} must look like key=value (e.g. samples=1024)")
    key, text = item.split("=", 1)
    key = key.strip()
    try:
        value = yaml.safe_load(text) if text.strip() else None
    except yaml.YAMLError:
        raise ConfigError(
            f"override {item!r}: the value {text!r} is not valid YAML "
            "(quote it, or write a list as [1.0, 2.0])"
        ) from None
    parts = key.split(".")
    if len(parts) == 1:
        parts = _locate(key)
    if len(parts) == 2 and parts[0] not in SECTIONS:
        raise ConfigError(
            f"override {item!r}: unknown section {parts[0]!r}; sections: {', '.join(SECTIONS)}"
        )
    if len(parts) > 2:
        raise ConfigError(f"override {item!r}: use section.key or a unique key")
    return {parts[0]: value} if len(parts) == 1 else {parts[0]: {parts[1]: value}}


def _locate(key: str) -> list[str]:
    """Find the section of a bare override key (``samples`` -> ``mppi.samples``)."""
    top = [_yaml_name(n) for n in _field_names(VIMPPIConfig) if n not in SECTIONS]
    if key in top:
        return [key]
    hits = [s for s, cls in SECTIONS.items() if key in map(_yaml_name, _field_names(cls))]
    if len(hits) == 1:
        return [hits[0], key]
    if not hits:
        every = top + [f"{s}.{_yaml_name(n)}" for s, c in SECTIONS.items() for n in _field_names(c)]
        raise ConfigError(f"unknown config key {key!r}; valid keys: {', '.join(every)}")
    raise ConfigError(f"key {key!r} is ambiguous: write one of {[f'{s}.{key}' for s in hits]}")
