"""Timing machinery of the controller benchmark (``scripts/benchmark_controller.py``):
the machine, the replayed states, controllers that
replay them call by call (in this process, or a baseline checkout's in a child process),
interleaved timing with a load probe, and the profile of one call's jitted pieces.

What the benchmark reports from these numbers (targets, the Markdown summary) is
:mod:`vimppi_controller.benchmarking.controller_report`.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import platform
import subprocess
import sys
import tarfile
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from tqdm import tqdm

from vimppi_controller import compile_cache, costs
from vimppi_controller.controller import VIMPPIController, build_vimppi
from vimppi_controller.errors import UsageError
from vimppi_controller.harness.trajectory import read_csv
from vimppi_controller.machine import cpu_model
from vimppi_controller.mppi import Planner

#: Harness period: ``t`` advances by this much per call [s].
CALL_DT = 0.002
#: The integrator every other one's ``ratio_to_euler`` is relative to.
BASELINE = "euler"


def worker_script() -> Path:
    """``benchmark_worker.py``: in a checkout's ``scripts/``, or installed as
    ``vimppi_controller.cli`` (it must stay a script: it imports the baseline's package)."""
    package = Path(__file__).resolve().parents[1]  # vimppi_controller/
    for folder in (package.parent / "scripts", package / "cli"):
        if (folder / "benchmark_worker.py").is_file():
            return folder / "benchmark_worker.py"
    raise FileNotFoundError(
        "benchmark_worker.py is neither in scripts/ nor in vimppi_controller/cli/"
    )


def load_average() -> list[float] | None:
    """1, 5 and 15 minute load averages, or ``None`` where the OS has none."""
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except OSError:
        return None


def library_version(repo: Path) -> str:
    """Git commit of the checkout ``repo`` and which library files differ from it, or
    "unknown"."""
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=repo, capture_output=True, text=True,
            check=True, timeout=10,
        ).stdout.strip()  # fmt: skip
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--", "vimppi_controller"], cwd=repo,
            capture_output=True, text=True, check=True, timeout=10,
        ).stdout.split("\n")  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    changed = sorted(line[3:] for line in dirty if line.strip())
    return head + (f" with uncommitted changes in {', '.join(changed)}" if changed else "")


def machine(repo: Path) -> dict[str, Any]:
    """CPU model (from /proc/cpuinfo), cores, versions, JAX device and settings (XLA's CPU
    thread count among them, ``compile_cache.xla_cpu_threads``), and the commit of the
    checkout ``repo``."""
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
        "xla_cpu_threads": compile_cache.xla_cpu_threads(),
        "prng_impl": str(jax.config.jax_default_prng_impl),
        "library": library_version(repo),
    }


def reference_states(robot: str, reference_dir: Path) -> Path:
    """Path of the recorded AR-EAPO swing-up of ``robot`` in ``reference_dir``
    (``../shared/reference`` beside a checkout)."""
    return reference_dir / f"{robot}_ar_eapo_seed0_sim_swingup.csv.gz"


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


def load_states(
    robot: str, path: str | None, start_time: float, reference_dir: Path
) -> tuple[np.ndarray, str]:
    """States ``(N, 4)`` to replay and a description of where they came from.

    ``path``: an official trajectory CSV (plain or gzip); ``None`` takes the
    recorded swing-up of ``robot`` in ``reference_dir`` when present, else ``synthetic_states``.
    Rows before ``start_time`` [s] are skipped.
    """
    file = Path(path) if path else reference_states(robot, reference_dir)
    if path and not file.is_file():
        raise FileNotFoundError(f"--states {path}: no such file (give an official trajectory CSV)")
    if file.is_file():
        data = read_csv(file)
        times = np.asarray(data.T)
        keep = times > start_time - 1e-9
        if not np.any(keep):
            raise UsageError(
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
        self.compile_s = controller.compile_s

    def call(self) -> float:
        """One ``get_control_output`` call; returns its wall time [s]."""
        return self.timed_call()[0]

    def timed_call(self) -> tuple[float, float]:
        """One call; returns its wall time and the process CPU time [s]."""
        x = self.states[self.i % len(self.states)]
        t = self.i * CALL_DT
        c0 = time.process_time()
        start = time.perf_counter()
        self.controller.get_control_output(x, t)
        elapsed = time.perf_counter() - start
        cpu = time.process_time() - c0
        self.i += 1
        return elapsed, cpu

    def counts(self) -> tuple[int, int]:
        """Detections and rejected plans so far."""
        return self.controller.n_detections, self.controller.n_invalid

    def close(self) -> None:
        """Nothing to release (the controller lives in this process)."""


class Worker:
    """A controller of a checkout in a child process (``benchmark_worker.py``).

    Same interface as ``Replay``: ``timed_call`` sends the next state and time and
    returns the wall and CPU time the child measured around its
    ``get_control_output`` call (the pipe is not timed; this process waits
    meanwhile, as it waits for its own calls). ``own_cache``: the checkout's code
    keeps its compilation cache (this library's); otherwise (older code, which has
    none) JAX's variable gives it one. ``cpu``: the child runs on that CPU only
    (``benchmark_worker.py --cpu``), so XLA gives it one thread unless
    ``PJRT_NPROC`` says otherwise.
    """

    def __init__(
        self,
        root: Path,
        robot: str,
        samples: int,
        horizon: int,
        integrator: str,
        states: np.ndarray,
        config: str | None = None,
        overrides: Sequence[str] = (),
        own_cache: bool = False,
        cpu: int | None = None,
    ) -> None:
        self.states = np.asarray(states, dtype=float)
        self.i = 0
        cmd = [
            sys.executable, str(worker_script()), "--robot", robot,
            "--samples", str(samples), "--horizon", str(horizon), "--integrator", integrator,
        ]  # fmt: skip
        if config:
            cmd += ["--config", config]
        for item in overrides:
            cmd += ["--override", item]
        if cpu is not None:
            cmd += ["--cpu", str(cpu)]
        env = dict(os.environ)
        cache = compile_cache.cache_dir()
        if not own_cache and cache is not None and "JAX_COMPILATION_CACHE_DIR" not in env:
            # older code has no cache of its own: JAX's variable gives its steps one (the
            # same executables, loaded instead of compiled, in a later benchmark run), per
            # thread count as the library's own
            subdir = compile_cache.thread_subdir(cpus=None if cpu is None else 1)
            baseline_cache = cache / "baseline" / subdir
            env["JAX_COMPILATION_CACHE_DIR"] = str(baseline_cache)
        env["PYTHONPATH"] = os.pathsep.join(
            [str(root), *filter(None, [os.environ.get("PYTHONPATH")])]
        )
        self.proc = subprocess.Popen(
            cmd, cwd=root, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
        )
        ready = self._read()
        library = Path(ready["library"]).resolve()
        if Path(root).resolve() not in library.parents:
            self.close()
            raise UsageError(
                f"{root}: the benchmark worker imported {library}, not this checkout's "
                "code (give a checkout or folder whose vimppi_controller/ it can import)"
            )
        self.compile_s = float(ready["compile_s"])
        self.cpus: list[int] | None = ready.get("cpus")  # the CPUs the child may run on

    def _read(self) -> dict[str, Any]:
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(
                f"baseline worker exited (status {self.proc.poll()}); see its stderr above"
            )
        return json.loads(line)

    def _send(self, request: dict[str, Any]) -> dict[str, Any]:
        assert self.proc.stdin is not None
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        return self._read()

    def call(self) -> float:
        """One call in the child; its wall time [s]."""
        return self.timed_call()[0]

    def timed_call(self) -> tuple[float, float]:
        """One call in the child; its wall and CPU time [s]."""
        x = self.states[self.i % len(self.states)]
        reply = self._send({"x": [float(v) for v in x], "t": self.i * CALL_DT})
        self.i += 1
        return float(reply["wall"]), float(reply["cpu"])

    def counts(self) -> tuple[int, int]:
        """Detections and rejected plans so far (asked from the child)."""
        reply = self._send({"stats": True})
        return int(reply["detections"]), int(reply["invalid"])

    def close(self) -> None:
        """End the child (end of input)."""
        if self.proc.poll() is None:
            assert self.proc.stdin is not None
            self.proc.stdin.close()
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()


@contextlib.contextmanager
def baseline_checkout(spec: str | None, repo: Path) -> Iterator[Path | None]:
    """The baseline's root folder: ``spec`` itself if it is a folder, else ``git archive spec``
    of the checkout ``repo``
    extracted into a temporary folder (removed afterwards); ``None`` without a baseline."""
    if spec is None:
        yield None
        return
    if Path(spec).is_dir():
        if not (Path(spec) / "vimppi_controller").is_dir():
            raise UsageError(f"--baseline {spec}: no vimppi_controller/ in that folder")
        yield Path(spec).resolve()
        return
    with tempfile.TemporaryDirectory(prefix="vimppi-baseline-") as tmp:
        archive = subprocess.run(
            ["git", "archive", "--format=tar", spec], cwd=repo, capture_output=True, check=False
        )
        if archive.returncode != 0:
            raise UsageError(
                f"--baseline {spec}: neither a folder nor a git revision of {repo} "
                f"({archive.stderr.decode().strip()})"
            )
        with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as tar:
            tar.extractall(tmp, filter="data")
        yield Path(tmp)


def describe_baseline(spec: str | None, repo: Path) -> str | None:
    """``spec`` with its full commit where it is a git revision of ``repo``."""
    if spec is None or Path(spec).is_dir():
        return spec
    try:
        full = subprocess.run(
            ["git", "rev-parse", "--short", spec], cwd=repo, capture_output=True, text=True,
            check=True, timeout=10,
        ).stdout.strip()  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return spec
    return (
        f"commit {full}" if full.startswith(spec) or spec.startswith(full) else f"{spec} ({full})"
    )


def parse_variants(items: Sequence[str]) -> dict[str, tuple[str, ...]]:
    """``NAME=KEY=VALUE[,KEY=VALUE]`` strings -> ``{NAME: (KEY=VALUE, ...)}``."""
    out: dict[str, tuple[str, ...]] = {}
    for item in items:
        name, sep, rest = item.partition("=")
        overrides = tuple(p for p in rest.split(",") if p)
        if not sep or not name or not overrides or any("=" not in p for p in overrides):
            raise UsageError(
                f"--variant {item!r}: write NAME=KEY=VALUE[,KEY=VALUE], e.g. knots5=noise_knots=5"
            )
        out[name] = overrides
    return out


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
    baseline: Path | None = None,
    variants: dict[str, tuple[str, ...]] | None = None,
    progress: bool = True,
    isolate: Path | None = None,
    cpu: int | None = None,
) -> tuple[list[dict[str, Any]], dict[str, float]]:
    """Time ``get_control_output`` for each ``(samples, integrator)``, interleaved.

    Returns the rows and the load probe's summary. Per config: the current code,
    then each of ``variants`` (more overrides), then the ``baseline`` checkout (a
    child process). Each round gives every controller ``ceil(calls / rounds)``
    consecutive calls (``rounds=None``: one call, the finest interleaving),
    starting with a different controller each round. ``ratio_to_euler`` is the
    median over the rounds of the paired ratio of round medians (robust to load
    drift), ``ratio_p25``/``ratio_p75`` its spread; ``speedup_vs_baseline`` the
    same for baseline / current. ``isolate``: the current code's root; its
    controllers (and the variants) then run in child processes too, as the baseline
    does, so that both sides of a speed-up are timed the same way (a controller in
    this process measured 3-6 % faster than the same code in a child: README,
    "VIMPPI controller"). ``cpu``: every child runs on that CPU only (``Worker``);
    it needs ``isolate`` for the current code's controllers.
    """
    if cpu is not None and isolate is None:
        raise ValueError("cpu needs isolate: only child processes are confined to a CPU")
    rounds = calls if rounds is None else rounds
    per_round = max(1, math.ceil(calls / rounds))
    variants = variants or {}
    runners: list[Replay | Worker] = []
    labels: list[dict[str, Any]] = []
    todo: list[tuple[int, str, str | None, str]] = []
    for samples, integ in configs:
        todo.append((samples, integ, None, "current"))
        todo += [(samples, integ, name, "current") for name in variants]
        if baseline is not None:
            todo.append((samples, integ, None, "baseline"))
    try:
        for samples, integ, variant, code in tqdm(todo, desc="compile", disable=not progress):
            extra = [*overrides, *variants.get(variant or "", ())]
            if code == "baseline":
                assert baseline is not None
                runner: Replay | Worker = Worker(
                    baseline, robot, samples, horizon, integ, states, config, extra, cpu=cpu
                )
            elif isolate is not None:
                runner = Worker(
                    isolate, robot, samples, horizon, integ, states, config, extra,
                    own_cache=True, cpu=cpu,
                )  # fmt: skip
            else:
                runner = Replay(
                    make_controller(robot, samples, horizon, integ, config, extra), states
                )
            for _ in range(warmup):
                runner.timed_call()
            runners.append(runner)
            labels.append(
                {"samples": samples, "integrator": integ, "variant": variant, "code": code}
            )
        probe = load_probe()
        probe_times: list[float] = []
        n = len(runners)
        times: list[list[list[float]]] = [[] for _ in range(n)]  # [runner][round][call]
        cpu: list[list[list[float]]] = [[] for _ in range(n)]  # process CPU time, same layout
        bar = tqdm(total=rounds * per_round * n, desc="timing", disable=not progress)
        for r in range(rounds):
            probe_times.append(probe())
            block: dict[int, tuple[list[float], list[float]]] = {}
            for j in [(r + k) % n for k in range(n)]:
                pairs = [runners[j].timed_call() for _ in range(per_round)]
                block[j] = ([p[0] for p in pairs], [p[1] for p in pairs])
                bar.update(per_round)
            for j in range(n):
                times[j].append(block[j][0])
                cpu[j].append(block[j][1])
        bar.close()
        counts = [runner.counts() for runner in runners]
    finally:
        for runner in runners:
            runner.close()
    rows: list[dict[str, Any]] = []
    for j, label in enumerate(labels):
        flat = [t for rnd in times[j] for t in rnd]
        cpu_ms = float(np.median([t for rnd in cpu[j] for t in rnd])) * 1e3
        rows.append(
            {
                "robot": robot,
                **label,
                "horizon": horizon,
                **summarize(flat),
                "cpu_ms": cpu_ms,
                "cpu_hz": 1000.0 / cpu_ms if cpu_ms > 0 else math.inf,
                "calls": len(flat),
                "compile_s": runners[j].compile_s,
                "detections": counts[j][0],
                "invalid_plans": counts[j][1],
                "round_medians_ms": [float(np.median(rnd)) * 1e3 for rnd in times[j]],
                "round_cpu_ms": [float(np.median(rnd)) * 1e3 for rnd in cpu[j]],
            }
        )

    def paired(num: dict[str, Any], den: dict[str, Any], key: str) -> np.ndarray:
        return np.asarray(num[key]) / np.maximum(np.asarray(den[key]), 1e-9)

    for row in rows:
        same = [b for b in rows if b["samples"] == row["samples"] and b["code"] == row["code"]]
        base = next(
            (b for b in same if b["integrator"] == BASELINE and b["variant"] == row["variant"]),
            None,
        )
        if base is None:
            row["ratio_to_euler"] = None
        else:
            per = paired(row, base, "round_medians_ms")
            row["ratio_to_euler"] = float(np.median(per))
            row["ratio_p25"], row["ratio_p75"] = (float(v) for v in np.percentile(per, [25, 75]))
            row["ratio_of_medians"] = row["median_ms"] / base["median_ms"]
            row["cpu_ratio_to_euler"] = float(np.median(paired(row, base, "round_cpu_ms")))
        old = next(
            (
                b for b in rows
                if b["code"] == "baseline" and b["samples"] == row["samples"]
                and b["integrator"] == row["integrator"]
            ),
            None,
        )  # fmt: skip
        if row["code"] == "current" and old is not None:
            per = paired(old, row, "round_medians_ms")
            row["speedup_vs_baseline"] = float(np.median(per))
            row["speedup_p25"], row["speedup_p75"] = (
                float(v) for v in np.percentile(per, [25, 75])
            )
            row["cpu_speedup_vs_baseline"] = float(np.median(paired(old, row, "round_cpu_ms")))
    probe_ms = np.asarray(probe_times) * 1e3
    return rows, {"median_ms": float(np.median(probe_ms)), "max_ms": float(np.max(probe_ms))}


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
    """Break one call into jitted pieces of the ``Planner``, timed round-robin."""
    ctrl = make_controller(robot, samples, horizon, integrator, config, overrides)
    replay, x, t, key = realistic_inputs(ctrl, states, warmup)
    planner: Planner = ctrl.planner
    params = ctrl.params
    state = ctrl.state
    U0 = state.U
    model = params.model

    sample = jax.jit(planner.sample)
    rollout = jax.jit(planner._rollout)
    cost = jax.jit(costs.trajectory_cost)
    update = jax.jit(planner.update)
    predict = jax.jit(planner.predict)
    V, dV = sample(params, key, U0, state.bank)
    xs = rollout(model, x, V)
    S = cost(params.cost, xs, U0, V)

    pieces = {
        "sample": blocking(sample, params, key, U0, state.bank),
        "rollout": blocking(rollout, model, x, V),
        "cost": blocking(cost, params.cost, xs, U0, V),
        "update": blocking(update, params, S, dV, U0),
        "predict": blocking(predict, model, x, U0),
        "plan": blocking(planner.plan, params, state, x, t),
        "call": replay.call,
    }
    piece_min: dict[str, float] = {}
    piece_cpu: dict[str, float] = {}
    piece_ms = time_round_robin(pieces, repeats, progress, "profile: pieces", piece_min, piece_cpu)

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
        "forecast_in_step": planner.forecast,
    }


def find_row(
    rows: Sequence[dict[str, Any]], samples: int, integ: str, code: str = "current"
) -> dict[str, Any] | None:
    """The row of ``samples`` and ``integ`` (the default config: no variant) of ``code``."""
    return next(
        (
            r for r in rows
            if r["samples"] == samples and r["integrator"] == integ
            and r.get("code", "current") == code and not r.get("variant")
        ),
        None,
    )  # fmt: skip


def cell(v: float | None, spec: str = ".2f") -> str:
    """``v`` formatted with ``spec``, or "-" for ``None`` (a table cell)."""
    return "-" if v is None else format(v, spec)
