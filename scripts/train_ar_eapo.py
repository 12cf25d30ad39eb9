"""Train an AR-EAPO swing-up policy (pendubot or acrobot).

    python scripts/train_ar_eapo.py --config configs/ar_eapo_pendubot.yaml --out runs/pendubot
    vimppi-train-ar-eapo --config ar_eapo_pendubot --out runs/pendubot   # installed command
    python scripts/train_ar_eapo.py --config ... --out runs/pendubot --resume runs/pendubot

Writes into ``--out``: the resolved ``config.yaml``, ``progress.csv`` (one row
per rollout: steps, wall time, mean reward, average-reward estimate, entropy,
losses), ``learning_curve.png``, ``checkpoints/`` (model zip + VecNormalize
pickle every ``checkpoint_every`` steps) and the final policy ``model.zip`` +
``vec_normalize_env.pkl``, the format ``ar_eapo_policy.loader`` reads. An
existing output folder is refused unless ``--force`` (start over) or
``--resume`` (continue from its latest checkpoint, or from a given checkpoint).
Ctrl-C (SIGINT) or SIGTERM stops the run cleanly: the policy and a checkpoint
are saved at the step reached, and ``--resume`` continues from there; a second
Ctrl-C aborts at once.

The config's ``trainer`` picks the implementation: ``jax`` (default; environment,
rollout and update compiled together, ``checkpoints/trainer_<steps>_steps.npz``
holds the whole state for an exact resume) or ``sb3`` (stable-baselines3).
With ``--no-progress`` the run prints a progress line a minute instead of a bar
(for a log file)::

    nice -n 19 python scripts/train_ar_eapo.py --config configs/ar_eapo_pendubot_v3.yaml \
        --out runs/pendubot --no-progress > runs/pendubot.log 2>&1 &

This script turns on JAX's float64 mode (the environment's physics run in float64,
the networks in float32).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import signal
import sys
import time
from pathlib import Path

import jax
import torch

if (Path(__file__).resolve().parents[1] / "vimppi_controller").is_dir():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # a checkout: its sources

from ar_eapo_policy.training import load_config, train
from vimppi_controller.deadline import thread_env
from vimppi_controller.errors import exit_on_input_error


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--config",
        required=True,
        help="training YAML (configs/ar_eapo_<robot>.yaml) or a shipped name (ar_eapo_pendubot)",
    )
    parser.add_argument("--out", required=True, help="output folder of the run")
    parser.add_argument("--total-steps", type=int, default=None, help="override total_timesteps")
    parser.add_argument(
        "--resume", default=None, help="checkpoint zip or run folder to continue from"
    )
    parser.add_argument("--force", action="store_true", help="overwrite a non-empty --out")
    parser.add_argument(
        "--threads", type=int, default=1, help="torch threads of trainer: sb3 (default 1)"
    )
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    parser.add_argument(
        "--single-thread",
        action="store_true",
        help="one XLA compute thread (steadier where other jobs share the cores)",
    )
    args = parser.parse_args(argv)

    if args.total_steps is not None and args.total_steps < 1:
        parser.error(f"--total-steps must be at least 1, got {args.total_steps}")
    if args.threads < 1:
        parser.error(f"--threads must be at least 1, got {args.threads}")
    torch.set_num_threads(args.threads)
    if args.single_thread:  # read when JAX starts its CPU backend, which has not happened yet
        # PJRT_NPROC / NPROC size XLA's own pool, the Eigen flag Eigen's. Until 2026-12-24
        # this option set only the Eigen flag, and XLA's pool kept a thread per core.
        os.environ.update(thread_env(1))
    jax.config.update("jax_enable_x64", True)  # the JAX environment's physics in float64
    with exit_on_input_error(parser.prog):
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    config = load_config(args.config)
    if args.total_steps is not None:
        config = dataclasses.replace(config, total_timesteps=args.total_steps)

    def install_stop_handlers(monitor) -> None:
        def stop(signum, frame) -> None:
            print(f"\nsignal {signum}: stopping after this step and saving", file=sys.stderr)
            monitor.request_stop()
            signal.signal(signal.SIGINT, signal.default_int_handler)

        signal.signal(signal.SIGINT, stop)
        signal.signal(signal.SIGTERM, stop)

    model = train(
        config,
        args.out,
        resume=args.resume,
        force=args.force,
        show_progress=not args.no_progress,
        on_start=install_stop_handlers,
        log=lambda line: print(f"[{time.strftime('%Y-%m-%d %H:%M:%S')}] {line}", flush=True),
    )
    print(f"trained {model.num_timesteps} steps; policy saved in {Path(args.out) / 'model.zip'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
