"""Leaderboard: randomised perturbation runs of several controllers, paper-style tables and figures.

    python scripts/leaderboard.py --quick
    python scripts/leaderboard.py --robot both --controllers vimppi,emppi,imppi,ifmppi \\
        --runs 20 --t-final 60 --samples 1024 --out results/leaderboard
    python scripts/leaderboard.py --robot acrobot --controllers vimppi,vimppi-ar-eapo,ar-eapo \\
        --policy '/work/shared/models/ar_eapo/{robot}' --seeds 0-9 --out runs/lb
    python scripts/leaderboard.py --summary-only --out results/leaderboard

Every (controller, seed) run is one simulation-stage episode (RK4 plant at
dt 0.002 s, 15 random resets of 0.2 s with the schedule of
``np.random.seed(seed)``), stored in ``OUT/<robot>/data/<controller>/seed_<seed>/``
(``sim_swingup.csv`` in the official format, ``scores.json``, the resolved
config, ``run.json``). Run i of every controller uses seed i's schedule.
Re-running the same command skips finished runs (an interrupted leaderboard
resumes); a stored run whose fingerprint (resolved config, data files,
overrides, seed, t_final, package sources and versions) differs from the
command's is refused unless ``--force`` recomputes it. Each robot gets
``summary.md``, ``summary.csv``, ``summary.json`` and figures in ``OUT/<robot>/``,
regenerated from the stored runs (``--summary-only``: without running).

Options for the MPPI family (``vimppi``, ``emppi``, ``imppi``, ``ifmppi``,
``rk4mppi``, ``vimppi-ar-eapo``): ``--samples``, ``--horizon``, ``--set KEY=VALUE``,
``--config FILE``; prefix any ``--set``/``--config`` value with ``CONTROLLER:`` to
give it to one controller only (``--set emppi:lambda=25``,
``--set ar-eapo:vmax=30``, ``--config vimppi:my.yaml``); ``{robot}`` in a path is
replaced by the robot. ``--policy`` goes to ``ar-eapo`` and ``vimppi-ar-eapo``.

The presets and the options' checks are ``vimppi_controller.leaderboard.options``
(``resolve_leaderboard``), the runs ``leaderboard.runs`` and ``leaderboard.executor``, the
tables and figures ``leaderboard.summary``; this script is the command line.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import matplotlib

matplotlib.use("Agg")

from vimppi_controller import registry
from vimppi_controller.harness.stage import HARDWARE_DEFAULTS
from vimppi_controller.leaderboard import executor as lx
from vimppi_controller.leaderboard import options
from vimppi_controller.leaderboard import runs as lb
from vimppi_controller.leaderboard import summary as lbs
from vimppi_controller.twin import cli as twin_cli


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--robot", default="both", help="pendubot | acrobot | both (default)")
    parser.add_argument(
        "--controllers",
        default=None,
        help="comma-separated registered controllers (default: the paper's six, "
        f"{','.join(lb.PAPER_CONTROLLERS)}; valid: {', '.join(sorted(registry.CONTROLLERS))})",
    )
    parser.add_argument("--runs", type=int, default=None, help="runs per controller (default 20)")
    parser.add_argument(
        "--seeds", default=None, help="explicit seeds, e.g. 0-9 or 0,3,7 (sets --runs)"
    )
    parser.add_argument(
        "--seed-start", type=int, default=0, help="first seed of --runs (default 0)"
    )
    parser.add_argument("--t-final", type=float, default=None, help="run length [s] (default 60)")
    parser.add_argument(
        "--out",
        default=None,
        help=f"output folder (default {options.LEADERBOARD_FULL['out']}; --quick: "
        f"{options.LEADERBOARD_QUICK['out']})",
    )
    options.add_controller_arguments(parser)
    options.add_label_argument(parser)
    parser.add_argument(
        "--workers",
        type=int,
        default=None,
        help=f"worker processes (default {lb.default_workers()}, the usable cores); 1 runs in "
        "this process",
    )
    lx.add_executor_arguments(parser)
    parser.add_argument(
        "--threaded-workers",
        action="store_true",
        help="let each worker use several compute threads (default with several workers: one)",
    )
    parser.add_argument(
        "--protocol",
        default="simulation_v3",
        choices=["simulation_v3", "hardware_model", *twin_cli.HARDWARE_PROTOCOLS],
        help="simulation_v3 (default): the RealAIGym simulation stage; hardware_model: a "
        "stress run (the identified hardware model as the plant, the controller at 200 Hz, "
        "velocity noise, a 20 ms delay and a motor lag; uncalibrated); icra2025_hardware / "
        "iros2024_hardware: the hardware stages on the calibrated twin of the real robot",
    )
    twin_cli.add_twin_arguments(parser)
    defaults = HARDWARE_DEFAULTS
    parser.add_argument(
        "--velocity-noise",
        type=float,
        default=None,
        help=f"hardware_model: velocity measurement noise std [rad/s] "
        f"(default {defaults['velocity_noise']:g})",
    )
    parser.add_argument(
        "--delay",
        type=float,
        default=None,
        help=f"hardware_model: measurement delay [s] (default {defaults['delay']:g})",
    )
    parser.add_argument(
        "--torque-response",
        type=float,
        default=None,
        help=f"hardware_model: motor response per plant step (1: none; default "
        f"{defaults['torque_response']:g} per {defaults['dt']:g} s step)",
    )
    parser.add_argument(
        "--control-dt",
        type=float,
        default=None,
        help=f"hardware_model: control period [s] (default {defaults['control_dt']:g}, 200 Hz)",
    )
    parser.add_argument(
        "--quick", action="store_true", help=f"preset: {options.leaderboard_quick_text()}"
    )
    parser.add_argument(
        "--summary-only",
        action="store_true",
        help="only regenerate the summaries and figures from the stored runs",
    )
    parser.add_argument(
        "--force", action="store_true", help="recompute stale runs, overwrite files"
    )
    parser.add_argument(
        "--accept-code-change",
        action="store_true",
        help="reuse stored runs whose config matches but were made by other code (noted in the "
        "summary)",
    )
    parser.add_argument("--dry-run", action="store_true", help="say what would run, run nothing")
    parser.add_argument("--no-plots", action="store_true", help="write the tables only")
    parser.add_argument(
        "--gzip-examples",
        action="store_true",
        help="also write sim_swingup.csv.gz of each controller's first run (to commit as an "
        "example while the CSVs stay out of git)",
    )
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    return parser


def _summaries(opts: dict, args: argparse.Namespace, notes: dict[str, list[str]]) -> list[Path]:
    written = []
    for robot in opts["robots"]:
        rdir = lb.robot_dir(opts["out"], robot)
        # the rows (folders) of the controllers: their labels
        rows = [
            spec.row
            for spec in lb.make_specs(
                robot, opts["controllers"], policy=opts["policies"][robot], labels=opts["labels"]
            )
        ]
        if args.summary_only:
            controllers = rows if args.controllers is not None else None
            seeds = opts["seeds"] if (args.seeds is not None or args.runs is not None) else None
        else:
            controllers, seeds = rows, opts["seeds"]
        if args.gzip_examples:
            names = controllers if controllers is not None else lbs.discover_controllers(rdir)
            for path in lb.gzip_first_runs(opts["out"], robot, names):
                print(f"{robot}: example trajectory {path}")
        stored = lbs.load_runs(rdir, controllers, seeds)
        if not any(stored.values()):
            print(
                f"{robot}: no complete runs under {rdir / lb.DATA_DIR}, no summary", file=sys.stderr
            )
            continue
        files = lbs.write_summary(
            rdir,
            robot,
            stored,
            force=args.force,
            plots=not args.no_plots,
            notes=notes.get(robot, []),
        )
        written.append(files["md"])
        print(f"{robot}: table {files['md']} (and {files['csv'].name}, {files['json'].name})")
        figs = [p for k, p in files.items() if k not in ("md", "csv", "json")]
        if figs:
            print(f"{robot}: figures {', '.join(str(p) for p in figs)}")
    return written


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        opts = options.resolve_leaderboard(args)
    except ValueError as e:
        parser.error(str(e))
    out: Path = opts["out"]

    if args.summary_only:
        try:
            for robot in opts["robots"]:
                lbs.check_summary_writable(lb.robot_dir(out, robot), args.force)
            written = _summaries(opts, args, {})
        except (FileExistsError, ValueError) as e:
            parser.error(str(e))
        return 0 if written else 1

    identities: dict = {}
    all_runs: list[lb.RunSpec] = []
    try:
        for robot in opts["robots"]:
            specs = lb.make_specs(
                robot,
                opts["controllers"],
                overrides=opts["overrides"],
                scoped_overrides=opts["scoped_overrides"],
                config=opts["config"],
                scoped_configs=opts["configs"],
                policy=opts["policies"][robot],
                labels=opts["labels"],
            )
            proto = opts["protocol"]
            all_runs += lb.build_runs(
                robot, specs, opts["seeds"], opts["t_final"], identities=identities,
                protocol=proto[robot] if isinstance(proto, dict) else proto,
            )  # fmt: skip
        for robot in opts["robots"]:
            lbs.check_summary_writable(lb.robot_dir(out, robot), args.force)
    except (ValueError, FileNotFoundError, FileExistsError) as e:
        parser.error(str(e))

    plan = lb.plan_runs(out, all_runs, force=args.force, accept_code_change=args.accept_code_change)
    if plan.blocked and not args.force:
        lines = [f"  {r.label}: {why}" for r, why in plan.stale[:10]]
        lines += [f"  {p}: no run.json (not a leaderboard run)" for p in plan.foreign[:10]]
        more = len(plan.stale) + len(plan.foreign) - len(lines)
        parser.error(
            f"{len(plan.stale) + len(plan.foreign)} stored run(s) under {out} differ from this "
            "command:\n"
            + "\n".join(lines)
            + (f"\n  ... and {more} more" if more > 0 else "")
            + "\npass --force to recompute them, --accept-code-change to reuse runs whose config "
            "matches, or choose another --out"
        )
    n_robots = len(opts["robots"])
    print(
        f"leaderboard: {len(all_runs)} runs ({n_robots} robot(s) x {len(opts['controllers'])} "
        f"controller(s) x {len(opts['seeds'])} seed(s), {opts['t_final']:g} s each): "
        f"{len(plan.done)} stored, {len(plan.todo)} to run"
        + (f" ({len(plan.stale) + len(plan.foreign)} replacing stale ones)" if plan.blocked else "")
        + f"; {opts['workers']} worker(s), executor {args.executor}; out {out}"
    )
    if args.dry_run:
        for run in plan.todo:
            print(f"  would run {run.label}")
        return 0

    workers = min(opts["workers"], max(1, len(plan.todo)))
    env = {} if workers == 1 or args.threaded_workers else dict(options.SINGLE_THREAD_ENV)
    replace = [r for r, _ in plan.stale] + [
        r for r in plan.todo if lb.run_dir(out, r.robot, r.controller.row, r.seed) in plan.foreign
    ]
    try:
        if args.executor == "ray":
            env = dict(options.SINGLE_THREAD_ENV) if not args.threaded_workers else {}
            with lx.make_executor("ray", opts["workers"], env, args.ray_address) as ex:
                workers = ex.slots
                report = lx.run_leaderboard(
                    ex, plan.todo, str(out), replace=replace, progress=not args.no_progress,
                    context={"executor": "ray", "workers": ex.slots, "worker_env": env},
                )  # fmt: skip
        else:
            report = lb.run_all(
                plan.todo, out, workers=workers, worker_env=env, replace=replace,
                progress=not args.no_progress,
            )  # fmt: skip
    except KeyboardInterrupt:
        print("\ninterrupted: finished runs are stored; run the same command again to resume")
        return 130
    if report.records:
        print(
            f"ran {len(report.records)} run(s) in {report.wall_s:.1f} s wall with {workers} "
            f"worker(s): {report.steps} control steps, {report.steps_per_s:.0f} steps/s "
            f"({report.calls / report.wall_s:.0f} controller calls/s); 1-min load average now "
            f"{os.getloadavg()[0]:.1f}"
        )
    notes: dict[str, list[str]] = {}
    for run in plan.reused_other_code:
        notes.setdefault(run.robot, [])
    for robot in notes:
        n = sum(r.robot == robot for r in plan.reused_other_code)
        notes[robot].append(
            f"{n} run(s) were reused from other code (--accept-code-change): their package "
            "sources differ from the current ones (see the source hashes above)."
        )
    for run, err in report.failures:
        notes.setdefault(run.robot, []).append(f"Run {run.label} failed: {err}")
        print(f"FAILED {run.label}: {err}", file=sys.stderr)
    try:
        _summaries(opts, args, notes)
    except (FileExistsError, ValueError) as e:
        parser.error(str(e))
    return 1 if report.failures else 0


if __name__ == "__main__":
    sys.exit(main())
