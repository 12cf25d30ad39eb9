"""The twin's description: plant, actuation, sensing and timing of the real robot, as data.

A :class:`TwinModel` is what ``configs/twin/<robot>.yaml`` holds and what
``scripts/calibrate_twin.py`` writes. It says, for the real double pendulum of the
RealAIGym competitions (design C.1, two T-Motor AK80-6 on a CAN bus):

* ``plant``: the rigid-body model in the official key spelling (``model.MODEL_KEYS``;
  friction ``b dq + cf atan(100 dq)`` and motor inertia ``Ir`` included). Keys left
  out come from the organisers' identified ``model_1.0``
  (:data:`MODEL_1_0`);
* ``actuation``: how a command becomes a torque on the joint: it starts to act
  ``transport_delay`` seconds after the command leaves the controller, and the
  applied torque follows it as a first-order lag with time constant ``lag``;
* ``sensing``: what a motor reply holds: the joint angle ``measurement_delay`` seconds
  old, quantised to ``position_quantum``; the velocity either as the loop's backward
  difference of those angles (``backward_difference``: the IROS 2024 loop) or as the
  motor's own estimate quantised to ``velocity_quantum`` and saturated at
  ``velocity_range`` (``motor_estimate``: the ICRA 2025 loop);
* ``timing``: ``comm_time``, the time of one motor's command and reply on the bus (the
  loop talks to motor 1, then motor 2);
* ``uncertainty``: the one-sigma spread of fitted values, for :meth:`TwinModel.draw`.

The physics of one plant step with this actuation is :func:`lagged_rk4_step`; the
hardware loop (``twin.loop``) and the calibration's replay both use it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from vimppi_controller import model as m
from vimppi_controller.config import CONFIG_DIR, ConfigError, read_yaml_file
from vimppi_controller.harness.simulator import FloatParams

#: The organisers' identified model of the real system (design C.1, model 1.0).
MODEL_1_0: dict[str, float] = {
    "m1": 0.5234602302310271,
    "m2": 0.6255677234174437,
    "l1": 0.2,
    "l2": 0.3,
    "r1": 0.2,
    "r2": 0.25569305436052964,
    "I1": 0.031887199591513114,
    "I2": 0.05086984812807257,
    "Ir": 6.287203962819607e-05,
    "gr": 6.0,
    "b1": 0.001,
    "b2": 0.001,
    "cf1": 0.16,
    "cf2": 0.12,
    "g": 9.81,
}
#: AK80-6 driver ranges as the IROS 2024 records show them: a 16-bit angle over
#: +-12.5 rad (3.81e-4 rad per count, the smallest step of every logged angle), a 12-bit
#: velocity over +-22.5 rad/s (every logged motor velocity lies on that grid).
POSITION_QUANTUM = 25.0 / 65535.0
VELOCITY_QUANTUM = 45.0 / 4095.0
VELOCITY_RANGE = 22.5
#: Velocity sources of a motor reply.
VELOCITY_SOURCES: tuple[str, ...] = ("backward_difference", "motor_estimate", "exact")
#: Twin configs shipped with the project.
TWIN_CONFIG_DIR: Path = CONFIG_DIR / "twin"

_PLANT_KEYS = tuple(k for k in m.MODEL_KEYS if k not in ("tl1", "tl2"))


@dataclasses.dataclass(frozen=True)
class Actuation:
    """From a command to the torque on the joint.

    Attributes:
        transport_delay: seconds from the command leaving the controller until the
            motor's torque starts to move toward it.
        lag: time constant of the first-order torque response [s] (0: at once).
        torque_scale: applied torque per commanded torque, per joint.
    """

    transport_delay: float = 0.0
    lag: float = 0.0
    torque_scale: tuple[float, float] = (1.0, 1.0)

    def __post_init__(self) -> None:
        _non_negative(self, "transport_delay", "lag")
        scale = tuple(float(v) for v in self.torque_scale)
        if len(scale) != 2 or not all(v > 0 and math.isfinite(v) for v in scale):
            raise ConfigError(f"actuation.torque_scale must be two positive numbers, got {scale}")
        object.__setattr__(self, "torque_scale", scale)


@dataclasses.dataclass(frozen=True)
class Sensing:
    """What a motor reply reports.

    Attributes:
        measurement_delay: age of the reported angle (and velocity) at the reply [s].
        position_quantum: resolution of the reported angle [rad] (0: exact).
        velocity: ``backward_difference`` | ``motor_estimate`` | ``exact``.
        velocity_quantum: resolution of the motor's velocity estimate [rad/s].
        velocity_range: the estimate saturates at +- this [rad/s].
    """

    measurement_delay: float = 0.0
    position_quantum: float = POSITION_QUANTUM
    velocity: str = "motor_estimate"
    velocity_quantum: float = VELOCITY_QUANTUM
    velocity_range: float = VELOCITY_RANGE

    def __post_init__(self) -> None:
        _non_negative(self, "measurement_delay", "position_quantum", "velocity_quantum")
        if not self.velocity_range > 0:
            raise ConfigError(
                f"sensing.velocity_range must be positive, got {self.velocity_range!r}"
            )
        if self.velocity not in VELOCITY_SOURCES:
            raise ConfigError(
                f"sensing.velocity {self.velocity!r} is unknown: choose one of "
                f"{', '.join(VELOCITY_SOURCES)}"
            )


@dataclasses.dataclass(frozen=True)
class Timing:
    """The loop's bus.

    Attributes:
        comm_time: one motor's command and reply on the CAN bus [s]; the loop sends to
            motor 1, waits for its reply, then to motor 2.
    """

    comm_time: float = 0.0

    def __post_init__(self) -> None:
        _non_negative(self, "comm_time")


@dataclasses.dataclass(frozen=True)
class TwinModel:
    """A calibrated description of the real robot (see the module docstring).

    Attributes:
        name: a label for tables.
        plant: the full rigid-body model, official keys (``MODEL_KEYS`` less ``tl``).
        actuation, sensing, timing: see their classes.
        uncertainty: one-sigma spread of fitted values, keyed ``plant.cf1``,
            ``actuation.lag``, ``sensing.measurement_delay`` ...
        source: free-form provenance (records, command, date), kept as written.
    """

    name: str = "model_1.0"
    plant: Mapping[str, float] = dataclasses.field(default_factory=lambda: dict(MODEL_1_0))
    actuation: Actuation = dataclasses.field(default_factory=Actuation)
    sensing: Sensing = dataclasses.field(default_factory=Sensing)
    timing: Timing = dataclasses.field(default_factory=Timing)
    uncertainty: Mapping[str, float] = dataclasses.field(default_factory=dict)
    source: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    def __post_init__(self) -> None:
        plant = dict(MODEL_1_0)
        unknown = sorted(set(self.plant) - set(_PLANT_KEYS))
        if unknown:
            raise ConfigError(
                f"plant: unknown key(s) {unknown}; valid keys: {', '.join(_PLANT_KEYS)}"
            )
        for k, v in self.plant.items():
            plant[k] = _number(v, f"plant.{k}")
        for k in ("m1", "m2", "l1", "l2", "I1", "I2", "gr", "g"):
            if not plant[k] > 0:
                raise ConfigError(f"plant.{k} must be positive, got {plant[k]!r}")
        object.__setattr__(self, "plant", plant)
        spread: dict[str, float] = {}
        for key, value in dict(self.uncertainty).items():
            self._locate(key)
            sigma = _number(value, f"uncertainty.{key}")
            if sigma < 0:
                raise ConfigError(f"uncertainty.{key} must be >= 0, got {sigma!r}")
            spread[key] = sigma
        object.__setattr__(self, "uncertainty", spread)
        object.__setattr__(self, "source", dict(self.source))

    def __hash__(self) -> int:
        return hash(self.to_yaml())

    # -- the physics ------------------------------------------------------------------
    def plant_params(self) -> m.ModelParams:
        """The plant for the simulator: both motors, [6, 6] N m (the loop's clip)."""
        return m.plant_params(dict(self.plant))

    def float_params(self) -> FloatParams:
        """``plant_params`` as slotted floats (for :func:`lagged_rk4_step`)."""
        return FloatParams(self.plant_params())

    # -- values by dotted name ----------------------------------------------------
    def _locate(self, key: str) -> tuple[str, str]:
        section, _, name = key.partition(".")
        if section == "plant" and name in _PLANT_KEYS:
            return section, name
        classes = {"actuation": Actuation, "sensing": Sensing, "timing": Timing}
        if section in classes and name in {f.name for f in dataclasses.fields(classes[section])}:
            if name in ("velocity", "torque_scale"):
                raise ConfigError(f"{key} is not a scalar and has no uncertainty")
            return section, name
        raise ConfigError(
            f"unknown twin parameter {key!r}: use plant.<{'|'.join(_PLANT_KEYS)}>, "
            "actuation.<transport_delay|lag>, sensing.<measurement_delay|...>, timing.comm_time"
        )

    def value(self, key: str) -> float:
        """The value of a dotted parameter name (``plant.cf1``, ``actuation.lag`` ...)."""
        section, name = self._locate(key)
        if section == "plant":
            return float(self.plant[name])
        return float(getattr(getattr(self, section), name))

    def replace(self, values: Mapping[str, float], name: str | None = None) -> TwinModel:
        """A copy with dotted parameters set (``{"plant.cf1": 0.1, "actuation.lag": 0.004}``)."""
        plant = dict(self.plant)
        parts: dict[str, dict[str, float]] = {"actuation": {}, "sensing": {}, "timing": {}}
        for key, v in values.items():
            section, field = self._locate(key)
            if section == "plant":
                plant[field] = float(v)
            else:
                parts[section][field] = float(v)
        return dataclasses.replace(
            self,
            name=self.name if name is None else name,
            plant=plant,
            actuation=dataclasses.replace(self.actuation, **parts["actuation"]),
            sensing=dataclasses.replace(self.sensing, **parts["sensing"]),
            timing=dataclasses.replace(self.timing, **parts["timing"]),
        )

    def draw(self, rng: np.random.Generator | int) -> TwinModel:
        """One draw from ``uncertainty``: independent normals, clipped at 0 from below."""
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        values = {
            key: max(0.0, self.value(key) + sigma * float(gen.standard_normal()))
            for key, sigma in sorted(self.uncertainty.items())
        }
        return self.replace(values, name=f"{self.name} (draw)")

    # -- files --------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """YAML-ready mapping, the layout :func:`load_twin` reads."""
        return {
            "name": self.name,
            "plant": {k: float(self.plant[k]) for k in _PLANT_KEYS},
            "actuation": _section_dict(self.actuation),
            "sensing": _section_dict(self.sensing),
            "timing": _section_dict(self.timing),
            "uncertainty": dict(self.uncertainty),
            "source": dict(self.source),
        }

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.to_dict(), sort_keys=False)

    def save(self, path: str | Path, *, force: bool = False) -> Path:
        """Write the YAML file; an existing file is kept unless ``force``."""
        path = Path(path)
        if path.exists() and not force:
            raise FileExistsError(f"{path} exists: pass force=True (--force) to replace it")
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.to_yaml(), encoding="utf-8")
        return path

    def describe(self) -> str:
        """One line for tables."""
        a, s = self.actuation, self.sensing
        return (
            f"{self.name}: cf {self.plant['cf1']:.3g}/{self.plant['cf2']:.3g} N m, "
            f"b {self.plant['b1']:.3g}/{self.plant['b2']:.3g}, Ir {self.plant['Ir']:.3g}; "
            f"torque after {1e3 * a.transport_delay:.2g} ms, lag {1e3 * a.lag:.2g} ms; "
            f"angles {1e3 * s.measurement_delay:.2g} ms old, velocity {s.velocity}"
        )


def _non_negative(obj: Any, *names: str) -> None:
    section = type(obj).__name__.lower()
    for name in names:
        value = _number(getattr(obj, name), f"{section}.{name}")
        if value < 0:
            raise ConfigError(f"{section}.{name} must be >= 0, got {value!r}")
        object.__setattr__(obj, name, value)


def _number(value: Any, where: str) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{where} must be a number, got {value!r}") from None
    if not math.isfinite(out):
        raise ConfigError(f"{where} must be finite, got {value!r}")
    return out


def _section_dict(obj: Any) -> dict[str, Any]:
    out = dataclasses.asdict(obj)
    return {k: list(v) if isinstance(v, tuple) else v for k, v in out.items()}


def _section(cls: type, raw: Any, name: str) -> Any:
    if raw is None:
        return cls()
    if not isinstance(raw, Mapping):
        raise ConfigError(f"{name} must be a mapping, got {raw!r}")
    fields = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(raw) - fields)
    if unknown:
        raise ConfigError(
            f"{name}: unknown key(s) {unknown}; valid keys: {', '.join(sorted(fields))}"
        )
    values = dict(raw)
    if "torque_scale" in values:
        ts = values["torque_scale"]
        values["torque_scale"] = (ts, ts) if isinstance(ts, (int, float)) else tuple(ts)
    return cls(**values)


def twin_from_dict(data: Mapping[str, Any], where: str = "twin") -> TwinModel:
    """Build a :class:`TwinModel` from the YAML layout (unknown keys are errors)."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{where}: expected a mapping at the top level")
    valid = ("name", "plant", "actuation", "sensing", "timing", "uncertainty", "source")
    unknown = sorted(set(data) - set(valid))
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {unknown}; valid keys: {', '.join(valid)}")
    try:
        return TwinModel(
            name=str(data.get("name", "twin")),
            plant=dict(data.get("plant") or {}),
            actuation=_section(Actuation, data.get("actuation"), "actuation"),
            sensing=_section(Sensing, data.get("sensing"), "sensing"),
            timing=_section(Timing, data.get("timing"), "timing"),
            uncertainty=dict(data.get("uncertainty") or {}),
            source=dict(data.get("source") or {}),
        )
    except ConfigError as err:
        raise ConfigError(f"{where}: {err}") from None


def available_twins() -> list[str]:
    """Names of the shipped twin configs (``configs/twin/*.yaml``)."""
    return (
        sorted(p.stem for p in TWIN_CONFIG_DIR.glob("*.yaml")) if TWIN_CONFIG_DIR.is_dir() else []
    )


def load_twin(source: str | Path) -> TwinModel:
    """A twin from a YAML file, or a shipped one by name (``pendubot``, ``acrobot``).

    The names ``model_1.0``, ``model_2.0`` and ``model_3.0`` are not files: use
    :func:`model_twin` with an official ``model_parameters.yml`` for those.
    """
    path = Path(source).expanduser()
    if not path.is_file():
        named = TWIN_CONFIG_DIR / f"{source}.yaml"
        if "/" in str(source) or not named.is_file():
            raise ConfigError(
                f"twin {str(source)!r} is neither a file nor a shipped twin "
                f"(available: {', '.join(available_twins()) or 'none'})"
            )
        path = named
    return twin_from_dict(read_yaml_file(path), where=str(path))


def model_twin(
    plant: Mapping[str, float],
    name: str,
    *,
    like: TwinModel | None = None,
) -> TwinModel:
    """A twin with another rigid-body model and the actuation and sensing of ``like``."""
    base = like or TwinModel()
    full = dict(MODEL_1_0)
    full.update({k: float(v) for k, v in plant.items() if k in _PLANT_KEYS})
    return dataclasses.replace(base, name=name, plant=full, uncertainty={})


def rk4_stage_step(
    p: Any, x: tuple[Any, Any, Any, Any], u0: Any, uh: Any, u1: Any, h: Any, xp: Any
) -> tuple[Any, Any, Any, Any]:
    """One RK4 step of ``model.xdot_terms`` with the torques ``u0``, ``uh``, ``u1`` (each a
    pair) at the stage times ``0, h/2, h``: the arithmetic of every lagged plant step
    (:func:`lagged_rk4_step`, :func:`lagged_rk4_step_array` and the JAX training
    environment), on floats (``xp=math``) or arrays (``np``, ``jax.numpy``)."""
    f = m.xdot_terms
    q1, q2, v1, v2 = x
    hh = 0.5 * h
    a1, a2, a3, a4 = f(p, q1, q2, v1, v2, u0[0], u0[1], xp)
    b1, b2, b3, b4 = f(p, q1 + hh * a1, q2 + hh * a2, v1 + hh * a3, v2 + hh * a4, uh[0], uh[1], xp)
    c1, c2, c3, c4 = f(p, q1 + hh * b1, q2 + hh * b2, v1 + hh * b3, v2 + hh * b4, uh[0], uh[1], xp)
    d1, d2, d3, d4 = f(p, q1 + h * c1, q2 + h * c2, v1 + h * c3, v2 + h * c4, u1[0], u1[1], xp)
    return (
        q1 + h * ((a1 + 2.0 * (b1 + c1) + d1) / 6.0),
        q2 + h * ((a2 + 2.0 * (b2 + c2) + d2) / 6.0),
        v1 + h * ((a3 + 2.0 * (b3 + c3) + d3) / 6.0),
        v2 + h * ((a4 + 2.0 * (b4 + c4) + d4) / 6.0),
    )


def lagged_rk4_step(
    p: FloatParams,
    x: Sequence[float],
    tau: Sequence[float],
    target: Sequence[float],
    lag: float,
    h: float,
) -> tuple[tuple[float, float, float, float], tuple[float, float]]:
    """One RK4 step of the plant whose torque follows ``target`` with a first-order lag.

    Over the step the applied torque is the exact solution of ``lag dtau/dt = target -
    tau`` with ``target`` constant, ``tau(s) = target + (tau0 - target) exp(-s / lag)``,
    evaluated at the RK4 stage times ``0, h/2, h``; ``lag = 0`` applies ``target`` at once.

    Args:
        p: plant parameters as floats.
        x: ``(q1, q2, dq1, dq2)`` at the start of the step.
        tau: applied torques at the start of the step [N m].
        target: torque the motors move toward over the step [N m].
        lag: time constant [s].
        h: step [s].

    Returns:
        ``(x_next, tau_next)``.
    """
    t1, t2 = float(target[0]), float(target[1])
    if lag > 0.0:
        e_half = math.exp(-0.5 * h / lag)
        e_full = e_half * e_half
        d1, d2 = tau[0] - t1, tau[1] - t2
        u0 = (tau[0], tau[1])
        uh = (t1 + d1 * e_half, t2 + d2 * e_half)
        u1 = (t1 + d1 * e_full, t2 + d2 * e_full)
    else:
        u0 = uh = u1 = (t1, t2)
    x_next = rk4_stage_step(p, tuple(x), u0, uh, u1, h, math)
    return x_next, u1


def quantise(value: float, quantum: float) -> float:
    """``value`` as the motor driver reports it: on the grid ``quantum (k + 1/2)``.

    The driver maps a range ``[-R, R]`` onto the integers ``0 ... 2^bits - 1`` by
    truncation, so ``R / quantum`` is a half-integer and the reported values are odd
    multiples of ``quantum / 2`` (the IROS 2024 records: a resting joint reads
    +-1.9e-4 rad, a resting velocity 5.5e-3 rad/s). ``quantum = 0``: unchanged.
    """
    if quantum <= 0.0:
        return value
    return quantum * (math.floor(value / quantum + 0.5) - 0.5)


# ---------------------------------------------------------------------------
# Array forms (NumPy): many windows or runs at once, the same arithmetic as above.
# ---------------------------------------------------------------------------


def lagged_rk4_step_array(
    p: m.ModelParams,
    x: np.ndarray,
    tau: np.ndarray,
    target: np.ndarray,
    lag: float,
    h: np.ndarray | float,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`lagged_rk4_step` on arrays: ``x (..., 4)``, ``tau, target (..., 2)``, ``h (...)``.

    ``p`` holds floats (or arrays that broadcast against ``x[..., 0]``); the physics is
    ``model.xdot_terms`` with ``xp=np``, the torque the exact first-order response at the
    stage times ``0, h/2, h`` as in the scalar step. Returns ``(x_next, tau_next)``.
    """
    x = np.asarray(x, dtype=np.float64)
    tau = np.asarray(tau, dtype=np.float64)
    target = np.asarray(target, dtype=np.float64)
    h = np.asarray(h, dtype=np.float64)
    t1, t2 = target[..., 0], target[..., 1]
    if lag > 0.0:
        e_half = np.exp(-0.5 * h / lag)
        e_full = e_half * e_half
        d1, d2 = tau[..., 0] - t1, tau[..., 1] - t2
        u0 = (tau[..., 0], tau[..., 1])
        uh = (t1 + d1 * e_half, t2 + d2 * e_half)
        u1 = (t1 + d1 * e_full, t2 + d2 * e_full)
    else:
        u0 = uh = u1 = (t1, t2)
    xs = (x[..., 0], x[..., 1], x[..., 2], x[..., 3])
    x_next = np.stack(rk4_stage_step(p, xs, u0, uh, u1, h, np), axis=-1)
    return x_next, np.stack(u1, axis=-1) * np.ones_like(tau)


def quantise_array(value: np.ndarray, quantum: float) -> np.ndarray:
    """:func:`quantise` on arrays (the driver grid, odd multiples of ``quantum / 2``)."""
    value = np.asarray(value, dtype=np.float64)
    if quantum <= 0.0:
        return value
    return quantum * (np.floor(value / quantum + 0.5) - 0.5)
