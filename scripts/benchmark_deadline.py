"""Deadline misses of the hardware controller at its period, with and without a CPU load.

    python scripts/benchmark_deadline.py                       # both hardware configs,
                                                               # 4096 and 1024 samples
    python scripts/benchmark_deadline.py --config pendubot_robust_hardware \\
        --samples 512 1024 2048 --horizon 20 30 --period 0.005 0.01 \\
        --xla-threads 1 2 --priority normal fifo:50 --no-write

What is timed: the hardware entry's call, ``SafetyGuard(VIMPPIController).get_control_output_
(x, t)`` (the call the ICRA 2025 reset wrapper makes), for each ``--config`` x ``--samples``
x ``--horizon`` (default: the config's) x ``--period`` (default: the config's
``controller_dt``) x ``--xla-threads`` (default: as the environment gives, one per CPU) x
``--priority``, built with ``samples=`` and ``horizon=`` overrides and compiled (``init()``)
before timing. Each ``(threads, priority)`` runs in a child process that sets both before
it imports JAX (``vimppi_controller.deadline``): ``normal`` is SCHED_OTHER at niceness 0,
the load's priority; ``nice:N`` SCHED_OTHER at niceness N; ``fifo:N`` SCHED_FIFO at
real-time priority N, as a real-time control PC runs its loop (above every normal process;
raising either needs root). The calls are paced as the hardware loop paces them (upstream
``run_experiment``): each step starts with the call, then busy-waits until ``period`` has
passed since the step started (a late call makes the next step start at once), and ``t`` is
the sum of the measured step durations. The states replay a recorded swing-up
(``../shared/reference/<robot>_ar_eapo_seed0_sim_swingup.csv.gz`` when present, else random
states near a swing-up path) at the row of time ``t``.

A **deadline miss** is a call slower than the period: on the robot it makes the loop late,
and the twin (``twin.loop.HardwareLoop``) charges the measured time, so the command acts
later. Each configuration is timed in ``--rounds`` pairs of blocks of ``--calls`` calls:
one block with the machine as it is, one while ``--load-procs`` child processes (default:
one per core) burn a core each in a busy loop (``while True: pass``, SCHED_OTHER at
niceness ``--load-nice``, default 0, whatever the benchmark's priority), the order
alternating from round to round (``--loaded-only``: the loaded blocks alone); ``--warmup``
calls precede every block. Reported per configuration and load: median, p99 and max latency
[ms] and the deadline misses (count and share); the ``loaded / idle`` ratios of the median
and the p99 compare the blocks of the same run. ``--reset-every N`` jumps the loop's clock
by a reset's 1 s before every N-th timed call, as the ICRA 2025 loop's resets do, so the
controller's detector re-seeds its plan in that call (a warm start's policy rollout runs
there); those calls are also reported apart. The machine, the load average and the
priority each child applied are printed. The Markdown summary goes to ``--out`` (default
``results/benchmark_deadline.md``) and its rows to the JSON file beside it; an existing
summary is kept unless ``--force`` (start anew) or ``--append`` (add this command's rows to
those in the JSON file); ``--no-write`` writes nothing; ``--json`` prints the result as JSON
on the last line.
"""

from __future__ import annotations

import argparse
import datetime as dt_
import json
import math
import os
import shlex
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

# no JAX here: a child must set its XLA threads and its priority before JAX starts
from vimppi_controller.deadline import (  # noqa: F401 (re-exported for the tests)
    STATES_DT,
    Load,
    apply_priority,
    measure_one,
    paced_calls,
    parse_priority,
    summarize,
    thread_env,
)
from vimppi_controller.errors import UsageError, exit_on_input_error
from vimppi_controller.machine import load_average

REPO = Path(__file__).resolve().parents[1]
#: Where the recorded swing-ups live (``../shared/reference`` next to the checkout).
REFERENCE_DIR = REPO.parent / "shared" / "reference"
DEFAULT_CONFIGS = ("pendubot_hardware", "acrobot_hardware")
DEFAULT_SAMPLES = (4096, 1024)
DEFAULT_OUT = REPO / "results" / "benchmark_deadline.md"


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument(
        "--config", nargs="+", default=list(DEFAULT_CONFIGS),
        help="configs (names in configs/ or YAML files); default: both hardware configs",
    )  # fmt: skip
    p.add_argument(
        "--samples", type=int, nargs="+", default=list(DEFAULT_SAMPLES),
        help="sample counts K (default 4096 1024)",
    )  # fmt: skip
    p.add_argument(
        "--horizon", type=int, nargs="+", default=None,
        help="horizons H [steps] (default: each config's mppi.horizon)",
    )  # fmt: skip
    p.add_argument(
        "--period", type=float, nargs="+", default=None,
        help="loop periods [s] (default: each config's controller_dt)",
    )  # fmt: skip
    p.add_argument(
        "--xla-threads", type=int, nargs="+", default=None,
        help="XLA CPU thread counts, one child process each (default: the environment's)",
    )  # fmt: skip
    p.add_argument(
        "--priority", nargs="+", default=["normal"],
        help="the benchmark's scheduling: normal, nice:N or fifo:N (default normal)",
    )  # fmt: skip
    p.add_argument("--calls", type=int, default=1000, help="calls per block (default 1000)")
    p.add_argument("--rounds", type=int, default=2, help="idle/loaded block pairs (default 2)")
    p.add_argument("--warmup", type=int, default=50, help="untimed calls per block (default 50)")
    p.add_argument(
        "--load-procs", type=int, default=os.cpu_count() or 1,
        help="busy-loop processes of the loaded blocks (default: one per core)",
    )  # fmt: skip
    p.add_argument(
        "--load-nice", type=int, default=0,
        help="niceness of the load processes (default 0, the normal priority)",
    )  # fmt: skip
    p.add_argument("--loaded-only", action="store_true", help="time no idle blocks")
    p.add_argument(
        "--reset-every", type=int, default=0,
        help="jump the loop's clock by a reset's 1 s before every N-th timed call, so the "
        "controller re-seeds its plan there (the warm start's call), and report those "
        "calls apart (default 0: no resets)",
    )  # fmt: skip
    p.add_argument(
        "--override", action="append", default=[],
        help="more KEY=VALUE config overrides, applied to every controller",
    )  # fmt: skip
    p.add_argument("--states", default=None, help="an official trajectory CSV to replay")
    p.add_argument("--out", default=str(DEFAULT_OUT), help="the Markdown summary")
    p.add_argument("--force", action="store_true", help="overwrite an existing --out")
    p.add_argument("--append", action="store_true", help="add rows to an existing --out")
    p.add_argument(
        "--summary-only", action="store_true",
        help="rewrite --out from the rows in its JSON file, timing nothing",
    )  # fmt: skip
    p.add_argument("--no-write", action="store_true", help="write no file")
    p.add_argument("--json", action="store_true", help="print the result as JSON last")
    p.add_argument("--worker", default=None, help=argparse.SUPPRESS)  # a child's job file
    args = p.parse_args(argv)
    for name in ("calls", "rounds", "warmup", "load_procs", "reset_every"):
        value = getattr(args, name)
        if value < (0 if name in ("warmup", "load_procs", "reset_every") else 1):
            raise UsageError(f"--{name.replace('_', '-')} must be positive, got {value}")
    for name in ("samples", "horizon", "xla_threads"):
        if any(v < 1 for v in getattr(args, name) or []):
            raise UsageError(f"--{name.replace('_', '-')} must be positive integers")
    if args.period is not None and not all(v > 0 and math.isfinite(v) for v in args.period):
        raise UsageError(f"--period must be positive seconds, got {args.period}")
    args.priority = [parse_priority(text) for text in args.priority]
    if args.force and args.append:
        raise UsageError("--force starts the summary anew, --append adds to it: give one")
    return args


def worker(job_file: str) -> int:
    """A child: apply the job's priority (its XLA threads came in the environment), then
    import JAX and time the job's grid; the rows go to the job's result file."""
    job = json.loads(Path(job_file).read_text())
    applied = apply_priority(parse_priority(job["priority"]))
    from vimppi_controller.benchmarking import load_states, machine
    from vimppi_controller.compile_cache import xla_cpu_threads

    info = machine(REPO)
    threads = xla_cpu_threads()
    print(
        f"child {os.getpid()}: priority {applied} applied, XLA CPU threads {threads}; machine: "
        f"{info['cpu']}, {info['cores']} cores, JAX {info['jax']} ({info['device']}), code "
        f"{info['library']}",
        flush=True,
    )
    cache: dict[str, Any] = {}

    def states_for(robot: str) -> Any:
        if robot not in cache:
            cache[robot] = load_states(robot, job["states"], 0.0, REFERENCE_DIR)
        return cache[robot]

    rows = []
    for config in job["configs"]:
        for samples in job["samples"]:
            for horizon in job["horizons"] or [None]:
                for period in job["periods"] or [None]:
                    row = measure_one(config, samples, horizon, period, job, states_for)
                    row.update(threads=threads, priority=applied)
                    rows.append(row)
                    for phase in job["phases"]:
                        p = row[phase]
                        print(
                            f"{config} K={samples} H={row['horizon']} period "
                            f"{row['period_ms']:g} ms, {threads} thr, {applied}, {phase:>6}: "
                            f"median {p['median_ms']:.2f} p99 {p['p99_ms']:.2f} max "
                            f"{p['max_ms']:.2f} ms, misses {p['misses']}/{p['calls']}",
                            flush=True,
                        )
    Path(job["result"]).write_text(json.dumps({"rows": rows, "machine": info}))
    return 0


def run_child(job: dict[str, Any], threads: int | None, n_rows: int) -> dict[str, Any]:
    """One ``(threads, priority)`` in a child process (this one stays as it is, so that it
    can stop a child at real-time priority that overruns its time)."""
    with tempfile.TemporaryDirectory() as tmp:
        job = {**job, "result": str(Path(tmp) / "result.json")}
        (Path(tmp) / "job.json").write_text(json.dumps(job))
        blocks = job["rounds"] * len(job["phases"]) * (job["calls"] + job["warmup"])
        timeout = n_rows * (300 + 10 * blocks * max(job["periods"] or [0.01]))
        rc = subprocess.run(
            [sys.executable, __file__, "--worker", str(Path(tmp) / "job.json")],
            env={**os.environ, **thread_env(threads)}, timeout=timeout,
        ).returncode  # fmt: skip
        if rc != 0:
            what = f"the child for XLA threads {threads}, priority {job['priority']}"
            if rc == 2:  # its usage error, e.g. a priority the OS refused, printed above
                raise UsageError(f"{what} stopped: see its message above")
            raise RuntimeError(f"{what} failed with exit status {rc}")
        return json.loads(Path(job["result"]).read_text())


def markdown(result: dict[str, Any]) -> str:
    runs = result["runs"]
    mach = runs[0]["machine"]
    lines = [
        "# Deadline misses of the hardware controller (issue 31, real time)",
        "",
        "Generated by `scripts/benchmark_deadline.py`; do not edit by hand. Commands, in order "
        "(the first with `--force`, the others with `--append`):",
        "",
        *(f"    {r['command']}" for r in runs),
        "",
        f"Machine: {mach['cpu']}, {mach['cores']} cores, {mach['platform']}; JAX "
        f"{mach['jax']} on {mach['device']}; code {mach['library']}. Per command, when it "
        "ended and its load averages (1, 5, 15 min) at the start and the end: "
        + "; ".join(f"{r['date']} {r['load_average']} to {r['load_average_end']}" for r in runs)
        + ". The 'idle' blocks run on the machine as it is, other users' work included.",
        "",
        "Each row: a command's `--rounds` idle and loaded blocks of `--calls` timed calls "
        "(after `--warmup` untimed ones each), alternating; the load is `--load-procs` "
        "busy-loop process(es) at SCHED_OTHER, niceness `--load-nice` (0 unless the command "
        "says otherwise). Threads: XLA's CPU thread count; priority: the benchmark "
        "process's scheduling (nice:N or fifo:N, the SCHED_FIFO real-time priority). The "
        "call is the hardware entry's, `SafetyGuard(VIMPPIController).get_control_output_(x, "
        "t)`, paced as the hardware loop paces it (busy-wait to the period). A miss is a "
        "call slower than the period.",
        "",
        "The column 'after a reset' (commands with `--reset-every N`): every N-th timed "
        "call follows a 1 s jump of the loop's clock, as after one of the loop's resets, so "
        "the controller re-seeds its plan there (its warm start runs in that call); those "
        "calls' median and max [ms] and misses, also counted in the row's other columns.",
        "",
        "| config | K | H | period [ms] | threads | priority | load | median [ms] | p99 [ms] "
        "| max [ms] | misses | p99 < period | after a reset | loaded/idle median "
        "| loaded/idle p99 |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in result["rows"]:
        for phase in ("idle", "loaded"):
            if phase not in row:
                continue
            p = row[phase]
            ratio = (
                (f"{row['ratio_median']:.2f}", f"{row['ratio_p99']:.2f}")
                if phase == "loaded" and "ratio_p99" in row
                else ("", "")
            )
            a = p.get("after_reset")
            after = (
                f"{a['median_ms']:.2f} / {a['max_ms']:.2f} ({a['misses']} / {a['calls']})"
                if a
                else ""
            )
            lines.append(
                f"| {row['config']} | {row['samples']} | {row['horizon']} | "
                f"{row['period_ms']:g} | {row['threads']} | {row['priority']} | {phase} | "
                f"{p['median_ms']:.2f} | {p['p99_ms']:.2f} | {p['max_ms']:.2f} | "
                f"{p['misses']} / {p['calls']} ({100 * p['miss_share']:.1f} %) "
                f"| {'yes' if p['p99_ms'] < row['period_ms'] else 'no'} | {after} "
                f"| {ratio[0]} | {ratio[1]} |"
            )
    lines += ["", "## What meets the target under load", "", *meets_target(result["rows"])]
    sources = {row["robot"]: row["states"] for row in result["rows"]}
    lines += [
        "",
        "States replayed: " + "; ".join(f"{k}: {v}" for k, v in sources.items()) + ".",
        "",
    ]
    return "\n".join(lines)


def meets_target(rows: list[dict[str, Any]]) -> list[str]:
    """Per config, horizon and period: the largest K whose loaded p99 is below the period,
    at each threads and priority measured (issue 31's real-time target)."""
    measured: dict[tuple[Any, ...], dict[int, bool]] = {}
    for row in rows:
        if "loaded" not in row:
            continue
        key = (row["config"], row["horizon"], row["period_ms"], row["threads"], row["priority"])
        ok = row["loaded"]["p99_ms"] < row["period_ms"]
        by_k = measured.setdefault(key, {})
        by_k[row["samples"]] = by_k.get(row["samples"], True) and ok  # every repeat must pass
    lines = [
        "| config | H | period [ms] | threads | priority | K measured "
        "| largest K with loaded p99 < period |",
        "|---|---|---|---|---|---|---|",
    ]
    for (config, horizon, period, threads, priority), by_k in sorted(measured.items()):
        passing = [k for k, ok in by_k.items() if ok]
        lines.append(
            f"| {config} | {horizon} | {period:g} | {threads} | {priority} | "
            f"{', '.join(map(str, sorted(by_k)))} | {max(passing) if passing else 'none'} |"
        )
    return lines


def run(args: argparse.Namespace, argv: Sequence[str] | None) -> int:
    command = "python scripts/benchmark_deadline.py " + shlex.join(
        list(argv) if argv is not None else sys.argv[1:]
    )
    out = Path(args.out)
    store = out.with_suffix(".json")
    if args.summary_only:
        if not store.is_file():
            raise FileNotFoundError(f"--summary-only: {store} (the rows of {out}) does not exist")
        out.write_text(markdown(json.loads(store.read_text())))
        print(f"wrote {out} from {store}")
        return 0
    if not args.no_write and out.exists() and not (args.force or args.append):
        raise FileExistsError(f"{out} exists: pass --force or --append, or --no-write")
    if args.append and not store.is_file():
        raise FileNotFoundError(f"--append: {store} (the rows of {out}) does not exist")
    load_start = load_average()
    print(
        f"settings: configs {args.config}, samples {args.samples}, horizons "
        f"{args.horizon or 'the config'}, periods {args.period or 'controller_dt'}, XLA "
        f"threads {args.xla_threads or 'as the environment gives'}, priorities "
        f"{[str(p) for p in args.priority]}, {args.rounds} x {args.calls} calls per load "
        f"(+{args.warmup} warm-up), {args.load_procs} load process(es) at niceness "
        f"{args.load_nice}, load average {load_start}",
        flush=True,
    )
    job = {
        "configs": list(args.config), "samples": list(args.samples),
        "horizons": args.horizon, "periods": args.period, "calls": args.calls,
        "rounds": args.rounds, "warmup": args.warmup, "load_procs": args.load_procs,
        "load_nice": args.load_nice, "overrides": list(args.override), "states": args.states,
        "phases": ["loaded"] if args.loaded_only else ["idle", "loaded"],
        "reset_every": args.reset_every,
    }  # fmt: skip
    n_rows = len(args.config) * len(args.samples) * len(args.horizon or [0])
    n_rows *= len(args.period or [0])
    rows, info = [], None
    for threads in args.xla_threads or [None]:
        for priority in args.priority:
            child = run_child({**job, "priority": str(priority)}, threads, n_rows)
            rows += child["rows"]
            info = info or child["machine"]
    this_run = {
        "command": command.strip(),
        "machine": info,
        "load_average": load_start,
        "load_average_end": load_average(),
        "date": dt_.datetime.now(dt_.timezone.utc).isoformat(timespec="seconds"),
    }
    result = {"runs": [this_run], "rows": rows}
    if args.append:
        old = json.loads(store.read_text())
        result = {"runs": [*old["runs"], this_run], "rows": [*old["rows"], *rows]}
    if not args.no_write:
        out.parent.mkdir(parents=True, exist_ok=True)
        store.write_text(json.dumps(result, indent=1) + "\n")
        out.write_text(markdown(result))
        print(f"wrote {out} and {store}")
    if args.json:
        print(json.dumps(result))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    with exit_on_input_error("benchmark_deadline.py"):
        args = parse_args(argv)
        if args.worker:
            return worker(args.worker)
        return run(args, argv)


if __name__ == "__main__":
    sys.exit(main())
