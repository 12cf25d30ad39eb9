"""The hardware-stage protocols of the competitions, run on the twin.

``icra2025_hardware`` (upstream ``experiments/icra_2025/leaderboard_score_run.py`` and
``parameters.py``, SPEC section 10): 60 s from rest; the controller wrapped in
``GlobalPolicyTestingControllerV2`` with 10 resets of 1.0 s toward random states (the
schedule of :func:`harness.perturbation.draw_schedule` for the run's seed), a reset PID
with kp 2, ki 0, kd 0.3 (its own dt 0.001 s), gravity compensation of model_1.0 and the
position term capped at 3 N m per joint; an extra reset when the measured
``|q| > 3.5 pi`` or ``|dq| > 20 rad/s``, which pushes the later resets back; the loop's
clip at 6 N m per motor and its safety stop (``|dq| > 25 rad/s`` or ``|q| > 4 pi``).
Outside the resets the controller's command is held to the rules' limits: 6 N m on the
active joint and 0.5 N m on the passive one. Score: the uptime above 0.45 m of the
recorded (measured) trajectory, over 60 s.

``iros2024_hardware`` (the IROS 2024 rules): 10 s swing-ups from rest without resets,
4 Gaussian torque pulses (2 per joint, at least 1 s apart, widths 0.05-0.1 s,
amplitudes 0.2-0.5 N m on the pendubot and 0.5-0.75 N m on the acrobot) that the motors
add to the clipped command; scored with the RealAI score v2 (success gated).

Both run on :class:`twin.loop.HardwareLoop`: the controller at its own period, given the
previous step's replies, its command acting after its computation time.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from vimppi_controller import model as m
from vimppi_controller.harness.conditions import random_pulses
from vimppi_controller.harness.perturbation import PerturbationWrapper, draw_schedule
from vimppi_controller.twin.loop import HardwareLoop, LoopResult, LoopSettings
from vimppi_controller.twin.model import MODEL_1_0, TwinModel, load_twin, model_twin

PROTOCOLS: tuple[str, ...] = ("icra2025_hardware", "iros2024_hardware")
#: The rules' torque limits outside the resets [N m]: active joint, passive joint.
ACTIVE_LIMIT = 6.0
PASSIVE_LIMIT = 0.5


@dataclass(frozen=True)
class ResetSettings:
    """``GlobalPolicyTestingControllerV2`` as the ICRA 2025 hardware stage set it up."""

    n_disturbances: int = 10
    reset_length: float = 1.0
    kp: float = 2.0
    ki: float = 0.0
    kd: float = 0.3
    pid_dt: float = 0.001
    pos_limit: float = 3.5 * math.pi
    vel_limit: float = 20.0
    pid_pos_contribution_limit: tuple[float, float] = (3.0, 3.0)
    shift_after_limit_reset: bool = True


@dataclass(frozen=True)
class PulseSettings:
    """The IROS 2024 perturbation: Gaussian torque pulses added by the motors."""

    n_per_joint: int = 2
    min_t_dist: float = 1.0
    sigma_minmax: tuple[float, float] = (0.05, 0.1)
    amplitude_minmax: Mapping[str, tuple[float, float]] = field(
        default_factory=lambda: {"pendubot": (0.2, 0.5), "acrobot": (0.5, 0.75)}, hash=False
    )
    dt: float = 0.001


@dataclass(frozen=True)
class HardwareProtocol:
    """A hardware-stage protocol on a twin (see the module docstring).

    Attributes:
        name: ``icra2025_hardware`` | ``iros2024_hardware``.
        twin: the robot.
        t_final: run length [s].
        period: the controller's period [s]; ``None`` takes the controller's own
            (:func:`controller_period`).
        latency: charged computation time per call [s]; ``None``: the measured one.
        resets: the reset wrapper (``None``: no resets).
        pulses: torque pulses (``None``: none).
        passive_limit, active_limit: the rules' limits outside the resets [N m].
        max_substep: the plant's RK4 sub-step [s].
        draw_per_seed: each run's robot is a draw from the twin's uncertainty, seeded
            by the run's seed (:meth:`TwinModel.draw`).
    """

    name: str
    twin: TwinModel
    t_final: float
    period: float | None = None
    latency: float | None = None
    resets: ResetSettings | None = None
    pulses: PulseSettings | None = None
    passive_limit: float = PASSIVE_LIMIT
    active_limit: float = ACTIVE_LIMIT
    max_substep: float = 5e-4
    draw_per_seed: bool = False

    official = False
    #: ``harness.episode.run_episode`` hands a run to :meth:`episode`
    hardware = True

    @property
    def n_disturbances(self) -> int:
        return 0 if self.resets is None else self.resets.n_disturbances

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (fingerprints, tables, ``recovery``'s reset settings)."""
        out: dict[str, Any] = {
            "name": self.name,
            "twin": self.twin.to_dict(),
            "t_final": self.t_final,
            "period": self.period,
            "latency": "measured" if self.latency is None else self.latency,
            "passive_limit": self.passive_limit,
            "active_limit": self.active_limit,
            "max_substep": self.max_substep,
            "draw_per_seed": self.draw_per_seed,
        }
        if self.resets is not None:
            out["resets"] = {
                k: list(v) if isinstance(v, tuple) else v for k, v in vars(self.resets).items()
            }
            out["n_disturbances"] = self.resets.n_disturbances
            out["reset_length"] = self.resets.reset_length
        if self.pulses is not None:
            out["pulses"] = {
                "n_per_joint": self.pulses.n_per_joint,
                "min_t_dist": self.pulses.min_t_dist,
                "sigma_minmax": list(self.pulses.sigma_minmax),
                "amplitude_minmax": {k: list(v) for k, v in self.pulses.amplitude_minmax.items()},
            }
        return out

    def describe(self) -> str:
        """One sentence for the tables."""
        period = "its own period" if self.period is None else f"a {1e3 * self.period:g} ms period"
        latency = (
            "its measured computation time"
            if self.latency is None
            else f"a latency of {1e3 * self.latency:g} ms"
        )
        what = (
            f"{self.resets.n_disturbances} resets of {self.resets.reset_length:g} s"
            if self.resets is not None
            else f"{2 * self.pulses.n_per_joint} torque pulses"
            if self.pulses
            else "no perturbation"
        )
        return (
            f"{self.name} on the twin '{self.twin.name}': {self.t_final:g} s from rest, {what}; "
            f"the controller at {period}, its command acting after {latency}; "
            f"limits {self.active_limit:g} / {self.passive_limit:g} N m (active / passive)"
        )

    def run(
        self,
        controller: Any,
        robot: str,
        seed: int,
        *,
        period: float | None = None,
        progress: Callable[[float], None] | None = None,
    ) -> HardwareRun:
        """One run of ``controller`` (initialised, goal set) on the twin.

        Args:
            controller: an ``AbstractController``-style controller.
            robot: ``pendubot`` | ``acrobot`` (the active joint and the scoring).
            seed: the reset schedule (``draw_schedule(seed, 10, 60)``) or pulse seed.
            period: the controller's period [s] when the protocol does not fix one.
        """
        m.check_robot(robot)
        dt = self.period if self.period is not None else period
        if dt is None:
            dt = controller_period(controller)
        twin = self.twin
        if self.draw_per_seed:
            twin = twin.draw(np.random.default_rng(np.random.SeedSequence([int(seed), 0xD2A7])))
        settings = LoopSettings(
            period=float(dt),
            t_final=self.t_final,
            latency=self.latency,
            max_substep=self.max_substep,
        )
        wrapper: PerturbationWrapper | None = None
        runner: Any = controller
        if self.resets is not None:
            r = self.resets
            wrapper = PerturbationWrapper(
                controller,
                schedule=draw_schedule(int(seed), r.n_disturbances, self.t_final),
                n_disturbances=r.n_disturbances,
                t_max=self.t_final,
                reset_length=r.reset_length,
                params=m.plant_params(dict(MODEL_1_0)),
                kp=r.kp,
                ki=r.ki,
                kd=r.kd,
                pid_dt=r.pid_dt,
                pos_limit=r.pos_limit,
                vel_limit=r.vel_limit,
                pid_pos_contribution_limit=r.pid_pos_contribution_limit,
                shift_after_limit_reset=r.shift_after_limit_reset,
            )
            runner = wrapper
        pulses = None
        pulse_info: dict[str, Any] = {}
        if self.pulses is not None:
            ps = self.pulses
            rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x1205]))
            pulses, pulse_info = random_pulses(
                rng,
                self.t_final,
                ps.dt,
                n_per_joint=ps.n_per_joint,
                min_t_dist=ps.min_t_dist,
                sigma_minmax=ps.sigma_minmax,
                amplitude_minmax=ps.amplitude_minmax[robot],
            )
        rules = RulesLimiter(runner, robot, self.active_limit, self.passive_limit, wrapper)
        loop = HardwareLoop(
            twin, settings, pulses=pulses, pulse_dt=self.pulses.dt if self.pulses else 0.002
        )
        result = loop.run(rules, progress=progress)
        return HardwareRun(
            protocol=self,
            robot=robot,
            seed=int(seed),
            period=float(dt),
            loop=result,
            wrapper=wrapper,
            rules=rules,
            pulses=pulse_info,
            twin=twin,
        )

    def episode(
        self,
        controller: Any,
        robot: str,
        seed: int | None,
        *,
        t_final: float | None = None,
        progress: bool | Callable[[float], None] = False,
    ) -> Any:
        """:meth:`run` as a ``harness.episode.EpisodeResult`` (the leaderboard's runs).

        ``t_final`` other than the protocol's runs the protocol over that length (the
        resets spread over it, as the official wrapper spreads them over ``t_max``).
        """
        from vimppi_controller.harness.episode import EpisodeResult

        if seed is None:
            raise ValueError("a hardware-protocol run needs an integer seed")
        proto = self
        if t_final is not None and float(t_final) != self.t_final:
            proto = replace(self, t_final=float(t_final))
        bar = None
        report = progress if callable(progress) else None
        if progress is True:
            from tqdm.auto import tqdm

            bar = tqdm(total=proto.t_final, unit="s", desc=f"{robot} seed {seed}", leave=False)
            report = lambda t: bar.update(max(0.0, min(t, proto.t_final) - bar.n))  # noqa: E731
        try:
            run = proto.run(controller, robot, int(seed), progress=report)
        finally:
            if bar is not None:
                bar.close()
        L = run.loop
        scores = run.scores()
        scores["uptime_in_memory_s"] = scores["uptime_s"]
        intervals = [] if run.wrapper is None else run.wrapper.disturbance_intervals
        return EpisodeResult(
            robot=robot,
            seed=int(seed),
            t_final=proto.t_final,
            perturbed=True,
            T=L.T,
            X=L.X_meas,
            U=L.U_con,
            disturbance_intervals=intervals,
            scores=scores,
            wall_s=L.wall_s,
            latencies_s=L.latencies_s,
            metadata={"protocol": proto.name, "hardware_events": run.events()},
            hardware_record=L,
        )


class RulesLimiter:
    """Holds the controller's commands to the rules' limits outside the resets.

    The reset PID (inside ``wrapper``) drives both motors with up to 6 N m; the
    competitor's controller may command up to ``active`` N m on its active joint and
    ``passive`` N m on the passive one. Commands beyond those are clipped and counted.
    """

    def __init__(
        self, runner: Any, robot: str, active: float, passive: float, wrapper: Any = None
    ) -> None:
        act = m.ROBOTS[robot]
        self.runner = runner
        self.wrapper = wrapper
        self.limits = tuple(active if a else passive for a in act)
        self.clipped = 0
        self.nonfinite = 0
        self.passive_max = 0.0
        self._passive = 1 - act.index(1.0) if robot != "double_pendulum" else None

    def get_control_output(self, x: Any, t: float) -> np.ndarray:
        u = np.asarray(self.runner.get_control_output(x, t), dtype=float).reshape(-1)
        if u.shape != (2,):
            raise ValueError(f"a controller must return two torques (2,), got shape {u.shape}")
        if self.wrapper is not None and self.wrapper.reset_mode:
            return u
        if not np.all(np.isfinite(u)):
            self.nonfinite += 1
            u = np.where(np.isfinite(u), u, 0.0)
        if self._passive is not None:
            self.passive_max = max(self.passive_max, abs(float(u[self._passive])))
        lim = np.asarray(self.limits)
        if np.any(np.abs(u) > lim + 1e-12):
            self.clipped += 1
            u = np.clip(u, -lim, lim)
        return u


@dataclass
class HardwareRun:
    """A hardware-protocol run: the loop's record and what the protocol counted."""

    protocol: HardwareProtocol
    robot: str
    seed: int
    period: float
    loop: LoopResult
    wrapper: PerturbationWrapper | None
    rules: RulesLimiter
    pulses: dict[str, Any]
    twin: TwinModel | None = None

    def scores(self) -> dict[str, Any]:
        """The stage's scores of the recorded trajectory (as the official file holds it)."""
        from vimppi_controller.harness.performance import v2_scores
        from vimppi_controller.harness.scoring import score_trajectory

        L = self.loop
        params = m.make_params(self.robot)
        out = score_trajectory(L.T, L.X_meas, L.U_con, params, t_final=self.protocol.t_final)
        if self.protocol.name == "iros2024_hardware":
            v2 = v2_scores(L.T, L.X_meas, L.U_con, params)
            out["realai_score_v2"] = v2["realai_score"]
            out["swingup_success"] = v2["success"]
            out["v2"] = v2
        return out

    def events(self) -> dict[str, Any]:
        """What the loop and the protocol counted (for ``scores.json``)."""
        L = self.loop
        w = self.wrapper
        lat = L.latencies_s
        return {
            "period_s": self.period,
            "late_steps": int(L.late_steps),
            "safety_stop_s": L.safety_stop,
            "rules_clipped_calls": self.rules.clipped,
            "nonfinite_commands": self.rules.nonfinite,
            "passive_torque_max_nm": min(
                self.rules.passive_max, self.rules.limits[self.rules._passive]
            )
            if self.rules._passive is not None
            else None,
            "limit_resets": 0 if w is None else w.reset_causes.count("limit"),
            "reset_causes": [] if w is None else list(w.reset_causes),
            "latency_median_ms": 1e3 * float(np.median(lat)) if len(lat) else None,
            "latency_p99_ms": 1e3 * float(np.percentile(lat, 99)) if len(lat) else None,
            "pulses": self.pulses,
            "twin": None if self.twin is None else self.twin.describe(),
        }


def controller_period(controller: Any) -> float:
    """The period a controller runs at on the hardware: its ``dt`` (an entry's), the
    ``controller_dt`` of its config (VIMPPI), or its ``period`` attribute; else an error."""
    for getter in (
        lambda c: c.hardware_period,
        lambda c: c.config.controller_dt,
        lambda c: c.dt,
    ):
        try:
            value = getter(controller)
        except AttributeError:
            continue
        if isinstance(value, (int, float)) and value > 0:
            return float(value)
    raise ValueError(
        f"cannot tell the period of {type(controller).__name__}: give it with --period "
        "(seconds), or set controller_dt in its config"
    )


def icra2025_hardware(
    twin: TwinModel,
    *,
    period: float | None = None,
    latency: float | None = None,
    t_final: float = 60.0,
    passive_limit: float = PASSIVE_LIMIT,
) -> HardwareProtocol:
    """The ICRA 2025 hardware stage on ``twin``."""
    return HardwareProtocol(
        name="icra2025_hardware",
        twin=twin,
        t_final=float(t_final),
        period=period,
        latency=latency,
        resets=ResetSettings(),
        passive_limit=float(passive_limit),
    )


def iros2024_hardware(
    twin: TwinModel,
    *,
    period: float | None = None,
    latency: float | None = None,
    t_final: float = 10.0,
    passive_limit: float = PASSIVE_LIMIT,
) -> HardwareProtocol:
    """The IROS 2024 hardware stage on ``twin``."""
    return HardwareProtocol(
        name="iros2024_hardware",
        twin=twin,
        t_final=float(t_final),
        period=period,
        latency=latency,
        pulses=PulseSettings(),
        passive_limit=float(passive_limit),
    )


def build_protocol(name: str, twin: TwinModel, **kwargs: Any) -> HardwareProtocol:
    """A protocol by name (``PROTOCOLS``); an unknown name lists the valid ones."""
    makers = {"icra2025_hardware": icra2025_hardware, "iros2024_hardware": iros2024_hardware}
    if name not in makers:
        raise ValueError(
            f"unknown hardware protocol {name!r}: choose one of {', '.join(PROTOCOLS)}"
        )
    return makers[name](twin, **kwargs)


def parse_twin_overrides(items: Sequence[str]) -> dict[str, Any]:
    """``["plant.cf1=0.05", "sensing.velocity=exact"]`` -> a mapping for :func:`with_overrides`."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--twin-set expects SECTION.KEY=VALUE, got {item!r}")
        out[key.strip()] = value.strip()
    return out


def with_overrides(twin: TwinModel, overrides: Mapping[str, Any]) -> TwinModel:
    """``twin`` with dotted values set; ``sensing.velocity`` takes a source name."""
    numbers = {k: v for k, v in overrides.items() if k != "sensing.velocity"}
    try:
        values = {k: float(v) for k, v in numbers.items()}
    except ValueError:
        raise ValueError(
            f"twin overrides must be numbers (but sensing.velocity): {numbers}"
        ) from None
    out = twin.replace(values) if values else twin
    if "sensing.velocity" in overrides:
        out = dataclasses.replace(
            out,
            sensing=dataclasses.replace(out.sensing, velocity=str(overrides["sensing.velocity"])),
        )
    if overrides:
        text = ", ".join(f"{k}={v}" for k, v in overrides.items())
        out = dataclasses.replace(out, name=f"{twin.name} with {text}")
    return out


def protocol_for(
    name: str,
    robot: str,
    *,
    twin: str | None = None,
    plant: str | None = None,
    overrides: Mapping[str, Any] | None = None,
    period: float | None = None,
    latency: float | None = None,
    draw_per_seed: bool = False,
) -> HardwareProtocol:
    """A hardware protocol for ``robot`` as the scripts' options describe it.

    Args:
        name: ``PROTOCOLS``.
        twin: a twin YAML path or shipped name, ``{robot}`` replaced; default the robot's
            shipped twin (``configs/twin/<robot>.yaml``).
        plant: an official ``model_parameters.yml`` whose rigid-body model replaces the
            twin's (actuation and sensing stay the twin's), e.g. model_3.0.
        overrides: dotted twin values (``actuation.lag``, ``sensing.velocity`` ...).
        period, latency: see :class:`HardwareProtocol`.
        draw_per_seed: each run on a draw from the twin's uncertainty.
    """
    m.check_robot(robot)
    tw = load_twin(twin.format(robot=robot) if twin else robot)
    if plant:
        path = Path(plant.format(robot=robot))
        tw = model_twin(m.load_model_parameters(path), f"{tw.name} on {path.stem}", like=tw)
    if overrides:
        tw = with_overrides(tw, overrides)
    proto = build_protocol(name, tw, period=period, latency=latency)
    return replace(proto, draw_per_seed=bool(draw_per_seed))
