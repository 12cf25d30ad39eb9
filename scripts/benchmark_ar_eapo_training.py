"""Training throughput of AR-EAPO: the JAX trainer against today's stable-baselines3 one.

    python scripts/benchmark_ar_eapo_training.py [--repeats 5] [--iterations 3]
        [--variant NAME:KEY=VALUE,...] [--out results/ar_eapo_training/benchmark.md]

Measures environment steps per second of whole training iterations (rollout of
``n_envs x n_steps`` steps plus the update) for

* ``sb3``: today's trainer, ``trainer: sb3`` (stable-baselines3 ``AREAPO`` on the
  NumPy ``SwingUpVecEnv``, torch with ``--threads`` threads, the training script's
  default 1), ``--sb3-rollouts`` rollouts per measurement;
* ``jax``: the config as given, ``trainer: jax`` (first iteration, the compilation,
  excluded and reported apart), ``--iterations`` iterations per measurement;
* each ``--variant``: the JAX trainer with config overrides, e.g.
  ``--variant epochs2:algorithm.n_epochs=2`` or
  ``--variant v3:env.scheme=simulation_v3,env.random_truncation_probability=0``.

The kinds take turns within each of ``--repeats`` rounds (so a change of the
machine's load hits all of them alike) and the table gives the median and range
of each, with the machine, the load average and the settings. The machine is
shared: compare rows of one run, not absolute rates across runs.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import jax
import torch

if (Path(__file__).resolve().parents[1] / "vimppi_controller").is_dir():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # a checkout: its sources

from ar_eapo_policy.algorithm import AREAPO
from ar_eapo_policy.env import make_vec_env
from ar_eapo_policy.training import TrainConfig, config_from_dict, load_config
from vimppi_controller.errors import exit_on_input_error


def override(config: TrainConfig, spec: str) -> TrainConfig:
    """``config`` with ``section.key=value`` overrides (comma separated, YAML values)."""
    import yaml

    data = config.to_dict()
    items, depth, cur = [], 0, ""
    for ch in spec:  # split on commas outside brackets: policy.vf=[256,256] is one item
        depth += {"[": 1, "]": -1}.get(ch, 0)
        if ch == "," and depth == 0:
            items.append(cur)
            cur = ""
        else:
            cur += ch
    items.append(cur)
    for item in filter(None, items):
        key, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"variant override {item!r} is not KEY=VALUE")
        *sections, name = key.strip().split(".")
        target = data
        for s in sections:
            if s not in target or not isinstance(target[s], dict):
                raise ValueError(f"variant override {item!r}: no config section {s!r}")
            target = target[s]
        target[name] = yaml.safe_load(value)
    return config_from_dict(data)


def sb3_rate(config: TrainConfig, rollouts: int) -> float:
    """Steps per second of ``rollouts`` rollouts + updates of today's trainer."""
    cfg = dataclasses.replace(
        config, trainer="sb3", env=dataclasses.replace(config.env, vectorized=True)
    )
    venv = make_vec_env(cfg.env, seed=0)
    model = AREAPO.from_config(venv, cfg.algorithm, cfg.policy, seed=0)
    steps = rollouts * cfg.env.n_envs * cfg.algorithm.n_steps
    t0 = time.perf_counter()
    model.learn(steps)
    return steps / (time.perf_counter() - t0)


class JaxRun:
    """A JAX trainer compiled once; ``rate()`` times ``iterations`` more iterations."""

    def __init__(self, config: TrainConfig) -> None:
        from ar_eapo_policy.jax_training import JaxTrainer

        self.trainer = JaxTrainer(dataclasses.replace(config, trainer="jax"))
        t0 = time.perf_counter()
        self.trainer.step()
        self.compile_s = time.perf_counter() - t0

    def rate(self, iterations: int) -> float:
        t0 = time.perf_counter()
        for _ in range(iterations):
            self.trainer.step()
        return iterations * self.trainer.steps_per_iteration / (time.perf_counter() - t0)


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} CPUs, {platform.system()} {platform.release()}"


def describe(config: TrainConfig) -> str:
    a, p, e = config.algorithm, config.policy, config.env
    return (
        f"{e.robot}, scheme {e.scheme}, {e.n_envs} envs x {a.n_steps} steps, batch "
        f"{a.batch_size}, {a.n_epochs} epochs, pi {list(p.pi)} vf {list(p.vf)}"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--config", default="ar_eapo_pendubot", help="training YAML or name")
    parser.add_argument("--repeats", type=int, default=5, help="rounds (default 5)")
    parser.add_argument("--iterations", type=int, default=3, help="JAX iterations per round")
    parser.add_argument("--sb3-rollouts", type=int, default=1, help="SB3 rollouts per round")
    parser.add_argument("--threads", type=int, default=1, help="torch threads of sb3")
    parser.add_argument(
        "--variant", action="append", default=[], metavar="NAME:OVERRIDES",
        help="a JAX variant, e.g. epochs2:algorithm.n_epochs=2 (repeatable)",
    )  # fmt: skip
    parser.add_argument("--no-sb3", action="store_true", help="skip today's trainer")
    parser.add_argument("--out", default=None, help="also write the report (markdown) here")
    args = parser.parse_args(argv)
    for name in ("repeats", "iterations", "sb3_rollouts", "threads"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} must be at least 1")
    torch.set_num_threads(args.threads)
    jax.config.update("jax_enable_x64", True)  # as scripts/train_ar_eapo.py
    with exit_on_input_error(parser.prog):
        base = load_config(args.config)
        variants = {"jax": base}
        for spec in args.variant:
            name, sep, overrides = spec.partition(":")
            if not sep or not name:
                parser.error(f"--variant {spec!r}: expected NAME:KEY=VALUE,...")
            variants[name] = override(base, overrides)
        return run(args, base, variants)


def run(args: argparse.Namespace, base: TrainConfig, variants: dict[str, TrainConfig]) -> int:
    lines = [
        "# AR-EAPO training throughput",
        "",
        f"Command: `python scripts/benchmark_ar_eapo_training.py {' '.join(sys.argv[1:])}`",
        "",
        f"- machine: {machine()}",
        f"- load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())}",
        f"- jax {jax.__version__}, torch {torch.__version__} ({args.threads} thread(s) for sb3), "
        f"XLA_FLAGS={os.environ.get('XLA_FLAGS', '')!r}",
        f"- rounds: {args.repeats}; per round: sb3 {args.sb3_rollouts} rollout(s), "
        f"jax {args.iterations} iteration(s) (after a compiling one)",
        "",
    ]
    print("\n".join(lines), flush=True)
    runs = {}
    for name, cfg in variants.items():
        runs[name] = JaxRun(cfg)
        print(f"compiled {name}: {runs[name].compile_s:.1f} s ({describe(cfg)})", flush=True)
    rates: dict[str, list[float]] = {name: [] for name in (["sb3"] if not args.no_sb3 else [])}
    rates.update({name: [] for name in variants})
    for r in range(args.repeats):
        if not args.no_sb3:
            rates["sb3"].append(sb3_rate(base, args.sb3_rollouts))
        for name, jr in runs.items():
            rates[name].append(jr.rate(args.iterations))
        print(
            f"round {r + 1}: " + "  ".join(f"{k} {v[-1]:,.0f}" for k, v in rates.items()),
            flush=True,
        )
    ref = statistics.median(rates["sb3"]) if "sb3" in rates else None
    table = [
        "| trainer | settings | env steps/s (median) | range | x today's | 50 M steps |",
        "|---|---|---|---|---|---|",
    ]
    for name, values in rates.items():
        med = statistics.median(values)
        cfg = base if name == "sb3" else variants[name]
        settings = describe(cfg) + (f", torch {args.threads} thread" if name == "sb3" else "")
        ratio = f"{med / ref:.1f}x" if ref else "-"
        table.append(
            f"| {name} | {settings} | **{med:,.0f}** | {min(values):,.0f}-{max(values):,.0f} | "
            f"{ratio} | {50e6 / med / 60:.0f} min |"
        )
    tail = [
        "",
        f"- load average after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}",
        "- compile (first JAX iteration): "
        + ", ".join(f"{k} {jr.compile_s:.1f} s" for k, jr in runs.items()),
        f"- raw rates per round: { ({k: [round(v) for v in vs] for k, vs in rates.items()}) }",
    ]
    report = "\n".join([*lines, *table, *tail]) + "\n"
    print("\n".join([*table, *tail]))
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
