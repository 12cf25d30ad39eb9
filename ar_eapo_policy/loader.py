"""Load AR-EAPO actors from stable-baselines3 policy files, without running their code.

Two layouts are read, both as a folder or as a ``model.zip`` with the observation
statistics beside it (``vec_normalize_env.pkl``):

* the **official** policies of the RealAIGym repository (V3 and the older IROS 2024
  ones). Their zip pickles ``policy_class`` (and the rollout buffer class, the AR
  config) by reference to the upstream ``double_pendulum`` package, which is
  usually not installed, and their learning-rate and clip-range schedules were
  pickled by cloudpickle on Python 3.10 and do not unpickle on 3.11;
* a **plain SB3** save (any ``OnPolicyAlgorithm`` subclass's ``save()``) of an
  ``ActorCriticPolicy``-style network, plus a pickled ``VecNormalize``.

Policy files are exchanged between competitors, and a pickle can run any code
when it is decoded. So by default nothing in them is unpickled:

* the network layout (``net_arch``, the activation, ``use_squashed_gaussian`` /
  ``squash_output``) and the spaces' shapes and bounds come from the
  human-readable JSON fields SB3 writes beside every pickled entry of the zip's
  ``data`` (``{":type:", ":serialized:", <readable keys>}``); the pickles
  (``":serialized:"``) are never decoded, only scanned for what they would call;
* the weights come from ``policy.pth`` with ``torch.load(..., weights_only=True)``,
  which builds tensors and containers only and refuses anything else;
* the observation statistics come from the ``VecNormalize`` pickle through a
  restricted unpickler that builds NumPy arrays from an explicit list of NumPy
  reconstructors and replaces every other class or function by an inert stand-in.

``trust_pickles=True`` (a keyword of :func:`load_policy`, the ``trust_pickles``
setting of the ``ar-eapo`` controller) opts in to SB3's own decoding of the
``policy_kwargs`` and space pickles with cloudpickle: only for files from a
source you trust. Every loading error is a :class:`PolicyFileError` (a
``ValueError``) whose message says what was expected and what to do.

The actor is rebuilt from the ``policy.pth`` state dict::

    mlp_extractor.policy_net.{0,2,...}   Linear layers, hidden activation between
    action_net                           Linear, latent -> 1 or 2 (the mean action)

The action has one value (:data:`ACTION_DIM`: the torque of the actuated joint; the
V3 and IROS 2024 policies, the project's own) or, for files of the official format
only, two (:data:`HARDWARE_ACTION_DIM`: one torque per joint, value ``i`` driving
joint ``i``; the ICRA 2025 hardware policies, whose second component drives the
passive joint within a small limit). A 2-D action of any other file is refused unless
the project's trainer left its ``config.yaml`` beside it with a per-joint scheme
(``env.scheme: twin_icra2025``, whose ``env.passive_torque`` and ``env.max_torque``
give the limits): the meaning (which joint, which limit) is a convention that a plain
SB3 save does not carry.

The official files are also recognised by content (:data:`KNOWN_POLICY_FILES`,
SHA-256 of ``model.zip``), because they do not store the velocity scale they were
trained and run with (V3: 30 rad/s, the older IROS 2024 ``AR_EAPO``: 20 rad/s, the
ICRA 2025 hardware policies: 25 rad/s on the pendubot and 20 on the acrobot) nor
the passive joint's limit of the hardware entry (0.5 N m).

Importing this module loads neither torch nor stable-baselines3; the loading
functions do.
"""

from __future__ import annotations

import base64
import hashlib
import io
import json
import math
import pickle
import re
import warnings
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

#: File names of a policy folder (the official layout, and the project's own).
MODEL_FILE = "model.zip"
VEC_NORMALIZE_FILE = "vec_normalize_env.pkl"

#: Observation size of the AR-EAPO policies: the scaled ``[q1, q2, dq1, dq2]``.
OBS_DIM = 4
#: Action size: one torque, for the actuated joint, in ``[-1, 1]``.
ACTION_DIM = 1
#: Action size of the official ICRA 2025 hardware policies: one torque per joint, in
#: ``[-1, 1]``, action ``i`` driving joint ``i`` (the passive joint's within a small limit).
HARDWARE_ACTION_DIM = 2
#: Action sizes the loader accepts: any file 1; a file of the official format also 2.
ACTION_DIMS: tuple[int, ...] = (ACTION_DIM, HARDWARE_ACTION_DIM)

#: Hidden activations the actor supports (torch class name -> our name).
ACTIVATIONS: dict[str, str] = {"ReLU": "relu", "Tanh": "tanh", "ELU": "elu"}
#: Policy classes whose deterministic action is ``tanh(action_net(...))`` whatever
#: their ``policy_kwargs`` say (the project's trainer; the official class has the
#: ``use_squashed_gaussian`` keyword instead).
SQUASHED_POLICY_CLASSES: tuple[str, ...] = ("ar_eapo_policy.algorithm.AREAPOPolicy",)

_POLICY_NET = "mlp_extractor.policy_net"
#: State-dict prefixes of layers the flat AR-EAPO actor cannot represent.
_UNSUPPORTED_PREFIXES = (
    "mlp_extractor.shared_net",
    "features_extractor.",
    "pi_features_extractor.",
)
_ACTION_NET = "action_net"
#: Entries of the zip's ``data`` that the actor needs; all others are skipped.
_NEEDED_ENTRIES = ("policy_kwargs", "observation_space", "action_space")


class PolicyFileError(ValueError):
    """A policy file is missing, unreadable, unsafe or holds an incompatible network.

    The message names the file, what was expected and what to do.
    """


@dataclass(frozen=True)
class KnownPolicy:
    """An official RealAIGym policy file, recognised by the SHA-256 of its ``model.zip``.

    ``release``: the upstream folder name (``"V3_AR_EAPO"`` or ``"AR_EAPO"``);
    ``vmax``: the velocity scale [rad/s] upstream runs it with (not stored in the
    file); ``upstream_path``: the folder in the RealAIGym repository; ``how``:
    ``"sha256"`` (byte-identical) or ``"folder name"`` (an unrecognised official file
    in a folder named like the older release); ``entry``: the upstream entry that
    runs it when that is not the simulation stage (``"ICRA 2025 hardware"``);
    ``action_dim``: its action size (:data:`ACTION_DIMS`); ``passive_torque_limit``:
    the limit [N m] of its action on the passive joint as that entry runs it
    (upstream's ``torque_compensation``; 0 for a 1-D action).
    """

    robot: str
    release: str
    vmax: float
    upstream_path: str
    how: str = "sha256"
    entry: str = ""
    action_dim: int = ACTION_DIM
    passive_torque_limit: float = 0.0

    @property
    def label(self) -> str:
        """Short name: ``"V3_AR_EAPO (pendubot)"``, ``"V3_AR_EAPO ICRA 2025 hardware (acrobot)"``.

        (The ``known_policy`` setting of a controller.)
        """
        entry = f" {self.entry}" if self.entry else ""
        return f"{self.release}{entry} ({self.robot})"

    def describe(self) -> str:
        """One line: which file this is and how upstream runs it (vmax, passive limit)."""
        how = "" if self.how == "sha256" else f", recognised by its {self.how}"
        if not self.entry:
            return (
                f"the official {self.release} policy for the {self.robot} ({self.upstream_path}"
                f"{how}), which upstream runs at vmax {self.vmax:g} rad/s"
            )
        return (
            f"the official {self.entry} {self.release} policy for the {self.robot} "
            f"({self.upstream_path}{how}; a {self.action_dim}-D action, one torque per "
            f"joint), which the {self.entry} entry runs at vmax {self.vmax:g} rad/s with "
            f"{self.passive_torque_limit:g} N m on the passive joint"
        )


_UPSTREAM = "data/policies/design_C.1/model_1.1"
_UPSTREAM_HARDWARE = "data/policies/design_C.1/model_1.0"
#: Upstream entry of the hardware policies (``KnownPolicy.entry``).
HARDWARE_ENTRY = "ICRA 2025 hardware"
#: Velocity scale [rad/s] of the ICRA 2025 hardware entry per robot (its
#: ``experiments/icra_2025/con_ar_eapo_<robot>.py``; not stored in the files).
HARDWARE_VMAX: dict[str, float] = {"pendubot": 25.0, "acrobot": 20.0}
#: Limit [N m] of the hardware policies' action on the passive joint as deployed
#: (upstream's ``torque_compensation``, ``t_limit_value`` of the entry).
HARDWARE_PASSIVE_TORQUE_LIMIT = 0.5


def _hardware(robot: str) -> KnownPolicy:
    return KnownPolicy(
        robot,
        "V3_AR_EAPO",
        HARDWARE_VMAX[robot],
        f"{_UPSTREAM_HARDWARE}/{robot}/V3_AR_EAPO",
        entry=HARDWARE_ENTRY,
        action_dim=HARDWARE_ACTION_DIM,
        passive_torque_limit=HARDWARE_PASSIVE_TORQUE_LIMIT,
    )


#: The official policy files, by SHA-256 of ``model.zip``: the V3 policies of the
#: simulation stage (run at 30 rad/s), the older IROS 2024 ones (trained and run at
#: 20 rad/s by the official ``con_ar_eapo.py`` entries) and the ICRA 2025 hardware
#: ones (``model_1.0``, 2-D action; run at 25 / 20 rad/s with 0.5 N m on the passive
#: joint by ``experiments/icra_2025/con_ar_eapo_<robot>.py``).
KNOWN_POLICY_FILES: dict[str, KnownPolicy] = {
    "acc6e478467cbf3be475e30365f20b3119dd6f2614ad27de413ce97518044b8b": KnownPolicy(
        "pendubot", "V3_AR_EAPO", 30.0, f"{_UPSTREAM}/pendubot/V3_AR_EAPO"
    ),
    "c6c6ae2d2776718a0edbdeb2cea5f848b954b4561cfc8df4eb8cd4094d4b5c0d": KnownPolicy(
        "acrobot", "V3_AR_EAPO", 30.0, f"{_UPSTREAM}/acrobot/V3_AR_EAPO"
    ),
    "90a69fb9b029cecf364d0299c576cec673d84600a3c1a159e39f223e6dbf01c0": KnownPolicy(
        "pendubot", "AR_EAPO", 20.0, f"{_UPSTREAM}/pendubot/AR_EAPO"
    ),
    "8f29ba85a06a81f0d8147c39db675a477be9013afb2ae31437f343fd9c5f88f4": KnownPolicy(
        "acrobot", "AR_EAPO", 20.0, f"{_UPSTREAM}/acrobot/AR_EAPO"
    ),
    "cf1548a21055ea71414b56b54c36925cf86a21e9062a297de0f7f763eafe213b": _hardware("pendubot"),
    "fb0d2ada20a0b78c077137f78ac4f8f40f19ff4bc2cfa91b87b3ce7148b69a68": _hardware("acrobot"),
}
#: Upstream folder names of the older (IROS 2024) policies, trained at 20 rad/s.
OLDER_RELEASE_FOLDERS: tuple[str, ...] = ("AR_EAPO", "AR-EAPO")


@dataclass(frozen=True)
class ActorNetwork:
    """The deterministic actor of an SB3 ``ActorCriticPolicy``.

    ``weights[i]`` has shape ``(n_in, n_out)`` (transposed from torch), so a layer
    is ``h @ weights[i] + biases[i]``. All layers but the last are followed by
    ``hidden_activation``; the last one (``action_net``) gives the mean action of
    shape ``(..., action_dim)`` (1, or 2 for the official hardware policies), which
    is squashed by ``tanh`` when ``squash_output`` (the official squashed-Gaussian
    policies) or else clipped to ``[-1, 1]`` (what SB3 ``predict`` does for a plain
    Gaussian policy).
    """

    weights: tuple[np.ndarray, ...]
    biases: tuple[np.ndarray, ...]
    hidden_activation: str
    squash_output: bool

    @property
    def hidden_sizes(self) -> tuple[int, ...]:
        """Widths of the hidden layers, e.g. ``(256, 256)``."""
        return tuple(int(w.shape[1]) for w in self.weights[:-1])

    @property
    def action_dim(self) -> int:
        """Size of the action: 1 (actuated joint only) or 2 (one value per joint)."""
        return int(self.weights[-1].shape[1])


@dataclass(frozen=True)
class ObsNormalization:
    """Observation statistics of a ``VecNormalize``.

    Normalised observation: ``clip((obs - mean) / sqrt(var + epsilon), -clip_obs,
    clip_obs)``. A ``VecNormalize`` with ``norm_obs=False`` loads as the identity
    (mean 0, var 1, epsilon 0, clip_obs inf).
    """

    mean: np.ndarray
    var: np.ndarray
    epsilon: float
    clip_obs: float
    count: float | None = None

    def __post_init__(self) -> None:
        if self.mean.shape != (OBS_DIM,) or self.var.shape != (OBS_DIM,):
            raise PolicyFileError(
                f"wrong observation size: the VecNormalize statistics have shapes "
                f"mean {self.mean.shape}, var {self.var.shape}; an AR-EAPO policy "
                f"observes {OBS_DIM} values (scaled q1, q2, dq1, dq2)"
            )
        if not (np.all(np.isfinite(self.mean)) and np.all(self.var >= 0.0)):
            raise PolicyFileError(
                "corrupt VecNormalize statistics: non-finite mean or negative var"
            )


@dataclass(frozen=True)
class LoadedPolicy:
    """An actor and its observation statistics, with where they came from.

    ``file_format`` is ``"official"`` when the zip's policy class lives in the
    upstream ``double_pendulum`` package, else ``"sb3"``; ``info`` holds what the
    zip says about itself (SB3 version, policy class, ``num_timesteps``);
    ``training`` what the project's trainer recorded beside it
    (:func:`read_training_settings`: robot, ``max_velocity``, ``max_torque``);
    ``known`` the official file it is, if recognised (:func:`identify_policy_file`).
    """

    actor: ActorNetwork
    obs_norm: ObsNormalization
    model_path: Path
    vec_normalize_path: Path
    file_format: str
    info: dict[str, Any] = field(default_factory=dict)
    training: dict[str, Any] = field(default_factory=dict)
    known: KnownPolicy | None = None


# -- paths ---------------------------------------------------------------------------


def _beside(model_path: Path) -> Path:
    """The statistics file expected beside a zip.

    ``vec_normalize_env.pkl``; for a trainer checkpoint ``model_<N>_steps.zip``,
    ``vec_normalize_<N>_steps.pkl`` when that exists.
    """
    match = re.fullmatch(r"model_(.+)\.zip", model_path.name)
    if match:
        checkpoint = model_path.parent / f"vec_normalize_{match.group(1)}.pkl"
        if checkpoint.is_file():
            return checkpoint
    return model_path.parent / VEC_NORMALIZE_FILE


def resolve_policy_files(
    path: str | Path, vec_normalize: str | Path | None = None
) -> tuple[Path, Path]:
    """``(model.zip, vec_normalize_env.pkl)`` of a policy given as a folder or a zip.

    ``path`` is a folder holding ``model.zip`` and ``vec_normalize_env.pkl``, or a
    zip (any name) with ``vec_normalize_env.pkl`` beside it (a trainer checkpoint
    ``model_<N>_steps.zip`` pairs with ``vec_normalize_<N>_steps.pkl``);
    ``vec_normalize`` names the statistics file explicitly instead.
    """
    path = Path(path).expanduser()
    expected = (
        f"a policy is a folder with {MODEL_FILE} and {VEC_NORMALIZE_FILE}, or a .zip "
        f"with {VEC_NORMALIZE_FILE} beside it (e.g. the official "
        f"data/policies/design_C.1/model_1.1/<robot>/V3_AR_EAPO/)"
    )
    if path.is_dir():
        model_path = path / MODEL_FILE
    elif path.exists():
        model_path = path
    else:
        raise PolicyFileError(f"policy path {path} does not exist: {expected}")
    if not model_path.is_file():
        raise PolicyFileError(f"missing policy file {model_path}: {expected}")
    if model_path.suffix != ".zip":
        raise PolicyFileError(f"policy file {model_path} is not a .zip: {expected}")
    vec_path = (
        Path(vec_normalize).expanduser() if vec_normalize is not None else _beside(model_path)
    )
    if not vec_path.is_file():
        raise PolicyFileError(
            f"missing observation statistics {vec_path} (the pickled VecNormalize "
            f"saved with the policy): {expected}"
        )
    return model_path, vec_path


#: Name of the resolved training config the project's trainer writes beside its policy.
TRAINING_CONFIG_FILE = "config.yaml"


def read_training_settings(model_path: str | Path) -> dict[str, Any]:
    """Robot, velocity scale and torque of the project's trainer, if it left them.

    Looks for the trainer's ``config.yaml`` beside ``model_path`` (or one folder
    up, for a zip in ``checkpoints/``) and returns ``{"robot", "max_velocity",
    "max_torque", "config_path"}`` from its ``env`` section, only the keys found;
    ``{}`` for the official files, which store none of this. A config whose
    ``env.scheme`` has a per-joint action (``ar_eapo_policy.env.PER_JOINT_SCHEMES``)
    adds ``"scheme"``, ``"action_dim"`` (2), ``"passive_torque"`` (its value or the
    ``EnvConfig`` default) and ``"dt"`` (the period it was trained at [s]).
    """
    model_path = Path(model_path)
    folders = [model_path.parent]
    if model_path.parent.name == "checkpoints":
        folders.append(model_path.parent.parent)
    for folder in folders:
        cfg_path = folder / TRAINING_CONFIG_FILE
        if not cfg_path.is_file():
            continue
        import yaml

        try:
            data = yaml.safe_load(cfg_path.read_text())
        except yaml.YAMLError as e:
            raise PolicyFileError(f"cannot read the training config {cfg_path}: {e}") from e
        env = data.get("env") if isinstance(data, dict) else None
        if not isinstance(env, dict):
            return {}
        out: dict[str, Any] = {"config_path": cfg_path}
        for key in ("robot", "max_velocity", "max_torque"):
            if key in env:
                try:
                    out[key] = env[key] if key == "robot" else float(env[key])
                except (TypeError, ValueError):
                    raise PolicyFileError(
                        f"{cfg_path}: env.{key} is {env[key]!r}, not a number"
                    ) from None
        from ar_eapo_policy.env import PER_JOINT_SCHEMES, EnvConfig

        if env.get("scheme") in PER_JOINT_SCHEMES:
            defaults = EnvConfig()
            out["scheme"] = env["scheme"]
            out["action_dim"] = HARDWARE_ACTION_DIM
            for key in ("passive_torque", "dt"):
                value = env.get(key, getattr(defaults, key))
                try:
                    out[key] = float(value)
                except (TypeError, ValueError):
                    raise PolicyFileError(
                        f"{cfg_path}: env.{key} is {value!r}, not a number"
                    ) from None
        return out
    return {}


# -- the zip -------------------------------------------------------------------------


def _read_raw_data(model_path: Path) -> dict[str, Any]:
    """The zip's ``data`` entry as plain JSON (nothing unpickled)."""
    try:
        with zipfile.ZipFile(model_path) as archive:
            names = archive.namelist()
            if "policy.pth" not in names:
                raise PolicyFileError(
                    f"{model_path} holds no policy.pth (found {', '.join(names)}): not a "
                    "stable-baselines3 policy save"
                )
            if "data" not in names:
                return {}
            raw = json.loads(archive.read("data").decode())
    except zipfile.BadZipFile as e:
        raise PolicyFileError(
            f"{model_path} is not a zip file: expected a stable-baselines3 model.zip"
        ) from e
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise PolicyFileError(
            f"{model_path}: its 'data' entry is not the JSON text stable-baselines3 writes "
            f"({e}): re-save the policy with SB3's model.save()"
        ) from e
    if not isinstance(raw, dict):
        raise PolicyFileError(
            f"{model_path}: its 'data' entry is JSON but not an object of named entries: "
            "re-save the policy with SB3's model.save()"
        )
    return raw


def _file_sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def identify_policy_file(
    model_path: str | Path, file_format: str = "", action_dim: int = ACTION_DIM
) -> KnownPolicy | None:
    """The official policy ``model_path`` is, or ``None``.

    Recognised by the SHA-256 of the zip (:data:`KNOWN_POLICY_FILES`, wherever the
    file lies); an unrecognised file of the official format (``file_format ==
    "official"``) with a 1-D action (``action_dim``) in a folder named like the older
    release (:data:`OLDER_RELEASE_FOLDERS`) is taken for that release (``how="folder
    name"``).
    """
    model_path = Path(model_path)
    known = KNOWN_POLICY_FILES.get(_file_sha256(model_path))
    if known is not None:
        return known
    folder = model_path.parent.name
    if file_format == "official" and action_dim == ACTION_DIM and folder in OLDER_RELEASE_FOLDERS:
        robot = model_path.parent.parent.name
        return KnownPolicy(robot, "AR_EAPO", 20.0, f"{_UPSTREAM}/{robot}/AR_EAPO", "folder name")
    return None


class _ProbeUnpickler(pickle.Unpickler):
    """Walks a pickle, recording every global it names; returns inert stand-ins for them.

    No global of the pickle is imported or called, so probing runs none of its code.
    """

    def __init__(self, data: bytes) -> None:
        super().__init__(io.BytesIO(data))
        self.found: list[tuple[str, str]] = []

    def find_class(self, module: str, name: str) -> Any:
        self.found.append((module, name))
        return type(name.rpartition(".")[2] or "_", (_Stub,), {"__module__": f"stub:{module}"})

    def persistent_load(self, pid: Any) -> Any:
        return _Stub()


def _pickle_globals(entry: Any) -> list[tuple[str, str]]:
    """``(module, name)`` of every global a serialized JSON entry's pickle refers to.

    ``[]`` for an entry without a pickle; a pickle that does not parse gives the
    globals found up to the point where it fails.
    """
    if not isinstance(entry, dict) or not isinstance(entry.get(":serialized:"), str):
        return []
    try:
        blob = base64.b64decode(entry[":serialized:"])
    except ValueError:
        return []
    probe = _ProbeUnpickler(blob)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            probe.load()
    except Exception:  # a truncated or odd pickle: what was found so far is the answer
        pass
    return probe.found


#: Modules (and builtins) whose functions a policy's pickle has no business calling:
#: reading a pickle that names one would run a program, touch files or the network.
_DANGEROUS_MODULES = frozenset(
    {
        "os", "posix", "nt", "subprocess", "sys", "shutil", "socket", "importlib", "runpy",
        "ctypes", "pty", "multiprocessing", "webbrowser", "code", "codeop", "pickle",
        "marshal", "io", "pathlib", "tempfile", "urllib", "http", "requests", "signal",
    }
)  # fmt: skip
_DANGEROUS_BUILTINS = frozenset(
    {"exec", "eval", "compile", "__import__", "open", "breakpoint", "input", "setattr",
     "delattr", "globals", "locals", "vars"}
)  # fmt: skip


def _dangerous(module: str, name: str) -> bool:
    root = module.split(".")[0]
    if module in ("builtins", "__builtin__"):
        return name in _DANGEROUS_BUILTINS
    return root in _DANGEROUS_MODULES or (
        root == "numpy" and name.split(".")[-1] in _NUMPY_FILE_FUNCTIONS
    )


_NUMPY_FILE_FUNCTIONS = frozenset(
    {"save", "savez", "savez_compressed", "savetxt", "load", "loadtxt", "fromfile", "tofile",
     "memmap", "genfromtxt", "open_memmap"}
)  # fmt: skip


def _dangerous_pickles(raw: dict[str, Any]) -> dict[str, list[str]]:
    """Entries of the zip's ``data`` whose pickles call something dangerous, and what."""
    out: dict[str, list[str]] = {}
    for key, entry in raw.items():
        calls = sorted({f"{m}.{n}" for m, n in _pickle_globals(entry) if _dangerous(m, n)})
        if calls:
            out[key] = calls
    return out


def _class_path(entry: Any) -> str:
    """``module.Class`` of a class pickled by reference in the zip's JSON, or ``""``.

    Read by probing the pickle (:class:`_ProbeUnpickler`), so nothing is imported or run.
    """
    if not isinstance(entry, dict) or ":serialized:" not in entry:
        return ""
    found = _pickle_globals(entry)
    if found:
        module, name = found[0]
        return f"{module}.{name}"
    return str(entry.get("__module__", ""))


def _readable(entry: Any) -> Any:
    """The human-readable part of a serialized JSON entry (its non-pickle keys)."""
    if isinstance(entry, dict) and ":serialized:" in entry:
        return {k: v for k, v in entry.items() if not k.startswith(":")}
    return entry


def _safe_data(raw: dict[str, Any]) -> dict[str, Any]:
    """The entries the actor needs, from the readable JSON fields only (no pickle decoded)."""
    data = {key: _readable(raw[key]) for key in _NEEDED_ENTRIES if key in raw}
    if isinstance(raw.get("num_timesteps"), int):
        data["num_timesteps"] = raw["num_timesteps"]
    return data


def _read_state_dict(model_path: Path) -> dict[str, Any]:
    """The ``policy.pth`` state dict, read with ``torch.load(weights_only=True)``.

    ``weights_only`` builds tensors and plain containers only: a ``policy.pth``
    holding any other object is refused (it could run code when unpickled).
    """
    import torch

    with zipfile.ZipFile(model_path) as archive:
        blob = archive.read("policy.pth")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            state = torch.load(io.BytesIO(blob), map_location="cpu", weights_only=True)
    except Exception as e:  # torch raises UnpicklingError, RuntimeError, ... by cause
        reason = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise PolicyFileError(
            f"refused {model_path}: its policy.pth does not load as a plain state dict of "
            f"tensors (torch.load with weights_only=True: {reason}). It is corrupt, or holds "
            "other objects, which could run code when unpickled, so it was not loaded: ask "
            "its author for a policy saved with SB3's model.save(), which holds tensors only"
        ) from e
    if not isinstance(state, dict) or not all(
        isinstance(k, str) and isinstance(v, torch.Tensor) for k, v in state.items()
    ):
        raise PolicyFileError(
            f"{model_path}: policy.pth is not a state dict (a mapping of parameter names "
            "to tensors), as SB3's model.save() writes it"
        )
    return state


def _load_zip(model_path: Path, raw: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(data, policy_state_dict)`` through SB3, replacing unneeded pickles (trusted files only).

    Entries the actor needs (``policy_kwargs`` and the spaces) are unpickled with
    cloudpickle when possible, which runs whatever code they hold; when one of
    them references an unavailable module, all of them fall back to their
    readable JSON fields.
    """
    from stable_baselines3.common.save_util import load_from_zip_file

    serialized = [k for k, v in raw.items() if isinstance(v, dict) and ":serialized:" in v]
    skip = {k: None for k in serialized if k not in _NEEDED_ENTRIES}
    data: dict[str, Any] | None = None
    params: dict[str, Any] = {}
    with warnings.catch_warnings():
        # numpy.core renames and "could not deserialize" notes of old pickles
        warnings.simplefilter("ignore")
        try:
            data, params, _ = load_from_zip_file(
                model_path, device="cpu", custom_objects=skip, print_system_info=False
            )
            for key in _NEEDED_ENTRIES:
                if key in serialized and key not in (data or {}):
                    raise ImportError(f"{key} did not unpickle")
        except Exception:  # a pickle that does not decode here (missing module, ...)
            skip = {k: None for k in serialized}
            try:
                data, params, _ = load_from_zip_file(
                    model_path, device="cpu", custom_objects=skip, print_system_info=False
                )
            except Exception as e:
                raise PolicyFileError(
                    f"stable-baselines3 cannot read {model_path} ({type(e).__name__}: {e}); "
                    "try loading it without trust_pickles"
                ) from e
            data = dict(data or {})
            for key in _NEEDED_ENTRIES:
                if key in raw:
                    data[key] = _readable(raw[key])
    if "policy" not in params:
        raise PolicyFileError(f"{model_path} holds no policy state dict (policy.pth)")
    return dict(data or {}), params["policy"]


def _kwarg(kwargs: Any, key: str) -> Any:
    return kwargs.get(key) if isinstance(kwargs, dict) else None


def _activation_name(value: Any) -> tuple[str, str] | None:
    """``(module, name)`` of an activation class, or of its JSON text ``"<class 'mod.Name'>"``.

    ``None`` when not given; a bare name (``"ReLU"``) is taken as ``torch.nn``'s.
    """
    if value is None:
        return None
    if isinstance(value, type):
        return value.__module__, value.__name__
    text = str(value).strip()
    match = re.fullmatch(r"<class '([\w.]+)'>", text)
    dotted = match.group(1) if match else text
    module, _, name = dotted.rpartition(".")
    return (module or "torch.nn", name)


def _space_shape_and_bounds(space: Any) -> tuple[tuple[int, ...] | None, Any, Any]:
    """Shape, low, high of a gymnasium ``Box`` or of its readable JSON fields."""
    if space is None:
        return None, None, None
    if hasattr(space, "shape") and hasattr(space, "low"):
        return tuple(space.shape), np.asarray(space.low), np.asarray(space.high)
    if isinstance(space, dict):
        shape = space.get("_shape")
        try:
            shape = tuple(int(s) for s in shape) if shape is not None else None
        except (TypeError, ValueError):
            raise PolicyFileError(
                f"unreadable space in the policy's data: _shape {shape!r} is not a list of "
                "integers (re-save the policy with SB3's model.save())"
            ) from None

        def parse(text: Any) -> Any:
            if text is None:
                return None
            try:
                return np.array(
                    [float(t) for t in str(text).strip("[] ").replace(",", " ").split()]
                )
            except ValueError:
                return None

        return shape, parse(space.get("low")), parse(space.get("high"))
    return None, None, None


def _tensor(state: dict[str, Any], key: str) -> np.ndarray:
    return np.asarray(state[key].detach().cpu().numpy(), dtype=np.float64)


def _actor_from_state_dict(
    state: dict[str, Any],
    model_path: Path,
    hidden_activation: str,
    squash_output: bool,
    action_dim: int | None = None,
    official: bool = False,
) -> ActorNetwork:
    """Rebuild the actor layers from a ``policy.pth`` state dict, with shape checks.

    ``action_dim``: the action size the zip's action space declares; ``None`` (no
    space stored) takes the ``action_net`` output size when it is one the file's
    format supports (:data:`ACTION_DIMS`; 2 for the official format only), else 1.
    """
    unsupported = [
        k
        for k in state
        if k.startswith(
            ("mlp_extractor.shared_net", "features_extractor.", "pi_features_extractor.")
        )
    ]
    if unsupported:
        raise PolicyFileError(
            f"incompatible network in {model_path}: it has layers the AR-EAPO actor does "
            f"not use ({', '.join(unsupported[:4])}); expected a flat observation fed "
            f"to {_POLICY_NET}.* then {_ACTION_NET}"
        )
    layer_ids = sorted(
        {
            int(m.group(1))
            for k in state
            if (m := re.fullmatch(re.escape(_POLICY_NET) + r"\.(\d+)\.weight", k))
        }
    )
    found = ", ".join(sorted(k for k in state if not k.startswith("mlp_extractor.value")))
    if not layer_ids or f"{_ACTION_NET}.weight" not in state:
        raise PolicyFileError(
            f"incompatible network in {model_path}: expected {_POLICY_NET}.0.weight ... and "
            f"{_ACTION_NET}.weight in policy.pth, found {found}"
        )
    if layer_ids != list(range(0, 2 * len(layer_ids), 2)):
        raise PolicyFileError(
            f"incompatible network in {model_path}: expected Linear layers at "
            f"{_POLICY_NET}.0, .2, .4 ... with an activation between them, found Linear "
            f"layers at indices {layer_ids}"
        )
    keys = [f"{_POLICY_NET}.{i}" for i in layer_ids] + [_ACTION_NET]
    if action_dim is None:
        out_dim = int(state[f"{_ACTION_NET}.weight"].shape[0])
        supported = ACTION_DIMS if official else (ACTION_DIM,)
        action_dim = out_dim if out_dim in supported else ACTION_DIM
    weights: list[np.ndarray] = []
    biases: list[np.ndarray] = []
    n_in = OBS_DIM
    for k in keys:
        if f"{k}.bias" not in state:
            raise PolicyFileError(f"incompatible network in {model_path}: {k} has no bias")
        w, b = _tensor(state, f"{k}.weight"), _tensor(state, f"{k}.bias")
        expected_out = action_dim if k == _ACTION_NET else (w.shape[0] if w.ndim == 2 else -1)
        if w.ndim != 2 or w.shape[1] != n_in or w.shape[0] != expected_out:
            what = (
                "wrong observation size"
                if k == keys[0] and w.ndim == 2 and w.shape[1] != n_in
                else "incompatible network"
            )
            shown = f"(?, {n_in})" if k != _ACTION_NET else f"({action_dim}, {n_in})"
            raise PolicyFileError(
                f"{what} in {model_path}: {k}.weight has shape {tuple(w.shape)}, expected "
                f"{shown} (torch layout: out x in; the AR-EAPO actor maps a {OBS_DIM}-value "
                f"observation through {_POLICY_NET} to an action of {action_dim} "
                f"value{'s' if action_dim > 1 else ''}, as the action space says)"
            )
        if b.shape != (w.shape[0],):
            raise PolicyFileError(
                f"incompatible network in {model_path}: {k}.bias has shape {tuple(b.shape)}, "
                f"expected ({w.shape[0]},)"
            )
        weights.append(np.ascontiguousarray(w.T))
        biases.append(b)
        n_in = w.shape[0]
    if not all(np.all(np.isfinite(a)) for a in (*weights, *biases)):
        raise PolicyFileError(f"corrupt network in {model_path}: non-finite weights")
    return ActorNetwork(tuple(weights), tuple(biases), hidden_activation, squash_output)


def load_actor_network(
    model_path: str | Path,
    *,
    squash_output: bool | None = None,
    trust_pickles: bool = False,
    per_joint_action: bool = False,
) -> tuple[ActorNetwork, dict[str, Any]]:
    """The actor of an SB3 ``model.zip`` and what the zip says about itself.

    ``squash_output``: ``None`` reads it from the file (``use_squashed_gaussian``
    of the official policy class, SB3's ``squash_output``, or a class of
    :data:`SQUASHED_POLICY_CLASSES`); pass ``True``
    (``tanh``) or ``False`` (clip to ``[-1, 1]``) to override.
    ``trust_pickles``: ``False`` (default) reads the layout and spaces from the
    JSON fields and decodes no pickle; ``True`` lets SB3 cloudpickle-decode
    ``policy_kwargs`` and the spaces (this runs any code they hold, with a
    ``UserWarning`` saying so): only for files from a source you trust.
    Returns ``(actor, info)``; ``info`` has ``file_format``, ``policy_class``,
    ``sb3_version``, ``num_timesteps``, ``net_arch``, ``trust_pickles`` and
    ``dangerous_pickles`` (entry -> what its pickle would call, for entries that
    name e.g. ``builtins.exec`` or ``os.system``; they were not decoded).
    ``per_joint_action``: accept a 2-D action (one torque per joint) from a file that is
    not of the official format (the project's trainer says so in its ``config.yaml``,
    :func:`read_training_settings`).
    """
    model_path = Path(model_path)
    if not model_path.is_file():
        raise PolicyFileError(f"missing policy file {model_path}: expected an SB3 {MODEL_FILE}")
    raw = _read_raw_data(model_path)
    dangerous = _dangerous_pickles(raw)
    if trust_pickles:
        calls = sorted({c for v in dangerous.values() for c in v})
        warnings.warn(
            f"trust_pickles=True: decoding the pickled entries {', '.join(_NEEDED_ENTRIES)} "
            f"of {model_path} with cloudpickle, which runs any code they hold; do this only "
            "for files from a source you trust"
            + (f" (this one would call {', '.join(calls)})" if calls else ""),
            UserWarning,
            stacklevel=2,
        )
        _read_state_dict(model_path)  # SB3 reads it with weights_only too: the clear error
        data, state = _load_zip(model_path, raw)
    else:
        if dangerous:
            what = "; ".join(f"{k}: {', '.join(v)}" for k, v in sorted(dangerous.items()))
            warnings.warn(
                f"{model_path} holds pickles that would run code when decoded ({what}). "
                "They were not decoded (safe loading reads the JSON fields and the tensors "
                "only); do not load this file with trust_pickles=True",
                UserWarning,
                stacklevel=2,
            )
        data, state = _safe_data(raw), _read_state_dict(model_path)
    kwargs = data.get("policy_kwargs") or {}

    policy_class = _class_path(raw.get("policy_class"))
    info: dict[str, Any] = {
        "file_format": "official" if policy_class.startswith("double_pendulum") else "sb3",
        "policy_class": policy_class,
        "num_timesteps": data.get("num_timesteps"),
        "net_arch": _kwarg(kwargs, "net_arch"),
        "trust_pickles": bool(trust_pickles),
        "dangerous_pickles": dangerous,
    }
    with zipfile.ZipFile(model_path) as archive:
        if "_stable_baselines3_version" in archive.namelist():
            info["sb3_version"] = archive.read("_stable_baselines3_version").decode().strip()

    act_value = _kwarg(kwargs, "activation_fn_pi")
    if act_value is None:
        act_value = _kwarg(kwargs, "activation_fn")
    # SB3's ActorCriticPolicy (and the upstream policy) default to Tanh
    act_module, act_name = _activation_name(act_value) or ("torch.nn", "Tanh")
    if act_name not in ACTIVATIONS or not (
        act_module == "torch.nn" or act_module.startswith("torch.nn.")
    ):
        raise PolicyFileError(
            f"incompatible network in {model_path}: hidden activation "
            f"{act_module}.{act_name} is not supported; expected one of torch.nn's "
            f"{', '.join(ACTIVATIONS)}"
        )
    if squash_output is None:
        squash_output = policy_class in SQUASHED_POLICY_CLASSES or bool(
            _kwarg(kwargs, "use_squashed_gaussian") or _kwarg(kwargs, "squash_output")
        )

    obs_shape, _, _ = _space_shape_and_bounds(data.get("observation_space"))
    if obs_shape is not None and obs_shape != (OBS_DIM,):
        raise PolicyFileError(
            f"wrong observation size in {model_path}: the policy observes shape {obs_shape}, "
            f"an AR-EAPO policy observes ({OBS_DIM},) (scaled q1, q2, dq1, dq2)"
        )
    act_shape, low, high = _space_shape_and_bounds(data.get("action_space"))
    official = info["file_format"] == "official"
    two_d = official or per_joint_action
    if act_shape is not None:
        _check_action_shape(act_shape, two_d, model_path)
    if (
        low is not None
        and high is not None
        and (not np.allclose(low, -1.0) or not np.allclose(high, 1.0))
    ):
        raise PolicyFileError(
            f"incompatible action space in {model_path}: bounds [{low}, {high}], expected "
            "[-1, 1] (the action is multiplied by the torque limit)"
        )
    action_dim = act_shape[0] if act_shape is not None else None
    actor = _actor_from_state_dict(
        state, model_path, ACTIVATIONS[act_name], squash_output, action_dim, two_d
    )
    return actor, info


_SUPPORTED_ACTIONS = (
    f"({ACTION_DIM},) (one torque for the actuated joint: the official V3 and IROS 2024 "
    f"policies, the project's own, plain SB3 saves) or, for the official RealAIGym format "
    f"only, ({HARDWARE_ACTION_DIM},) (one torque per joint: the ICRA 2025 hardware "
    f"policies)"
)


def _check_action_shape(shape: tuple[int, ...], official: bool, model_path: Path) -> None:
    """Refuse an action space the actor cannot drive, saying what is supported."""
    if shape == (ACTION_DIM,) or (official and shape == (HARDWARE_ACTION_DIM,)):
        return
    if shape == (HARDWARE_ACTION_DIM,):
        raise PolicyFileError(
            f"incompatible network in {model_path}: action space of shape {shape}, expected "
            f"({ACTION_DIM},) (one torque for the actuated joint). A {HARDWARE_ACTION_DIM}-D "
            "action (one torque per joint) is supported for the official RealAIGym format "
            "(the ICRA 2025 hardware policies, whose policy class is upstream's "
            "double_pendulum AR-EAPO) and for the project's trainer with its config.yaml "
            "beside the file saying env.scheme: twin_icra2025 (which gives the passive "
            "joint's limit): a plain SB3 save does not say which joint each value drives "
            "nor within which limit"
        )
    raise PolicyFileError(
        f"incompatible network in {model_path}: action space of shape {shape}; an AR-EAPO "
        f"policy has an action of shape {_SUPPORTED_ACTIONS}"
    )


# -- the VecNormalize pickle ------------------------------------------------------------


class _Stub:
    """Inert stand-in for any class of the pickle other than NumPy's: keeps its state."""

    def __new__(cls, *args: Any, **kwargs: Any) -> _Stub:
        return object.__new__(cls)

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.__dict__["_args"] = args

    def __setstate__(self, state: Any) -> None:
        if isinstance(state, tuple) and len(state) == 2:  # (dict state, slot state)
            merged: dict[str, Any] = {}
            for part in state:
                if isinstance(part, dict):
                    merged.update(part)
            state = merged
        if isinstance(state, dict):
            self.__dict__.update(state)
        else:
            self.__dict__["_state"] = state

    def __setitem__(self, key: Any, value: Any) -> None:
        self.__dict__.setdefault("_items", {})[key] = value

    def append(self, value: Any) -> None:
        self.__dict__.setdefault("_list", []).append(value)

    def extend(self, values: Any) -> None:
        self.__dict__.setdefault("_list", []).extend(values)


_SAFE_BUILTINS = frozenset(
    {"set", "frozenset", "slice", "range", "complex", "bytearray", "list", "dict", "tuple"}
)


#: The NumPy globals a pickled ``VecNormalize`` needs to rebuild its arrays and
#: scalars (``numpy.core`` spellings of NumPy 1.x are mapped to ``numpy._core``).
#: Nothing else of NumPy is callable from the pickle (``numpy.save`` would write files).
_NUMPY_RECONSTRUCTORS = frozenset(
    {
        ("numpy", "ndarray"),
        ("numpy", "dtype"),
        ("numpy._core.multiarray", "_reconstruct"),
        ("numpy._core.multiarray", "scalar"),
        ("numpy._core.numeric", "_frombuffer"),
    }
)


class _StatsUnpickler(pickle.Unpickler):
    """Builds NumPy arrays and dtypes for real, every other class or function as a ``_Stub``.

    Real globals: :data:`_NUMPY_RECONSTRUCTORS`, a few inert builtin types
    (:data:`_SAFE_BUILTINS`), ``copyreg._reconstructor`` and
    ``collections.OrderedDict``; calling a stub builds an inert object, so the
    pickle runs no code of its own.
    """

    _stubs: ClassVar[dict[tuple[str, str], type]] = {}

    def find_class(self, module: str, name: str) -> Any:
        if module == "numpy.core" or module.startswith("numpy.core."):
            module = "numpy._core" + module[len("numpy.core") :]
        if (
            (module, name) in _NUMPY_RECONSTRUCTORS
            or (module == "builtins" and name in _SAFE_BUILTINS)
            or (module == "copyreg" and name == "_reconstructor")
            or (module == "collections" and name == "OrderedDict")
        ):
            try:
                return super().find_class(module, name)
            except (ImportError, AttributeError):
                if module.startswith("numpy._core"):  # NumPy 1.x spelling
                    return super().find_class("numpy.core" + module[len("numpy._core") :], name)
                raise
        key = (module, name)
        if key not in self._stubs:
            self._stubs[key] = type(name, (_Stub,), {"__module__": f"stub:{module}"})
        return self._stubs[key]

    def persistent_load(self, pid: Any) -> Any:
        return _Stub()


def load_obs_normalization(vec_normalize_path: str | Path) -> ObsNormalization:
    """Observation statistics of a pickled ``VecNormalize``.

    Reads ``obs_rms.mean``, ``obs_rms.var`` (shape ``(4,)``), ``epsilon``, ``clip_obs``.

    Only the statistics are read; the environment, spaces and RNG in the pickle
    are left as inert stand-ins, so classes that are not installed do no harm.
    """
    vec_normalize_path = Path(vec_normalize_path)
    if not vec_normalize_path.is_file():
        raise PolicyFileError(
            f"missing observation statistics {vec_normalize_path}: expected the pickled "
            f"VecNormalize ({VEC_NORMALIZE_FILE}) saved with the policy"
        )
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            obj = _StatsUnpickler(io.BytesIO(vec_normalize_path.read_bytes())).load()
    except Exception as e:  # any corrupt pickle: report the file, not pickle internals
        raise PolicyFileError(
            f"cannot read {vec_normalize_path} as a pickled VecNormalize: {e}"
        ) from e
    state = getattr(obj, "__dict__", {})
    rms = state.get("obs_rms")
    rms_state = getattr(rms, "__dict__", {})
    if "mean" not in rms_state or "var" not in rms_state:
        raise PolicyFileError(
            f"{vec_normalize_path} is not a VecNormalize with observation statistics "
            "(no obs_rms.mean / obs_rms.var): save it with VecNormalize.save(path)"
        )
    if isinstance(rms_state["mean"], dict):
        raise PolicyFileError(
            f"{vec_normalize_path} normalises a dict observation; an AR-EAPO policy "
            f"observes a flat array of {OBS_DIM} values"
        )
    if not state.get("norm_obs", True):
        return ObsNormalization(np.zeros(OBS_DIM), np.ones(OBS_DIM), 0.0, math.inf, None)
    count = rms_state.get("count")
    return ObsNormalization(
        mean=np.asarray(rms_state["mean"], dtype=np.float64).reshape(-1),
        var=np.asarray(rms_state["var"], dtype=np.float64).reshape(-1),
        epsilon=float(state.get("epsilon", 1e-8)),
        clip_obs=float(state.get("clip_obs", 10.0)),
        count=None if count is None else float(count),
    )


# -- all together -------------------------------------------------------------------------


def load_policy(
    path: str | Path,
    *,
    vec_normalize: str | Path | None = None,
    squash_output: bool | None = None,
    trust_pickles: bool = False,
) -> LoadedPolicy:
    """Load an AR-EAPO actor and its observation statistics, running no code of the files.

    ``path``: a folder with ``model.zip`` and ``vec_normalize_env.pkl``, or a zip
    with ``vec_normalize_env.pkl`` beside it (``vec_normalize`` overrides that).
    ``squash_output``, ``trust_pickles``: see :func:`load_actor_network` (the
    statistics pickle is always read with the restricted unpickler).
    Raises :class:`PolicyFileError` for missing, corrupt, unsafe or incompatible files.
    """
    model_path, vec_path = resolve_policy_files(path, vec_normalize)
    training = read_training_settings(model_path)
    per_joint = training.get("action_dim") == HARDWARE_ACTION_DIM
    actor, info = load_actor_network(
        model_path,
        squash_output=squash_output,
        trust_pickles=trust_pickles,
        per_joint_action=per_joint,
    )
    if per_joint and actor.action_dim != HARDWARE_ACTION_DIM:
        raise PolicyFileError(
            f"incompatible network in {model_path}: its action has {actor.action_dim} "
            f"value(s), but {training['config_path']} trained a per-joint action of "
            f"{HARDWARE_ACTION_DIM} (env.scheme {training['scheme']}): the file and the "
            "config beside it do not belong together"
        )
    obs_norm = load_obs_normalization(vec_path)
    return LoadedPolicy(
        actor=actor,
        obs_norm=obs_norm,
        model_path=model_path.resolve(),
        vec_normalize_path=vec_path.resolve(),
        file_format=info["file_format"],
        info=info,
        training=training,
        known=identify_policy_file(model_path, info["file_format"], actor.action_dim),
    )
