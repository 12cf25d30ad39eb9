"""Worker processes for the run-heavy commands: one loop that every suite shares.

``spawn`` pools (each worker sets its environment, e.g. ``XLA_FLAGS``, before it
imports JAX) and the outcomes of calls, ``(args, result, error)``, as they finish
(``as_finished``, ``run_unordered``) or in order in this process (``run_inline``),
so one failing run is reported while the others go on. The leaderboard
and robustness suites (``runs.run_all``, ``robustness.run_suite``) and the
executors of ``executor`` use them. Nothing here knows what a run is.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import Any

#: ``(args, result, error)``: ``error`` is ``None`` when the call returned ``result``.
Outcome = tuple[tuple, Any, "BaseException | None"]


def set_worker_env(env: Mapping[str, str]) -> None:
    """Pool initializer: set a worker's environment before it imports JAX."""
    os.environ.update({str(k): str(v) for k, v in env.items()})


def spawn_pool(workers: int, env: Mapping[str, str] | None = None) -> cf.ProcessPoolExecutor:
    """A ``spawn`` process pool of ``workers`` processes with ``env`` set in each."""
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    return cf.ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=set_worker_env,
        initargs=(dict(env or {}),),
    )


def as_finished(
    submit: Callable[..., cf.Future], fn: Callable[..., Any], items: Iterable[tuple]
) -> Iterator[Outcome]:
    """Submit ``fn(*args)`` for every ``args`` of ``items``; yield each outcome as it finishes.

    An ``Exception`` of a call is yielded as its error; an interruption of the
    consumer (``KeyboardInterrupt``, closing the generator) cancels the calls not
    yet started and propagates.
    """
    futures = {submit(fn, *args): args for args in items}
    try:
        for fut in cf.as_completed(futures):
            try:
                result = fut.result()
            except Exception as err:
                yield futures[fut], None, err
            else:
                yield futures[fut], result, None
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise


def run_inline(fn: Callable[..., Any], items: Iterable[tuple]) -> Iterator[Outcome]:
    """The outcomes of ``fn(*args)`` for each ``args`` of ``items``, in order, in this process."""
    for args in items:
        try:
            result = fn(*args)
        except Exception as err:
            yield args, None, err
        else:
            yield args, result, None


def run_unordered(
    fn: Callable[..., Any],
    items: Iterable[tuple],
    *,
    workers: int,
    env: Mapping[str, str] | None = None,
) -> Iterator[Outcome]:
    """``as_finished`` on a fresh ``spawn_pool(workers, env)``, shut down at the end.

    ``fn`` must be importable by the workers (a module-level function). After an
    interruption the pool is shut down without waiting: queued calls are cancelled
    and the calls running finish or die with their workers.
    """
    processes = spawn_pool(workers, env)
    try:
        yield from as_finished(processes.submit, fn, items)
    except BaseException:
        processes.shutdown(wait=False, cancel_futures=True)
        raise
    processes.shutdown(wait=True)
