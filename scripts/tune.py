"""Tune a controller config with Optuna: YAML search spaces, leaderboard objectives, held-out check.

    python scripts/tune.py --robot acrobot --space configs/tune/vimppi_acrobot.yaml \\
        --objective simulation_v3 --trials 12 --seeds 100-101 --out results/tuning/acrobot
    python scripts/tune.py --robot pendubot --space configs/tune/vimppi_pendubot.yaml \\
        --objective simulation_v3,robustness_v2 --trials 40 --out runs/tune_pareto
    python scripts/tune.py ... --storage postgresql://user@db-host/optuna --study acrobot-1 \\
        --executor ray --ray-address auto        # the same command on several machines

Each trial samples the space (config keys with ranges, log scales, choices and
conditions; ``configs/tune/``), runs the configuration on the tuning seeds (default
100-102, disjoint from the leaderboards' 0-19) through the leaderboards' run stores
under ``OUT/runs/`` (fingerprinted: a resumed study reuses its runs), and reports
the mean score after each seed so Optuna's pruner can stop a trailing trial. The
study lives in ``--storage`` (default ``sqlite:///OUT/study.db``); the same command
again continues it up to ``--trials``; several processes (or machines, with a
server database) may work on one study at once.

At the end the best config is re-scored against its base on the held-out seeds
(default 0-19) in one batch of runs, with per-seed paired differences. It is written
as ``OUT/tuned.yaml`` (``extends:`` the base, only the changed keys) when it beats
the base by more than ``--ship-z`` standard errors, else as ``OUT/candidate.yaml``,
marked not shipped. ``OUT/summary.md`` has the trials, the Pareto front of a
multi-objective study, the held-out table and Optuna's history, importance and
slice plots.

The options' checks are ``vimppi_controller.tuning.options``, the search space
``tuning.space``, the scores ``tuning.objectives``, the study, held-out check and report
``tuning.study``; this script is the command line.
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

if (Path(__file__).resolve().parents[1] / "vimppi_controller").is_dir():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # a checkout: its sources

import matplotlib

matplotlib.use("Agg")

from vimppi_controller.errors import exit_on_input_error
from vimppi_controller.leaderboard import executor as lx
from vimppi_controller.leaderboard import options
from vimppi_controller.leaderboard import runs as lb
from vimppi_controller.tuning import options as tune_options


def build_parser() -> argparse.ArgumentParser:
    from vimppi_controller.tuning.objectives import OBJECTIVES
    from vimppi_controller.tuning.study import PRUNERS

    parser = argparse.ArgumentParser(
        description=__doc__.split("\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--robot", required=True, help="pendubot | acrobot")
    parser.add_argument(
        "--controller",
        default="vimppi",
        help="a controller of the MPPI family (default vimppi; "
        f"valid: {', '.join(lb.MPPI_CONTROLLERS)})",
    )
    parser.add_argument("--space", required=True, help="search space YAML (see configs/tune/)")
    parser.add_argument(
        "--objective",
        default="simulation_v3",
        help=f"{' | '.join(OBJECTIVES)}, or several separated by commas (a multi-objective "
        "study with a Pareto front; default simulation_v3)",
    )
    parser.add_argument(
        "--trials",
        type=int,
        default=20,
        help="trials of the study in all (finished or pruned; default 20)",
    )
    parser.add_argument("--out", required=True, help="folder of the study's runs and report")
    parser.add_argument(
        "--storage",
        default=None,
        help="Optuna storage URL (any SQLAlchemy URL; default sqlite:///OUT/study.db)",
    )
    parser.add_argument("--study", default=None, help="study name (default: tune-ROBOT-SPACE)")
    parser.add_argument(
        "--seeds",
        default=tune_options.DEFAULT_SEEDS,
        help=f"tuning seeds (default {tune_options.DEFAULT_SEEDS}; not 0-19)",
    )
    parser.add_argument(
        "--heldout-seeds",
        default=tune_options.HELDOUT_SEEDS,
        help=f"held-out seeds of the final check (default {tune_options.HELDOUT_SEEDS})",
    )
    parser.add_argument("--no-heldout", action="store_true", help="skip the held-out check")
    parser.add_argument(
        "--t-final", type=float, default=60.0, help="simulation_v3 run length [s] (default 60)"
    )
    parser.add_argument("--samples", type=int, default=None, help="fixed override samples=N")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="fixed config override of every trial and the base, repeatable",
    )
    parser.add_argument(
        "--criteria", default=None, help="robustness_v2: comma-separated criteria (default all six)"
    )
    parser.add_argument(
        "--robustness-full",
        action="store_true",
        help="robustness_v2: the full 722-run suite per seed (default: the --quick subset)",
    )
    parser.add_argument(
        "--pruner",
        default="median",
        choices=list(PRUNERS),
        help="prune trials seed by seed (default median)",
    )
    parser.add_argument("--sampler-seed", type=int, default=0, help="TPE sampler seed")
    parser.add_argument(
        "--startup-trials",
        type=int,
        default=5,
        help="random trials before TPE models the space (default 5)",
    )
    parser.add_argument(
        "--enqueue-base",
        action="store_true",
        help="run the base config as a trial first (once per study): a reference "
        "on the tuning seeds and a known point for TPE; its values must lie in the space",
    )
    parser.add_argument(
        "--ship-z",
        type=float,
        default=2.0,
        help="ship the tuned config when its held-out mean gain exceeds this "
        "many standard errors (default 2)",
    )
    parser.add_argument(
        "--reuse-runs",
        default=None,
        metavar="DIR",
        help="a leaderboard folder whose runs of the same config are copied "
        "in (e.g. results/leaderboard for the base on seeds 0-19)",
    )
    parser.add_argument(
        "--workers",
        type=int,
        default=None,
        help=f"runs at once (default {lb.default_workers()}); trials run in as many threads",
    )
    lx.add_executor_arguments(parser)
    parser.add_argument(
        "--force", action="store_true", help="recompute stale runs; use an --out of another study"
    )
    parser.add_argument(
        "--accept-code-change",
        action="store_true",
        help="reuse stored runs whose config matches but were made by other code",
    )
    parser.add_argument(
        "--report-only", action="store_true", help="write the report from the storage, run nothing"
    )
    parser.add_argument("--no-plots", action="store_true", help="no figures")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    return parser


#: The executor of the running command (stopped at once by SIGTERM or Ctrl-C).
_ACTIVE: list = []


def _interrupt(signum: int, frame: object) -> None:
    """SIGTERM and Ctrl-C: stop the workers first (trial threads waiting on them then
    return), then unwind; stored runs and finished trials stay."""
    for ex in _ACTIVE:
        ex.terminate()
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    previous = {sig: signal.signal(sig, _interrupt) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        return _main(argv)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        _ACTIVE.clear()


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    from vimppi_controller.tuning import objectives as tobj
    from vimppi_controller.tuning import space as tspace
    from vimppi_controller.tuning import study as tst

    try:
        checked = tune_options.check_options(args)
    except ValueError as e:
        parser.error(str(e))
    robot, objectives, seeds = checked.robot, checked.objectives, checked.seeds
    heldout, workers, criteria = checked.heldout, checked.workers, checked.criteria
    fixed = list(args.set) + ([f"samples={args.samples}"] if args.samples is not None else [])
    out = Path(args.out)
    storage = args.storage or tst.default_storage(out)
    name = args.study or f"tune-{robot}-{Path(args.space).stem}"
    with exit_on_input_error(parser.prog):
        space = tspace.load_space(
            args.space, robot=robot, controller=args.controller, extra_fixed=fixed
        )
        # a base outside the space is refused here, before the study is touched
        base_point = space.base_params() if args.enqueue_base else None
        tst.check_out(out, name, storage, args.force)
        settings = tst.StudySettings(
            robot=robot,
            controller=args.controller,
            objectives=tuple(objectives),
            seeds=tuple(seeds),
            t_final=float(args.t_final),
            space_sha256=tst.space_sha256(space),
            fixed=space.fixed,
            robustness=("full" if args.robustness_full else "quick")
            + (f" {','.join(criteria)}" if criteria else ""),
        )
        try:
            study = tst.open_study(
                name, storage, settings, args.sampler_seed, args.pruner, args.startup_trials
            )
        except ValueError as e:
            parser.error(str(e))
        evaluator = tobj.Evaluator(
            robot=robot,
            controller=args.controller,
            base=space.base,
            fixed=space.fixed,
            store=out / "runs",
            t_final=float(args.t_final),
            criteria=criteria,
            full=args.robustness_full,
            force=args.force,
            accept_code_change=args.accept_code_change,
            reuse=Path(args.reuse_runs) if args.reuse_runs else None,
        )
        clock = tst.timed()
        held = None
        env = dict(options.SINGLE_THREAD_ENV) if workers > 1 or args.executor == "ray" else {}
        print(
            f"study {name} ({storage}): {len(tst.finished(study))} of {args.trials} trials "
            f"finished; {len(space.params)} parameters; objective(s) {', '.join(objectives)}; "
            f"tuning seeds {args.seeds}; executor {args.executor}, {workers} worker(s); out {out}"
        )
        try:
            if args.report_only:
                ex = None
            else:
                tst.record_command(study, lb.python_command())
                if base_point is not None and tst.enqueue_base(study, base_point):
                    print("the base config is queued as the next trial")
                ex = lx.make_executor(args.executor, workers, env, args.ray_address)
                _ACTIVE.append(ex)
            try:
                if ex is not None:
                    tst.run_trials(
                        study,
                        space,
                        evaluator,
                        objectives,
                        seeds,
                        args.trials,
                        ex,
                        jobs=min(workers, ex.slots),
                        progress=not args.no_progress,
                    )
                best = tst.best_trials(study)
                if ex is not None and best and not args.no_heldout:
                    overrides = best[0].user_attrs.get("overrides", [])
                    print(
                        f"held-out seeds {args.heldout_seeds}: base against trial "
                        f"{best[0].number} ({' '.join(overrides) or 'no change'})"
                    )
                    held = tst.heldout(evaluator, objectives, overrides, heldout, ex)
                elif best:  # a check made earlier for the same best trial still holds
                    held = tst.stored_heldout(out, best[0], heldout)
            except BaseException:
                if ex is not None:
                    ex.terminate()  # no orphaned workers running queued runs
                    ex = None
                raise
            finally:
                if ex is not None:
                    ex.close()
        except KeyboardInterrupt:
            print(
                "\ninterrupted: finished runs and trials are stored; run the same command "
                "again to resume"
            )
            return 130
        tst.fail_stale(study)  # trials of processes that died show as failed, not running
        files = tst.write_report(
            out,
            study,
            space,
            settings,
            command=lb.python_command(),
            held=held,
            heldout_seeds=heldout,
            z=args.ship_z,
            plots=not args.no_plots,
            evaluator=evaluator,
            wall_s=clock(),
            report_only=args.report_only,
        )
    print(f"report {files['md']}" + (f", config {files['config']}" if "config" in files else ""))
    if held is not None:
        for o, r in held.items():
            print(
                f"held-out {o}: base {r['base_mean']:.3f}, tuned {r['tuned_mean']:.3f}, paired "
                f"difference {r['mean_diff']:+.3f} +- {r['se']:.3f} ({r['n']} seeds): "
                + ("shipped" if tst.shipped(r, args.ship_z) else "not shipped")
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
