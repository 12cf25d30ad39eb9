"""Robustness leaderboard (RealAIGym robustness_v2): 722 runs per controller, tables and figures.

    python scripts/robustness.py --quick
    python scripts/robustness.py --robot both --controllers vimppi,ar-eapo --samples 1024 \\
        --policy '../shared/models/ar_eapo/{robot}' --out results/robustness_v2
    python scripts/robustness.py --robot pendubot --controllers ar-eapo \\
        --policy '../shared/models/ar_eapo_iros2024/{robot}' --set ar-eapo:vmax=20 \\
        --criteria model,time_delay --out runs/robustness
    python scripts/robustness.py --summary-only --out results/robustness_v2

Every run is 10 s from rest under one criterion's plant or conditions (model
parameters, velocity noise, torque noise, torque step response, delay, random torque
pulses; SPEC section 9), scored by the final state. Runs are stored in
``OUT/<robot>/data/<controller>/runs.jsonl`` as they finish; the same command again
runs only what is missing, and refuses runs made with another configuration or code
unless ``--force`` (recompute) or ``--accept-code-change`` (reuse, noted). Random
criteria are seeded from ``--seed`` (default 0). Each robot gets, over every
controller stored in ``OUT``, ``summary.csv`` (fractions; a criterion with missing
runs is left empty), ``summary.md`` (our rows beside the published ones, wall times),
per-run tables, the official ``benchmark_results.pkl`` and the figures.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

if (Path(__file__).resolve().parents[1] / "vimppi_controller").is_dir():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # a checkout: its sources

import matplotlib

matplotlib.use("Agg")

from vimppi_controller.errors import exit_on_input_error
from vimppi_controller.harness import robustness as rb
from vimppi_controller.leaderboard import executor as lx
from vimppi_controller.leaderboard import options
from vimppi_controller.leaderboard import robustness as lr

DEFAULT_OUT = "results/robustness_v2"
QUICK = {"out": "runs/robustness_quick", "samples": 256}
QUICK_TEXT = (
    "smoke test: 5 values per list, 2 repetitions per noise value, 5 perturbation runs, "
    f"MPPI at {QUICK['samples']} samples, out {QUICK['out']} (not the official score)"
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    options.add_suite_arguments(parser, DEFAULT_OUT, QUICK_TEXT)
    parser.add_argument(
        "--criteria",
        default=",".join(rb.CRITERIA),
        help=f"comma-separated criteria (default all six: {','.join(rb.CRITERIA)})",
    )
    parser.add_argument(
        "--seed", type=int, default=0, help="base seed of the random criteria (default 0)"
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.quick:
        if args.out is None:
            args.out = QUICK["out"]
        if args.samples is None:
            args.samples = QUICK["samples"]
    try:
        criteria = rb.check_criteria([c.strip() for c in args.criteria.split(",") if c.strip()])
        if not criteria:
            raise ValueError(f"no criterion given: choose from {', '.join(rb.CRITERIA)}")
        opts = options.resolve(args, ["vimppi", "ar-eapo"], DEFAULT_OUT)
    except ValueError as e:
        parser.error(str(e))
    notes = ["quick preset: a subset of every list, not the official score"] if args.quick else []
    if not args.summary_only:
        for robot in opts.robots:
            runs = rb.protocol_runs(robot, criteria, base_seed=args.seed, quick=args.quick)
            with exit_on_input_error(parser.prog):  # configs and policy files: one line
                plan = lr.plan_suite(
                    opts.out, robot, opts.controllers[robot], runs,
                    force=args.force, accept_code_change=args.accept_code_change,
                )  # fmt: skip
            print(
                f"{robot}: {len(runs)} runs per controller x {len(opts.controllers[robot])}: "
                f"{plan.done} stored, {len(plan.todo)} to run"
                + (
                    f", {plan.reused_other_code} made by other code reused"
                    if plan.reused_other_code
                    else ""
                )
            )
            if plan.reused_other_code:
                notes.append(
                    f"{plan.reused_other_code} stored runs were made by other code "
                    "(--accept-code-change)"
                )
            if plan.stale and not args.force:
                first = plan.stale[0]
                print(
                    f"{parser.prog}: error: {robot}: {len(plan.stale)} stored runs differ in "
                    f"{first[1]} from this "
                    f"command (first: {first[0]}); pass --force to recompute them, or "
                    "--accept-code-change to reuse runs whose config matches",
                    file=sys.stderr,
                )
                return 2
            if args.dry_run or not plan.todo:
                continue
            for ctrl in opts.controllers[robot]:
                lr.write_controller_file(opts.out, robot, ctrl)
            if opts.executor == "ray":
                with lx.make_executor("ray", opts.workers, opts.worker_env, opts.ray_address) as ex:
                    report = lx.run_robustness(ex, str(opts.out), plan,
                                               progress=not args.no_progress)  # fmt: skip
            else:
                report = lr.run_suite(
                    opts.out, plan, workers=opts.workers, worker_env=opts.worker_env,
                    progress=not args.no_progress,
                )  # fmt: skip
            print(f"{robot}: {report.done} runs in {report.wall_s / 60:.1f} min")
            for name, err in report.failures:
                print(f"{robot}: run {name} failed: {err}", file=sys.stderr)
            if report.failures:
                return 1
    if args.dry_run:
        return 0
    for robot in opts.robots:
        rdir = opts.out / robot
        files = lr.write_summary(rdir, robot, None, plots=not args.no_plots, notes=notes)
        print(f"{robot}: table {files['md']} (and {files['csv'].name})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
