"""AR-EAPO training: YAML config, checkpoints, resume, progress log and plot.

The YAML file (``configs/ar_eapo_<robot>.yaml``) holds data only::

    total_timesteps: 5000000
    seed: 0
    checkpoint_every: 1000000    # env steps between checkpoints
    trainer: jax                 # jax (ar_eapo_policy.jax_*) or sb3 (stable-baselines3)
    env: {robot: pendubot, dt: 0.01, ...}          # EnvConfig
    algorithm: {learning_rate: 5.0e-4, ...}         # AlgorithmConfig
    policy: {pi: [256, 256], vf: [512, 512], ...}   # PolicyConfig

It is loaded into frozen dataclasses; an unknown key is an error that lists the
valid keys, numbers written as strings (PyYAML reads ``1e-3`` as a string) are
converted, anything else of the wrong type is an error.

Output folder layout (``train(config, out_dir)``)::

    config.yaml              the resolved config
    progress.csv             one row per rollout
    learning_curve.png       mean reward per step and entropy over env steps
    checkpoints/model_<steps>_steps.zip + vec_normalize_<steps>_steps.pkl
    checkpoints/trainer_<steps>_steps.npz   the JAX trainer's whole state (resume point)
    model.zip + vec_normalize_env.pkl    the final policy (SB3 zip, pickled VecNormalize)

Two trainers run the same algorithm and write the same policy files:
``trainer: jax`` (``ar_eapo_policy.jax_env``, ``jax_algorithm``, ``jax_training``:
environment, rollout and update compiled together) and ``trainer: sb3`` (the
stable-baselines3 ``AREAPO`` of ``ar_eapo_policy.algorithm`` on the NumPy
environment of ``ar_eapo_policy.env``; ``env.scheme: official`` only).
"""

from __future__ import annotations

import csv
import dataclasses
import re
import time
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecNormalize

from ar_eapo_policy.algorithm import AREAPO, AlgorithmConfig, PolicyConfig
from ar_eapo_policy.env import EnvConfig, make_vec_env
from vimppi_controller.config import (
    CONFIG_DIR,
    ConfigError,
    available_configs,
    coerce_value,
    read_yaml_file,
)

MODEL_FILE = "model.zip"
VEC_NORMALIZE_FILE = "vec_normalize_env.pkl"
CHECKPOINT_DIR = "checkpoints"
PROGRESS_COLUMNS = (
    "steps",
    "wall_time_s",
    "mean_reward",
    "mean_episode_reward",
    "mean_episode_length",
    "rho_r",
    "mean_entropy",
    "policy_loss",
    "value_loss",
    "clip_fraction",
    "approx_kl",
    "up_fraction",
    "entropy_value_loss",
    "explained_variance",
)
#: The trainers (``TrainConfig.trainer``).
TRAINERS = ("jax", "sb3")


@dataclass(frozen=True)
class TrainConfig:
    """A whole training run: step budget, seed, checkpoint period and the three parts."""

    total_timesteps: int = 5_000_000
    seed: int | None = 0
    checkpoint_every: int = 1_000_000
    trainer: str = "jax"
    env: EnvConfig = field(default_factory=EnvConfig)
    algorithm: AlgorithmConfig = field(default_factory=AlgorithmConfig)
    policy: PolicyConfig = field(default_factory=PolicyConfig)

    def __post_init__(self) -> None:
        if self.total_timesteps < 1:
            raise ValueError("total_timesteps must be at least 1")
        if self.checkpoint_every < 1:
            raise ValueError("checkpoint_every must be at least 1")
        if self.trainer not in TRAINERS:
            raise ValueError(
                f"unknown trainer {self.trainer!r}: choose one of {', '.join(TRAINERS)}"
            )
        if self.trainer == "sb3" and self.env.scheme != "official":
            raise ValueError(
                f"env.scheme {self.env.scheme!r} needs trainer: jax (the stable-baselines3 "
                "trainer's NumPy environment implements the official scheme only)"
            )
        steps_per_rollout = self.env.n_envs * self.algorithm.n_steps
        if self.algorithm.batch_size > steps_per_rollout:
            raise ValueError(
                f"algorithm.batch_size ({self.algorithm.batch_size}) exceeds the steps per "
                f"rollout env.n_envs * algorithm.n_steps = {steps_per_rollout}"
            )

    def to_dict(self) -> dict[str, Any]:
        return {
            "total_timesteps": self.total_timesteps,
            "seed": self.seed,
            "checkpoint_every": self.checkpoint_every,
            "trainer": self.trainer,
            "env": self.env.to_dict(),
            "algorithm": self.algorithm.to_dict(),
            "policy": self.policy.to_dict(),
        }


# ---------------------------------------------------------------------------
# Loading and validation
# ---------------------------------------------------------------------------

_SECTIONS = {"env": EnvConfig, "algorithm": AlgorithmConfig, "policy": PolicyConfig}


def _build(cls: type, data: Any, where: str) -> Any:
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{where or 'config'} must be a mapping, got {type(data).__name__}")
    names = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(data) - set(names))
    if unknown:
        prefix = f"{where}." if where else ""
        raise ConfigError(
            f"unknown key(s) {', '.join(prefix + str(k) for k in unknown)} in the AR-EAPO "
            f"training config; valid keys{' of ' + where if where else ''}: {', '.join(names)}"
        )
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for name, value in data.items():
        full = f"{where}.{name}" if where else name
        if name in _SECTIONS and not where:
            kwargs[name] = _build(_SECTIONS[name], value, name)
        else:
            kwargs[name] = coerce_value(value, hints[name], full)
    try:
        return cls(**kwargs)
    except ConfigError:
        raise
    except ValueError as err:
        raise ConfigError(f"invalid AR-EAPO training config: {err}") from None


def config_from_dict(data: dict[str, Any]) -> TrainConfig:
    """Validate a nested dict (the YAML content) into a ``TrainConfig``."""
    return _build(TrainConfig, data, "")


def shipped_training_configs() -> list[str]:
    """Names of the shipped AR-EAPO training configs (``configs/ar_eapo_*.yaml``).

    The controller configs that share the prefix (``ar_eapo_hardware_<robot>``, settings
    of the ``ar-eapo-hardware`` controller) are left out: a training config sets
    ``total_timesteps``.
    """
    out = []
    for name in available_configs():
        if not name.startswith("ar_eapo_"):
            continue
        try:
            data = read_yaml_file(CONFIG_DIR / f"{name}.yaml")
        except ConfigError:
            continue
        if isinstance(data, dict) and "total_timesteps" in data:
            out.append(name)
    return out


def load_config(path: str | Path) -> TrainConfig:
    """Read and validate a training config: a YAML path, or a name in ``configs/``.

    ``"ar_eapo_pendubot"`` names the shipped ``configs/ar_eapo_pendubot.yaml``
    (package data in a non-editable install). Raises ``FileNotFoundError`` for
    neither, ``ConfigError`` for bad YAML (file and line), keys or values.
    """
    path = Path(path).expanduser()
    if (
        not path.is_file()
        and path.name == str(path)
        and (CONFIG_DIR / f"{path.stem}.yaml").is_file()
    ):
        path = CONFIG_DIR / f"{path.stem}.yaml"
    if not path.is_file():
        shipped = ", ".join(shipped_training_configs())
        raise FileNotFoundError(
            f"AR-EAPO training config {path} does not exist: pass a YAML file or the name of "
            f"a shipped one ({shipped})"
        )
    data = read_yaml_file(path)
    try:
        return config_from_dict(data or {})
    except ConfigError as err:
        raise ConfigError(f"{path}: {err}") from None


def save_config(config: TrainConfig, path: str | Path) -> None:
    """Write the resolved config as YAML (it loads back to an equal config)."""
    with Path(path).open("w") as f:
        yaml.safe_dump(config.to_dict(), f, sort_keys=False)


# ---------------------------------------------------------------------------
# Checkpoints
# ---------------------------------------------------------------------------

_CKPT_RE = re.compile(r"model_(\d+)_steps\.zip$")


def checkpoint_paths(directory: str | Path, steps: int) -> tuple[Path, Path]:
    """Model zip and VecNormalize pickle of the checkpoint at ``steps``."""
    d = Path(directory)
    return d / f"model_{steps}_steps.zip", d / f"vec_normalize_{steps}_steps.pkl"


def resolve_resume(path: str | Path) -> tuple[Path, Path]:
    """Model zip and VecNormalize pickle to resume from.

    ``path`` is a checkpoint zip (``model_<steps>_steps.zip`` or ``model.zip``),
    a run folder (its latest checkpoint, else its final ``model.zip``) or a
    checkpoints folder.
    """
    path = Path(path)
    if path.is_dir():
        ckpt_dir = path / CHECKPOINT_DIR if (path / CHECKPOINT_DIR).is_dir() else path
        found = sorted(
            (int(m.group(1)), p)
            for p in ckpt_dir.glob("model_*_steps.zip")
            if (m := _CKPT_RE.search(p.name))
        )
        if found:
            return checkpoint_paths(ckpt_dir, found[-1][0])
        if (path / MODEL_FILE).is_file():
            return path / MODEL_FILE, path / VEC_NORMALIZE_FILE
        raise FileNotFoundError(f"no checkpoint (model_<steps>_steps.zip) or model.zip in {path}")
    if not path.is_file():
        raise FileNotFoundError(f"checkpoint {path} does not exist")
    m = _CKPT_RE.search(path.name)
    pkl = (
        checkpoint_paths(path.parent, int(m.group(1)))[1] if m else path.parent / VEC_NORMALIZE_FILE
    )
    return path, pkl


def save_policy(model: AREAPO, model_path: Path, vec_path: Path) -> None:
    """SB3 save of the algorithm plus the pickled ``VecNormalize`` (if any)."""
    model.save(model_path)
    vec = model.get_vec_normalize_env()
    if vec is not None:
        vec.save(str(vec_path))


# ---------------------------------------------------------------------------
# Callback: progress bar, CSV, checkpoints
# ---------------------------------------------------------------------------


class TrainingMonitor(BaseCallback):
    """After each rollout: a CSV row, the progress bar, and a checkpoint when due."""

    def __init__(
        self,
        out_dir: Path,
        total_timesteps: int,
        checkpoint_every: int,
        wall_offset: float = 0.0,
        show_progress: bool = True,
    ) -> None:
        super().__init__()
        self.out_dir = out_dir
        self.total = total_timesteps
        self.checkpoint_every = checkpoint_every
        self.wall_offset = wall_offset
        self.show_progress = show_progress
        self._bar: Any = None
        self._pending: dict[str, float] | None = None
        self._next_ckpt = 0
        self.stop_requested = False

    def _on_training_start(self) -> None:
        from tqdm import tqdm

        self._t0 = time.time()
        done = self.model.num_timesteps
        self._next_ckpt = (done // self.checkpoint_every + 1) * self.checkpoint_every
        self._bar = tqdm(
            total=self.total,
            initial=done,
            unit="step",
            unit_scale=True,
            desc="AR-EAPO",
            disable=not self.show_progress,
            mininterval=5.0,
        )
        self._csv_path = self.out_dir / "progress.csv"
        if not self._csv_path.exists():
            with self._csv_path.open("w", newline="") as f:
                csv.writer(f).writerow(PROGRESS_COLUMNS)

    def wall_time(self) -> float:
        return self.wall_offset + time.time() - self._t0

    def request_stop(self) -> None:
        """Stop after the current environment step (the run is then saved as usual)."""
        self.stop_requested = True

    def _on_step(self) -> bool:
        return not self.stop_requested

    def _on_rollout_end(self) -> None:
        # Loss statistics of this rollout's update arrive with the next rollout
        # start; the row is written then (or at training end).
        self._flush()
        model: AREAPO = self.model  # type: ignore[assignment]
        eps = list(model.ep_info_buffer or [])
        self._pending = {
            "steps": model.num_timesteps,
            "mean_reward": model.rollout_stats.get("mean_reward", np.nan),
            "mean_episode_reward": float(np.mean([e["r"] for e in eps])) if eps else np.nan,
            "mean_episode_length": float(np.mean([e["l"] for e in eps])) if eps else np.nan,
            "rho_r": model.rollout_stats.get("rho_r", np.nan),
            "mean_entropy": model.rollout_stats.get("mean_entropy", np.nan),
        }
        self._bar.update(model.num_timesteps - self._bar.n)
        self._bar.set_postfix(
            reward=f"{self._pending['mean_reward']:.3f}",
            entropy=f"{self._pending['mean_entropy']:.2f}",
            refresh=False,
        )
        if model.num_timesteps >= self._next_ckpt:
            self.save_checkpoint()
            self._next_ckpt = (
                model.num_timesteps // self.checkpoint_every + 1
            ) * self.checkpoint_every

    def _on_rollout_start(self) -> None:
        self._flush()

    def _flush(self) -> None:
        if self._pending is None:
            return
        model: AREAPO = self.model  # type: ignore[assignment]
        row = dict(self._pending)
        row["wall_time_s"] = self.wall_time()
        for key in (
            "policy_loss",
            "value_loss",
            "clip_fraction",
            "approx_kl",
            "entropy_value_loss",
            "explained_variance",
        ):
            row[key] = model.train_stats.get(key, np.nan)
        with self._csv_path.open("a", newline="") as f:
            csv.writer(f).writerow([row.get(c, np.nan) for c in PROGRESS_COLUMNS])
        self._pending = None

    def save_checkpoint(self) -> None:
        model: AREAPO = self.model  # type: ignore[assignment]
        ckpt_dir = self.out_dir / CHECKPOINT_DIR
        ckpt_dir.mkdir(exist_ok=True)
        model.wall_time_s = self.wall_time()  # type: ignore[attr-defined]
        save_policy(model, *checkpoint_paths(ckpt_dir, model.num_timesteps))

    def _on_training_end(self) -> None:
        self._flush()
        if self._bar is not None:
            self._bar.close()


# ---------------------------------------------------------------------------
# Plot
# ---------------------------------------------------------------------------


def plot_learning_curve(csv_path: str | Path, png_path: str | Path, title: str = "") -> None:
    """Mean reward per step (and the average-reward estimate) and mean entropy
    over env steps, from ``progress.csv``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with Path(csv_path).open() as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return
    steps = np.array([float(r["steps"]) for r in rows])
    col = {c: np.array([float(r[c]) for r in rows]) for c in PROGRESS_COLUMNS if c in rows[0]}
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    ax1.plot(steps, col["mean_reward"], lw=0.8, label="mean reward per step (rollout)")
    if len(steps) > 10:
        k = max(len(steps) // 50, 1)
        kernel = np.ones(k) / k
        smooth = np.convolve(col["mean_reward"], kernel, mode="valid")
        ax1.plot(steps[k - 1 :], smooth, lw=1.5, label=f"moving average ({k} rollouts)")
    ax1.set_ylabel("reward per step")
    ax1.grid(alpha=0.3)
    ax1.legend(loc="lower right", fontsize=8)
    ax2.plot(steps, col["mean_entropy"], lw=0.8, color="C2")
    ax2.set_ylabel("entropy  -log pi  [nats]")
    ax2.set_xlabel("environment steps")
    ax2.grid(alpha=0.3)
    if title:
        ax1.set_title(title)
    fig.tight_layout()
    fig.savefig(png_path, dpi=120)
    plt.close(fig)


# ---------------------------------------------------------------------------
# Training
# ---------------------------------------------------------------------------


def _inside(path: Path, folder: Path) -> bool:
    try:
        path.resolve().relative_to(folder.resolve())
    except ValueError:
        return False
    return True


def train(
    config: TrainConfig,
    out_dir: str | Path,
    *,
    resume: str | Path | None = None,
    force: bool = False,
    show_progress: bool = True,
    on_start: Any = None,
    log: Any = print,
) -> Any:
    """Train AR-EAPO into ``out_dir`` (layout in the module docstring).

    ``resume``: a checkpoint or run folder (see ``resolve_resume``); the step
    count, the averages and the normalisation statistics (with the JAX trainer:
    its whole state) continue from it and training goes on to
    ``config.total_timesteps``. Without ``resume`` an existing, non-empty
    ``out_dir`` is refused unless ``force`` (which deletes the old run's progress
    log and checkpoints); resuming another run into a folder that holds a policy
    is refused too. ``on_start(monitor)`` is called before training starts: a
    script can keep the monitor to ``request_stop()`` it (for example on SIGINT);
    a stopped run saves its final policy and a checkpoint at the step reached,
    from which ``resume`` continues. ``log``: where the JAX trainer's progress
    lines go when ``show_progress`` is off (one a minute).

    Returns the ``AREAPO`` model (``trainer: sb3``) or the ``JaxTrainer``; both
    have ``num_timesteps``.
    """
    out = Path(out_dir)
    if resume is None and out.exists() and any(out.iterdir()) and not force:
        raise FileExistsError(
            f"output folder {out} exists and is not empty: pass --force to overwrite it "
            "or --resume to continue a run"
        )
    if (
        resume is not None
        and (out / MODEL_FILE).exists()
        and not force
        and not _inside(Path(resume), out)
    ):
        raise FileExistsError(
            f"{out} holds a trained policy ({MODEL_FILE}) of another run than {resume}: "
            "pass --force to overwrite it or choose another --out"
        )
    out.mkdir(parents=True, exist_ok=True)
    if resume is None and force:
        (out / "progress.csv").unlink(missing_ok=True)
        ckpt = out / CHECKPOINT_DIR
        if ckpt.is_dir():
            for stale in ckpt.iterdir():
                if stale.is_file():
                    stale.unlink()
    save_config(config, out / "config.yaml")
    if config.trainer == "jax":
        return _train_jax(config, out, resume, show_progress, on_start, log)
    return _train_sb3(config, out, resume, show_progress, on_start)


def _train_sb3(
    config: TrainConfig, out: Path, resume: Any, show_progress: bool, on_start: Any
) -> AREAPO:
    venv = make_vec_env(config.env, seed=config.seed)
    wall_offset = 0.0
    if resume is not None:
        model_path, vec_path = resolve_resume(resume)
        if isinstance(venv, VecNormalize):
            if not vec_path.is_file():
                raise FileNotFoundError(
                    f"cannot resume from {model_path}: its normalisation statistics "
                    f"{vec_path} are missing"
                )
            venv = VecNormalize.load(str(vec_path), venv.venv)
            venv.training = True
        model = AREAPO.load(model_path, env=venv, device="cpu")
        wall_offset = float(getattr(model, "wall_time_s", 0.0))
        _check_remaining(model.num_timesteps, config, model_path)
    else:
        model = AREAPO.from_config(venv, config.algorithm, config.policy, seed=config.seed)

    monitor = TrainingMonitor(
        out, config.total_timesteps, config.checkpoint_every, wall_offset, show_progress
    )
    if on_start is not None:
        on_start(monitor)
    remaining = config.total_timesteps - model.num_timesteps
    model.learn(remaining, callback=monitor, reset_num_timesteps=resume is None)
    model.wall_time_s = monitor.wall_time()  # type: ignore[attr-defined]
    save_policy(model, out / MODEL_FILE, out / VEC_NORMALIZE_FILE)
    monitor.save_checkpoint()
    plot_learning_curve(
        out / "progress.csv",
        out / "learning_curve.png",
        f"AR-EAPO {config.env.robot}: {model.num_timesteps:,} steps, "
        f"{monitor.wall_time() / 60:.1f} min",
    )
    return model


def _check_remaining(steps: int, config: TrainConfig, source: Path) -> None:
    if steps >= config.total_timesteps:
        raise ConfigError(
            f"checkpoint {source} already has {steps} steps, not fewer "
            f"than total_timesteps {config.total_timesteps}: raise --total-steps"
        )


class StopFlag:
    """What ``on_start`` receives from the JAX trainer: ``request_stop()`` ends the run
    after the current iteration (it is then saved as usual)."""

    def __init__(self) -> None:
        self.stop_requested = False

    def request_stop(self) -> None:
        self.stop_requested = True


def _resume_jax(trainer: Any, resume: str | Path) -> Path:
    """Load the resume point into ``trainer``: the trainer state of the latest (or the
    named) checkpoint, else the SB3 files. Returns the file used."""
    from ar_eapo_policy.jax_training import latest_trainer_checkpoint, trainer_checkpoint_path

    path = Path(resume)
    npz: Path | None = None
    if path.is_file() and path.suffix == ".npz":
        npz = path
    elif path.is_dir():
        ckpt_dir = path / CHECKPOINT_DIR if (path / CHECKPOINT_DIR).is_dir() else path
        npz = latest_trainer_checkpoint(ckpt_dir)
    elif path.is_file() and (m := _CKPT_RE.search(path.name)):
        candidate = trainer_checkpoint_path(path.parent, int(m.group(1)))
        npz = candidate if candidate.is_file() else None
    if npz is not None:
        trainer.load_trainer_state(npz)
        return npz
    model_path, vec_path = resolve_resume(path)
    if not vec_path.is_file():
        raise FileNotFoundError(
            f"cannot resume from {model_path}: its normalisation statistics {vec_path} are missing"
        )
    trainer.load_sb3(model_path, vec_path)
    return model_path


def _truncate_progress(csv_path: Path, steps: int) -> None:
    """Drop rows past ``steps`` (written after the checkpoint a run resumes from)."""
    if not csv_path.is_file():
        return
    with csv_path.open() as f:
        rows = list(csv.reader(f))
    if not rows:
        return
    kept = [rows[0]] + [r for r in rows[1:] if r and float(r[0]) <= steps]
    if len(kept) != len(rows):
        with csv_path.open("w", newline="") as f:
            csv.writer(f).writerows(kept)


def _train_jax(
    config: TrainConfig,
    out: Path,
    resume: Any,
    show_progress: bool,
    on_start: Any,
    log: Any,
) -> Any:
    from collections import deque

    from tqdm import tqdm

    from ar_eapo_policy.jax_training import (
        KEEP_TRAINER_CHECKPOINTS,
        TRAINER_FILE_RE,
        JaxTrainer,
        trainer_checkpoint_path,
    )

    trainer = JaxTrainer(config)
    if resume is not None:
        source = _resume_jax(trainer, resume)
        _check_remaining(trainer.num_timesteps, config, source)
        if not show_progress:
            log(f"resumed from {source} at {trainer.num_timesteps:,} steps")
    csv_path = out / "progress.csv"
    _truncate_progress(csv_path, trainer.num_timesteps)
    if not csv_path.exists():
        with csv_path.open("w", newline="") as f:
            csv.writer(f).writerow(PROGRESS_COLUMNS)
    stop = StopFlag()
    if on_start is not None:
        on_start(stop)

    ckpt_dir = out / CHECKPOINT_DIR
    every = config.checkpoint_every
    t0 = time.time()

    def wall() -> float:
        return trainer.wall_offset + time.time() - t0

    def checkpoint() -> None:
        ckpt_dir.mkdir(exist_ok=True)
        w = wall()
        steps = trainer.num_timesteps
        trainer.export_sb3(*checkpoint_paths(ckpt_dir, steps), w)
        trainer.save_trainer_state(trainer_checkpoint_path(ckpt_dir, steps), w)
        old = sorted(
            (int(m.group(1)), p)
            for p in ckpt_dir.glob("trainer_*_steps.npz")
            if (m := TRAINER_FILE_RE.search(p.name))
        )
        for _, p in old[:-KEEP_TRAINER_CHECKPOINTS]:
            p.unlink()

    next_ckpt = (trainer.num_timesteps // every + 1) * every
    episodes: deque[tuple[float, float]] = deque(maxlen=100)
    bar = tqdm(
        total=config.total_timesteps,
        initial=trainer.num_timesteps,
        unit="step",
        unit_scale=True,
        desc=f"AR-EAPO {config.env.robot}",
        disable=not show_progress,
        mininterval=5.0,
    )
    last_log = time.time()
    start_steps = trainer.num_timesteps
    if not show_progress:
        log(f"compiling the iteration ({trainer.steps_per_iteration} steps per call)")
    try:
        while trainer.num_timesteps < config.total_timesteps and not stop.stop_requested:
            metrics = trainer.step()
            done = metrics["dones"]
            returns = metrics["episode_returns"][done]
            lengths = metrics["episode_lengths"][done]
            episodes.extend(zip(returns.tolist(), lengths.tolist(), strict=True))
            row = {k: v for k, v in metrics.items() if np.ndim(v) == 0}
            row["steps"] = trainer.num_timesteps
            row["wall_time_s"] = wall()
            if episodes:
                row["mean_episode_reward"] = float(np.mean([e[0] for e in episodes]))
                row["mean_episode_length"] = float(np.mean([e[1] for e in episodes]))
            with csv_path.open("a", newline="") as f:
                csv.writer(f).writerow([row.get(c, np.nan) for c in PROGRESS_COLUMNS])
            bar.update(trainer.num_timesteps - bar.n)
            bar.set_postfix(
                reward=f"{row['mean_reward']:.3f}", up=f"{row['up_fraction']:.2f}", refresh=False
            )
            if not show_progress and time.time() - last_log >= 60.0:
                last_log = time.time()
                rate = (trainer.num_timesteps - start_steps) / max(time.time() - t0, 1e-9)
                eta = (config.total_timesteps - trainer.num_timesteps) / max(rate, 1e-9)
                log(
                    f"{trainer.num_timesteps:>11,} / {config.total_timesteps:,} steps "
                    f"({100 * trainer.num_timesteps / config.total_timesteps:5.1f} %)  "
                    f"{rate:7,.0f} steps/s  reward {row['mean_reward']:.4f}  "
                    f"up {row['up_fraction']:.3f}  entropy {row['mean_entropy']:.3f}  "
                    f"wall {wall() / 60:.1f} min  ETA {eta / 60:.1f} min"
                )
            if trainer.num_timesteps >= next_ckpt:
                checkpoint()
                next_ckpt = (trainer.num_timesteps // every + 1) * every
    finally:
        bar.close()
    checkpoint()
    trainer.export_sb3(out / MODEL_FILE, out / VEC_NORMALIZE_FILE, wall())
    plot_learning_curve(
        csv_path,
        out / "learning_curve.png",
        f"AR-EAPO {config.env.robot}: {trainer.num_timesteps:,} steps, {wall() / 60:.1f} min",
    )
    if not show_progress:
        log(f"saved {out / MODEL_FILE} at {trainer.num_timesteps:,} steps, {wall() / 60:.1f} min")
    return trainer


# ---------------------------------------------------------------------------
# Quick check of a trained policy in the training environment
# ---------------------------------------------------------------------------


def evaluate_swingup(run_dir: str | Path, seconds: float = 10.0, seed: int = 0) -> dict[str, float]:
    """Deterministic rollout of a saved policy in its training environment.

    Starts near rest (the training start distribution, ``seed``), runs
    ``seconds`` of ``env.dt`` steps without truncation and returns the time the
    end-effector spends above ``0.9 (l1 + l2)`` [s] (the competition's "up"
    line), the time of the first crossing [s] (``nan`` if never), the maximum
    end-effector height [m] and the mean reward per step. A quick, harness-free
    check; the competition scores come from the evaluation harness.
    """
    from ar_eapo_policy.env import SwingUpEnv
    from vimppi_controller.model import ee_height_terms

    run = Path(run_dir)
    config = load_config(run / "config.yaml")
    env_cfg = dataclasses.replace(config.env, random_truncation_probability=0.0)
    n_steps = round(seconds / env_cfg.dt)
    env_cfg = dataclasses.replace(env_cfg, max_steps=n_steps + 1)
    model = AREAPO.load(run / MODEL_FILE, device="cpu")
    env = SwingUpEnv(env_cfg)
    norm = None
    if env_cfg.norm_obs:
        from stable_baselines3.common.vec_env import DummyVecEnv

        norm = VecNormalize.load(str(run / VEC_NORMALIZE_FILE), DummyVecEnv([lambda: env]))
        norm.training = False
    obs, _ = env.reset(seed=seed)
    p = env.params
    line = 0.9 * (p.l1 + p.l2)
    heights, rewards = [], []
    for _ in range(n_steps):
        o = norm.normalize_obs(obs[None]) if norm is not None else obs[None]
        action, _ = model.predict(o, deterministic=True)
        obs, r, _, _, _ = env.step(action[0])
        rewards.append(r)
        heights.append(float(ee_height_terms(p, env.x[0], env.x[1], np)))
    h = np.array(heights)
    up = h > line
    return {
        "uptime_s": float(up.sum() * env_cfg.dt),
        "first_up_s": float((np.argmax(up) + 1) * env_cfg.dt) if up.any() else float("nan"),
        "max_height_m": float(h.max()),
        "mean_reward": float(np.mean(rewards)),
        "seconds": float(n_steps * env_cfg.dt),
    }
