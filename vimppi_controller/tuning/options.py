"""``scripts/tune.py``'s options checked: one robot, a tunable controller, objectives, and
tuning seeds kept apart from the leaderboards' and the held-out ones.

Like :func:`vimppi_controller.leaderboard.options.resolve` for the leaderboards: the script
parses, :func:`check_options` checks (a ``ValueError`` saying what to fix, which the script
turns into its one-line error) and returns what the study needs.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

from vimppi_controller import registry
from vimppi_controller.leaderboard import runs as lb

#: Tuning seeds by default: disjoint from the leaderboards' 0-19.
DEFAULT_SEEDS = "100-102"
#: Seeds of the held-out check of the best trial.
HELDOUT_SEEDS = "0-19"
#: The committed leaderboards' seeds: tuning seeds must avoid them.
LEADERBOARD_SEEDS = frozenset(range(20))


@dataclass(frozen=True)
class TuneOptions:
    """The checked options: the robot, the objectives' names, the tuning and held-out
    seeds, the worker count and the robustness_v2 criteria (empty: all six)."""

    robot: str
    objectives: list[str]
    seeds: list[int]
    heldout: list[int]
    workers: int
    criteria: tuple[str, ...]


def check_options(args: argparse.Namespace) -> TuneOptions:
    """Check ``scripts/tune.py``'s parsed options (Optuna installed, the robot, controller,
    objectives, seeds, ``--t-final``, ``--set``, workers, executor, criteria,
    ``--reuse-runs``); raise ``ValueError`` saying what to fix."""
    from vimppi_controller.leaderboard.executor import check_executor
    from vimppi_controller.tuning.objectives import parse_objectives
    from vimppi_controller.tuning.study import require_optuna

    require_optuna()
    robot = lb.parse_robots(args.robot)[0] if args.robot != "both" else None
    if robot is None:
        raise ValueError("--robot takes one robot: pendubot or acrobot")
    registry.check_controller(args.controller)
    if args.controller not in lb.MPPI_CONTROLLERS:
        raise ValueError(
            f"--controller {args.controller!r} has no config to tune: choose "
            f"one of {', '.join(lb.MPPI_CONTROLLERS)}"
        )
    objectives = parse_objectives(args.objective)
    seeds = lb.parse_seeds(args.seeds)
    heldout = lb.parse_seeds(args.heldout_seeds)
    if set(seeds) & LEADERBOARD_SEEDS:
        raise ValueError(
            f"--seeds {args.seeds} overlap the leaderboards' seeds 0-19: tune "
            "on others (default 100-102)"
        )
    if set(seeds) & set(heldout):
        raise ValueError(f"--seeds {args.seeds} overlap --heldout-seeds {args.heldout_seeds}")
    if not args.t_final > 0:
        raise ValueError(f"--t-final must be positive, got {args.t_final}")
    for item in args.set:
        if "=" not in item:
            raise ValueError(f"--set expects KEY=VALUE, got {item!r}")
    workers = args.workers if args.workers is not None else lb.default_workers()
    if workers < 1:
        raise ValueError(f"--workers must be at least 1, got {workers}")
    check_executor(args.executor, args.ray_address)
    criteria: tuple[str, ...] = ()
    if args.criteria:
        from vimppi_controller.harness import robustness as rb

        criteria = tuple(rb.check_criteria([c.strip() for c in args.criteria.split(",")]))
    if args.reuse_runs is not None and not Path(args.reuse_runs).is_dir():
        raise ValueError(f"--reuse-runs {args.reuse_runs} is not a folder")
    return TuneOptions(robot, objectives, seeds, heldout, workers, criteria)
