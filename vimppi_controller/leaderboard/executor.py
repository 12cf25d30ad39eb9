"""Where runs execute: this machine's worker processes (``local``) or Ray tasks (``ray``).

Every run-heavy command (``leaderboard.py``, ``robustness.py``, ``performance.py``,
``tune.py``) hands its runs to an executor. Both executors call the same run
functions (``runs.execute_run``, ``robustness.execute``, ``performance.execute``);
only where they run differs, so local and Ray runs land in the same run store, mix
and resume. The store is written by the driver process only where a suite's store
is a shared file (``runs.jsonl``); a leaderboard run folder is written by the
process that ran it, which for a Ray cluster means the folder must be on a file
system the nodes share (or every node runs with ``--out`` on its own disk and the
folders are collected afterwards).

``local``
    ``workers`` spawned processes (``workers == 1``: this process), each with
    ``worker_env`` set before it imports JAX.
``ray``
    One Ray task of one CPU per run (``num_cpus=1``). ``address=None`` starts a
    Ray instance on this machine with ``workers`` CPUs; ``"auto"`` or
    ``"ray://HOST:10001"`` joins a running cluster. Each task first checks that
    its node runs the same package sources as the driver (the fingerprints the
    driver computed would otherwise describe other code) and sets ``worker_env``.

Ray is the optional extra ``cluster`` (``pip install -e ".[cluster]"``); asking for it
without Ray installed is a ``ValueError`` that says so in one line.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import sys
from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import Any

from vimppi_controller.leaderboard import pool

EXECUTORS: tuple[str, ...] = ("local", "ray")
RAY_MISSING = (
    '--executor ray needs Ray, which is not installed: pip install -e ".[cluster]" '
    "(or pip install 'ray>=2.9')"
)


def add_executor_arguments(parser: argparse.ArgumentParser) -> None:
    """``--executor local|ray`` and ``--ray-address`` (shared by the run-heavy scripts)."""
    parser.add_argument(
        "--executor",
        default="local",
        choices=list(EXECUTORS),
        help="local (default): worker processes on this machine; ray: one Ray task of 1 CPU "
        'per run (pip install -e ".[cluster]")',
    )
    parser.add_argument(
        "--ray-address",
        default=None,
        help="with --executor ray: 'auto' (the cluster this machine belongs to), "
        "ray://HOST:10001, or none (default: start Ray here with --workers CPUs)",
    )


def check_executor(name: str, address: str | None = None) -> None:
    """Raise ``ValueError`` (one line, with the fix) for an unusable executor choice."""
    if name not in EXECUTORS:
        raise ValueError(f"unknown executor {name!r}: choose {' or '.join(EXECUTORS)}")
    if name == "local" and address is not None:
        raise ValueError("--ray-address applies to --executor ray only")
    if name == "ray":
        try:
            import ray  # noqa: F401
        except ImportError:
            raise ValueError(RAY_MISSING) from None


def _checked_call(
    fn: Callable[..., Any], args: tuple, source_hash: str, env: Mapping[str, str]
) -> Any:
    """Run ``fn(*args)`` on a Ray worker after checking its package sources are the driver's."""
    from vimppi_controller.leaderboard.runs import source_hash as here

    if here() != source_hash:
        import platform

        raise RuntimeError(
            f"node {platform.node()} runs other vimppi sources ({here()[:12]}) than the driver "
            f"({source_hash[:12]}): install the same checkout on every node"
        )
    pool.set_worker_env(env)
    return fn(*args)


class Executor:
    """Submit run functions; ``submit`` returns a ``concurrent.futures.Future``.

    Use as a context manager (``with make_executor(...) as ex``) so worker
    processes are shut down. ``slots`` is how many runs may usefully be in flight.
    """

    name = "base"
    slots = 1

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future:  # pragma: no cover
        raise NotImplementedError

    def close(self) -> None:
        """Release the workers (queued runs are cancelled)."""

    def terminate(self) -> None:
        """Stop at once (after an interruption); by default the same as ``close``."""
        self.close()

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def map_unordered(
        self, fn: Callable[..., Any], items: Iterable[tuple]
    ) -> Iterator[pool.Outcome]:
        """``(args, result, error)`` for each ``fn(*args)`` as it finishes (errors returned)."""
        return pool.as_finished(self.submit, fn, items)


class InlineExecutor(Executor):
    """Runs each call in this process when submitted (``local`` with one worker)."""

    name = "local"

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future:
        fut: cf.Future = cf.Future()
        try:
            fut.set_result(fn(*args))
        except Exception as err:
            fut.set_exception(err)
        return fut


class ProcessExecutor(Executor):
    """A ``spawn`` process pool of ``workers`` processes with ``env`` set before JAX loads."""

    name = "local"

    def __init__(self, workers: int, env: Mapping[str, str] | None = None) -> None:
        self.slots = workers
        self._pool = pool.spawn_pool(workers, env)

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future:
        return self._pool.submit(fn, *args)

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)

    def terminate(self) -> None:
        """Stop the workers now (an interrupted command: their unfinished runs are lost, the
        stored ones stay), so no orphaned worker goes on running queued runs."""
        for proc in list((getattr(self._pool, "_processes", None) or {}).values()):
            proc.terminate()
        self._pool.shutdown(wait=False, cancel_futures=True)


#: Local Ray starts tried before giving up: Ray waits a fixed 30 s for its raylet, which a
#: machine busy with other runs can exceed (seen with a load average of 10 on 2 cores).
RAY_START_ATTEMPTS = 3


def _init_ray(ray: Any, kwargs: Mapping[str, Any], *, local: bool) -> None:
    """``ray.init(**kwargs)``; a local start that timed out is shut down and tried again."""
    for attempt in range(1, RAY_START_ATTEMPTS + 1):
        try:
            ray.init(**kwargs)
            return
        except Exception as err:  # Ray raises a bare Exception for this
            if not local or "timed out during startup" not in str(err):
                raise
            ray.shutdown()
            if attempt == RAY_START_ATTEMPTS:
                raise RuntimeError(
                    f"a local Ray instance did not start in {RAY_START_ATTEMPTS} tries of Ray's "
                    "30 s: the machine is too busy; retry when it is quieter, or start Ray "
                    "yourself (`ray start --head`) and pass --ray-address auto"
                ) from err
            print(f"Ray did not start in time (try {attempt}); trying again", file=sys.stderr)


class RayExecutor(Executor):
    """One Ray task (one CPU) per call; see the module docstring for ``address``."""

    name = "ray"

    def __init__(
        self, workers: int, env: Mapping[str, str] | None = None, address: str | None = None
    ) -> None:
        check_executor("ray", address)
        import ray

        from vimppi_controller.leaderboard.runs import source_hash

        self._ray = ray
        self._started = False
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {
                "include_dashboard": False,
                "log_to_driver": False,
                "logging_level": "warning",
            }
            if address is None:
                kwargs["num_cpus"] = workers
            else:
                kwargs["address"] = address
            _init_ray(ray, kwargs, local=address is None)
            self._started = True
        self.slots = max(1, int(ray.cluster_resources().get("CPU", workers)))
        self._env = dict(env or {})
        self._hash = source_hash()
        self._remote = ray.remote(num_cpus=1, max_retries=0)(_checked_call)

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future:
        return self._remote.remote(fn, args, self._hash, self._env).future()

    def close(self) -> None:
        if self._started:
            self._ray.shutdown()


def make_executor(
    name: str,
    workers: int,
    env: Mapping[str, str] | None = None,
    address: str | None = None,
) -> Executor:
    """The executor ``name`` with ``workers`` local slots (Ray: the cluster's CPUs)."""
    check_executor(name, address)
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    if name == "ray":
        return RayExecutor(workers, env, address)
    return InlineExecutor() if workers == 1 else ProcessExecutor(workers, env)


# ---------------------------------------------------------------------------
# The suites' runs through an executor (the ``local`` defaults, ``runs.run_all`` and
# ``robustness.run_suite``, run on the same ``pool``)
# ---------------------------------------------------------------------------


def run_leaderboard(
    executor: Executor,
    runs: list,
    out: str,
    *,
    replace: Iterable = (),
    progress: bool = True,
    context: Mapping[str, Any] | None = None,
) -> Any:
    """``runs.run_all`` through ``executor``: a ``RunReport`` of the simulation-stage runs."""
    import time

    from tqdm.auto import tqdm

    from vimppi_controller.leaderboard import runs as lb

    replace_set = set(replace)
    report = lb.RunReport(workers=executor.slots)
    if not runs:
        return report
    context = dict(context or {"executor": executor.name, "workers": executor.slots})
    bar = tqdm(total=len(runs), desc=f"leaderboard runs ({executor.name})", unit="run",
               disable=not progress)  # fmt: skip
    wall0 = time.perf_counter()
    items = [
        (run, str(out), run in replace_set, context) for run in lb.schedule(runs, executor.slots)
    ]
    try:
        for args, rec, err in executor.map_unordered(lb._execute_in_worker, items):
            if err is not None:
                report.failures.append((args[0], f"{type(err).__name__}: {err}"))
            else:
                report.records.append(rec)
                bar.set_postfix_str(
                    f"{rec['label']}: uptime {rec['uptime_s']:.2f} s", refresh=False
                )
            bar.update()
    finally:
        report.wall_s = time.perf_counter() - wall0
        bar.close()
    return report


def run_robustness(executor: Executor, out: str, plan: Any, *, progress: bool = True) -> Any:
    """``robustness.run_suite`` through ``executor``: records stored by this process."""
    import time

    from tqdm.auto import tqdm

    from vimppi_controller.leaderboard import robustness as lr

    report = lr.SuiteReport()
    todo = sorted(plan.todo, key=lambda item: (item[0], item[1].label))
    if not todo:
        return report
    stale = {name for name, _, _ in plan.stale}
    replaced = {(r, c.label) for r, c, run, _, _ in todo if f"{r}/{c.label}/{run.key}" in stale}
    bar = tqdm(total=len(todo), desc=f"robustness runs ({executor.name})", unit="run",
               disable=not progress)  # fmt: skip
    ok = 0
    wall0 = time.perf_counter()
    try:
        for (robot, ctrl, run, _, _), rec, err in executor.map_unordered(lr.execute, todo):
            if err is not None:
                report.failures.append((f"{robot}/{ctrl.label}/{run.key}", repr(err)))
            else:
                lr.append_store(lr.data_dir(out, rec["robot"], rec["label"]), rec)
                report.done += 1
                ok += bool(rec["success"])
                bar.set_postfix_str(f"{ok}/{report.done} succeeded", refresh=False)
            bar.update()
    finally:
        report.wall_s = time.perf_counter() - wall0
        bar.close()
        for robot, label in replaced:
            folder = lr.data_dir(out, robot, label)
            lr.compact_store(folder, lr.read_store(folder))
    return report


def run_performance(
    executor: Executor, out: str, todo: list, *, progress: bool = True
) -> list[tuple[tuple, Any, BaseException | None]]:
    """``performance.execute`` of each ``(robot, controller, fp, parts)`` through ``executor``."""
    from tqdm.auto import tqdm

    from vimppi_controller.leaderboard import performance as lp

    results = []
    bar = tqdm(total=len(todo), desc=f"simulation_v2 runs ({executor.name})", unit="run",
               disable=not progress)  # fmt: skip
    try:
        items = [(str(out), *item) for item in todo]
        for args, rec, err in executor.map_unordered(lp.execute, items):
            results.append((args, rec, err))
            if rec is not None:
                bar.set_postfix_str(f"{args[2].label}: RealAI {rec['realai_score']:.3f}")
            bar.update()
    finally:
        bar.close()
    return results
