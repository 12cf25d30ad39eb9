"""Machinery of the deadline benchmark (``scripts/benchmark_deadline.py``): the loop's
pacing, the deadline misses, the CPU load, and the process settings a real-time control PC
would choose (the XLA CPU thread count and the scheduling priority).

The thread count and the priority must be in place before JAX starts its CPU client: XLA
sizes its thread pool once (``compile_cache.xla_cpu_threads``), and on Linux a thread's
policy and niceness pass only to the threads it creates afterwards. So the benchmark
measures each ``(threads, priority)`` in a child process that applies them first
(``thread_env``, ``apply_priority``) and imports JAX after. This module imports no JAX
itself; ``measure_one`` imports the controller when it runs.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from vimppi_controller.errors import UsageError

#: Time step of the recorded swing-ups [s] (the simulation stage's).
STATES_DT = 0.002
#: The busy loop each load process runs; it dies with the process that started it
#: (``PR_SET_PDEATHSIG``), so a benchmark killed mid-block leaves no burner behind.
BURN = (
    "import ctypes\n"
    "try:\n    ctypes.CDLL(None).prctl(1, 9)\nexcept Exception:\n    pass\n"
    "while True: pass"
)
#: The variables that size XLA's CPU thread pool (``compile_cache.THREAD_VARS``, which
#: imports JAX: this module must not).
THREAD_VARS = ("PJRT_NPROC", "NPROC")
#: SCHED_FIFO priorities Linux accepts.
FIFO_RANGE = (1, 99)
#: Niceness range.
NICE_RANGE = (-20, 19)


@dataclass(frozen=True)
class Priority:
    """How the benchmarked process is scheduled: ``normal`` (SCHED_OTHER at niceness 0, the
    load's priority), ``nice`` (SCHED_OTHER at niceness ``value``) or ``fifo`` (SCHED_FIFO
    at real-time priority ``value``, above every SCHED_OTHER process)."""

    kind: str
    value: int = 0

    def __str__(self) -> str:
        return "normal" if self.kind == "normal" else f"{self.kind}:{self.value}"


def parse_priority(text: str) -> Priority:
    """``normal``, ``nice:N`` (N from -20 to 19) or ``fifo:N`` (N from 1 to 99)."""
    spec = text.strip().lower()
    if spec == "normal":
        return Priority("normal", 0)
    kind, sep, number = spec.partition(":")
    bounds = {"nice": NICE_RANGE, "fifo": FIFO_RANGE}.get(kind)
    try:
        value = int(number) if sep else None
    except ValueError:
        value = None
    if bounds is None or value is None or not bounds[0] <= value <= bounds[1]:
        raise UsageError(
            f"--priority {text!r}: give normal, nice:N (N from {NICE_RANGE[0]} to "
            f"{NICE_RANGE[1]}) or fifo:N (N from {FIFO_RANGE[0]} to {FIFO_RANGE[1]})"
        )
    return Priority(kind, value)


def current_priority() -> str:
    """This thread's scheduling as ``fifo:N``, ``rr:N`` or ``nice:N``."""
    policy = os.sched_getscheduler(0)
    if policy == os.SCHED_FIFO:
        return f"fifo:{os.sched_getparam(0).sched_priority}"
    if policy == os.SCHED_RR:
        return f"rr:{os.sched_getparam(0).sched_priority}"
    return f"nice:{os.getpriority(os.PRIO_PROCESS, 0)}"


def threads_of_this_process() -> list[int]:
    """Thread ids of this process (``/proc/self/task``; just this one where there is none)."""
    try:
        return sorted(int(tid) for tid in os.listdir("/proc/self/task"))
    except OSError:
        return [0]


def apply_priority(priority: Priority) -> str:
    """Schedule this process (its threads, and so every thread they create later) as
    ``priority``; returns what now applies (``current_priority``). Raises ``UsageError``
    with the reason when the OS refuses (raising a priority needs root or CAP_SYS_NICE)."""
    try:
        for tid in threads_of_this_process():
            if priority.kind == "fifo":
                os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(priority.value))
            else:
                os.sched_setscheduler(tid, os.SCHED_OTHER, os.sched_param(0))
                os.setpriority(os.PRIO_PROCESS, tid, priority.value)
    except OSError as exc:
        raise UsageError(
            f"--priority {priority}: cannot be applied ({exc}); a higher priority than this "
            "process's needs root or CAP_SYS_NICE (and for fifo an RLIMIT_RTPRIO that allows "
            "it); run as root or choose --priority normal"
        ) from exc
    applied = current_priority()
    expected = "nice:0" if priority.kind == "normal" else str(priority)
    if applied != expected:
        raise UsageError(f"--priority {priority}: asked for {expected}, the OS applied {applied}")
    return applied


def thread_env(threads: int | None) -> dict[str, str]:
    """Environment that gives XLA's CPU client ``threads`` threads (``None``: no change).

    ``PJRT_NPROC`` and ``NPROC`` size the client's pool (``THREAD_VARS``);
    for one thread Eigen's own pool is switched off as well, as the leaderboard's workers
    do (``leaderboard.options.SINGLE_THREAD_ENV``)."""
    if threads is None:
        return {}
    env = {var: str(threads) for var in THREAD_VARS}
    if threads == 1:
        flags = os.environ.get("XLA_FLAGS", "")
        if "xla_cpu_multi_thread_eigen" not in flags:
            flags = (flags + " --xla_cpu_multi_thread_eigen=false").strip()
        env["XLA_FLAGS"] = flags
    return env


class Load:
    """``n`` busy-loop child processes while the ``with`` block runs (none for ``n = 0``),
    each at SCHED_OTHER and the niceness ``nice`` (0: the normal priority), whatever this
    process's own policy (a child would inherit SCHED_FIFO or a negative niceness)."""

    def __init__(self, n: int, nice: int = 0, settle_s: float = 0.5) -> None:
        self.n = n
        self.nice = nice
        self.settle_s = settle_s
        self.procs: list[subprocess.Popen[bytes]] = []

    def __enter__(self) -> Load:
        # no preexec_fn: that forks this multithreaded (JAX) process; a spawned child's
        # priority is set from here, before the next one starts (under SCHED_FIFO two
        # unreset burners would own both cores of a 2-core machine)
        for _ in range(self.n):
            proc = subprocess.Popen([sys.executable, "-c", BURN], stdin=subprocess.DEVNULL)
            self.procs.append(proc)
            os.sched_setscheduler(proc.pid, os.SCHED_OTHER, os.sched_param(0))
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


#: The clock gap [s] of a reset in ``paced_calls``: the ICRA 2025 loop's reset length,
#: during which the reset wrapper's PID, not the controller, drives the robot.
RESET_GAP = 1.0


def paced_calls(
    call: Callable[[np.ndarray, float], Any],
    states: np.ndarray,
    period: float,
    n: int,
    t0: float,
    clock: Callable[[], float] = time.perf_counter,
    reset_every: int = 0,
) -> tuple[np.ndarray, float]:
    """``n`` calls paced like the hardware loop; returns their wall times [s] and the loop
    time ``t`` [s] after them (the sum of the step durations, from ``t0``).

    ``reset_every`` > 0: before every ``reset_every``-th call (calls ``reset_every - 1``,
    ``2 reset_every - 1``, ...) the loop's clock jumps by :data:`RESET_GAP`, as after one
    of the loop's resets, so the controller's detector sees the gap and re-seeds its plan
    in that call (:func:`reset_calls` marks them)."""
    walls = np.empty(n)
    t = t0
    for i in range(n):
        if reset_every > 0 and (i + 1) % reset_every == 0:
            t += RESET_GAP
        start = clock()
        x = states[round(t / STATES_DT) % len(states)]
        call(x, t)
        walls[i] = clock() - start
        while clock() - start < period:
            pass
        t += clock() - start
    return walls, t


def reset_calls(n: int, reset_every: int) -> np.ndarray:
    """Which of ``n`` calls of ``paced_calls(..., reset_every=...)`` follow a reset gap."""
    i = np.arange(n)
    return (i + 1) % reset_every == 0 if reset_every > 0 else np.zeros(n, dtype=bool)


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
    horizon: int | None,
    period: float | None,
    spec: dict[str, Any],
    states_for: Callable[[str], tuple[np.ndarray, str]],
) -> dict[str, Any]:
    """Idle and loaded blocks for one configuration (``spec``: calls, rounds, warmup,
    load_procs, load_nice, overrides, phases); see ``scripts/benchmark_deadline.py``."""
    from vimppi_controller.config import load_config
    from vimppi_controller.controller import build_vimppi
    from vimppi_controller.safety import SafetyGuard, rules_torque_limit

    cfg = load_config(config)
    robot = cfg.robot
    period = float(period if period is not None else cfg.controller_dt)
    overrides = [f"samples={samples}", *([f"horizon={horizon}"] if horizon else [])]
    planner = build_vimppi(
        robot, "vimppi", config=config, overrides=[*overrides, *spec["overrides"]]
    )
    start = time.perf_counter()
    planner.init()
    compile_s = time.perf_counter() - start
    guard = SafetyGuard(planner, rules_torque_limit(robot), period)
    guard.init()
    states, source = states_for(robot)
    walls: dict[str, list[np.ndarray]] = {phase: [] for phase in spec["phases"]}
    t = 0.0
    every = int(spec.get("reset_every", 0))
    for r in range(spec["rounds"]):
        order = spec["phases"] if r % 2 == 0 else spec["phases"][::-1]
        for phase in order:
            with Load(spec["load_procs"] if phase == "loaded" else 0, spec["load_nice"]):
                _, t = paced_calls(guard.get_control_output_, states, period, spec["warmup"], t)
                w, t = paced_calls(
                    guard.get_control_output_, states, period, spec["calls"], t,
                    reset_every=every,
                )  # fmt: skip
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
        w = np.concatenate(blocks)
        row[phase] = summarize(w, period)
        if every > 0:  # the re-seeding calls after a gap, apart: also within the above
            mask = np.concatenate([reset_calls(len(b), every) for b in blocks])
            row[phase]["after_reset"] = summarize(w[mask], period)
    if every > 0:
        row["reset_every"] = every
    if "idle" in row and "loaded" in row:
        row["ratio_median"] = row["loaded"]["median_ms"] / row["idle"]["median_ms"]
        row["ratio_p99"] = row["loaded"]["p99_ms"] / row["idle"]["p99_ms"]
    stats = guard.stats()
    row["guard_overruns"] = stats["events"]["overrun"]
    row["detections"] = planner.n_detections  # the resets the planner's detector saw
    # a safe answer skips the planner (a stale or non-finite state): it must not happen here
    row["guard_safe_calls"] = stats["safe_calls"] - stats["events"]["overrun_stop"]
    return row
