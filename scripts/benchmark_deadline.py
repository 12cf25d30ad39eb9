"""Deadline misses of the hardware controller at its period, with and without a CPU load.

    python scripts/benchmark_deadline.py                       # both hardware configs,
                                                               # 4096 and 1024 samples
    python scripts/benchmark_deadline.py --config pendubot_hardware --samples 2048 \\
        --period 0.005 0.01 --calls 2000 --load-procs 1 --no-write

What is timed: the hardware entry's call, ``SafetyGuard(VIMPPIController).get_control_output_
(x, t)`` (the call the ICRA 2025 reset wrapper makes), for each ``--config`` x
``--samples`` x ``--period`` (default: the config's ``controller_dt``), built with a
``samples=`` override and compiled (``init()``) before timing. The calls are paced as the
hardware loop paces them (upstream ``run_experiment``): each step starts with the call,
then busy-waits until ``period`` has passed since the step started (a late call makes the
next step start at once), and ``t`` is the sum of the measured step durations. The states
replay a recorded swing-up (``../shared/reference/<robot>_ar_eapo_seed0_sim_swingup.csv.gz``
when present, else random states near a swing-up path) at the row of time ``t``.

A **deadline miss** is a call slower than the period: on the robot it makes the loop late,
and the twin (``twin.loop.HardwareLoop``) charges the measured time, so the command acts
later. Each configuration is timed in ``--rounds`` pairs of blocks of ``--calls`` calls:
one block with the machine as it is, one while ``--load-procs`` child processes (default:
one per core) burn a core each in a busy loop (``python -c "while True: pass"`` at the
same priority), the order alternating from round to round; ``--warmup`` calls precede
every block. Reported per configuration and load: median, p99 and max latency [ms] and
the deadline misses (count and share); the ``loaded / idle`` ratios of the median and the
p99 compare the blocks of the same run. The machine (CPU, cores, JAX, XLA threads, the
commit) and the load average are printed with the settings. The Markdown summary goes to
``--out`` (default ``results/benchmark_deadline.md``; an existing file is kept unless
``--force``; ``--no-write`` writes nothing); ``--json`` prints the result as JSON on the
last line.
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
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from vimppi_controller.benchmarking import load_average, load_states, machine
from vimppi_controller.config import load_config
from vimppi_controller.controller import build_vimppi
from vimppi_controller.errors import UsageError, exit_on_input_error
from vimppi_controller.safety import SafetyGuard, rules_torque_limit

REPO = Path(__file__).resolve().parents[1]
#: Where the recorded swing-ups live (``../shared/reference`` next to the checkout).
REFERENCE_DIR = REPO.parent / "shared" / "reference"
#: Time step of the recorded swing-ups [s] (the simulation stage's).
STATES_DT = 0.002
DEFAULT_CONFIGS = ("pendubot_hardware", "acrobot_hardware")
DEFAULT_SAMPLES = (4096, 1024)
DEFAULT_OUT = REPO / "results" / "benchmark_deadline.md"
#: The busy loop each load process runs.
BURN = "while True: pass"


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
        "--period", type=float, nargs="+", default=None,
        help="loop periods [s] (default: each config's controller_dt)",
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
        help="niceness of the load processes (default 0, the normal priority; run this script "
        "under `nice -n -10` to measure what a raised priority of the controller buys)",
    )  # fmt: skip
    p.add_argument(
        "--override", action="append", default=[],
        help="more KEY=VALUE config overrides, applied to every controller",
    )  # fmt: skip
    p.add_argument("--states", default=None, help="an official trajectory CSV to replay")
    p.add_argument("--out", default=str(DEFAULT_OUT), help="the Markdown summary")
    p.add_argument("--force", action="store_true", help="overwrite an existing --out")
    p.add_argument("--no-write", action="store_true", help="write no file")
    p.add_argument("--json", action="store_true", help="print the result as JSON last")
    args = p.parse_args(argv)
    for name in ("calls", "rounds", "warmup", "load_procs"):
        value = getattr(args, name)
        if value < (0 if name in ("warmup", "load_procs") else 1):
            raise UsageError(f"--{name.replace('_', '-')} must be positive, got {value}")
    if any(k < 1 for k in args.samples):
        raise UsageError(f"--samples must be positive integers, got {args.samples}")
    if args.period is not None and not all(v > 0 and math.isfinite(v) for v in args.period):
        raise UsageError(f"--period must be positive seconds, got {args.period}")
    return args


class Load:
    """``n`` busy-loop child processes while the ``with`` block runs (none for ``n = 0``),
    each at the niceness ``nice`` (0: the normal priority, whatever this process's own)."""

    def __init__(self, n: int, nice: int = 0, settle_s: float = 0.5) -> None:
        self.n = n
        self.nice = nice
        self.settle_s = settle_s
        self.procs: list[subprocess.Popen[bytes]] = []

    def __enter__(self) -> Load:
        # no preexec_fn: that forks this multithreaded (JAX) process; a spawned child's
        # priority is set from here instead
        self.procs = [
            subprocess.Popen([sys.executable, "-c", BURN], stdin=subprocess.DEVNULL)
            for _ in range(self.n)
        ]
        for proc in self.procs:
            os.setpriority(os.PRIO_PROCESS, proc.pid, self.nice)
        if self.procs:
            time.sleep(self.settle_s)  # let the scheduler see them busy
        return self

    def __exit__(self, *exc: object) -> None:
        for proc in self.procs:
            proc.terminate()
        for proc in self.procs:
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        self.procs = []


def paced_calls(
    call: Callable[[np.ndarray, float], Any],
    states: np.ndarray,
    period: float,
    n: int,
    t0: float,
    clock: Callable[[], float] = time.perf_counter,
) -> tuple[np.ndarray, float]:
    """``n`` calls paced like the hardware loop; returns their wall times [s] and the loop
    time ``t`` [s] after them (the sum of the step durations, from ``t0``)."""
    walls = np.empty(n)
    t = t0
    for i in range(n):
        start = clock()
        x = states[round(t / STATES_DT) % len(states)]
        call(x, t)
        walls[i] = clock() - start
        while clock() - start < period:
            pass
        t += clock() - start
    return walls, t


def summarize(walls: np.ndarray, period: float) -> dict[str, Any]:
    """Median, p99 and max [ms] and the deadline misses (calls slower than ``period``)."""
    ms = walls * 1e3
    misses = int(np.count_nonzero(walls > period))
    return {
        "calls": len(walls),
        "median_ms": float(np.median(ms)),
        "p99_ms": float(np.percentile(ms, 99)),
        "max_ms": float(np.max(ms)),
        "misses": misses,
        "miss_share": misses / len(walls),
    }


def measure_one(
    config: str,
    samples: int,
    period: float | None,
    args: argparse.Namespace,
    states_for: Callable[[str], tuple[np.ndarray, str]],
) -> dict[str, Any]:
    """Both loads for one configuration (see the module docstring)."""
    cfg = load_config(config)
    robot = cfg.robot
    period = float(period if period is not None else cfg.controller_dt)
    planner = build_vimppi(
        robot, "vimppi", config=config, overrides=[f"samples={samples}", *args.override]
    )
    start = time.perf_counter()
    planner.init()
    compile_s = time.perf_counter() - start
    guard = SafetyGuard(planner, rules_torque_limit(robot), period)
    guard.init()
    states, source = states_for(robot)
    walls: dict[str, list[np.ndarray]] = {"idle": [], "loaded": []}
    t = 0.0
    for r in range(args.rounds):
        order = ("idle", "loaded") if r % 2 == 0 else ("loaded", "idle")
        for phase in order:
            with Load(args.load_procs if phase == "loaded" else 0, args.load_nice):
                _, t = paced_calls(guard.get_control_output_, states, period, args.warmup, t)
                w, t = paced_calls(guard.get_control_output_, states, period, args.calls, t)
            walls[phase].append(w)
    row: dict[str, Any] = {
        "config": config,
        "robot": robot,
        "samples": samples,
        "horizon": planner.config.mppi.horizon,
        "period_ms": 1e3 * period,
        "compile_s": round(compile_s, 2),
        "states": source,
    }
    for phase, blocks in walls.items():
        row[phase] = summarize(np.concatenate(blocks), period)
    row["ratio_median"] = row["loaded"]["median_ms"] / row["idle"]["median_ms"]
    row["ratio_p99"] = row["loaded"]["p99_ms"] / row["idle"]["p99_ms"]
    stats = guard.stats()
    row["guard_overruns"] = stats["events"]["overrun"]
    # a safe answer skips the planner (a stale or non-finite state): it must not happen here
    row["guard_safe_calls"] = stats["safe_calls"] - stats["events"]["overrun_stop"]
    return row


def markdown(result: dict[str, Any]) -> str:
    s = result["settings"]
    mach = result["machine"]
    lines = [
        "# Deadline misses of the hardware controller (issue 31, real time)",
        "",
        "Generated by `scripts/benchmark_deadline.py`; do not edit by hand. Command:",
        "",
        f"    {s['command']}",
        "",
        f"Machine: {mach['cpu']}, {mach['cores']} cores, {mach['platform']}; JAX "
        f"{mach['jax']} on {mach['device']}, XLA CPU threads {mach['xla_cpu_threads']}; "
        f"code {mach['library']}. Date {result['date']}. Load average (1, 5, 15 min) "
        f"{result['load_average']} at the start, {result['load_average_end']} at the end: "
        "the 'idle' blocks run on the machine as it is, other users' work included.",
        "",
        f"Each row: {s['rounds']} idle and {s['rounds']} loaded blocks of {s['calls']} timed "
        f"calls (after {s['warmup']} untimed ones each), alternating; the load is "
        f"{s['load_procs']} busy-loop process(es) at niceness {s['load_nice']}, the benchmark "
        f"at niceness {s['nice']}. The call is the "
        "hardware entry's, `SafetyGuard(VIMPPIController).get_control_output_(x, t)`, paced "
        "as the hardware loop paces it (busy-wait to the period). A miss is a call slower "
        "than the period.",
        "",
        "| config | K | H | period [ms] | load | median [ms] | p99 [ms] | max [ms] "
        "| misses | p99 < period | loaded/idle median | loaded/idle p99 |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in result["rows"]:
        for phase in ("idle", "loaded"):
            p = row[phase]
            ratio = (
                (f"{row['ratio_median']:.2f}", f"{row['ratio_p99']:.2f}")
                if phase == "loaded"
                else ("", "")
            )
            lines.append(
                f"| {row['config']} | {row['samples']} | {row['horizon']} | "
                f"{row['period_ms']:g} | {phase} | {p['median_ms']:.2f} | {p['p99_ms']:.2f} | "
                f"{p['max_ms']:.2f} | {p['misses']} / {p['calls']} ({100 * p['miss_share']:.1f} %) "
                f"| {'yes' if p['p99_ms'] < row['period_ms'] else 'no'} | {ratio[0]} | {ratio[1]} |"
            )
    sources = {row["robot"]: row["states"] for row in result["rows"]}
    lines += [
        "",
        "States replayed: " + "; ".join(f"{k}: {v}" for k, v in sources.items()) + ".",
        "",
    ]
    return "\n".join(lines)


def run(args: argparse.Namespace, argv: Sequence[str] | None) -> int:
    command = "python scripts/benchmark_deadline.py " + shlex.join(
        list(argv) if argv is not None else sys.argv[1:]
    )
    out = Path(args.out)
    if not args.no_write and out.exists() and not args.force:
        raise FileExistsError(f"{out} exists: pass --force to overwrite it, or --no-write")
    load_start = load_average()
    info = machine(REPO)
    print(
        f"machine: {info['cpu']}, {info['cores']} cores, JAX {info['jax']} "
        f"({info['device']}), XLA CPU threads {info['xla_cpu_threads']}, code {info['library']}"
    )
    print(
        f"settings: configs {args.config}, samples {args.samples}, periods "
        f"{args.period or 'controller_dt'}, {args.rounds} x {args.calls} calls per load "
        f"(+{args.warmup} warm-up), {args.load_procs} load process(es) at niceness "
        f"{args.load_nice}, this process at {os.getpriority(os.PRIO_PROCESS, 0)}, load average "
        f"{load_start}"
    )
    cache: dict[str, tuple[np.ndarray, str]] = {}

    def states_for(robot: str) -> tuple[np.ndarray, str]:
        if robot not in cache:
            cache[robot] = load_states(robot, args.states, 0.0, REFERENCE_DIR)
        return cache[robot]

    rows = []
    for config in args.config:
        for samples in args.samples:
            for period in args.period or [None]:
                row = measure_one(config, samples, period, args, states_for)
                rows.append(row)
                for phase in ("idle", "loaded"):
                    p = row[phase]
                    print(
                        f"{config} K={samples} period {row['period_ms']:g} ms {phase:>6}: "
                        f"median {p['median_ms']:.2f} p99 {p['p99_ms']:.2f} max "
                        f"{p['max_ms']:.2f} ms, misses {p['misses']}/{p['calls']}",
                        flush=True,
                    )
                print(
                    f"  loaded/idle: median x{row['ratio_median']:.2f}, p99 x{row['ratio_p99']:.2f}"
                )
    result = {
        "rows": rows,
        "machine": info,
        "load_average": load_start,
        "load_average_end": load_average(),
        "date": dt_.datetime.now(dt_.timezone.utc).isoformat(timespec="seconds"),
        "settings": {
            "command": command.strip(),
            "configs": list(args.config),
            "samples": list(args.samples),
            "periods": args.period,
            "calls": args.calls,
            "rounds": args.rounds,
            "warmup": args.warmup,
            "load_procs": args.load_procs,
            "load_nice": args.load_nice,
            "nice": os.getpriority(os.PRIO_PROCESS, 0),
            "xla_cpu_threads": info["xla_cpu_threads"],
            "overrides": list(args.override),
        },
    }
    if not args.no_write:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(markdown(result))
        print(f"wrote {out}")
    if args.json:
        print(json.dumps(result))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    with exit_on_input_error("benchmark_deadline.py"):
        args = parse_args(argv)
        return run(args, argv)


if __name__ == "__main__":
    sys.exit(main())
