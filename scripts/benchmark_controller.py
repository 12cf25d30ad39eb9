"""Latency of the full VIMPPI control call ``get_control_output(x, t)``, with a profile.

    python scripts/benchmark_controller.py                     # 4096 x 20 variational (+ euler)
    python scripts/benchmark_controller.py --all --force       # grid + profile -> results/...md
    python scripts/benchmark_controller.py --samples 1024 --integrator rk4 --json --no-write

What is timed: one ``VIMPPIController`` per (samples, integrator), built from the
robot's config with ``samples=``, ``horizon=`` and ``integrator=`` overrides,
compiled by ``init()`` and warmed up, then each call of
``get_control_output(x, t)`` (NumPy state in, NumPy torque out: conversion,
dispatch and the jitted step) is timed with ``time.perf_counter`` (wall) and
``time.process_time`` (CPU time of the process, all threads: for a call on one
thread it leaves out the time spent waiting for a core, an estimate of the wall
time on an idle machine; for a call that XLA spreads over several threads it is
the work done, and the summary says which it was). The states
replay a recorded swing-up (``../shared/reference/<robot>_ar_eapo_seed0_sim_swingup.csv.gz``
when present, else ``--states FILE``, else random states near the swing-up
path) and ``t`` advances by 0.002 s per call, as in the harness, so no
disturbance is detected and the plan shifts as in a real run. The controllers
alternate call by call (``--rounds R``: blocks of ``calls / R`` calls), the order
rotating each round, so that load changes on this shared machine hit all of
them alike; the ratio of each integrator to ``euler`` at the same sample count
is the median of the paired per-round ratios of the same run. A fixed NumPy
workload (the *load probe*) is timed once per round: its median says how loaded
the machine was.

``--profile`` (on with ``--all``) breaks one call (``--profile-samples`` x
``--horizon``, ``--profile-integrator``) into jitted pieces of the ``Planner``
(noise sampling, rollout, cost, weighting/update, the rest of the jitted step,
Python/dispatch) and compares, on the same inputs:

* rollout forms built from the library's own options
  (``integrators.get_component_step(integrator, trig=..., coulomb=..., **the
  config's other options)`` rolled out with ``lax.scan(..., unroll=...)``): the
  planner as configured, the library's form before the speed-up (``trig="xla"``,
  ``coulomb=True``, ``unroll=1``), each option changed alone from that form,
  sample chunks (``lax.map``, not a library option), and explicit Euler in the
  old and the current form;
* transcendental functions: XLA's ``sin``/``cos``, the library's polynomial
  ``fastmath.sincos`` and NumPy's; XLA's ``arctan`` (the library's, used only
  where the model has Coulomb friction) against ``poly_arctan``, a polynomial
  tried in this script only;
* alternatives the library does not have: other noise generators (``rbg`` keys,
  Box-Muller, antithetic samples, a pre-drawn bank) and XLA/JAX environment
  settings (``XLA_FLAGS``, ``JAX_DEFAULT_PRNG_IMPL``), each in a child process of
  this script since they must be set before JAX starts. ``--no-env`` skips the
  child processes.

``--json`` prints one JSON object on the last line: the first requested row's
``samples``, ``horizon``, ``integrator``, ``median_ms``, ``p99_ms``, ``hz`` at
the top level and every row under ``"rows"``, with ``"machine"``,
``"jax_version"``, ``"load_average"``, the targets, the profile and
``"upstream_references"``: upstream VIMPPI's latencies stored from other
machines, printed as references with their machines, never divided by this
run's times. The
Markdown summary goes to ``--out`` (default ``results/benchmark_controller.md``);
an existing file is kept unless ``--force`` (``--no-write`` writes nothing).
A benchmark is not resumable by design: its numbers are only comparable
within one run.
"""

from __future__ import annotations

import argparse
import datetime as dt_
import json
import math
import os
import platform
import shlex
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import jax
import jax.numpy as jnp
import numpy as np
from tqdm import tqdm

from vimppi_controller import costs, fastmath, integrators
from vimppi_controller.controller import VIMPPIController, build_vimppi
from vimppi_controller.harness.trajectory import read_csv
from vimppi_controller.machine import cpu_model
from vimppi_controller.mppi import Planner

REPO = Path(__file__).resolve().parents[1]
#: Where the recorded swing-ups live (``../shared/reference`` next to the checkout).
REFERENCE_DIR = REPO.parent / "shared" / "reference"
#: Harness period: ``t`` advances by this much per call [s].
CALL_DT = 0.002
#: The full grid of ``--all``.
GRID_SAMPLES = (4096, 1024)
GRID_INTEGRATORS = tuple(integrators.INTEGRATORS)
BASELINE = "euler"
#: Upstream VIMPPI's latency per call, stored references measured elsewhere (the
#: project's spec, sections 7 and 8) and never by this script: a ratio to this run's
#: numbers would compare two machines, so none is drawn. ``ours_ms``: this project,
#: timed back to back with upstream on that machine.
UPSTREAM_REFERENCES: tuple[dict[str, Any], ...] = (
    {
        "samples": 4096,
        "horizon": 20,
        "ms": 91.0,
        "machine": "the project's earlier 2-core AMD EPYC machine",
        "ours_ms": None,
    },
    {
        "samples": 4096,
        "horizon": 20,
        "ms": 51.5,
        "machine": "a 2-core Intel Xeon",
        "ours_ms": 3.19,
    },
    {
        "samples": 1024,
        "horizon": 20,
        "ms": 13.8,
        "machine": "a 2-core Intel Xeon",
        "ours_ms": 1.57,
    },
)
#: Targets of the issue (horizon 20).
TARGET_HORIZON = 20
TARGET_HZ_4096 = 150.0
TARGET_HZ_1024 = 500.0
TARGET_RATIO = 1.5
DEFAULT_OUT = "results/benchmark_controller.md"

#: Child-process settings tried by the profile: name -> (description, env changes).
#: ``XLA_FLAGS`` entries are appended to any flags already set.
ENV_VARIANTS: dict[str, tuple[str, dict[str, str]]] = {
    "default": ("no change", {}),
    "eigen_single_thread": (
        "`XLA_FLAGS=--xla_cpu_multi_thread_eigen=false`",
        {"XLA_FLAGS": "--xla_cpu_multi_thread_eigen=false"},
    ),
    "host_devices_2": (
        "`XLA_FLAGS=--xla_force_host_platform_device_count=2`",
        {"XLA_FLAGS": "--xla_force_host_platform_device_count=2"},
    ),
    "fast_math": (
        "`XLA_FLAGS=--xla_cpu_enable_fast_math=true`",
        {"XLA_FLAGS": "--xla_cpu_enable_fast_math=true"},
    ),
    "legacy_emitters": (
        "`XLA_FLAGS=--xla_cpu_use_fusion_emitters=false`",
        {"XLA_FLAGS": "--xla_cpu_use_fusion_emitters=false"},
    ),
    "no_thunk_runtime": (
        "`XLA_FLAGS=--xla_cpu_use_thunk_runtime=false`",
        {"XLA_FLAGS": "--xla_cpu_use_thunk_runtime=false"},
    ),
    "prng_rbg": ("`JAX_DEFAULT_PRNG_IMPL=rbg`", {"JAX_DEFAULT_PRNG_IMPL": "rbg"}),
    "prng_unsafe_rbg": (
        "`JAX_DEFAULT_PRNG_IMPL=unsafe_rbg`",
        {"JAX_DEFAULT_PRNG_IMPL": "unsafe_rbg"},
    ),
}


# ---------------------------------------------------------------------------
# Machine, states, controllers
# ---------------------------------------------------------------------------


def load_average() -> list[float] | None:
    """1, 5 and 15 minute load averages, or ``None`` where the OS has none."""
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except OSError:
        return None


def library_version() -> str:
    """Git commit of the checkout, and which library files differ from it (or "unknown")."""
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True,
            check=True, timeout=10,
        ).stdout.strip()  # fmt: skip
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--", "vimppi_controller"], cwd=REPO,
            capture_output=True, text=True, check=True, timeout=10,
        ).stdout.split("\n")  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    changed = sorted(line[3:] for line in dirty if line.strip())
    return head + (f" with uncommitted changes in {', '.join(changed)}" if changed else "")


def machine() -> dict[str, Any]:
    """CPU model (from /proc/cpuinfo), cores, versions, JAX device and settings."""
    dev = jax.devices()[0]
    return {
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "jax": jax.__version__,
        "numpy": np.__version__,
        "device": f"{dev.platform} ({dev.device_kind})",
        "platform": platform.platform(),
        "xla_flags": os.environ.get("XLA_FLAGS", ""),
        "prng_impl": str(jax.config.jax_default_prng_impl),
        "library": library_version(),
    }


def reference_states(robot: str) -> Path:
    """Path of the recorded AR-EAPO swing-up of ``robot`` in ``../shared/reference``."""
    return REFERENCE_DIR / f"{robot}_ar_eapo_seed0_sim_swingup.csv.gz"


def synthetic_states(n: int, seed: int = 0) -> np.ndarray:
    """``(n, 4)`` random states near a swing-up path (used when no recording exists).

    ``q1`` goes from 0 to pi along the sequence with N(0, 0.3) rad noise, ``q2``
    is N(0, 0.5) rad, the velocities N(0, 2) rad/s.
    """
    rng = np.random.default_rng(seed)
    q1 = np.linspace(0.0, math.pi, n) + rng.normal(0.0, 0.3, n)
    q2 = rng.normal(0.0, 0.5, n)
    v = rng.normal(0.0, 2.0, (n, 2))
    return np.column_stack([q1, q2, v])


def load_states(robot: str, path: str | None, start_time: float) -> tuple[np.ndarray, str]:
    """States ``(N, 4)`` to replay and a description of where they came from.

    ``path``: an official trajectory CSV (plain or gzip); ``None`` takes the
    recorded swing-up of ``robot`` when present, else ``synthetic_states``.
    Rows before ``start_time`` [s] are skipped.
    """
    file = Path(path) if path else reference_states(robot)
    if path and not file.is_file():
        raise SystemExit(f"--states {path}: no such file (give an official trajectory CSV)")
    if file.is_file():
        data = read_csv(file)
        times = np.asarray(data.T)
        keep = times > start_time - 1e-9
        if not np.any(keep):
            raise SystemExit(
                f"--start-time {start_time} s is past the end of {file} ({data.T[-1]:.3f} s)"
            )
        X = data.X[keep]
        return X, f"`{file.name}` from t = {data.T[keep][0]:.3f} s ({len(X)} states)"
    X = synthetic_states(4096)
    return X, "random states near a swing-up path (no recorded swing-up found)"


def make_controller(
    robot: str,
    samples: int,
    horizon: int,
    integrator: str,
    config: str | None = None,
    overrides: Sequence[str] = (),
) -> VIMPPIController:
    """A compiled controller (``init()`` done) from the robot's config plus overrides."""
    extra = [f"samples={samples}", f"horizon={horizon}", f"integrator={integrator}", *overrides]
    controller = build_vimppi(robot, "vimppi", config=config, overrides=extra)
    controller.init()
    return controller


class Replay:
    """Feeds a controller the recorded states at ``t = i * CALL_DT``, timing each call."""

    def __init__(self, controller: VIMPPIController, states: np.ndarray) -> None:
        self.controller = controller
        self.states = np.asarray(states, dtype=float)
        self.i = 0

    def call(self) -> float:
        """One ``get_control_output`` call; returns its wall time [s]."""
        x = self.states[self.i % len(self.states)]
        t = self.i * CALL_DT
        start = time.perf_counter()
        self.controller.get_control_output(x, t)
        elapsed = time.perf_counter() - start
        self.i += 1
        return elapsed


def load_probe(n: int = 100_000) -> Callable[[], float]:
    """A fixed NumPy workload (about 1-3 ms here); returns a function timing one run [s].

    NumPy is untouched by XLA flags and JAX settings, so its time measures only
    how much CPU the machine leaves us.
    """
    a = np.linspace(-3.0, 3.0, n, dtype=np.float32)

    def run() -> float:
        start = time.perf_counter()
        b = np.sin(a) * a + np.cos(a * 0.5)
        np.sqrt(b * b + 1.0)
        return time.perf_counter() - start

    return run


def summarize(times: Sequence[float]) -> dict[str, float]:
    """Median, p10, p99, mean, min, max [ms] and Hz (1000 / median) of times [s]."""
    ms = np.asarray(times, dtype=float) * 1e3
    med = float(np.median(ms))
    return {
        "median_ms": med,
        "p10_ms": float(np.percentile(ms, 10)),
        "p99_ms": float(np.percentile(ms, 99)),
        "mean_ms": float(np.mean(ms)),
        "min_ms": float(np.min(ms)),
        "max_ms": float(np.max(ms)),
        "hz": 1000.0 / med,
    }


def measure(
    configs: Sequence[tuple[int, str]],
    *,
    robot: str,
    horizon: int,
    states: np.ndarray,
    calls: int,
    warmup: int,
    rounds: int | None = None,
    config: str | None = None,
    overrides: Sequence[str] = (),
    progress: bool = True,
) -> tuple[list[dict[str, Any]], dict[str, float]]:
    """Time ``get_control_output`` for each ``(samples, integrator)``, interleaved.

    Returns the rows (one per config, in the given order) and the load probe's
    summary. Each round gives every controller ``ceil(calls / rounds)``
    consecutive calls (``rounds=None``: one call, the finest interleaving),
    starting with a different controller each round. ``ratio_to_euler`` is the
    median over the rounds of the paired ratio of round medians (robust to load
    drift); ``ratio_p25``/``ratio_p75`` its spread.
    """
    rounds = calls if rounds is None else rounds
    per_round = max(1, math.ceil(calls / rounds))
    replays: list[Replay] = []
    compile_s: list[float] = []
    for samples, integ in tqdm(configs, desc="compile", disable=not progress):
        c = make_controller(robot, samples, horizon, integ, config, overrides)
        compile_s.append(c.compile_s)
        replay = Replay(c, states)
        for _ in range(warmup):
            replay.call()
        replays.append(replay)
    probe = load_probe()
    probe_times: list[float] = []
    times: list[list[list[float]]] = [[] for _ in configs]  # [config][round][call]
    cpu: list[list[list[float]]] = [[] for _ in configs]  # process CPU time, same layout
    bar = tqdm(total=rounds * per_round * len(configs), desc="timing", disable=not progress)
    for r in range(rounds):
        probe_times.append(probe())
        order = [(r + j) % len(configs) for j in range(len(configs))]
        block: dict[int, tuple[list[float], list[float]]] = {}
        for j in order:
            wall_j, cpu_j = [], []
            for _ in range(per_round):
                c0 = time.process_time()
                wall_j.append(replays[j].call())
                cpu_j.append(time.process_time() - c0)
            block[j] = (wall_j, cpu_j)
            bar.update(per_round)
        for j in range(len(configs)):
            times[j].append(block[j][0])
            cpu[j].append(block[j][1])
    bar.close()
    rows: list[dict[str, Any]] = []
    for j, (samples, integ) in enumerate(configs):
        flat = [t for rnd in times[j] for t in rnd]
        cpu_ms = float(np.median([t for rnd in cpu[j] for t in rnd])) * 1e3
        c = replays[j].controller
        rows.append(
            {
                "robot": robot,
                "samples": samples,
                "horizon": horizon,
                "integrator": integ,
                **summarize(flat),
                "cpu_ms": cpu_ms,
                "cpu_hz": 1000.0 / cpu_ms if cpu_ms > 0 else math.inf,
                "calls": len(flat),
                "compile_s": compile_s[j],
                "detections": c.n_detections,
                "invalid_plans": c.n_invalid,
                "round_medians_ms": [float(np.median(rnd)) * 1e3 for rnd in times[j]],
                "round_cpu_ms": [float(np.median(rnd)) * 1e3 for rnd in cpu[j]],
            }
        )
    for row in rows:
        base = next(
            (b for b in rows if b["samples"] == row["samples"] and b["integrator"] == BASELINE),
            None,
        )
        if base is None:
            row["ratio_to_euler"] = None
            continue
        per = np.asarray(row["round_medians_ms"]) / np.asarray(base["round_medians_ms"])
        row["ratio_to_euler"] = float(np.median(per))
        row["ratio_p25"], row["ratio_p75"] = (float(v) for v in np.percentile(per, [25, 75]))
        row["ratio_of_medians"] = row["median_ms"] / base["median_ms"]
        cpu_per = np.asarray(row["round_cpu_ms"]) / np.maximum(base["round_cpu_ms"], 1e-9)
        row["cpu_ratio_to_euler"] = float(np.median(cpu_per))
    probe_ms = np.asarray(probe_times) * 1e3
    return rows, {"median_ms": float(np.median(probe_ms)), "max_ms": float(np.max(probe_ms))}


# ---------------------------------------------------------------------------
# Targets
# ---------------------------------------------------------------------------


def _row(rows: Sequence[dict[str, Any]], samples: int, integ: str) -> dict[str, Any] | None:
    return next((r for r in rows if r["samples"] == samples and r["integrator"] == integ), None)


#: CPU time above this multiple of the wall time means the call ran on several threads
MULTI_THREAD_RATIO = 1.2


def cpu_parallelism(rows: Sequence[dict[str, Any]]) -> float | None:
    """Median over the rows of CPU time / wall time per call (about 1: one thread)."""
    ratios = [r["cpu_ms"] / r["median_ms"] for r in rows if r.get("cpu_ms") and r["median_ms"]]
    return float(np.median(ratios)) if ratios else None


def targets(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """The issue's targets, each with the measured value and ``met`` (``None``: not measured).

    The idle-machine estimate of a rate (``1000 / CPU ms``) holds only for a call
    that runs on one thread; where the CPU time exceeds ``MULTI_THREAD_RATIO``
    times the wall time it is left out (``None``). CPU-time ratios stay valid.
    """
    out: list[dict[str, Any]] = []
    h20 = [r for r in rows if r["horizon"] == TARGET_HORIZON]
    for samples, goal in ((4096, TARGET_HZ_4096), (1024, TARGET_HZ_1024)):
        v = _row(h20, samples, "variational")
        cpu_hz = None if v is None else v.get("cpu_hz")
        if v is not None and v.get("cpu_ms") and v["cpu_ms"] > MULTI_THREAD_RATIO * v["median_ms"]:
            cpu_hz = None  # several threads: CPU time is no idle-machine wall time
        out.append(
            {
                "target": f">= {goal:.0f} Hz at {samples} x 20, variational rollouts",
                "measured": None if v is None else f"{v['hz']:.1f} Hz",
                "met": None if v is None else v["hz"] >= goal,
                "idle_estimate": None if cpu_hz is None else f"{cpu_hz:.1f} Hz",
                "idle_met": None if cpu_hz is None else cpu_hz >= goal,
            }
        )
    for samples in sorted({r["samples"] for r in h20}, reverse=True):
        v = _row(h20, samples, "variational")
        if v is None or v.get("ratio_to_euler") is None:
            continue
        cpu_ratio = v.get("cpu_ratio_to_euler")
        out.append(
            {
                "target": f"variational <= {TARGET_RATIO} x euler at {samples} x 20",
                "measured": f"{v['ratio_to_euler']:.2f} x",
                "met": v["ratio_to_euler"] <= TARGET_RATIO,
                "idle_estimate": None if cpu_ratio is None else f"{cpu_ratio:.2f} x",
                "idle_met": None if cpu_ratio is None else cpu_ratio <= TARGET_RATIO,
            }
        )
    return out


def upstream_sentence() -> str:
    """The stored upstream latencies with their machines (``UPSTREAM_REFERENCES``)."""
    machines: dict[str, list[dict[str, Any]]] = {}
    for r in UPSTREAM_REFERENCES:
        machines.setdefault(r["machine"], []).append(r)
    parts = []
    for machine, refs in machines.items():
        paired = any(r["ours_ms"] is not None for r in refs)
        values = [
            f"{r['ms']:g} ms at {r['samples']} x {r['horizon']}"
            + (f" (this project {r['ours_ms']:.2f} ms)" if r["ours_ms"] is not None else "")
            for r in refs
        ]
        where = f"on {machine}" + (", measured back to back with this project" if paired else "")
        parts.append(f"{where}: {' and '.join(values)}")
    return (
        "Stored references, not measured in this run (the upstream code timed on other "
        "machines): upstream VIMPPI per call "
        + "; ".join(parts)
        + ". Compare this run's times with them only on the same machine."
    )


# ---------------------------------------------------------------------------
# Profile: jitted pieces of one call
# ---------------------------------------------------------------------------


def time_round_robin(
    fns: dict[str, Callable[[], Any]],
    repeats: int,
    progress: bool,
    desc: str,
    mins: dict[str, float] | None = None,
    cpu: dict[str, float] | None = None,
) -> dict[str, float]:
    """Median wall time [ms] of each no-argument function, called round-robin.

    Each function must block until its result is ready. Two untimed calls first.
    ``mins``, if given, receives the minimum times [ms]; ``cpu`` the median
    process CPU time [ms] (all threads).
    """
    for fn in fns.values():
        fn()
        fn()
    times: dict[str, list[float]] = {k: [] for k in fns}
    cpu_times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in tqdm(range(repeats), desc=desc, disable=not progress):
        for name, fn in fns.items():
            c0 = time.process_time()
            start = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - start)
            cpu_times[name].append(time.process_time() - c0)
    if mins is not None:
        mins.update({k: float(np.min(v)) * 1e3 for k, v in times.items()})
    if cpu is not None:
        cpu.update({k: float(np.median(v)) * 1e3 for k, v in cpu_times.items()})
    return {k: float(np.median(v)) * 1e3 for k, v in times.items()}


def blocking(fn: Callable[..., Any], *args: Any) -> Callable[[], Any]:
    """``fn(*args)``, blocking until the result is ready."""
    return lambda: jax.block_until_ready(fn(*args))


def weights_update(S: Any, dV: Any, U0: Any, lam: Any, lim: Any, mask: Any) -> tuple[Any, Any]:
    """The step's weighting and update, as ``Planner.plan`` does it.

    ``S`` ``(K,)`` costs, ``dV`` ``(H, 2, K)`` clipped noise, ``U0`` ``(H, 2)`` the
    nominal sequence [Nm]; returns the new sequence ``(H, 2)`` and the ESS.
    """
    finite = jnp.isfinite(S)
    S = jnp.where(finite, S, jnp.inf)
    w = jax.nn.softmax(-(S - jnp.min(S)) / lam)
    w = jnp.where(finite, w, 0.0)
    dU = jnp.einsum("k,hjk->hj", w, jnp.where(finite[None, None, :], dV, 0.0))
    return jnp.clip(U0 + dU, -lim, lim) * mask, 1.0 / jnp.sum(w * w)


def make_rollout(
    step: Callable[..., Any], dt: float, *, unroll: int | bool = 1, chunk: int | None = None
) -> Callable[..., Any]:
    """A rollout like ``Planner._rollout``: ``(model, x0 (4,), V (H, 2, K)) -> 4 x (H, K)``.

    ``unroll``: ``lax.scan``'s unroll factor; ``chunk``: roll the samples out in
    chunks of this many (``lax.map`` over chunks) to keep the intermediates in cache.
    """

    def scan_rollout(model: Any, x0: Any, V: Any) -> tuple[Any, ...]:
        K = V.shape[-1]
        s0 = tuple(jnp.full((K,), x0[i], V.dtype) for i in range(4))

        def body(s: Any, v: Any) -> tuple[Any, Any]:
            sn = tuple(c.astype(V.dtype) for c in step(model, s, (v[0], v[1]), dt))
            return sn, sn

        return jax.lax.scan(body, s0, V, unroll=unroll)[1]

    if chunk is None:
        return scan_rollout

    def chunked(model: Any, x0: Any, V: Any) -> tuple[Any, ...]:
        H, n, K = V.shape
        if K % chunk:
            raise ValueError(f"samples {K} are not a multiple of the chunk {chunk}")
        Vc = V.reshape(H, n, K // chunk, chunk).transpose(2, 0, 1, 3)
        xs = jax.lax.map(lambda v: scan_rollout(model, x0, v), Vc)  # 4 x (C, H, chunk)
        return tuple(c.transpose(1, 0, 2).reshape(H, K) for c in xs)

    return chunked


def compiled(fn: Callable[..., Any], *args: Any) -> Callable[..., Any]:
    """``jax.jit(fn)`` compiled for ``args``."""
    return jax.jit(fn).lower(*args).compile()


# -- rollout forms from the library's options ----------------------------------------

#: The library's rollout before the speed-up: XLA ``sin``/``cos``, the Coulomb
#: friction terms traced, one horizon step per ``lax.scan`` iteration.
OLD_FORM: dict[str, Any] = {"trig": "xla", "coulomb": True, "unroll": 1}


def planner_integrator(planner: Planner) -> tuple[str, dict[str, Any]]:
    """The integrator name and options (``trig``, ``coulomb`` included) the planner was built with.

    Read from ``Planner.integrator`` / ``Planner.integrator_options``, i.e. what
    the controller actually passed, ``coulomb`` included.
    """
    return planner.integrator, dict(planner.integrator_options)


def configured_form(planner: Planner) -> dict[str, Any]:
    """``trig``, ``coulomb`` and ``unroll`` of the planner's rollout (the options' defaults
    where the planner was built without them)."""
    _, options = planner_integrator(planner)
    return {
        "trig": options.get("trig", "xla"),
        "coulomb": bool(options.get("coulomb", True)),
        "unroll": planner.unroll,
    }


def form_text(trig: str, coulomb: bool, unroll: int | bool) -> str:
    """The options of a rollout form as Markdown code."""
    return f'`trig="{trig}"`, `coulomb={coulomb}`, `unroll={unroll}`'


def rollout_forms(planner: Planner, model: Any) -> dict[str, tuple[str, Callable[..., Any]]]:
    """Rollout forms to compare: name -> (description, ``f(model, x0, V) -> 4 x (H, K)``).

    ``current`` is ``Planner._rollout``; the others are ``make_rollout`` of
    ``integrators.get_component_step`` with the planner's own options except
    ``trig``, ``coulomb`` and ``unroll``: ``old`` is the library before the
    speed-up (``OLD_FORM``), ``old_poly``, ``old_no_coulomb`` (only where the
    model's cf1 = cf2 = 0, where it is exact) and ``old_unrolled`` change one
    option of it, ``chunk_N`` rolls the configured form out in sample chunks,
    ``euler_old``/``euler_current`` are explicit Euler in the old and the
    configured form (absent when the planner's integrator is Euler).
    """
    integ, options = planner_integrator(planner)
    fixed = {k: v for k, v in options.items() if k not in integrators.COMMON_OPTIONS}
    now = configured_form(planner)
    horizon, samples, dt = planner.horizon, planner.samples, planner.mppi_dt

    def form(
        name: str, trig: str, coulomb: bool, unroll: int | bool, chunk: int | None = None
    ) -> Callable[..., Any]:
        own = fixed if name == integ else {}
        step = integrators.get_component_step(name, **own, trig=trig, coulomb=coulomb)
        return make_rollout(step, dt, unroll=unroll, chunk=chunk)

    old = OLD_FORM
    forms: dict[str, tuple[str, Callable[..., Any]]] = {
        "current": (f"`Planner._rollout` as configured ({form_text(**now)})", planner._rollout),
        "old": (
            "XLA sin/cos, Coulomb term traced, scan loop (the library before the speed-up: "
            f"{form_text(**old)})",
            form(integ, **old),
        ),
        "old_poly": (
            'the old form with only polynomial sin/cos (`trig="poly"`)',
            form(integ, **{**old, "trig": "poly"}),
        ),
    }
    cf = np.asarray([model.cf1, model.cf2], dtype=float)
    if np.all(cf == 0.0):
        forms["old_no_coulomb"] = (
            "the old form with only the Coulomb term dropped (`coulomb=False`; exact: the model's "
            "cf1 = cf2 = 0)",
            form(integ, **{**old, "coulomb": False}),
        )
    forms["old_unrolled"] = (
        f"the old form with only the horizon unrolled (`unroll={horizon}`)",
        form(integ, **{**old, "unroll": horizon}),
    )
    for chunk in (512, 1024):
        if samples > chunk and samples % chunk == 0:
            forms[f"chunk_{chunk}"] = (
                f"as configured, samples in chunks of {chunk} (`lax.map`; not a library option)",
                form(integ, **now, chunk=chunk),
            )
    if integ != BASELINE:
        forms["euler_old"] = (
            f"explicit Euler, the old form ({form_text(**old)})",
            form(BASELINE, **old),
        )
        forms["euler_current"] = (
            f"explicit Euler, the library's current form ({form_text(**now)})",
            form(BASELINE, **now),
        )
    return forms


def poly_arctan(x: Any) -> Any:
    """``arctan`` by a degree-11 odd polynomial on [0, 1] and ``pi/2 - atan(1/x)`` beyond.

    An experiment of this script only: the library has no polynomial ``arctan``
    (``fastmath.POLY.arctan`` is XLA's); its rollouts drop the ``atan`` of the
    Coulomb friction instead where the model has none (``coulomb=False``).
    """
    ax = jnp.abs(x)
    big = ax > 1.0
    z = jnp.where(big, 1.0 / jnp.maximum(ax, 1e-30), ax)
    z2 = z * z
    c = (0.99997726, -0.33262347, 0.19354346, -0.11643287, 0.05265332, -0.0117212)
    p = c[5]
    for coeff in c[4::-1]:
        p = coeff + z2 * p
    p = z * p
    return jnp.sign(x) * jnp.where(big, 0.5 * math.pi - p, p)


def _subjaxprs(value: Any) -> Iterator[Any]:
    """Jaxprs nested in an equation parameter (``jaxpr``, ``body_jaxpr``, ``branches``)."""
    if hasattr(value, "eqns"):
        yield value
    elif hasattr(getattr(value, "jaxpr", None), "eqns"):
        yield value.jaxpr
    elif isinstance(value, tuple | list):
        for v in value:
            yield from _subjaxprs(v)


def count_primitives(step: Callable[..., Any], model: Any, dt: float) -> dict[str, int]:
    """Transcendental and division primitives in one traced step on scalars."""
    z = jnp.zeros((), jnp.float32)
    traced = jax.make_jaxpr(lambda s, u: step(model, s, u, dt))((z, z, z, z), (z, z))
    return jaxpr_primitives(traced)


def jaxpr_primitives(jaxpr: Any) -> dict[str, int]:
    """``sin``, ``cos``, ``atan`` and ``div`` equations in a closed jaxpr, nested ones included."""
    counts = {"sin": 0, "cos": 0, "atan": 0, "div": 0}

    def walk(jp: Any) -> None:
        for eqn in jp.eqns:
            if eqn.primitive.name in counts:
                counts[eqn.primitive.name] += 1
            for param in eqn.params.values():
                for sub in _subjaxprs(param):
                    walk(sub)

    walk(jaxpr.jaxpr)
    return counts


def _max_err(a: Any, ref: np.ndarray) -> float:
    return float(np.max(np.abs(np.asarray(a, dtype=np.float64) - ref)))


def box_muller(key: Any, shape: tuple[int, ...], dtype: Any) -> Any:
    """Standard normals of ``shape`` from uniform pairs (Box-Muller)."""
    n = math.prod(shape)
    m = (n + 1) // 2
    tiny = float(jnp.finfo(dtype).tiny)
    u = jax.random.uniform(key, (2, m), dtype, minval=tiny, maxval=1.0)
    r = jnp.sqrt(-2.0 * jnp.log(u[0]))
    th = (2.0 * math.pi) * u[1]
    return jnp.concatenate([r * jnp.cos(th), r * jnp.sin(th)])[:n].reshape(shape)


def noise_generators(shape: tuple[int, ...], dtype: Any) -> dict[str, tuple[str, Any, Any]]:
    """Noise variants: name -> (description, jitted ``f(key) -> (H, n_act, K)``, key)."""
    H, n_act, K = shape
    threefry = jax.random.key(0, impl="threefry2x32")
    rbg = jax.random.key(0, impl="rbg")
    unsafe = jax.random.key(0, impl="unsafe_rbg")
    bank = jax.random.normal(jax.random.key(1), (H, n_act, 4 * K), dtype)

    def from_bank(k: Any) -> Any:
        off = jax.random.randint(k, (), 0, 3 * K + 1)
        return jax.lax.dynamic_slice_in_dim(bank, off, K, axis=2)

    def antithetic(k: Any) -> Any:
        half = jax.random.normal(k, (H, n_act, (K + 1) // 2), dtype)
        return jnp.concatenate([half, -half], axis=2)[:, :, :K]

    def normal(k: Any) -> Any:
        return jax.random.normal(k, shape, dtype)

    def uniform(k: Any) -> Any:
        return jax.random.uniform(k, shape, dtype)

    def bm(k: Any) -> Any:
        return box_muller(k, shape, dtype)

    table = {
        "threefry_normal": ("`jax.random.normal`, threefry (the library now)", normal, threefry),
        "threefry_uniform": ("`jax.random.uniform`, threefry (no erfinv)", uniform, threefry),
        "threefry_box_muller": ("Box-Muller from threefry uniforms", bm, threefry),
        "threefry_antithetic": ("antithetic: K/2 normals and negatives", antithetic, threefry),
        "rbg_normal": ('`jax.random.normal`, `key(..., impl="rbg")`', normal, rbg),
        "rbg_box_muller": ("Box-Muller from rbg uniforms", bm, rbg),
        "unsafe_rbg_normal": ('`jax.random.normal`, `impl="unsafe_rbg"`', normal, unsafe),
        "bank_offset": ("pre-drawn bank of 4K normals, random offset", from_bank, threefry),
    }
    return {name: (desc, jax.jit(fn), key) for name, (desc, fn, key) in table.items()}


def transcendentals(
    n: int, repeats: int, progress: bool = False
) -> tuple[dict[str, float], dict[str, float]]:
    """Time sin + cos and arctan on ``n`` float32 elements; return the medians [ms] and the
    maximum absolute errors against float64 NumPy.

    sin + cos: XLA's, the library's polynomial ``fastmath.sincos`` and NumPy's, on
    angles uniform in [-pi, pi); arctan: XLA's, this script's ``poly_arctan`` and
    NumPy's, on ``100 x N(0, 2)`` (the smoothed Coulomb friction's ``atan(100 dq)``).
    """
    rng = np.random.default_rng(0)
    ang = rng.uniform(-math.pi, math.pi, n).astype(np.float32)
    vel = (100.0 * rng.normal(0.0, 2.0, n)).astype(np.float32)
    a_j, v_j = jnp.asarray(ang), jnp.asarray(vel)
    fns = {
        "jnp_sincos": jax.jit(lambda a: (jnp.sin(a), jnp.cos(a))),
        "poly_sincos": jax.jit(fastmath.sincos),
        "jnp_arctan": jax.jit(jnp.arctan),
        "poly_arctan": jax.jit(poly_arctan),
    }
    ms = time_round_robin(
        {
            "jnp_sincos": blocking(fns["jnp_sincos"], a_j),
            "poly_sincos": blocking(fns["poly_sincos"], a_j),
            "numpy_sincos": lambda: (np.sin(ang), np.cos(ang)),
            "jnp_arctan": blocking(fns["jnp_arctan"], v_j),
            "poly_arctan": blocking(fns["poly_arctan"], v_j),
            "numpy_arctan": lambda: np.arctan(vel),
        },
        repeats,
        progress,
        "profile: transcendentals",
    )
    a64, v64 = ang.astype(np.float64), vel.astype(np.float64)
    err = {}
    for name in ("jnp_sincos", "poly_sincos"):
        s_, c_ = fns[name](a_j)
        err[name] = max(_max_err(s_, np.sin(a64)), _max_err(c_, np.cos(a64)))
    for name in ("jnp_arctan", "poly_arctan"):
        err[name] = _max_err(fns[name](v_j), np.arctan(v64))
    return ms, err


def primitive_counts(planner: Planner, model: Any) -> dict[str, dict[str, int]]:
    """Primitives of one step of every integrator in the old form (``trig="xla"``,
    ``coulomb=True``), the planner's integrator with its other options."""
    integ, options = planner_integrator(planner)
    fixed = {k: v for k, v in options.items() if k not in integrators.COMMON_OPTIONS}
    old = {"trig": OLD_FORM["trig"], "coulomb": OLD_FORM["coulomb"]}
    return {
        name: count_primitives(
            integrators.get_component_step(name, **(fixed if name == integ else {}), **old),
            model,
            planner.mppi_dt,
        )
        for name in integrators.INTEGRATORS
    }


def realistic_inputs(
    ctrl: VIMPPIController, states: np.ndarray, warmup: int
) -> tuple[Replay, Any, Any, Any]:
    """Replay ``max(warmup, 2)`` calls; return the replay and the next call's ``x``, ``t`` and key.

    With ``ctrl.state.U`` (the plan after those calls) and the key,
    ``ctrl.planner.sample`` draws the samples of the next call.
    """
    replay = Replay(ctrl, states)
    for _ in range(max(warmup, 2)):
        replay.call()
    dtype = ctrl.state.U.dtype
    x = jnp.asarray(replay.states[replay.i % len(replay.states)], dtype)
    t = jnp.asarray(replay.i * CALL_DT, dtype)
    return replay, x, t, jax.random.split(ctrl.state.key)[1]


def profile(
    *,
    robot: str,
    samples: int,
    horizon: int,
    integrator: str,
    states: np.ndarray,
    repeats: int,
    warmup: int,
    config: str | None = None,
    overrides: Sequence[str] = (),
    progress: bool = True,
) -> dict[str, Any]:
    """Break one call into jitted pieces and try alternatives (see the module docstring)."""
    ctrl = make_controller(robot, samples, horizon, integrator, config, overrides)
    replay, x, t, key = realistic_inputs(ctrl, states, warmup)
    planner: Planner = ctrl.planner
    params = ctrl.params
    state = ctrl.state
    dtype = state.U.dtype
    U0 = state.U
    model = params.model

    sample = jax.jit(planner.sample)
    rollout = jax.jit(planner._rollout)
    cost = jax.jit(costs.trajectory_cost)
    update = jax.jit(weights_update)
    predict = jax.jit(planner.predict)
    V, dV = sample(params, key, U0)
    xs = rollout(model, x, V)
    S = cost(params.cost, xs, U0, V)
    lim, mask = model.torque_limit, model.actuation

    # -- 1. pieces of the call ---------------------------------------------------------
    pieces = {
        "sample": blocking(sample, params, key, U0),
        "rollout": blocking(rollout, model, x, V),
        "cost": blocking(cost, params.cost, xs, U0, V),
        "update": blocking(update, S, dV, U0, params.lam, lim, mask),
        "predict": blocking(predict, model, x, U0),
        "plan": blocking(planner.plan, params, state, x, t),
        "call": replay.call,
    }
    piece_min: dict[str, float] = {}
    piece_cpu: dict[str, float] = {}
    piece_ms = time_round_robin(pieces, repeats, progress, "profile: pieces", piece_min, piece_cpu)

    # -- 2. rollout forms: the library's options, one at a time ------------------------
    dt = planner.mppi_dt
    variants = {
        name: (desc, compiled(fn, model, x, V))
        for name, (desc, fn) in rollout_forms(planner, model).items()
    }
    ref = [np.asarray(c) for c in xs]
    rollout_rows: dict[str, dict[str, Any]] = {}
    for name, (desc, fn) in variants.items():
        out = [np.asarray(c) for c in fn(model, x, V)]
        same = not name.startswith("euler")
        diff = (
            max(float(np.nanmax(np.abs(a - b))) for a, b in zip(out, ref, strict=True))
            if same
            else None
        )
        rollout_rows[name] = {"description": desc, "max_abs_diff": diff}
    rollout_min: dict[str, float] = {}
    rollout_cpu: dict[str, float] = {}
    rollout_ms = time_round_robin(
        {k: blocking(fn, model, x, V) for k, (_, fn) in variants.items()},
        repeats,
        progress,
        "profile: rollouts",
        rollout_min,
        rollout_cpu,
    )
    for name, ms in rollout_ms.items():
        rollout_rows[name]["ms"] = ms
        rollout_rows[name]["min_ms"] = rollout_min[name]
        rollout_rows[name]["cpu_ms"] = rollout_cpu[name]
        rollout_rows[name]["cpu_vs_current"] = rollout_cpu[name] / max(rollout_cpu["current"], 1e-9)
        rollout_rows[name]["vs_current"] = ms / rollout_ms["current"]

    # -- 3. transcendental functions on (H * K,) angles ------------------------------------
    n = horizon * samples
    trig_ms, trig_err = transcendentals(n, repeats, progress)
    counts = primitive_counts(planner, model)
    configured = configured_form(planner)

    # -- 4. noise generation -------------------------------------------------------------
    shape = (horizon, len(planner.actuated), samples)
    gens = noise_generators(shape, dtype)
    noise_ms = time_round_robin(
        {name: blocking(fn, k) for name, (_, fn, k) in gens.items()},
        repeats,
        progress,
        "profile: noise",
    )
    noise_rows: dict[str, dict[str, Any]] = {}
    for name, (desc, fn, k) in gens.items():
        z = np.asarray(fn(k), dtype=np.float64)
        noise_rows[name] = {
            "description": desc,
            "ms": noise_ms[name],
            "vs_current": noise_ms[name] / noise_ms["threefry_normal"],
            "share_of_call": noise_ms[name] / piece_ms["call"],
            "mean": float(z.mean()),
            "std": float(z.std()),
        }

    parts = ("sample", "rollout", "cost", "update")
    in_graph = sum(piece_ms[p] for p in parts)
    breakdown = {p: piece_ms[p] for p in parts}
    breakdown["rest_of_step"] = piece_ms["plan"] - in_graph
    breakdown["python_dispatch"] = piece_ms["call"] - piece_ms["plan"]
    breakdown_min = {p: piece_min[p] for p in parts}
    breakdown_min["rest_of_step"] = piece_min["plan"] - sum(piece_min[p] for p in parts)
    breakdown_min["python_dispatch"] = piece_min["call"] - piece_min["plan"]
    breakdown_cpu = {p: piece_cpu[p] for p in parts}
    breakdown_cpu["rest_of_step"] = piece_cpu["plan"] - sum(piece_cpu[p] for p in parts)
    breakdown_cpu["python_dispatch"] = piece_cpu["call"] - piece_cpu["plan"]
    return {
        "samples": samples,
        "horizon": horizon,
        "integrator": integrator,
        "repeats": repeats,
        "pieces_ms": piece_ms,
        "pieces_min_ms": piece_min,
        "breakdown_ms": breakdown,
        "breakdown_min_ms": breakdown_min,
        "breakdown_cpu_ms": breakdown_cpu,
        "pieces_cpu_ms": piece_cpu,
        "rollout_ns_per_sample_step": piece_ms["rollout"] * 1e6 / (samples * horizon),
        "rollouts": rollout_rows,
        "transcendentals_ms": trig_ms,
        "transcendentals_max_error": trig_err,
        "transcendental_elements": n,
        "primitives_per_step": counts,
        "primitives_configured": count_primitives(planner.step, model, dt),
        "configured": {**configured, "options": planner_integrator(planner)[1]},
        "noise": noise_rows,
    }


# ---------------------------------------------------------------------------
# Environment variants (child processes)
# ---------------------------------------------------------------------------


def child_env(changes: dict[str, str]) -> dict[str, str]:
    """This process's environment with ``changes`` (``XLA_FLAGS`` appended)."""
    env = dict(os.environ)
    for k, v in changes.items():
        if k == "XLA_FLAGS" and env.get(k):
            env[k] = f"{env[k]} {v}"
        else:
            env[k] = v
    return env


def run_child(args: argparse.Namespace, changes: dict[str, str]) -> dict[str, Any]:
    """One child run of this script (variational + euler at the profile size), parsed."""
    cmd = [
        sys.executable,
        str(Path(__file__).resolve()),
        "--robot", args.robot,
        "--samples", str(args.profile_samples),
        "--horizon", str(args.horizon),
        "--integrator", args.profile_integrator,
        "--calls", str(args.env_calls),
        "--warmup", str(args.warmup),
        "--start-time", str(args.start_time),
        "--json", "--no-write", "--no-progress", "--no-profile",
    ]  # fmt: skip
    if args.states:
        cmd += ["--states", args.states]
    if args.config:
        cmd += ["--config", args.config]
    for item in args.override:
        cmd += ["--override", item]
    proc = subprocess.run(
        cmd, env=child_env(changes), capture_output=True, text=True, timeout=900, check=False
    )
    lines = proc.stdout.strip().splitlines()
    if proc.returncode != 0 or not lines:
        err = [ln for ln in proc.stderr.strip().splitlines() if ln.strip()]
        return {"error": err[-1][:300] if err else f"exit status {proc.returncode}"}
    return json.loads(lines[-1])


def env_experiments(args: argparse.Namespace, progress: bool) -> dict[str, Any]:
    """Each of ``args.env_variants`` in ``args.env_rounds`` alternating rounds of child runs."""
    names = list(args.env_variants)
    runs: dict[str, list[dict[str, Any]]] = {n: [] for n in names}
    bar = tqdm(total=len(names) * args.env_rounds, desc="env variants", disable=not progress)
    for r in range(args.env_rounds):
        order = names if r % 2 == 0 else names[::-1]
        for name in order:
            runs[name].append(run_child(args, ENV_VARIANTS[name][1]))
            bar.update(1)
    bar.close()
    out: dict[str, Any] = {}
    integ = args.profile_integrator
    for name in names:
        errors = [r["error"] for r in runs[name] if "error" in r]
        good = [r for r in runs[name] if "rows" in r]
        entry: dict[str, Any] = {"description": ENV_VARIANTS[name][0], "runs": len(good)}
        if errors and not good:
            entry["error"] = errors[0]
            out[name] = entry
            continue

        def stat(rows: list[dict[str, Any]], integ_: str, key: str) -> float:
            return _row(rows, args.profile_samples, integ_)[key]

        med = statistics.median
        entry.update(
            main_ms=med(stat(r["rows"], integ, "median_ms") for r in good),
            main_p10_ms=med(stat(r["rows"], integ, "p10_ms") for r in good),
            euler_ms=med(stat(r["rows"], BASELINE, "median_ms") for r in good),
            euler_p10_ms=med(stat(r["rows"], BASELINE, "p10_ms") for r in good),
            ratio_to_euler=med(stat(r["rows"], integ, "ratio_to_euler") for r in good),
            main_cpu_ms=med(stat(r["rows"], integ, "cpu_ms") for r in good),
            euler_cpu_ms=med(stat(r["rows"], BASELINE, "cpu_ms") for r in good),
            probe_ms=med(r["load_probe"]["median_ms"] for r in good),
            prng_impl=good[0]["machine"]["prng_impl"],
            xla_flags=good[0]["machine"]["xla_flags"],
        )
        out[name] = entry
    base = out.get("default", {})
    for entry in out.values():
        if "main_ms" in entry and "main_ms" in base:
            entry["speedup_median"] = base["main_ms"] / entry["main_ms"]
            entry["speedup_p10"] = base["main_p10_ms"] / entry["main_p10_ms"]
            entry["euler_speedup_p10"] = base["euler_p10_ms"] / entry["euler_p10_ms"]
            entry["speedup_cpu"] = base["main_cpu_ms"] / max(entry["main_cpu_ms"], 1e-9)
    return {
        "integrator": integ,
        "samples": args.profile_samples,
        "horizon": args.horizon,
        "rounds": args.env_rounds,
        "calls": args.env_calls,
        "variants": out,
    }


# ---------------------------------------------------------------------------
# Markdown
# ---------------------------------------------------------------------------


def _fmt(v: float | None, spec: str = ".2f") -> str:
    return "-" if v is None else format(v, spec)


def _yes(met: bool | None) -> str:
    return "not measured" if met is None else ("**met**" if met else "**not met**")


def rollout_sentences(roll: dict[str, dict[str, Any]]) -> list[str]:
    """Which rollout form is fastest (Euler rows left out), and the old form against the
    configured one, from the profile's ``rollouts`` rows (wall medians)."""
    cur = roll["current"]
    best = min((k for k in roll if not k.startswith("euler")), key=lambda k: roll[k]["ms"])
    if best == "current":
        lines = [
            f"Of the rollout forms tried, the configured one ({cur['description']}) is the "
            f"fastest: {cur['ms']:.2f} ms."
        ]
    else:
        lines = [
            f"Of the rollout forms tried, {roll[best]['description']} is the fastest: "
            f"{roll[best]['ms']:.2f} ms vs {cur['ms']:.2f} ms for the configured one "
            f"({roll[best]['vs_current']:.2f} x)."
        ]
    if "old" in roll:
        old = roll["old"]
        lines.append(
            f"The library's rollout before the speed-up takes {old['ms']:.2f} ms "
            f"({old['vs_current']:.2f} x the configured one; CPU time "
            f"{old['cpu_vs_current']:.2f} x)."
        )
    return lines


def limits_text(prof: dict[str, Any]) -> list[str]:
    """Plain sentences saying what limits the speed, from the profile's numbers."""
    b = prof["breakdown_ms"]
    call = prof["pieces_ms"]["call"]
    share = {k: v / call for k, v in b.items()}
    top = max(("sample", "rollout", "cost", "update"), key=lambda k: b[k])
    cpu_call = max(prof["pieces_cpu_ms"]["call"], 1e-9)
    cpu_roll = prof["breakdown_cpu_ms"]["rollout"]
    lines = [
        f"At {prof['samples']} x {prof['horizon']} with `{prof['integrator']}` rollouts one call "
        f"takes {call:.2f} ms; the largest part is the {top} ({b[top]:.2f} ms, "
        f"{100 * share[top]:.0f} %), then noise sampling {100 * share['sample']:.0f} %, "
        f"cost {100 * share['cost']:.0f} %, weighting/update {100 * share['update']:.0f} %; "
        f"Python/dispatch of `get_control_output` is {b['python_dispatch']:.2f} ms "
        f"({100 * share['python_dispatch']:.0f} %).",
        f"Its CPU time is {cpu_call:.2f} ms (about {1000 / cpu_call:.0f} Hz on an idle core), "
        f"of which the rollout takes {cpu_roll:.2f} ms ({100 * cpu_roll / cpu_call:.0f} %).",
        f"The rollout costs {prof['rollout_ns_per_sample_step']:.0f} ns per sample and step "
        "(wall median).",
    ]
    lines += rollout_sentences(prof["rollouts"])
    tr = prof["transcendentals_ms"]
    lines.append(
        f"XLA's `sin` + `cos` on {prof['transcendental_elements']} random angles take "
        f"{tr['jnp_sincos']:.2f} ms, the library's polynomial `fastmath.sincos` "
        f"{tr['poly_sincos']:.2f} ms, NumPy {tr['numpy_sincos']:.2f} ms; `arctan` (XLA's, "
        f"the library's) {tr['jnp_arctan']:.2f} ms vs {tr['poly_arctan']:.2f} ms for this "
        "script's polynomial (not in the library)."
    )
    nz = prof["noise"]
    now = nz["threefry_normal"]
    cheapest = min(nz, key=lambda k: nz[k]["ms"])
    lines.append(
        f"Noise generation (`jax.random.normal`, threefry) is {now['ms']:.2f} ms "
        f"({100 * now['share_of_call']:.0f} % of the call); the cheapest alternative "
        f"tried, {nz[cheapest]['description']}, "
        f"takes {nz[cheapest]['ms']:.2f} ms."
    )
    return lines


def _load_sentence(result: dict[str, Any], machine: dict[str, Any]) -> str:
    """What the load average says about the absolute times."""
    loads = [v[0] for v in (result.get("load_average"), result.get("load_average_end")) if v]
    cores = machine.get("cores") or 1
    if loads and max(loads) > cores:
        return (
            f"**The 1-min load average exceeded the {cores} cores** during the run (other "
            "processes, or this process's own threads), so the absolute times are upper bounds "
            "of what the code does on an idle machine; the ratios, measured in the same "
            "interleaved run, matter more."
        )
    return (
        f"The 1-min load average stayed within the {cores} cores. The ratios, measured in the "
        "same interleaved run, are steadier than the absolute times."
    )


def _cpu_sentence(parallelism: float | None) -> str:
    """How to read the CPU column, given the CPU / wall ratio of the calls."""
    if parallelism is not None and parallelism > MULTI_THREAD_RATIO:
        return (
            f"Here the calls ran on more than one thread (CPU time {parallelism:.1f} times the "
            "wall time, median over the rows): XLA spreads the work over the cores, so the CPU "
            "time is the work done, not an idle-machine wall time, and *Hz (CPU)* roughly the "
            "rate of one core alone."
        )
    return (
        "The calls ran on one thread, so the CPU time leaves out only the time the process "
        "waited for a core: it estimates the wall time on an idle machine."
    )


def write_markdown(path: Path, result: dict[str, Any]) -> None:
    """The summary: settings, table, targets, profile."""
    m = result["machine"]
    s = result["settings"]
    L: list[str] = [
        "# VIMPPI controller: latency of `get_control_output`",
        "",
        f"Command: `{s['command']}`",
        "",
        f"Machine: {m['cpu']}, {m['cores']} cores, {m['platform']}; Python {m['python']}, "
        f"JAX {m['jax']} on {m['device']}, NumPy {m['numpy']}"
        + (f", `XLA_FLAGS={m['xla_flags']}`" if m["xla_flags"] else "")
        + f". Library: commit {m['library']}. Run {result['date']}; "
        f"load average at start {result['load_average']}, "
        f"at the end {result['load_average_end']}; load probe (a fixed NumPy workload timed "
        f"between the blocks) median {result['load_probe']['median_ms']:.2f} ms.",
        "",
        _load_sentence(result, m),
        "",
        f"Settings: robot `{s['robot']}`, its config (`configs/{s['robot']}.yaml`, float32) "
        f"with `samples`, `horizon`, `integrator` overridden"
        + (f" and `{' '.join(s['overrides'])}`" if s["overrides"] else "")
        + f"; states replayed from {s['states']}, `t` advancing by {CALL_DT} s per call; "
        f"per controller `init()` (compile), {s['warmup']} warm-up calls, then "
        + (
            f"{s['calls']} timed calls, the controllers alternating call by call (the order "
            "rotating each round)"
            if s["per_round"] == 1
            else f"{s['calls']} timed calls in {s['rounds']} interleaved rounds (blocks of "
            f"{s['per_round']} calls, the order rotating)"
        )
        + ". Median, p10 and p99 of the wall time over the calls; Hz = 1000 / median. "
        "*CPU* is the median process CPU time per call (`time.process_time`, all threads), "
        "*Hz (CPU)* = 1000 / CPU. "
        + _cpu_sentence(cpu_parallelism(result["rows"]))
        + " The ratio to `euler` (same sample count) is the "
        "median over the rounds of the paired ratio, robust to the load drifting, with its "
        "interquartile range; *CPU ratio* the same for CPU times.",
        "",
        "| samples | horizon | integrator | median [ms] | p99 [ms] | Hz | p10 [ms] | CPU [ms] "
        "| Hz (CPU) | ratio to euler | ratio IQR | CPU ratio | compile [s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in result["rows"]:
        iqr = (
            f"{r['ratio_p25']:.2f} - {r['ratio_p75']:.2f}"
            if r.get("ratio_to_euler") is not None
            else "-"
        )
        L.append(
            f"| {r['samples']} | {r['horizon']} | `{r['integrator']}` | {r['median_ms']:.2f} | "
            f"{r['p99_ms']:.2f} | {r['hz']:.1f} | {r['p10_ms']:.2f} | {r['cpu_ms']:.2f} | "
            f"{r['cpu_hz']:.1f} | {_fmt(r.get('ratio_to_euler'))} | {iqr} | "
            f"{_fmt(r.get('cpu_ratio_to_euler'))} | {r['compile_s']:.1f} |"
        )
    bad = [r for r in result["rows"] if r["detections"] or r["invalid_plans"]]
    if bad:
        L += ["", "Note: some controllers detected disturbances or rejected plans during the run:"]
        L += [
            f"- {r['samples']} `{r['integrator']}`: {r['detections']} detections, "
            f"{r['invalid_plans']} invalid plans"
            for r in bad
        ]
    L += [
        "",
        upstream_sentence(),
        "",
        "## Targets",
        "",
        "Status from the wall-clock medians; the idle-machine estimate uses the CPU times "
        "instead (for a rate only where the call ran on one thread).",
        "",
        "| target | measured (wall) | status | idle-machine estimate (CPU) | status there |",
        "|---|---|---|---|---|",
    ]
    L += [
        f"| {t['target']} | {t['measured'] or '-'} | {_yes(t['met'])} | "
        f"{t.get('idle_estimate') or '-'} | "
        f"{_yes(t.get('idle_met')) if t.get('idle_estimate') else '-'} |"
        for t in result["targets"]
    ]
    met = [t for t in result["targets"] if t["met"]]
    missed = [t for t in result["targets"] if t["met"] is False]
    L += [
        "",
        f"Met: {', '.join(t['target'] for t in met) or 'none'}. "
        f"Not met: {', '.join(t['target'] for t in missed) or 'none'}.",
    ]
    prof = result.get("profile")
    if prof:
        L += _profile_markdown(prof)
    env = result.get("env")
    if env:
        L += _env_markdown(env)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(L) + "\n")


def _profile_markdown(prof: dict[str, Any]) -> list[str]:
    b = prof["breakdown_ms"]
    call = prof["pieces_ms"]["call"]
    desc = {
        "sample": "noise sampling: `planner.sample` (normals, scatter, clip)",
        "rollout": "rollout: `planner._rollout` under `jax.jit`",
        "cost": "cost: `costs.trajectory_cost`",
        "update": "weighting and update (softmax, weighted noise, clip)",
        "rest_of_step": "rest of the jitted step: `planner.plan` minus the four pieces "
        "(shift, detector, warm-start branch, predicted trajectory, diagnostics; "
        "negative where fusion across the pieces saves time)",
        "python_dispatch": "Python/dispatch: `get_control_output` minus `planner.plan`",
    }
    L = [
        "",
        f"## Profile: one {prof['samples']} x {prof['horizon']} `{prof['integrator']}` call",
        "",
        f"Each piece jitted on its own and timed round-robin ({prof['repeats']} repeats; "
        "median, and the minimum, the run least disturbed by other work) with realistic "
        "inputs (the controller's plan after the warm-up calls). The pieces are separate "
        "jitted calls, so their sum need not equal `planner.plan`; the two derived rows "
        "carry the noise of both terms.",
        "",
        "| part | median [ms] | min [ms] | CPU [ms] | share of the call (CPU) |",
        "|---|---|---|---|---|",
    ]
    bmin, bcpu = prof["breakdown_min_ms"], prof["breakdown_cpu_ms"]
    pm, pmin, pcpu = prof["pieces_ms"], prof["pieces_min_ms"], prof["pieces_cpu_ms"]
    ccpu = max(pcpu["call"], 1e-9)
    L += [
        f"| {desc[k]} | {v:.3f} | {bmin[k]:.3f} | {bcpu[k]:.3f} | {100 * bcpu[k] / ccpu:.0f} % |"
        for k, v in b.items()
    ]
    L += [
        f"| **the full call** `get_control_output` | **{call:.3f}** | {pmin['call']:.3f} "
        f"| **{pcpu['call']:.3f}** | 100 % |",
        f"| (jitted `planner.plan` alone) | {pm['plan']:.3f} | {pmin['plan']:.3f} | "
        f"{pcpu['plan']:.3f} | {100 * pcpu['plan'] / ccpu:.0f} % |",
        f"| (`planner.predict`, part of the rest) | {pm['predict']:.3f} | "
        f"{pmin['predict']:.3f} | {pcpu['predict']:.3f} | {100 * pcpu['predict'] / ccpu:.0f} % |",
        "",
        "What limits the speed:",
        "",
    ]
    L += [f"- {line}" for line in limits_text(prof)]
    L += [
        "",
        "### Rollout forms: the library's options, one at a time (same inputs)",
        "",
        "Each form but the first is `make_rollout(integrators.get_component_step(integrator, "
        "trig=..., coulomb=..., **the config's other options), dt, unroll=...)`: `trig` "
        '`"xla"` (XLA\'s `sin`/`cos`) or `"poly"` (`fastmath`\'s branch-free polynomials), '
        "`coulomb=False` leaves the Coulomb friction's `atan` terms out at trace time (exact "
        "when the model's cf1 = cf2 = 0), `unroll` is `lax.scan`'s unroll factor (the horizon: "
        "no loop). *Current* is the configured `Planner._rollout`; the old form is the library "
        "before the speed-up, and each row after it named *the old form with only* changes "
        "one option of it (`coulomb=False` only where the model has no Coulomb friction). The "
        "difference is the largest over all states of the horizon (float32; `sin`/`cos` "
        "differ at rounding level, which the dynamics amplify along the horizon); Euler rows "
        "are another integrator and have none.",
        "",
        "| rollout | median [ms] | min [ms] | CPU [ms] | vs current (medians) "
        "| vs current (CPU) | max abs difference to current |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in prof["rollouts"].values():
        L.append(
            f"| {row['description']} | {row['ms']:.3f} | {row['min_ms']:.3f} | "
            f"{row['cpu_ms']:.3f} | {row['vs_current']:.2f} | {row['cpu_vs_current']:.2f} | "
            f"{_fmt(row['max_abs_diff'], '.1e')} |"
        )
    tr, te = prof["transcendentals_ms"], prof["transcendentals_max_error"]
    L += [
        "",
        f"### Transcendental functions ({prof['transcendental_elements']} float32 elements)",
        "",
        "Angles uniform in [-pi, pi), `arctan` arguments 100 x N(0, 2) (the smoothed Coulomb "
        "friction's `atan(100 dq)`); random order, as the samples are.",
        "",
        "| function | ms | max abs error (vs float64 NumPy) |",
        "|---|---|---|",
        f'| `jnp.sin` + `jnp.cos` (XLA; `trig="xla"`) | {tr["jnp_sincos"]:.3f} '
        f"| {te['jnp_sincos']:.1e} |",
        f"| `fastmath.sincos` (the library's branch-free polynomial sin + cos; "
        f'`trig="poly"`) | {tr["poly_sincos"]:.3f} | {te["poly_sincos"]:.1e} |',
        f"| `np.sin` + `np.cos` | {tr['numpy_sincos']:.3f} | - |",
        f"| `jnp.arctan` (XLA; the library's, traced only with `coulomb=True`) "
        f"| {tr['jnp_arctan']:.3f} | {te['jnp_arctan']:.1e} |",
        f"| `poly_arctan`: branch-free polynomial arctan (this script only, not in the library) "
        f"| {tr['poly_arctan']:.3f} | {te['poly_arctan']:.1e} |",
        f"| `np.arctan` | {tr['numpy_arctan']:.3f} | - |",
        "",
        "Primitives in one traced integrator step (per sample; before XLA's CSE, which may merge "
        'or duplicate some across fusions), in the old form (`trig="xla"`, `coulomb=True`) '
        "and, last, the profiled integrator as configured (the polynomial `sin`/`cos` are "
        "multiplications and additions, so they count no `sin`/`cos`):",
        "",
        "| integrator | sin | cos | atan | div |",
        "|---|---|---|---|---|",
    ]
    for name, c in prof["primitives_per_step"].items():
        L.append(f"| `{name}` | {c['sin']} | {c['cos']} | {c['atan']} | {c['div']} |")
    c, conf = prof["primitives_configured"], prof["configured"]
    opts = form_text(conf["trig"], conf["coulomb"], conf["unroll"])
    L.append(
        f"| `{prof['integrator']}` as configured ({opts}) "
        f"| {c['sin']} | {c['cos']} | {c['atan']} | {c['div']} |"
    )
    L += [
        "",
        f"### Noise generation ({prof['horizon']} x n_actuated x {prof['samples']} normals)",
        "",
        "| generator | ms | vs current | share of the call | mean | std |",
        "|---|---|---|---|---|---|",
    ]
    for row in prof["noise"].values():
        L.append(
            f"| {row['description']} | {row['ms']:.3f} | {row['vs_current']:.2f} | "
            f"{100 * row['share_of_call']:.0f} % | {row['mean']:+.3f} | {row['std']:.3f} |"
        )
    return L


def _env_markdown(env: dict[str, Any]) -> list[str]:
    integ = env["integrator"]
    L = [
        "",
        f"### XLA and JAX settings (child processes, {env['samples']} x {env['horizon']})",
        "",
        f"Each setting runs this script in a child process (`--no-profile`: `{integ}` and "
        f"`euler` alternating call by call, {env['calls']} timed calls each), "
        f"{env['rounds']} times in alternating order; medians over those runs. Child processes "
        "run at different times and the load changes between them, so the wall-time speed-ups "
        "compare the p10 latency (the calls least disturbed by other work) and the median "
        "with `default` and carry the load's noise; the CPU-time speed-up is steadier but "
        "cannot show a gain from more threads (it counts all of them); the ratio to `euler` is "
        "paired within each child.",
        "",
        f"| setting | `{integ}` median [ms] | `{integ}` p10 [ms] | `{integ}` CPU [ms] "
        f"| `euler` p10 [ms] | `euler` CPU [ms] | ratio to euler | speed-up `{integ}` (p10) "
        "| speed-up (median) | speed-up (CPU) | load probe [ms] | runs |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for entry in env["variants"].values():
        if "error" in entry:
            L.append(f"| {entry['description']} | failed: `{entry['error']}` |||||||||| 0 |")
            continue
        L.append(
            f"| {entry['description']} | {entry['main_ms']:.2f} | {entry['main_p10_ms']:.2f} | "
            f"{entry['main_cpu_ms']:.2f} | {entry['euler_p10_ms']:.2f} | "
            f"{entry['euler_cpu_ms']:.2f} | {entry['ratio_to_euler']:.2f} | "
            f"{_fmt(entry.get('speedup_p10'))} | {_fmt(entry.get('speedup_median'))} | "
            f"{_fmt(entry.get('speedup_cpu'))} | {entry['probe_ms']:.2f} | {entry['runs']} |"
        )
    return L


# ---------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------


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
    parser.add_argument("--no-env", action="store_true", help="skip the child-process settings")
    parser.add_argument(
        "--env-variants", nargs="+", default=list(ENV_VARIANTS), choices=list(ENV_VARIANTS)
    )
    parser.add_argument("--env-rounds", type=int, default=3, help="child runs per setting")
    parser.add_argument("--env-calls", type=int, default=60, help="timed calls per child")
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument("--out", default=DEFAULT_OUT, help="Markdown summary")
    parser.add_argument("--force", action="store_true", help="overwrite an existing --out")
    parser.add_argument("--no-write", action="store_true", help="write no Markdown")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    args = parser.parse_args(argv)
    if args.rounds is None:
        args.rounds = args.calls
    for name in ("calls", "warmup", "rounds", "repeats", "env_rounds", "env_calls", "horizon"):
        value = getattr(args, name)
        if value < (0 if name == "warmup" else 1):
            parser.error(f"--{name.replace('_', '-')} must be positive, got {value}")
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
    if not args.no_write and Path(args.out).exists() and not args.force:
        parser.error(
            f"{args.out} exists: pass --force to overwrite it, --out PATH to write elsewhere, "
            "or --no-write"
        )
    return args


def grid(args: argparse.Namespace) -> list[tuple[int, str]]:
    """``(samples, integrator)`` pairs to measure: euler first at each K, then the rest."""
    names = [BASELINE] + [n for n in dict.fromkeys(args.integrator) if n != BASELINE]
    return [(k, n) for k in dict.fromkeys(args.samples) for n in names]


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    progress = not args.no_progress
    command = "python scripts/benchmark_controller.py " + shlex.join(
        list(argv) if argv is not None else sys.argv[1:]
    )
    load_start = load_average()
    info = machine()
    states, source = load_states(args.robot, args.states, args.start_time)
    configs = grid(args)
    rows, probe = measure(
        configs,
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
    env = None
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
        if not args.no_env:
            env = env_experiments(args, progress)
    per_round = max(1, math.ceil(args.calls / args.rounds))
    primary = _row(rows, args.samples[0], args.integrator[0]) or rows[0]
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
        },
        "targets": targets(rows),
        "upstream_references": [dict(r) for r in UPSTREAM_REFERENCES],
        "profile": prof,
        "env": env,
    }
    if not args.no_write:
        write_markdown(Path(args.out), result)
    if args.json:
        print(json.dumps(result))
    else:
        for r in rows:
            print(
                f"{r['samples']:>6} x {r['horizon']:<3} {r['integrator']:<13} "
                f"median {r['median_ms']:8.2f} ms  p99 {r['p99_ms']:8.2f} ms  "
                f"{r['hz']:7.1f} Hz  ratio {_fmt(r.get('ratio_to_euler'))}"
            )
        for t in result["targets"]:
            print(f"target {t['target']}: {t['measured'] or '-'} ({_yes(t['met'])})")
        print(upstream_sentence())
        if not args.no_write:
            print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
