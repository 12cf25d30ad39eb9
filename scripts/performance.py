"""Performance leaderboard (RealAIGym simulation_v2): a 10 s swing-up per controller, by cost.

    python scripts/performance.py --quick
    python scripts/performance.py --robot both --controllers vimppi,vimppi-ar-eapo,ar-eapo \\
        --samples 1024 --policy '../shared/models/ar_eapo/{robot}' --out results/simulation_v2
    python scripts/performance.py --robot both --controllers ar-eapo \\
        --policy '../shared/models/ar_eapo_iros2024/{robot}' --set ar-eapo:vmax=20 \\
        --out results/simulation_v2
    python scripts/performance.py --summary-only --out results/simulation_v2

Each controller runs once per robot (the protocol is deterministic): 10 s from rest on
the nominal plant, no disturbances. The run is stored in
``OUT/<robot>/data/<controller>/`` (official ``sim_swingup.csv`` and a gzipped copy,
``scores.json``, the official ``leaderboard_entry.csv`` row, the resolved config,
``run.json``); the same command again reuses it while its fingerprint matches
(``--force`` recomputes a stale one, ``--accept-code-change`` reuses it). Each robot
gets, over every controller stored in ``OUT``, ``summary.csv``, ``summary.md`` (with
the published RealAI scores) and figures.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

if (Path(__file__).resolve().parents[1] / "vimppi_controller").is_dir():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # a checkout: its sources

import matplotlib

matplotlib.use("Agg")

from tqdm.auto import tqdm

from vimppi_controller.errors import exit_on_input_error
from vimppi_controller.leaderboard import executor as lx
from vimppi_controller.leaderboard import options
from vimppi_controller.leaderboard import performance as lp

DEFAULT_OUT = "results/simulation_v2"
QUICK = {"out": "runs/performance_quick", "samples": 256}
QUICK_TEXT = f"MPPI at {QUICK['samples']} samples, out {QUICK['out']}"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    options.add_suite_arguments(parser, DEFAULT_OUT, QUICK_TEXT)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.quick:
        args.out = args.out or QUICK["out"]
        args.samples = args.samples or QUICK["samples"]
    try:
        opts = options.resolve(args, ["vimppi", "ar-eapo"], DEFAULT_OUT)
    except ValueError as e:
        parser.error(str(e))
    notes: list[str] = [f"quick preset: MPPI at {args.samples} samples"] if args.quick else []
    if not args.summary_only:
        todo = []
        for robot in opts.robots:
            with exit_on_input_error(parser.prog):  # configs and policy files: one line
                p = lp.plan(
                    opts.out,
                    robot,
                    opts.controllers[robot],
                    force=args.force,
                    accept_code_change=args.accept_code_change,
                )
            print(f"{robot}: {p.done} stored, {len(p.todo)} to run")
            if p.reused_other_code:
                notes.append(f"{p.reused_other_code} stored runs were made by other code")
            if p.stale and not args.force:
                print(
                    f"{parser.prog}: error: {robot}: stored runs differ from this command "
                    f"({p.stale[0][1]} of "
                    f"{p.stale[0][0]}): pass --force to recompute, or --accept-code-change",
                    file=sys.stderr,
                )
                return 2
            todo += p.todo
        if args.dry_run:
            return 0
        if opts.executor == "ray":  # local: one run after another in this process, as before
            with lx.make_executor("ray", opts.workers, opts.worker_env, opts.ray_address) as ex:
                done = lx.run_performance(ex, str(opts.out), todo, progress=not args.no_progress)
            for (_, robot, ctrl, _, _), _, err in done:
                if err is not None:
                    print(f"{robot}: run {ctrl.label} failed: {err!r}", file=sys.stderr)
            if any(err is not None for _, _, err in done):
                return 1
        else:
            bar = tqdm(todo, desc="simulation_v2 runs", unit="run", disable=args.no_progress)
            for robot, ctrl, fp, parts in bar:
                bar.set_description(f"{robot}/{ctrl.label}")
                rec = lp.execute(opts.out, robot, ctrl, fp, parts)
                bar.set_postfix_str(f"RealAI {rec['realai_score']:.3f}")
    for robot in opts.robots:
        files = lp.write_summary(
            opts.out / robot, robot, None, plots=not args.no_plots, notes=notes
        )
        print(f"{robot}: table {files['md']} (and {files['csv'].name})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
