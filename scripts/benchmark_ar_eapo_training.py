"""Training throughput of AR-EAPO: vectorised NumPy env against DummyVecEnv.

    python scripts/benchmark_ar_eapo_training.py [--rollouts 2] [--repeats 1]

Builds the full-size network of configs/ar_eapo_pendubot.yaml (64 envs, 128 steps
per rollout), runs ``--rollouts`` rollouts plus updates with one torch thread for
each environment kind and prints env steps per second (median over ``--repeats``),
the ratio, and the cost of the environments alone [us per env-step].
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import torch

if (Path(__file__).resolve().parents[1] / "vimppi_controller").is_dir():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # a checkout: its sources

from ar_eapo_policy.algorithm import AREAPO
from ar_eapo_policy.env import make_vec_env
from ar_eapo_policy.training import load_config
from vimppi_controller.errors import exit_on_input_error


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--config",
        default="ar_eapo_pendubot",
        help="training YAML or a shipped name (default ar_eapo_pendubot)",
    )
    parser.add_argument("--rollouts", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    with exit_on_input_error(parser.prog):
        config = load_config(args.config)
    steps = args.rollouts * config.env.n_envs * config.algorithm.n_steps
    results = {}
    for vectorized in (True, False):
        env_cfg = dataclasses.replace(config.env, vectorized=vectorized)
        rates, env_costs = [], []
        for _ in range(args.repeats):
            venv = make_vec_env(env_cfg, seed=0)
            model = AREAPO.from_config(venv, config.algorithm, config.policy, seed=0)
            t0 = time.perf_counter()
            model.learn(steps)
            rates.append(steps / (time.perf_counter() - t0))
            actions = np.zeros((env_cfg.n_envs, 1))
            venv.reset()
            t0 = time.perf_counter()
            for _ in range(100):
                venv.step(actions)
            env_costs.append((time.perf_counter() - t0) / (100 * env_cfg.n_envs) * 1e6)
        name = "SwingUpVecEnv" if vectorized else "DummyVecEnv"
        results[name] = statistics.median(rates)
        print(
            f"{name:14s} {results[name]:8.0f} env steps/s (training), "
            f"env alone {statistics.median(env_costs):6.1f} us per env-step"
        )
    ratio = results["SwingUpVecEnv"] / results["DummyVecEnv"]
    print(f"ratio SwingUpVecEnv / DummyVecEnv: {ratio:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
