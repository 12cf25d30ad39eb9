"""Latency of the full VIMPPI control call ``get_control_output(x, t)``, against a baseline.

    python scripts/benchmark_controller.py                     # 4096 x 20 variational (+ euler)
    python scripts/benchmark_controller.py --all --baseline 8a2b697 --force   # -> results/...md
    python scripts/benchmark_controller.py --samples 1024 --integrator rk4 --json --no-write
    python scripts/benchmark_controller.py --samples 1024 --variant knots5=noise_knots=5

What is timed: one ``VIMPPIController`` per (samples, integrator), built from the
robot's config with ``samples=``, ``horizon=`` and ``integrator=`` overrides,
compiled by ``init()`` and warmed up, then each call of
``get_control_output(x, t)`` (NumPy state in, NumPy torque out: conversion,
dispatch and the jitted step) is timed with ``time.perf_counter`` (wall) and
``time.process_time`` (CPU time of the process, all threads). The states replay
a recorded swing-up (``../shared/reference/<robot>_ar_eapo_seed0_sim_swingup.csv.gz``
when present, else ``--states FILE``, else random states near the swing-up path)
and ``t`` advances by 0.002 s per call, as in the harness, so no disturbance is
detected and the plan shifts as in a real run.

The controllers alternate call by call (``--rounds R``: blocks of ``calls / R``
calls), the order rotating each round, so that load changes on this shared
machine hit all of them alike; ratios are medians of the paired per-round
ratios of the same run. A fixed NumPy workload (the *load probe*) is timed once
per round: its median says how loaded the machine was.

``--baseline REV`` (a git revision of this repository, extracted with ``git
archive`` into a temporary folder, or the path of a checkout) times the same
controllers of that code in the same run: each in a child process
(``scripts/benchmark_worker.py`` with the baseline first on ``PYTHONPATH``) that
takes its turn in the rotation, one call per request, so the baseline is
interleaved call by call too; its rows carry ``"code": "baseline"`` and each
current row its ``speedup_vs_baseline``. The current code's controllers then run in
child processes of their own as well (from this checkout), so that both sides of a
speed-up are timed the same way: in this process the same code measured 3-6 % faster
than in a child. ``--in-process`` keeps them here. ``--variant NAME=KEY=VALUE[,KEY=VALUE]``
adds rows of the current code with more overrides (e.g. ``noise_knots=5``).
``--cpu N`` runs every controller (current, variants, baseline) in a child process
confined to CPU ``N``, as ``taskset -c N`` would: XLA then runs one thread, and the
caller's, JAX's and XLA's threads hand the call over on one CPU (README, "One CPU, in
a control loop").

``--profile`` (on with ``--all``) breaks one call into jitted pieces of the
``Planner`` (noise sampling, rollout, cost, weighting/update, the rest of the
jitted step, Python/dispatch). The experiments behind the rollout's speed
(rollout forms, transcendental functions, other noise generators, XLA settings)
and what they concluded are in the manual (``docs/guides/performance.md``) and
``results/controller_experiments.md``.

``--json`` prints one JSON object on the last line: the first requested row's
``samples``, ``horizon``, ``integrator``, ``median_ms``, ``p99_ms``, ``hz`` at
the top level and every row under ``"rows"``, with ``"machine"``,
``"jax_version"``, ``"load_average"``, the targets, the profile and
``"upstream_references"``: upstream VIMPPI's latencies stored from other
machines, printed as references with their machines, never divided by this
run's times. The Markdown summary goes to ``--out`` (default
``results/benchmark_controller.md``); an existing file is kept unless
``--force`` (``--no-write`` writes nothing). A benchmark is not resumable by
design: its numbers are only comparable within one run.

The timing machinery (replay, baseline worker, interleaved measurement, profile) is
``vimppi_controller.benchmarking.timing``, the targets and the report
``vimppi_controller.benchmarking.controller_report``; this script is the command line.
"""

from __future__ import annotations

import argparse
import datetime as dt_
import json
import math
import os
import shlex
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import jax
import numpy as np

from vimppi_controller import integrators
from vimppi_controller.benchmarking.controller_report import (
    UPSTREAM_REFERENCES,
    console_lines,
    targets,
    write_markdown,
)
from vimppi_controller.benchmarking.timing import (
    BASELINE,
    CALL_DT,
    baseline_checkout,
    describe_baseline,
    find_row,
    load_average,
    load_states,
    machine,
    measure,
    parse_variants,
    profile,
)
from vimppi_controller.errors import exit_on_input_error

REPO = Path(__file__).resolve().parents[1]
#: Where the recorded swing-ups live (``../shared/reference`` next to the checkout).
REFERENCE_DIR = REPO.parent / "shared" / "reference"
#: The full grid of ``--all``.
GRID_SAMPLES = (4096, 1024)
GRID_INTEGRATORS = tuple(integrators.INTEGRATORS)
DEFAULT_OUT = "results/benchmark_controller.md"


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--robot", default="pendubot", help="pendubot | acrobot")
    parser.add_argument(
        "--samples", type=int, nargs="+", default=None, help="K (default 4096; --all: 4096 1024)"
    )
    parser.add_argument("--horizon", type=int, default=20, help="H")
    parser.add_argument(
        "--integrator",
        nargs="+",
        default=None,
        help="integrator names (default variational; --all: every one); euler is always added",
    )
    parser.add_argument("--all", action="store_true", help="the full grid, with --profile")
    parser.add_argument(
        "--no-euler", action="store_true", help="no euler rows (and no ratio to euler)"
    )
    parser.add_argument("--calls", type=int, default=200, help="timed calls per controller")
    parser.add_argument("--warmup", type=int, default=20, help="untimed calls after init()")
    parser.add_argument(
        "--rounds",
        type=int,
        default=None,
        help="interleaved rounds (default: one per call, the controllers alternating call by call)",
    )
    parser.add_argument("--states", default=None, help="trajectory CSV to replay")
    parser.add_argument("--start-time", type=float, default=0.0, help="replay from this time [s]")
    parser.add_argument("--config", default=None, help="config file or name (default: robot's)")
    parser.add_argument(
        "--override", action="append", default=[], metavar="KEY=VALUE", help="config override"
    )
    prof = parser.add_mutually_exclusive_group()
    prof.add_argument("--profile", action="store_true", help="add the profile")
    prof.add_argument("--no-profile", action="store_true", help="no profile (even with --all)")
    parser.add_argument("--profile-samples", type=int, default=None, help="default: first K")
    parser.add_argument("--profile-integrator", default="variational")
    parser.add_argument("--repeats", type=int, default=40, help="profile repeats per piece")
    parser.add_argument(
        "--baseline",
        default=None,
        metavar="REV_OR_PATH",
        help="also time this code (a git revision of this repository, or a checkout's path) in "
        "child processes, interleaved call by call",
    )
    parser.add_argument(
        "--in-process",
        action="store_true",
        help="with --baseline: time the current code in this process (default: in a child "
        "process of its own, as the baseline, so that both are timed the same way)",
    )
    parser.add_argument(
        "--variant",
        action="append",
        default=[],
        metavar="NAME=KEY=VALUE[,KEY=VALUE]",
        help="extra rows of the current code with these overrides (repeatable)",
    )
    parser.add_argument(
        "--cpu",
        type=int,
        default=None,
        help="run every controller in a child process on this CPU only (XLA: one thread)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument("--out", default=DEFAULT_OUT, help="Markdown summary")
    parser.add_argument("--force", action="store_true", help="overwrite an existing --out")
    parser.add_argument("--no-write", action="store_true", help="write no Markdown")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    args = parser.parse_args(argv)
    if args.rounds is None:
        args.rounds = args.calls
    for name in ("calls", "warmup", "rounds", "repeats", "horizon"):
        value = getattr(args, name)
        if value < (0 if name == "warmup" else 1):
            parser.error(f"--{name.replace('_', '-')} must be positive, got {value}")
    if args.cpu is not None:
        if args.in_process:
            parser.error("--cpu runs the controllers in child processes: drop --in-process")
        if not hasattr(os, "sched_getaffinity"):
            parser.error("--cpu needs CPU affinity (Linux): run without it")
        allowed = sorted(os.sched_getaffinity(0))
        if args.cpu not in allowed:
            parser.error(f"--cpu {args.cpu}: this process may run on CPUs {allowed} only")
    if args.samples is None:
        args.samples = list(GRID_SAMPLES) if args.all else [4096]
    if any(k < 1 for k in args.samples):
        parser.error(f"--samples must be positive, got {args.samples}")
    if args.integrator is None:
        args.integrator = list(GRID_INTEGRATORS) if args.all else ["variational"]
    for name in [*args.integrator, args.profile_integrator]:
        try:
            integrators.check_integrator(name)
        except ValueError as err:
            parser.error(str(err))
    if args.profile_samples is None:
        args.profile_samples = args.samples[0]
    args.do_profile = (args.all or args.profile) and not args.no_profile
    try:
        args.variants = parse_variants(args.variant)
    except ValueError as err:
        parser.error(str(err))
    if not args.no_write and Path(args.out).exists() and not args.force:
        parser.error(
            f"{args.out} exists: pass --force to overwrite it, --out PATH to write elsewhere, "
            "or --no-write"
        )
    return args


def grid(args: argparse.Namespace) -> list[tuple[int, str]]:
    """``(samples, integrator)`` pairs to measure: euler first at each K (unless
    ``--no-euler``), then the rest."""
    names = [] if args.no_euler else [BASELINE]
    names += [n for n in dict.fromkeys(args.integrator) if n != BASELINE or args.no_euler]
    return [(k, n) for k in dict.fromkeys(args.samples) for n in names]


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    with exit_on_input_error("benchmark_controller.py"):
        return run(args, argv)


def run(args: argparse.Namespace, argv: Sequence[str] | None) -> int:
    """Measure, write and print what ``args`` ask for (``main`` after parsing)."""
    progress = not args.no_progress
    command = "python scripts/benchmark_controller.py " + shlex.join(
        list(argv) if argv is not None else sys.argv[1:]
    )
    load_start = load_average()
    info = machine(REPO)
    states, source = load_states(args.robot, args.states, args.start_time, REFERENCE_DIR)
    configs = grid(args)
    isolated = (args.baseline is not None or args.cpu is not None) and not args.in_process
    with baseline_checkout(args.baseline, REPO) as base:
        rows, probe = measure(
            configs,
            baseline=base,
            isolate=REPO if isolated else None,
            cpu=args.cpu,
            variants=args.variants,
            robot=args.robot,
            horizon=args.horizon,
            states=states,
            calls=args.calls,
            warmup=args.warmup,
            rounds=args.rounds,
            config=args.config,
            overrides=args.override,
            progress=progress,
        )
    prof = None
    if args.do_profile:
        prof = profile(
            robot=args.robot,
            samples=args.profile_samples,
            horizon=args.horizon,
            integrator=args.profile_integrator,
            states=states,
            repeats=args.repeats,
            warmup=args.warmup,
            config=args.config,
            overrides=args.override,
            progress=progress,
        )
    per_round = max(1, math.ceil(args.calls / args.rounds))
    primary = find_row(rows, args.samples[0], args.integrator[0]) or rows[0]
    result: dict[str, Any] = {
        **{
            k: primary[k] for k in ("samples", "horizon", "integrator", "median_ms", "p99_ms", "hz")
        },
        "rows": rows,
        "machine": info,
        "jax_version": jax.__version__,
        "numpy_version": np.__version__,
        "load_average": load_start,
        "load_average_end": load_average(),
        "load_probe": probe,
        "date": dt_.datetime.now(dt_.timezone.utc).isoformat(timespec="seconds"),
        "settings": {
            "command": command.strip(),
            "robot": args.robot,
            "states": source,
            "calls": per_round * args.rounds,
            "warmup": args.warmup,
            "rounds": args.rounds,
            "per_round": per_round,
            "call_dt": CALL_DT,
            "overrides": list(args.override),
            "config": args.config,
            "baseline": describe_baseline(args.baseline, REPO),
            "isolated": isolated,
            "cpu": args.cpu,
            "variants": {k: list(v) for k, v in args.variants.items()},
        },
        "targets": targets(rows),
        "upstream_references": [dict(r) for r in UPSTREAM_REFERENCES],
        "profile": prof,
    }
    if args.json:
        print(json.dumps(result), flush=True)
    if not args.no_write:
        write_markdown(Path(args.out), result)
    if not args.json:
        print("\n".join(console_lines(result)))
        if not args.no_write:
            print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
