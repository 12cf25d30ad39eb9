"""Command-line options shared by the suite commands (``robustness.py``, ``performance.py``),
and those of ``scripts/leaderboard.py`` resolved (:func:`resolve_leaderboard`).

The same conventions as ``scripts/leaderboard.py``: ``--robot``, ``--controllers``,
``--samples``/``--horizon``/``--set [CONTROLLER:]KEY=VALUE``/``--config
[CONTROLLER:]FILE`` for the MPPI family, ``--policy`` (``{robot}`` placeholder or
``pendubot=PATH,acrobot=PATH``) for the AR-EAPO controllers, ``--label
CONTROLLER=NAME`` for the row name, ``--workers``, ``--force``,
``--executor local|ray``/``--ray-address``,
``--accept-code-change``, ``--summary-only``, ``--dry-run``, ``--no-plots``,
``--no-progress``, ``--quick``.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

from vimppi_controller import compile_cache, registry
from vimppi_controller.harness.stage import hardware_model_protocol
from vimppi_controller.leaderboard import runs as lb
from vimppi_controller.twin import cli as twin_cli

#: Environment of worker processes when there are several: one compute thread each.
#: ``PJRT_NPROC`` (and TSL's ``NPROC``) sizes the XLA CPU client's thread pool, which
#: XLA splits its larger loops over (by default one thread per schedulable CPU);
#: ``--xla_cpu_multi_thread_eigen=false`` only covers Eigen's library calls. Without
#: them two workers on two cores ran four busy threads: at 4096 samples 2.3-2.9 times
#: slower per call (README, "Leaderboard").
SINGLE_THREAD_ENV = {
    **{var: "1" for var in compile_cache.THREAD_VARS},  # PJRT_NPROC, NPROC
    "XLA_FLAGS": "--xla_cpu_multi_thread_eigen=false",
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
}


def add_controller_arguments(parser: argparse.ArgumentParser) -> None:
    """``--samples``, ``--horizon``, ``--set``, ``--config``, ``--policy``: how controllers are
    built (shared with ``scripts/leaderboard.py``)."""
    parser.add_argument("--samples", type=int, default=None, help="MPPI override: samples=N")
    parser.add_argument("--horizon", type=int, default=None, help="MPPI override: horizon=N")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="[CONTROLLER:]KEY=VALUE",
        help="config override, repeatable; without a prefix for the MPPI family",
    )
    parser.add_argument(
        "--config",
        action="append",
        default=[],
        metavar="[CONTROLLER:]FILE",
        help="controller YAML config ({robot} is replaced); without a prefix for the MPPI family",
    )
    parser.add_argument(
        "--policy",
        default=None,
        help="AR-EAPO policy per robot: pendubot=PATH,acrobot=PATH, or a path with {robot}",
    )


def add_label_argument(parser: argparse.ArgumentParser) -> None:
    """``--label CONTROLLER=NAME`` (shared with ``scripts/leaderboard.py``)."""
    parser.add_argument(
        "--label",
        action="append",
        default=[],
        metavar="CONTROLLER=NAME",
        help="row and folder name of a controller (default: its name; ar-eapo with an iros2024 "
        "policy: ar-eapo-iros2024, the paper's and the published leaderboards' AR-EAPO)",
    )


def add_suite_arguments(parser: argparse.ArgumentParser, default_out: str, quick: str) -> None:
    """Add the shared options to ``parser`` (``quick``: what ``--quick`` does)."""
    parser.add_argument("--robot", default="both", help="pendubot | acrobot | both (default)")
    parser.add_argument(
        "--controllers",
        default=None,
        help="comma-separated registered controllers (default: vimppi,ar-eapo; valid: "
        f"{', '.join(sorted(registry.CONTROLLERS))})",
    )
    parser.add_argument("--out", default=None, help=f"output folder (default {default_out})")
    add_controller_arguments(parser)
    add_label_argument(parser)
    parser.add_argument(
        "--workers",
        type=int,
        default=None,
        help=f"worker processes (default {lb.default_workers()}); 1 runs in this process",
    )
    parser.add_argument(
        "--threaded-workers",
        action="store_true",
        help="let each worker use several compute threads (default with several workers: one)",
    )
    from vimppi_controller.leaderboard.executor import add_executor_arguments

    add_executor_arguments(parser)
    parser.add_argument("--quick", action="store_true", help=quick)
    parser.add_argument(
        "--summary-only", action="store_true", help="only regenerate summaries and figures"
    )
    parser.add_argument("--force", action="store_true", help="recompute stale runs")
    parser.add_argument(
        "--accept-code-change",
        action="store_true",
        help="reuse stored runs whose config matches but were made by other code (noted)",
    )
    parser.add_argument("--dry-run", action="store_true", help="say what would run, run nothing")
    parser.add_argument("--no-plots", action="store_true", help="write the tables only")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")


@dataclass(frozen=True)
class SuiteOptions:
    """The resolved shared options."""

    robots: list[str]
    controllers: dict[str, list]  # robot -> [SuiteController]
    workers: int
    out: Path
    worker_env: dict[str, str]
    executor: str = "local"
    ray_address: str | None = None


def resolve(
    args: argparse.Namespace, default_controllers: list[str], default_out: str
) -> SuiteOptions:
    """Check the shared options; raise ``ValueError`` saying what to fix."""
    from vimppi_controller.leaderboard.executor import check_executor
    from vimppi_controller.leaderboard.robustness import SuiteController

    robots = lb.parse_robots(args.robot)
    names = (
        lb.parse_controllers(args.controllers)
        if args.controllers is not None
        else list(default_controllers)
    )
    common, scoped = lb.split_scoped(args.set, names)
    for item in common + [v for vs in scoped.values() for v in vs]:
        if "=" not in item:
            raise ValueError(f"--set expects [CONTROLLER:]KEY=VALUE, got {item!r}")
    if args.samples is not None:
        if args.samples < 1:
            raise ValueError(f"--samples must be at least 1, got {args.samples}")
        common.append(f"samples={args.samples}")
    if args.horizon is not None:
        common.append(f"horizon={args.horizon}")
    cfg_common, cfg_scoped = lb.split_scoped(args.config, names)
    if len(cfg_common) > 1:
        raise ValueError(f"--config without a controller prefix given twice: {cfg_common}")
    labels = lb.parse_labels(args.label, names)
    policies = lb.parse_policy(args.policy, robots)
    controllers = {}
    for robot in robots:
        specs = lb.make_specs(
            robot,
            names,
            overrides=common,
            scoped_overrides=scoped,
            config=cfg_common[0] if cfg_common else None,
            scoped_configs={k: v[0] for k, v in cfg_scoped.items()},
            policy=policies[robot],
            labels=labels,
        )
        ctrls = [SuiteController(spec, spec.row) for spec in specs]
        seen = [c.label for c in ctrls]
        dup = sorted({s for s in seen if seen.count(s) > 1})
        if dup:
            raise ValueError(f"two controllers would share the row name(s) {dup}: give --label")
        controllers[robot] = ctrls
    workers = args.workers if args.workers is not None else lb.default_workers()
    if workers < 1:
        raise ValueError(f"--workers must be at least 1, got {workers}")
    executor = getattr(args, "executor", "local")
    check_executor(executor, getattr(args, "ray_address", None))
    if executor == "ray":  # every task is a process of its own
        env = {} if args.threaded_workers else dict(SINGLE_THREAD_ENV)
    else:
        env = {} if (workers == 1 or args.threaded_workers) else dict(SINGLE_THREAD_ENV)
    return SuiteOptions(
        robots=robots,
        controllers=controllers,
        workers=workers,
        out=Path(args.out if args.out is not None else default_out),
        worker_env=env,
        executor=executor,
        ray_address=getattr(args, "ray_address", None),
    )


#: ``scripts/leaderboard.py --quick``: a few minutes on a 2-core machine, no policy file needed.
LEADERBOARD_QUICK = {
    "controllers": ["vimppi", "emppi"],
    "controllers_with_policy": ["vimppi", "vimppi-ar-eapo", "ar-eapo", "emppi"],
    "runs": 2,
    "t_final": 10.0,
    "samples": 256,
    "out": "runs/leaderboard_quick",
}
#: The full leaderboard's defaults (the paper's protocol: 20 runs of 60 s).
LEADERBOARD_FULL = {"runs": 20, "t_final": 60.0, "out": "results/leaderboard"}


def leaderboard_quick_text() -> str:
    """What ``scripts/leaderboard.py --quick`` does, for its help."""
    q = LEADERBOARD_QUICK
    return (
        f"{q['runs']} runs x {q['t_final']:g} s of {','.join(q['controllers'])} at "
        f"{q['samples']} samples (with --policy also ar-eapo and vimppi-ar-eapo), out "
        f"{q['out']}; explicit options win"
    )


def scoped_configs(items: list[str], controllers: list[str]) -> tuple[str | None, dict[str, str]]:
    """``--config [CONTROLLER:]FILE`` items -> the common file (or ``None``) and one file per
    controller; each at most once."""
    common, scoped = lb.split_scoped(items, controllers)
    if len(common) > 1:
        raise ValueError(f"--config without a controller prefix given twice: {common}")
    for name, files in scoped.items():
        if len(files) > 1:
            raise ValueError(f"--config {name}: given twice: {files}")
    return (common[0] if common else None), {k: v[0] for k, v in scoped.items()}


def resolve_leaderboard(args: argparse.Namespace) -> dict:
    """``scripts/leaderboard.py``'s options with the preset (``--quick`` or the full
    leaderboard) applied and checked: robots, controllers, seeds, ``t_final``, overrides,
    configs, policies, labels, workers, the protocol (``None``: simulation_v3; one per robot
    on the twin) and ``out``. Raises ``ValueError`` saying what to fix."""
    from vimppi_controller.leaderboard.executor import check_executor

    quick = LEADERBOARD_QUICK
    robots = lb.parse_robots(args.robot)
    if args.controllers is not None:
        controllers = lb.parse_controllers(args.controllers)
    elif args.quick:
        controllers = list(quick["controllers_with_policy" if args.policy else "controllers"])
    else:
        controllers = list(lb.PAPER_CONTROLLERS)
    preset = quick if args.quick else LEADERBOARD_FULL
    if args.seeds is not None:
        seeds = lb.parse_seeds(args.seeds)
        if args.runs is not None and args.runs != len(seeds):
            raise ValueError(
                f"--runs {args.runs} disagrees with --seeds {args.seeds} ({len(seeds)})"
            )
    else:
        runs = args.runs if args.runs is not None else preset["runs"]
        if runs < 1:
            raise ValueError(f"--runs must be at least 1, got {runs}")
        if args.seed_start < 0:
            raise ValueError(f"--seed-start must be non-negative, got {args.seed_start}")
        seeds = list(range(args.seed_start, args.seed_start + runs))
    t_final = args.t_final if args.t_final is not None else preset["t_final"]
    if not t_final > 0:
        raise ValueError(f"--t-final must be positive, got {t_final}")
    samples = (
        args.samples if args.samples is not None else (quick["samples"] if args.quick else None)
    )
    common, scoped = lb.split_scoped(args.set, controllers)
    for item in common + [v for vs in scoped.values() for v in vs]:
        if "=" not in item:
            raise ValueError(f"--set expects [CONTROLLER:]KEY=VALUE, got {item!r}")
    if samples is not None:
        common.append(f"samples={samples}")
    if args.horizon is not None:
        common.append(f"horizon={args.horizon}")
    config, configs = scoped_configs(args.config, controllers)
    workers = args.workers if args.workers is not None else lb.default_workers()
    if workers < 1:
        raise ValueError(f"--workers must be at least 1, got {workers}")
    check_executor(args.executor, args.ray_address)
    stress = {
        "velocity_noise": args.velocity_noise,
        "delay": args.delay,
        "torque_response": args.torque_response,
        "control_dt": args.control_dt,
    }
    given = {k: v for k, v in stress.items() if v is not None}
    protocols = twin_cli.hardware_protocols(args, robots)
    if protocols is not None:
        if given:
            flags = ", ".join("--" + k.replace("_", "-") for k in given)
            raise ValueError(f"{flags} apply to --protocol hardware_model only")
        protocol = protocols
        if args.t_final is None:  # the stage's own length (60 s ICRA, 10 s IROS)
            t_final = next(iter(protocols.values())).t_final
    elif args.protocol == "hardware_model":
        protocol = hardware_model_protocol(**given)
    elif given:
        flags = ", ".join("--" + k.replace("_", "-") for k in given)
        raise ValueError(f"{flags} apply to --protocol hardware_model only")
    else:
        protocol = None
    return {
        "protocol": protocol,
        "robots": robots,
        "controllers": controllers,
        "seeds": seeds,
        "t_final": float(t_final),
        "overrides": common,
        "scoped_overrides": scoped,
        "config": config,
        "configs": configs,
        "policies": lb.parse_policy(args.policy, robots),
        "labels": lb.parse_labels(args.label, controllers),
        "workers": workers,
        "out": Path(args.out if args.out is not None else preset["out"]),
    }
