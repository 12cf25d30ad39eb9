"""AR-EAPO as a RealAIGym controller, and its registry factory ``ar-eapo``.

``ArEapoController`` follows the official ``AbstractController`` API: the harness
calls ``get_control_output(x, t)``, the perturbation wrapper
``get_control_output_(x, t)``, which returns the policy's deterministic torques
``(2,)`` [Nm] (the passive joint exactly 0).

``make_ar_eapo_controller`` builds it for ``scripts/simulate.py --controller
ar-eapo [--policy PATH] [--config FILE] [--set key=value ...]``. Settings, first
found wins:

* ``policy``: the ``policy`` argument (``--policy``), an override
  ``policy=PATH``, the config's ``policy``, else the project's own policy in
  ``ar_eapo_policy/models/<robot>/`` (:func:`default_policy_path`);
* ``vmax`` [rad/s]: override, config, the ``max_velocity`` the project's trainer
  recorded beside the policy, the velocity scale upstream runs a recognised
  official file with (:data:`ar_eapo_policy.loader.KNOWN_POLICY_FILES`: 30 for the
  V3 policies, 20 for the older IROS 2024 ``AR_EAPO`` ones), else 30 (what the
  official simulation stage used for the V3 policies) with a warning for an
  unrecognised official-format file. An explicit vmax other than the one a
  recognised official file is run with also warns. ``controller.vmax_source``
  says where the value came from, and ``save_`` writes it as a comment;
* ``torque_limit`` [Nm]: override, config, the trainer's ``max_torque``, else 6;
* ``dtype``: ``float32`` (default: upstream's torch float32 arithmetic, which
  the official harness's per-seed results depend on) or ``float64`` (the exact
  NumPy actor), see :mod:`ar_eapo_policy.policy`;
* ``trust_pickles``: ``false`` (default: the zip's pickles are never decoded) or
  ``true`` (SB3 decodes them, which runs any code they hold: trusted files only).

``settings()`` records all of them, and ``known_policy`` (which official file the
policy is, if recognised), so a run's fingerprint changes with each.

The config is a small YAML with the keys of :data:`CONFIG_KEYS`, the same file
``save_`` writes (relative paths in it are relative to the file's folder).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ar_eapo_policy.loader import (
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
#: File written by ``ArEapoController.save_`` (readable back as ``config``).
SETTINGS_FILE = "ar_eapo_controller.yaml"
#: Keys of an AR-EAPO controller config (and of the file ``save_`` writes).
CONFIG_KEYS: tuple[str, ...] = (
    "controller",
    "robot",
    "policy",
    "vec_normalize",
    "vmax",
    "torque_limit",
    "dtype",
    "trust_pickles",
    "known_policy",
)
#: Keys an override ``key=value`` may set.
OVERRIDE_KEYS: tuple[str, ...] = (
    "policy",
    "vec_normalize",
    "vmax",
    "torque_limit",
    "dtype",
    "trust_pickles",
)
#: Arithmetic of the ``ar-eapo`` controller unless set: upstream's (torch float32).
DEFAULT_DTYPE = "float32"

_UPRIGHT = np.array([np.pi, 0.0, 0.0, 0.0])


def default_policy_path(robot: str) -> Path:
    """Folder of the project's own policy for ``robot``: ``ar_eapo_policy/models/<robot>``."""
    return MODELS_DIR / check_robot(robot)


class ArEapoController(AbstractController):  # type: ignore[misc, valid-type]
    """The deterministic AR-EAPO policy as a controller.

    Args:
        policy: a loaded :class:`ArEapoPolicy` (robot, vmax, torque limit and
            arithmetic included).
        vmax_source: where ``policy.vmax`` came from, in words (``save_`` writes it
            as a comment; not a setting).
    """

    def __init__(self, policy: ArEapoPolicy, vmax_source: str = "given") -> None:
        super().__init__()
        self.policy = policy
        self.robot = policy.robot
        self.goal = _UPRIGHT.copy()
        self.vmax_source = vmax_source

    @classmethod
    def from_path(
        cls,
        path: str | Path,
        robot: str,
        *,
        vmax: float,
        torque_limit: float = DEFAULT_TORQUE_LIMIT,
        dtype: str = DEFAULT_DTYPE,
    ) -> ArEapoController:
        """Controller of the policy at ``path`` (folder or ``model.zip``)."""
        policy = ArEapoPolicy.from_path(
            path, robot, vmax=vmax, torque_limit=torque_limit, dtype=dtype
        )
        return cls(policy, vmax_source="given")

    def get_control_output_(self, x: Any, t: float | None = None) -> np.ndarray:
        """Torques ``(2,)`` [Nm] at state ``x`` ``(4,)`` [rad, rad, rad/s, rad/s]; ``t`` unused."""
        x = np.asarray(x, dtype=np.float64)
        if x.shape != (4,):
            raise ValueError(f"state must have shape (4,) [q1, q2, dq1, dq2], got {x.shape}")
        if not np.isfinite(x).all():
            raise ValueError(f"non-finite state {x}: the simulation diverged before this call")
        return self.policy(x)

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
        """The controller's settings, as ``save_`` writes them."""
        return {"controller": "ar-eapo", **self.policy.settings()}

    def save_(self, save_dir: str | Path) -> None:
        """Write ``ar_eapo_controller.yaml`` (the settings; where vmax came from as a comment)."""
        path = Path(save_dir) / SETTINGS_FILE
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w") as f:
            f.write(f"# vmax {self.policy.vmax:g} rad/s: {self.vmax_source}\n")
            yaml.safe_dump(self.settings(), f, sort_keys=False)

    def __repr__(self) -> str:
        return f"ArEapoController({self.policy!r})"


def _read_config(config: str | Path) -> dict[str, Any]:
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
    if data.get("controller", "ar-eapo") != "ar-eapo":
        raise ConfigError(f"{path} configures controller {data['controller']!r}, not 'ar-eapo'")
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


def _resolve_vmax(settings: dict[str, Any], loaded: Any) -> tuple[float, str]:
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


def make_ar_eapo_controller(
    robot: str,
    *,
    config: str | Path | None = None,
    overrides: Sequence[str] = (),
    policy: str | Path | None = None,
    seed: int | None = None,
) -> ArEapoController:
    """Registry factory of ``ar-eapo`` (see the module docstring for the settings).

    ``seed`` is accepted for the common factory signature and unused: the
    deterministic policy draws no random numbers. Returns a controller with the
    upright goal set; ``init()`` not yet called.
    """
    check_robot(robot)
    if seed is not None and not isinstance(seed, (int, np.integer)):
        raise ValueError(f"seed must be an integer or None, got {seed!r}")
    settings: dict[str, Any] = _read_config(config) if config is not None else {}
    if settings.get("robot") not in (None, robot):
        raise ConfigError(
            f"config {config} is for the {settings['robot']}, not the {robot}: use the "
            f"{robot}'s config or drop its 'robot' key"
        )
    settings.update(_parse_overrides(overrides))
    if policy is not None:
        settings["policy"] = policy

    own = settings.get("policy") is None
    path = default_policy_path(robot) if own else Path(str(settings["policy"])).expanduser()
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
            raise _missing_own_policy(robot, path, e) from e
        raise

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
    try:
        vmax, vmax_source = _resolve_vmax(settings, loaded)
        torque_limit = check_torque_limit(torque_limit)
    except ValueError as err:  # a setting of the config or the overrides
        raise ConfigError(str(err)) from None
    actor = ArEapoPolicy(loaded, robot, vmax=vmax, torque_limit=torque_limit, dtype=dtype)
    controller = ArEapoController(actor, vmax_source=vmax_source)
    controller.set_goal(_UPRIGHT)
    return controller
