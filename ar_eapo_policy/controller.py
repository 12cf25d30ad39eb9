"""AR-EAPO as a RealAIGym controller, and its registry factories ``ar-eapo`` and
``ar-eapo-hardware``.

``ArEapoController`` follows the official ``AbstractController`` API: the harness
calls ``get_control_output(x, t)``, the perturbation wrapper
``get_control_output_(x, t)``, which returns the policy's deterministic torques
``(2,)`` [Nm] (a 1-D policy: the passive joint exactly 0; a 2-D hardware policy:
both joints, the passive one within ``passive_torque_limit``).

``make_ar_eapo_controller`` builds it for ``scripts/simulate.py --controller
ar-eapo [--policy PATH] [--config FILE] [--set key=value ...]``;
``make_ar_eapo_hardware_controller`` for ``--controller ar-eapo-hardware``, the
ICRA 2025 hardware entry (upstream ``experiments/icra_2025/con_ar_eapo_<robot>.py``)
as deployed. The two differ in three things only: ``ar-eapo-hardware`` defaults to
the official hardware policy (:func:`default_hardware_policy_path`), refuses a
policy with a 1-D action (run those with ``ar-eapo``), and writes its own name in
the settings. Given the hardware files (recognised by SHA-256,
:data:`ar_eapo_policy.loader.KNOWN_POLICY_FILES`), ``ar-eapo`` picks up the same
deployed settings. Settings, first found wins:

* ``policy``: the ``policy`` argument (``--policy``), an override
  ``policy=PATH``, the config's ``policy``, else the project's own policy in
  ``ar_eapo_policy/models/<robot>/`` (:func:`default_policy_path`);
* ``vmax`` [rad/s]: override, config, the ``max_velocity`` the project's trainer
  recorded beside the policy, the velocity scale upstream runs a recognised
  official file with (:data:`ar_eapo_policy.loader.KNOWN_POLICY_FILES`: 30 for the
  V3 policies, 20 for the older IROS 2024 ``AR_EAPO`` ones, 25 / 20 for the ICRA
  2025 hardware ones of the pendubot / acrobot), else 30 (what the official
  simulation stage used for the V3 policies) with a warning for an unrecognised
  official-format file (an unrecognised 2-D one: the hardware entry's value for
  the robot, with a warning). An explicit vmax other than the one a recognised
  official file is run with also warns. ``controller.vmax_source`` says where the
  value came from, and ``save_`` writes it as a comment;
* ``torque_limit`` [Nm]: override, config, the trainer's ``max_torque``, else 6
  (the actuated joint; upstream's ``max_torque``);
* ``passive_torque_limit`` [Nm]: 2-D policies only, the limit of the action on the
  passive joint (upstream's ``torque_compensation``): override, config, the
  ``passive_torque`` the project's trainer recorded beside a 2-D policy of its own
  (scheme ``twin_icra2025``), else 0.5 (the hardware entry's); a positive value for a
  1-D policy is an error;
* ``filter``: ``lowpass`` or ``none``, the measurement filter of upstream's
  ``lowpass_filter``, with ``filter_alpha`` (4 weights of the new sample),
  ``filter_x0`` (the state it starts from) and ``filter_velocity_cut`` [rad/s]
  (velocities below it in magnitude are set to 0 first; <= 0: no cut): override,
  config, else the hardware entry's filter (:data:`DEPLOYED_LOWPASS`: alpha [1, 1,
  0.2, 0.2], x0 zeros, cut 0.1) for an official 2-D policy and none for a 1-D one or
  a 2-D one of the project's trainer (trained without a filter). It is
  applied where upstream's ``AbstractController`` applies its filter, in
  ``get_control_output``, and reset by ``init()`` and ``reset()``. The official
  perturbation wrapper (``GlobalPolicyTestingControllerV2``, and this project's
  copy of it) calls only the inner ``get_control_output_``, so under it the inner
  filter is bypassed, as upstream's was in the ICRA 2025 score run
  (``experiments/icra_2025/leaderboard_score_run.py`` hands the wrapper to the
  hardware loop); the filter acts only where the controller is called directly;
* ``controller_dt`` [s]: the period the entry runs at (the controller does not use
  it; hardware protocols and ``con_*.py`` files read ``controller.controller_dt``):
  override, config, the ``dt`` a 2-D policy of the project's trainer was trained at,
  else 0.002 (the hardware entry's) for a 2-D policy and unset for a 1-D one;
* ``dtype``: ``float32`` (default: the arithmetic of the upstream controller that
  runs the file, which the official harness's per-seed results depend on: SB3's
  torch float32 for a 1-D policy, the ``NumbaJITController``'s float32 for a 2-D
  one) or ``float64`` (the exact NumPy actor), see :mod:`ar_eapo_policy.policy`;
* ``trust_pickles``: ``false`` (default: the zip's pickles are never decoded) or
  ``true`` (SB3 decodes them, which runs any code they hold: trusted files only).

``settings()`` records all of them, and ``known_policy`` (which official file the
policy is, if recognised), so a run's fingerprint changes with each. For a 1-D
policy without a filter or ``controller_dt`` the new keys are left out, so its
settings (and its runs' fingerprints) are those of earlier versions.

The config is a small YAML with the keys of :data:`CONFIG_KEYS`, the same file
``save_`` writes (relative paths in it are relative to the file's folder);
``configs/ar_eapo_hardware_<robot>.yaml`` spell out the hardware entry's settings.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ar_eapo_policy.loader import (
    HARDWARE_ACTION_DIM,
    HARDWARE_VMAX,
    MODEL_FILE,
    VEC_NORMALIZE_FILE,
    PolicyFileError,
    load_policy,
)
from ar_eapo_policy.policy import (
    DEFAULT_TORQUE_LIMIT,
    V3_SIMULATION_VMAX,
    ArEapoPolicy,
    check_dtype,
    check_robot,
    check_torque_limit,
    check_vmax,
)
from vimppi_controller.abstract_controller import AbstractController
from vimppi_controller.config import ConfigError, read_yaml_file

#: Folder of the project's own trained policies, one sub-folder per robot.
MODELS_DIR = Path(__file__).resolve().parent / "models"
#: Folder of the official ICRA 2025 hardware policies beside a checkout
#: (``../shared/models/ar_eapo_hardware/<robot>``), the default of ``ar-eapo-hardware``.
HARDWARE_MODELS_DIR = Path(__file__).resolve().parents[2] / "shared" / "models" / "ar_eapo_hardware"
#: File written by ``ArEapoController.save_`` (readable back as ``config``).
SETTINGS_FILE = "ar_eapo_controller.yaml"
#: Registry names of the factories of this module.
NAME = "ar-eapo"
HARDWARE_NAME = "ar-eapo-hardware"
#: Keys an override ``key=value`` may set.
OVERRIDE_KEYS: tuple[str, ...] = (
    "policy",
    "vec_normalize",
    "vmax",
    "torque_limit",
    "passive_torque_limit",
    "dtype",
    "trust_pickles",
    "filter",
    "filter_alpha",
    "filter_x0",
    "filter_velocity_cut",
    "controller_dt",
)
#: Keys of an AR-EAPO controller config (and of the file ``save_`` writes).
CONFIG_KEYS: tuple[str, ...] = ("controller", "robot", *OVERRIDE_KEYS, "known_policy")
#: Arithmetic of the ``ar-eapo`` controller unless set: upstream's (float32).
DEFAULT_DTYPE = "float32"
#: Measurement filters (the ``filter`` setting).
FILTERS: tuple[str, ...] = ("none", "lowpass")
#: Period of the ICRA 2025 hardware entry [s] (``dt`` of its ``con_ar_eapo_<robot>.py``).
HARDWARE_CONTROLLER_DT = 0.002
_FILTER_KEYS = ("filter_alpha", "filter_x0", "filter_velocity_cut")

_UPRIGHT = np.array([np.pi, 0.0, 0.0, 0.0])


def default_policy_path(robot: str) -> Path:
    """Folder of the project's own policy for ``robot``: ``ar_eapo_policy/models/<robot>``."""
    return MODELS_DIR / check_robot(robot)


def shipped_policies() -> tuple[str, ...]:
    """Names of the policies the package ships: the folders under :data:`MODELS_DIR`."""
    if not MODELS_DIR.is_dir():
        return ()
    return tuple(sorted(p.name for p in MODELS_DIR.iterdir() if (p / MODEL_FILE).is_file()))


def resolve_policy_path(policy: str | Path) -> Path:
    """A policy given by path, or by the name of a folder the package ships.

    A bare name that is not a path here (``pendubot_twin``) names
    ``ar_eapo_policy/models/<name>`` (:func:`shipped_policies`), so a config can point
    at a shipped policy in a non-editable install too; anything else is a path.
    """
    path = Path(str(policy)).expanduser()
    if not path.exists() and len(path.parts) == 1 and path.name in shipped_policies():
        return MODELS_DIR / path.name
    return path


def default_hardware_policy_path(robot: str) -> Path:
    """Folder of the official ICRA 2025 hardware policy for ``robot`` beside a checkout:
    ``../shared/models/ar_eapo_hardware/<robot>`` (:data:`HARDWARE_MODELS_DIR`)."""
    return HARDWARE_MODELS_DIR / check_robot(robot)


def _four_floats(key: str, value: Any) -> tuple[float, float, float, float]:
    if isinstance(value, str):  # an override: "[1, 1, 0.2, 0.2]" or "1,1,0.2,0.2"
        text = value.strip()
        value = yaml.safe_load(text if text.startswith("[") else f"[{text}]")
    try:
        items = [float(v) for v in value]
    except (TypeError, ValueError):
        raise ValueError(f"{key} must be 4 numbers [q1, q2, dq1, dq2], got {value!r}") from None
    if len(items) != 4 or not all(math.isfinite(v) for v in items):
        raise ValueError(f"{key} must be 4 finite numbers [q1, q2, dq1, dq2], got {value!r}")
    return items[0], items[1], items[2], items[3]


@dataclass(frozen=True)
class LowpassFilter:
    """Settings of upstream's ``lowpass_filter`` (``double_pendulum.filter.lowpass``).

    Per call, on a state ``x`` ``(4,)`` [rad, rad, rad/s, rad/s]: velocities with
    ``|dq| < velocity_cut`` are set to 0 (no cut when ``velocity_cut <= 0``), then
    ``y = (1 - alpha) * y_prev + alpha * x``, starting from ``y_prev = x0``. Alpha 1
    passes a component through; the hardware entry's :data:`DEPLOYED_LOWPASS`
    passes the angles and smooths the velocities with weight 0.2 on the new sample.
    """

    alpha: tuple[float, float, float, float] = (1.0, 1.0, 0.2, 0.2)
    x0: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    velocity_cut: float = 0.1

    def __post_init__(self) -> None:
        alpha = _four_floats("filter_alpha", self.alpha)
        if not all(0.0 <= a <= 1.0 for a in alpha):
            raise ValueError(
                f"filter_alpha must lie in [0, 1] (the weight of the new sample; 1 passes "
                f"it through), got {list(alpha)}"
            )
        try:
            cut = float(self.velocity_cut)
        except (TypeError, ValueError):
            raise ValueError(
                f"filter_velocity_cut must be a number of rad/s, got {self.velocity_cut!r}"
            ) from None
        if not math.isfinite(cut):
            raise ValueError(f"filter_velocity_cut must be finite, got {self.velocity_cut!r}")
        object.__setattr__(self, "alpha", alpha)
        object.__setattr__(self, "x0", _four_floats("filter_x0", self.x0))
        object.__setattr__(self, "velocity_cut", cut)

    def settings(self) -> dict[str, Any]:
        """``filter``, ``filter_alpha``, ``filter_x0``, ``filter_velocity_cut`` (for YAML)."""
        return {
            "filter": "lowpass",
            "filter_alpha": list(self.alpha),
            "filter_x0": list(self.x0),
            "filter_velocity_cut": self.velocity_cut,
        }


#: The ICRA 2025 hardware entry's filter: ``lowpass_filter(alpha=[1.0, 1.0, 0.2, 0.2],
#: x0=[0.0, 0.0, 0.0, 0.0], filt_velocity_cut=0.1)``.
DEPLOYED_LOWPASS = LowpassFilter()


class ArEapoController(AbstractController):  # type: ignore[misc, valid-type]
    """The deterministic AR-EAPO policy as a controller.

    Args:
        policy: a loaded :class:`ArEapoPolicy` (robot, vmax, torque limits and
            arithmetic included).
        vmax_source: where ``policy.vmax`` came from, in words (``save_`` writes it
            as a comment; not a setting).
        lowpass: the measurement filter applied in ``get_control_output`` (where
            upstream's ``AbstractController`` applies its filter), ``None`` for none.
            ``get_control_output_``, which the official perturbation wrapper calls,
            never filters: under that wrapper the filter is bypassed, as upstream's
            was in the ICRA 2025 score runs.
        controller_dt: the period [s] the entry runs at, for the harness and
            ``con_*.py`` files (``None``: not set); the controller does not use it.
        name: the registry name written in ``settings()`` (``"ar-eapo"`` or
            ``"ar-eapo-hardware"``).
    """

    def __init__(
        self,
        policy: ArEapoPolicy,
        vmax_source: str = "given",
        *,
        lowpass: LowpassFilter | None = None,
        controller_dt: float | None = None,
        name: str = NAME,
    ) -> None:
        super().__init__()
        if name not in (NAME, HARDWARE_NAME):
            raise ValueError(f"name must be {NAME!r} or {HARDWARE_NAME!r}, got {name!r}")
        self.policy = policy
        self.robot = policy.robot
        self.goal = _UPRIGHT.copy()
        self.vmax_source = vmax_source
        self.lowpass = lowpass
        self.controller_dt = None if controller_dt is None else _check_dt(controller_dt)
        self.registry_name = name
        self._lowpass_state = self._filter_start()

    @classmethod
    def from_path(
        cls,
        path: str | Path,
        robot: str,
        *,
        vmax: float,
        torque_limit: float = DEFAULT_TORQUE_LIMIT,
        passive_torque_limit: float | None = None,
        dtype: str = DEFAULT_DTYPE,
        lowpass: LowpassFilter | None = None,
        controller_dt: float | None = None,
    ) -> ArEapoController:
        """Controller of the policy at ``path`` (folder or ``model.zip``), settings as given
        (no deployed defaults: use the registry factories for those)."""
        policy = ArEapoPolicy.from_path(
            path,
            robot,
            vmax=vmax,
            torque_limit=torque_limit,
            passive_torque_limit=passive_torque_limit,
            dtype=dtype,
        )
        return cls(policy, vmax_source="given", lowpass=lowpass, controller_dt=controller_dt)

    @property
    def hardware_period(self) -> float:
        """The period [s] this controller runs at on the robot: ``controller_dt`` when
        set, else :data:`HARDWARE_CONTROLLER_DT` (2 ms: the ICRA 2025 entry's ``dt``, and
        the 2.00 ms median period of the IROS 2024 AR-EAPO logs). Read by the twin's
        hardware loop; not a setting (``settings()`` holds ``controller_dt`` only)."""
        return HARDWARE_CONTROLLER_DT if self.controller_dt is None else self.controller_dt

    def get_control_output(self, x: Any, t: float | None = None) -> np.ndarray:
        """The harness's call: the measurement filter (if set), then the base class's
        ``get_control_output`` (its own filter, ``get_control_output_``, compensation, logs)."""
        if self.lowpass is not None:
            x = self.filter_state(x)
        return super().get_control_output(x, t)

    def filter_state(self, x: Any) -> np.ndarray:
        """One step of the measurement filter on ``x`` ``(4,)``: the filtered state ``(4,)``.

        Upstream's ``lowpass_filter`` arithmetic (see :class:`LowpassFilter`); the
        identity when no filter is set. Advances the filter's state.
        """
        x = _check_state(x)
        f = self.lowpass
        if f is None:
            return x
        y = np.array(x, dtype=np.float64)
        if f.velocity_cut > 0.0:
            y[2:] = np.where(np.abs(y[2:]) < f.velocity_cut, 0.0, y[2:])
        alpha = np.asarray(f.alpha)
        y = (1.0 - alpha) * self._lowpass_state + alpha * y
        self._lowpass_state = y
        return y.copy()

    def _filter_start(self) -> np.ndarray:
        return np.zeros(4) if self.lowpass is None else np.asarray(self.lowpass.x0, dtype=float)

    def get_control_output_(self, x: Any, t: float | None = None) -> np.ndarray:
        """Torques ``(2,)`` [Nm] at state ``x`` ``(4,)`` [rad, rad, rad/s, rad/s]; ``t`` unused.

        Unfiltered (the filter lives in ``get_control_output``)."""
        return self.policy(_check_state(x))

    def init(self) -> None:
        """Restart the measurement filter from ``x0``, then the base class's ``init``."""
        self._lowpass_state = self._filter_start()
        super().init()

    def reset(self) -> None:
        """Restart the measurement filter from ``x0``, then the base class's ``reset``."""
        self._lowpass_state = self._filter_start()
        super().reset()

    def init_(self) -> None:
        """One call at rest, so the first real call costs what every other does."""
        self.policy(np.zeros(4))

    def set_goal(self, x: Any) -> None:
        """Accept only the upright goal ``[pi, 0, 0, 0]`` (modulo 2 pi), the policy's only goal."""
        goal = np.asarray(x, dtype=np.float64).reshape(-1)
        if goal.shape != (4,):
            raise ValueError(f"goal must have 4 entries [q1, q2, dq1, dq2], got shape {goal.shape}")
        angles = np.mod(goal[:2] - _UPRIGHT[:2] + np.pi, 2.0 * np.pi) - np.pi
        if not (np.allclose(angles, 0.0, atol=1e-9) and np.allclose(goal[2:], 0.0, atol=1e-9)):
            raise ValueError(
                f"an AR-EAPO policy swings up to the upright goal [pi, 0, 0, 0] only, got {goal}"
            )
        self.goal = goal

    def reset_(self) -> None:
        """Nothing to reset: the policy has no state."""

    def settings(self) -> dict[str, Any]:
        """The controller's settings, as ``save_`` writes them.

        ``filter`` (and its parameters) is written for a 2-D policy, whose default is
        the deployed filter, and whenever a filter is set; ``controller_dt`` when set.
        """
        out: dict[str, Any] = {"controller": self.registry_name, **self.policy.settings()}
        known = out.pop("known_policy")
        if self.lowpass is not None:
            out.update(self.lowpass.settings())
        elif self.policy.action_dim != 1:
            out["filter"] = "none"
        if self.controller_dt is not None:
            out["controller_dt"] = self.controller_dt
        out["known_policy"] = known
        return out

    def save_(self, save_dir: str | Path) -> None:
        """Write ``ar_eapo_controller.yaml`` (the settings; where vmax came from as a comment)."""
        path = Path(save_dir) / SETTINGS_FILE
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w") as f:
            f.write(f"# vmax {self.policy.vmax:g} rad/s: {self.vmax_source}\n")
            yaml.safe_dump(self.settings(), f, sort_keys=False)

    def __repr__(self) -> str:
        extra = "" if self.lowpass is None else f", {self.lowpass}"
        return f"ArEapoController({self.policy!r}{extra})"


def _check_state(x: Any) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    if x.shape != (4,):
        raise ValueError(f"state must have shape (4,) [q1, q2, dq1, dq2], got {x.shape}")
    if not np.isfinite(x).all():
        raise ValueError(f"non-finite state {x}: the simulation diverged before this call")
    return x


def _check_dt(value: Any) -> float:
    try:
        dt = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"controller_dt must be a number of seconds, got {value!r}") from None
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(
            f"controller_dt must be finite and > 0 s, got {value!r} (the hardware entry ran "
            f"at {HARDWARE_CONTROLLER_DT})"
        )
    return dt


def _read_config(config: str | Path, name: str = NAME) -> dict[str, Any]:
    path = Path(config).expanduser()
    if not path.is_file():
        raise FileNotFoundError(
            f"AR-EAPO controller config {path} does not exist: write a YAML with keys "
            f"{', '.join(CONFIG_KEYS)} (the file ArEapoController.save_ writes is one)"
        )
    data = read_yaml_file(path) or {}  # bad syntax: a ConfigError with file and line
    if not isinstance(data, dict):
        raise ConfigError(f"{path} must hold a mapping with keys {', '.join(CONFIG_KEYS)}")
    unknown = sorted(set(data) - set(CONFIG_KEYS))
    if unknown:
        raise ConfigError(
            f"unknown key(s) {unknown} in {path}: valid keys are {', '.join(CONFIG_KEYS)}"
        )
    if data.get("controller", name) != name:
        raise ConfigError(
            f"{path} configures controller {data['controller']!r}, not {name!r}: build it "
            f"with --controller {data['controller']}, or change its 'controller' key"
        )
    for key in ("policy", "vec_normalize"):
        if data.get(key) is not None:
            p = Path(str(data[key])).expanduser()
            data[key] = p if p.is_absolute() else path.parent / p
    return data


def _parse_overrides(overrides: Sequence[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for item in overrides:
        key, sep, value = str(item).partition("=")
        key = key.strip()
        if not sep or not key:
            raise ConfigError(
                f"override {item!r} is not key=value: the AR-EAPO controller takes "
                f"{', '.join(k + '=...' for k in OVERRIDE_KEYS)}"
            )
        if key not in OVERRIDE_KEYS:
            raise ConfigError(
                f"unknown override {key!r} for the AR-EAPO controller: valid keys are "
                f"{', '.join(OVERRIDE_KEYS)}"
            )
        out[key] = value.strip()
    return out


def _parse_bool(key: str, value: Any) -> bool:
    if isinstance(value, bool):
        return value
    text = str(value).strip().lower()
    if text in ("true", "yes", "1", "on"):
        return True
    if text in ("false", "no", "0", "off"):
        return False
    raise ValueError(f"{key} must be true or false, got {value!r}")


def _resolve_vmax(settings: dict[str, Any], loaded: Any, robot: str) -> tuple[float, str]:
    """``(vmax, where it came from)``; warns where the value is a guess or looks wrong."""
    known = loaded.known
    if "vmax" in settings:
        vmax = check_vmax(settings["vmax"])
        if known is not None and vmax != known.vmax:
            warnings.warn(
                f"vmax {vmax:g} rad/s for {loaded.model_path}: this is {known.describe()}; "
                f"set vmax={known.vmax:g} to run it as upstream does",
                UserWarning,
                stacklevel=3,
            )
        return vmax, "set explicitly"
    if "max_velocity" in loaded.training:
        cfg = loaded.training["config_path"]
        return check_vmax(loaded.training["max_velocity"]), f"max_velocity of {cfg}"
    if known is not None:
        return known.vmax, known.describe()
    if loaded.actor.action_dim == HARDWARE_ACTION_DIM:
        vmax = HARDWARE_VMAX[robot]
        warnings.warn(
            f"{loaded.model_path} is an official-format AR-EAPO policy with a 2-D action "
            f"that this project does not recognise, and the file stores no velocity scale: "
            f"using vmax {vmax:g} rad/s (what the ICRA 2025 hardware entry ran its "
            f"{robot} policy at). Set vmax=... explicitly to silence this",
            UserWarning,
            stacklevel=3,
        )
        return vmax, f"default (unrecognised 2-D official file: the hardware {robot} value)"
    if loaded.file_format == "official":
        warnings.warn(
            f"{loaded.model_path} is an official-format AR-EAPO policy this project does not "
            f"recognise, and the file stores no velocity scale: using vmax "
            f"{V3_SIMULATION_VMAX:g} rad/s (the V3 policies' simulation stage; the older "
            f"IROS 2024 policies need 20). Set vmax=... explicitly to silence this",
            UserWarning,
            stacklevel=3,
        )
        return V3_SIMULATION_VMAX, "default (unrecognised official file: the V3 value)"
    return V3_SIMULATION_VMAX, "default (the V3 policies' simulation-stage value)"


def _missing_own_policy(robot: str, folder: Path, error: Exception) -> PolicyFileError:
    return PolicyFileError(
        f"the project's own AR-EAPO policy for the {robot} is not available yet: "
        f"expected {folder / MODEL_FILE} and {folder / VEC_NORMALIZE_FILE} ({error}). "
        f"Pass a policy instead, e.g. the official one: --policy /path/to/official/{robot} "
        f"(a folder with {MODEL_FILE} and {VEC_NORMALIZE_FILE}, such as the upstream "
        f"data/policies/design_C.1/model_1.1/{robot}/V3_AR_EAPO), or train one with "
        f"python scripts/train_ar_eapo.py --config configs/ar_eapo_{robot}.yaml --out DIR"
    )


def _missing_hardware_policy(robot: str, folder: Path, error: Exception) -> PolicyFileError:
    return PolicyFileError(
        f"the official ICRA 2025 hardware AR-EAPO policy for the {robot} is not at "
        f"{folder} ({error}). Pass it: --policy /path/to/double_pendulum/data/policies/"
        f"design_C.1/model_1.0/{robot}/V3_AR_EAPO (a folder with {MODEL_FILE} and "
        f"{VEC_NORMALIZE_FILE})"
    )


def _resolve_filter(settings: dict[str, Any], deployed: bool) -> LowpassFilter | None:
    """The ``filter`` setting and its parameters; the default is the hardware entry's
    lowpass filter where ``deployed`` (an official 2-D policy), else none."""
    given = {k: settings[k] for k in _FILTER_KEYS if settings.get(k) is not None}
    name = settings.get("filter")
    if name is None or (isinstance(name, str) and name.strip().lower() in ("", "null", "~")):
        name = "lowpass" if deployed or given else "none"
    name = str(name).strip().lower()
    if name not in FILTERS:
        raise ValueError(
            f"filter must be one of {', '.join(FILTERS)}, got {settings.get('filter')!r} "
            "(lowpass: upstream's lowpass_filter, the hardware entry's)"
        )
    if name == "none":
        if given:
            raise ValueError(
                f"{', '.join(sorted(given))} set with filter none: they configure the lowpass "
                "filter; set filter=lowpass or drop them"
            )
        return None
    d = DEPLOYED_LOWPASS
    return LowpassFilter(
        alpha=given.get("filter_alpha", d.alpha),
        x0=given.get("filter_x0", d.x0),
        velocity_cut=given.get("filter_velocity_cut", d.velocity_cut),
    )


def make_ar_eapo_controller(
    robot: str,
    *,
    config: str | Path | None = None,
    overrides: Sequence[str] = (),
    policy: str | Path | None = None,
    seed: int | None = None,
) -> ArEapoController:
    """Registry factory of ``ar-eapo`` (see the module docstring for the settings).

    ``policy``: default the project's own (:func:`default_policy_path`). ``seed``
    is accepted for the common factory signature and unused: the deterministic
    policy draws no random numbers. Returns a controller with the upright goal
    set; ``init()`` not yet called.
    """
    return _make(NAME, robot, config=config, overrides=overrides, policy=policy, seed=seed)


def make_ar_eapo_hardware_controller(
    robot: str,
    *,
    config: str | Path | None = None,
    overrides: Sequence[str] = (),
    policy: str | Path | None = None,
    seed: int | None = None,
) -> ArEapoController:
    """Registry factory of ``ar-eapo-hardware``: the ICRA 2025 hardware AR-EAPO entry.

    As deployed by upstream's ``experiments/icra_2025/con_ar_eapo_<robot>.py``:
    the 2-D hardware policy (``policy``: default
    :func:`default_hardware_policy_path`), vmax 25 (pendubot) / 20 (acrobot),
    limits 6 N m on the actuated joint and 0.5 on the passive one, float32 as
    ``NumbaJITController`` computes it, the lowpass filter (alpha [1, 1, 0.2, 0.2],
    x0 zeros, velocity cut 0.1) in ``get_control_output``, ``controller_dt``
    0.002 s. ``config``, ``overrides``: the keys of :data:`CONFIG_KEYS` /
    :data:`OVERRIDE_KEYS`, as for ``ar-eapo``. A policy with a 1-D action is
    refused (run it with ``ar-eapo``). ``seed`` is unused.
    """
    return _make(HARDWARE_NAME, robot, config=config, overrides=overrides, policy=policy, seed=seed)


def _make(
    name: str,
    robot: str,
    *,
    config: str | Path | None,
    overrides: Sequence[str],
    policy: str | Path | None,
    seed: int | None,
) -> ArEapoController:
    check_robot(robot)
    if seed is not None and not isinstance(seed, (int, np.integer)):
        raise ValueError(f"seed must be an integer or None, got {seed!r}")
    settings: dict[str, Any] = _read_config(config, name) if config is not None else {}
    if settings.get("robot") not in (None, robot):
        raise ConfigError(
            f"config {config} is for the {settings['robot']}, not the {robot}: use the "
            f"{robot}'s config or drop its 'robot' key"
        )
    settings.update(_parse_overrides(overrides))
    if policy is not None:
        settings["policy"] = policy

    own = settings.get("policy") is None
    default_path = default_hardware_policy_path if name == HARDWARE_NAME else default_policy_path
    path = default_path(robot) if own else resolve_policy_path(settings["policy"])
    vec_normalize = settings.get("vec_normalize")
    try:
        dtype = check_dtype(settings.get("dtype", DEFAULT_DTYPE))
        trust = _parse_bool("trust_pickles", settings.get("trust_pickles", False))
    except ValueError as err:  # a setting of the config or the overrides
        raise ConfigError(str(err)) from None
    try:
        loaded = load_policy(path, vec_normalize=vec_normalize, trust_pickles=trust)
    except PolicyFileError as e:
        if own and not (path / MODEL_FILE).is_file():
            missing = _missing_hardware_policy if name == HARDWARE_NAME else _missing_own_policy
            raise missing(robot, path, e) from e
        if not path.exists() and len(path.parts) == 1:
            raise PolicyFileError(
                f"{e}; nor is {str(path)!r} a policy the package ships (its names: "
                f"{', '.join(shipped_policies()) or 'none'})"
            ) from e
        raise
    action_dim = loaded.actor.action_dim
    if name == HARDWARE_NAME and action_dim != HARDWARE_ACTION_DIM:
        raise PolicyFileError(
            f"{HARDWARE_NAME} runs the ICRA 2025 hardware policies, whose action has "
            f"{HARDWARE_ACTION_DIM} values (one torque per joint); {loaded.model_path} has a "
            f"{action_dim}-D action (the actuated joint only): run it with --controller "
            f"{NAME}, or pass the hardware policy (data/policies/design_C.1/model_1.0/"
            f"{robot}/V3_AR_EAPO upstream)"
        )

    trained_for = loaded.training.get("robot")
    if trained_for is not None and trained_for != robot:
        raise PolicyFileError(
            f"the policy {loaded.model_path} was trained for the {trained_for} "
            f"(its {loaded.training['config_path'].name} says so), not the {robot}: "
            f"pass the {robot}'s policy"
        )
    if loaded.known is not None and loaded.known.robot != robot:
        raise PolicyFileError(
            f"the policy {loaded.model_path} is {loaded.known.describe()}, not a policy for "
            f"the {robot}: pass the {robot}'s policy"
        )
    torque_limit = settings.get(
        "torque_limit", loaded.training.get("max_torque", DEFAULT_TORQUE_LIMIT)
    )
    passive = settings.get("passive_torque_limit")
    # a 2-D policy of the project's trainer runs at the period it was trained at, without
    # the hardware entry's filter (its training environment had none)
    trained_2d = action_dim != 1 and "scheme" in loaded.training
    default_dt = loaded.training.get("dt", HARDWARE_CONTROLLER_DT) if action_dim != 1 else None
    dt = settings.get("controller_dt", default_dt)
    try:
        vmax, vmax_source = _resolve_vmax(settings, loaded, robot)
        torque_limit = check_torque_limit(torque_limit)
        if passive is not None:
            passive = check_torque_limit(passive, "passive_torque_limit")
        lowpass = _resolve_filter(settings, action_dim != 1 and not trained_2d)
        dt = None if dt is None else _check_dt(dt)
        actor = ArEapoPolicy(
            loaded,
            robot,
            vmax=vmax,
            torque_limit=torque_limit,
            passive_torque_limit=passive,
            dtype=dtype,
        )
    except PolicyFileError:
        raise
    except ValueError as err:  # a setting of the config or the overrides
        raise ConfigError(str(err)) from None
    controller = ArEapoController(
        actor, vmax_source=vmax_source, lowpass=lowpass, controller_dt=dt, name=name
    )
    controller.set_goal(_UPRIGHT)
    return controller
