"""JAX's persistent compilation cache for the controller's jitted step.

Compiling the 4096 x 20 step takes 15-25 s on a 2-core CPU, and every process
that builds a controller (each leaderboard worker, each official ``con_*.py``
entry) paid it. With the cache, the first process writes the compiled
executables to disk and every later process with the same code, settings, JAX
version and machine loads them instead.

Where: ``$VIMPPI_COMPILATION_CACHE`` if set (a directory; ``off``, ``0``,
``none``, ``false`` or the empty string disable the cache), else
``$XDG_CACHE_HOME/vimppi/jax``, else ``~/.cache/vimppi/jax``. Nothing happens at
import: ``VIMPPIController`` calls ``enable()`` when it is built, and a script may
call ``enable(path)`` itself. A cache directory the user already gave JAX
(``jax_compilation_cache_dir``, e.g. through ``JAX_COMPILATION_CACHE_DIR``) is
left as it is. The test suite switches the cache off (``tests/conftest.py``).

What JAX 0.10 needs on CPU: ``jax_compilation_cache_dir`` (the directory;
CPU executables are serialisable since JAX 0.4.26), ``jax_enable_compilation_cache``
(True by default) and the thresholds ``jax_persistent_cache_min_compile_time_secs``
(default 1 s: faster compiles are not written) and
``jax_persistent_cache_min_entry_size_bytes`` (0: any size). ``enable`` lowers the
compile-time threshold to ``MIN_COMPILE_TIME_S`` (0: every compile), so that the many
small jitted pieces (estimator, detector, warm start, the step's packing) are cached
too; they add up to seconds of start-up. The cache is trusted code: keep it in a
directory only you can write.

One subdirectory per XLA CPU thread count (``xla-cpu-threads-N``, ``xla_cpu_threads``):
XLA splits a step's larger loops over its CPU client's threads when it compiles, and
JAX's cache key does not include that count, so without it a process with two
threads could load a step compiled single-threaded (``PJRT_NPROC=1``, the leaderboard
workers) and run it on one thread, or the other way round.
"""

from __future__ import annotations

import os
from pathlib import Path

import jax

#: environment variable that moves (a directory) or disables (``OFF_VALUES``) the cache
ENV_VAR = "VIMPPI_COMPILATION_CACHE"
OFF_VALUES = frozenset({"", "0", "off", "none", "false", "no"})
#: compiles faster than this [s] are not written to the cache. 0: every one is. The packed
#: control step's (un)packing functions compile in 0.04-0.09 s each; cached, a second
#: process was ready 0.2-1.2 s sooner than with a 0.1 s threshold (README, "VIMPPI controller")
MIN_COMPILE_TIME_S = 0.0
#: environment variables that size the XLA CPU client's thread pool, first one set wins
THREAD_VARS = ("PJRT_NPROC", "NPROC")

#: the directory this module gave JAX (None: it gave none)
_enabled: str | None = None


def default_dir() -> Path:
    """``$XDG_CACHE_HOME/vimppi/jax``, or ``~/.cache/vimppi/jax`` without it."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "vimppi" / "jax"


def cache_dir(setting: str | os.PathLike[str] | None = None) -> Path | None:
    """The cache directory for ``setting`` (else ``$VIMPPI_COMPILATION_CACHE``, else the default).

    Returns ``None`` when the setting or the variable switches the cache off.
    """
    value = os.fspath(setting) if setting is not None else os.environ.get(ENV_VAR)
    if value is None:
        return default_dir()
    if value.strip().lower() in OFF_VALUES:
        return None
    return Path(value).expanduser()


def xla_cpu_threads(cpus: int | None = None) -> int:
    """The thread count XLA's CPU client gets in this process.

    ``PJRT_NPROC`` (else ``NPROC``) when set to a positive integer, else the CPUs this
    process may run on (``cpus``: for a process that may run on that many). It is
    fixed when JAX first uses its CPU back end.
    """
    for var in THREAD_VARS:
        value = os.environ.get(var, "").strip()
        if value.isdigit() and int(value) > 0:
            return int(value)
    if cpus is not None:
        return cpus
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def thread_subdir(cpus: int | None = None) -> str:
    """``xla-cpu-threads-N``: the cache subdirectory of this process's XLA thread count
    (``cpus``: of a process that may run on that many CPUs, ``xla_cpu_threads``)."""
    return f"xla-cpu-threads-{xla_cpu_threads(cpus)}"


def enable(setting: str | os.PathLike[str] | None = None) -> Path | None:
    """Point JAX's persistent compilation cache at ``cache_dir(setting)``; returns it.

    The executables go into its subdirectory ``thread_subdir()``.

    Idempotent. ``None`` (and no change) when the cache is off or the directory
    cannot be created; the directory the user configured when JAX already has
    one that this module did not set. Switching off after an earlier ``enable``
    in the same process detaches the cache again.
    """
    global _enabled
    from jax.experimental.compilation_cache import compilation_cache as cc

    current = jax.config.jax_compilation_cache_dir
    if current and current != _enabled:
        return Path(current)  # the user's own cache
    base = cache_dir(setting)
    path = None if base is None else base / thread_subdir()
    if path is None:
        if _enabled is not None:
            jax.config.update("jax_compilation_cache_dir", None)
            cc.reset_cache()
            _enabled = None
        return None
    if _enabled == str(path):
        return path
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    if _enabled is not None:
        cc.reset_cache()  # another directory than before: reopen
    jax.config.update("jax_compilation_cache_dir", str(path))
    if jax.config.jax_persistent_cache_min_compile_time_secs > MIN_COMPILE_TIME_S:
        jax.config.update("jax_persistent_cache_min_compile_time_secs", MIN_COMPILE_TIME_S)
    _enabled = str(path)
    return path


def enabled_dir() -> Path | None:
    """The directory ``enable`` gave JAX in this process, or ``None``."""
    return Path(_enabled) if _enabled else None


__all__ = [
    "ENV_VAR",
    "MIN_COMPILE_TIME_S",
    "OFF_VALUES",
    "THREAD_VARS",
    "cache_dir",
    "default_dir",
    "enable",
    "enabled_dir",
    "thread_subdir",
    "xla_cpu_threads",
]
