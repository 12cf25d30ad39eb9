"""A safety guard for the real robot: a safe torque on every fault, never beyond the limits.

:class:`SafetyGuard` wraps any ``AbstractController``-style controller (``VIMPPIController``,
``ArEapoController``, ...) and answers each call of ``get_control_output(x, t)`` (the
harness's path: it calls the wrapped controller's ``get_control_output``) or
``get_control_output_(x, t)`` (the path the official reset wrapper
``GlobalPolicyTestingControllerV2`` takes: it calls the wrapped ``get_control_output_``)
as follows, in this order:

1. **non-finite state** (a NaN or inf in ``x``): zero torque on both joints; the
   wrapped controller is not called (a NaN would enter its plan).
2. **stale state**: the motor replies stopped changing at all. The same state (every
   entry within ``stale_tolerance`` of the previous call's, exact repetition with the
   default 0) seen for more than ``stale_calls`` consecutive calls, or for longer than
   ``stale_time`` seconds of ``t``, is stale: zero torque, the wrapped controller not
   called, until the state changes. A live robot's replies are not expected to repeat
   bit for bit for long (the records show 0.03-0.06 rad/s of velocity noise at
   standstill, SPEC section 10); replies that do point to a dead bus or a frozen
   driver. On a noiseless simulated robot held still (by friction, at rest) it can also
   be the truth: the defaults leave room for that (the noiseless twin repeated a
   pendubot's state for at most 19 calls at 5 ms).
3. the wrapped controller's call, timed (wall clock):
   * **plan failure**: it raised an ``Exception`` (``plan_exception``) or returned a
     torque that is not two finite numbers (``plan_nonfinite``): the safe torque;
   * **overrun**: the call took longer than ``period``. The command still goes out
     and the overrun is counted; from the ``overrun_calls``-th overrun in a row on,
     the guard answers with the safe torque (``overrun_stop``) while it keeps calling
     the controller (its plan stays current), until a call is within the period again.
4. every torque that leaves the guard is clipped to ``torque_limit`` per joint; each
   clipped call and each clipped joint is counted.

The safe torque of step 3's faults is ``zero`` or ``damping``: ``-kd * dq``, clipped to
the limits. Faults of the state itself (steps 1-2) always give zero: damping needs a
velocity one can trust.

Counts: :meth:`SafetyGuard.stats` (a dict); :meth:`SafetyGuard.save_` writes them as
``safety_stats.json`` into the run's folder (beside the wrapped controller's own files);
with ``stats_path`` the guard also writes them at interpreter exit once it has been
called (the official hardware loop saves no controller files). ``init_`` and ``reset_``
start a fresh count.

Settings: :class:`SafetySettings`, a frozen dataclass; :func:`load_safety_settings`
reads it from a YAML section (unknown keys are errors). The limits and the period are
the entry's (:func:`rules_torque_limit`, its ``dt``), given to the guard directly.
"""

from __future__ import annotations

import atexit
import dataclasses
import json
import math
import os
import time
import typing
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vimppi_controller import model as m
from vimppi_controller.abstract_controller import AbstractController
from vimppi_controller.config import ConfigError, coerce_value, read_yaml_file

#: The rules' torque limits for a competitor's controller [N m] (SPEC section 10): the
#: active joint's motor limit and the passive joint's friction-compensation allowance.
RULES_ACTIVE_LIMIT = 6.0
RULES_PASSIVE_LIMIT = 0.5
#: Safe torques (:attr:`SafetySettings.safe_torque`).
SAFE_TORQUES: tuple[str, ...] = ("zero", "damping")
#: What the guard counts, by kind (:meth:`SafetyGuard.stats` ``events``).
EVENTS: tuple[str, ...] = (
    "nonfinite_state",  # calls with a NaN / inf state (answered with zero torque)
    "stale_state",  # calls with a stale state (answered with zero torque)
    "overrun",  # calls of the wrapped controller slower than the period (all of them)
    "overrun_stop",  # calls answered with the safe torque for overrunning in a row
    "plan_exception",  # calls where the wrapped controller raised
    "plan_nonfinite",  # calls where it returned a non-finite (or malformed) torque
)
#: The statistics file :meth:`SafetyGuard.save_` writes into a run's folder.
STATS_FILE = "safety_stats.json"
#: Where a hardware entry's guard writes its stats at exit (a JSON file), read by
#: :func:`entry_stats_path`; default ``data/safety/<entry>-<date>-<time>.json``.
ENV_STATS = "VIMPPI_SAFETY_STATS"


def rules_torque_limit(
    robot: str, active: float = RULES_ACTIVE_LIMIT, passive: float = RULES_PASSIVE_LIMIT
) -> tuple[float, float]:
    """Per-joint limits [N m] for ``robot``: ``active`` on its actuated joint(s), ``passive``
    on the other (pendubot ``(6.0, 0.5)``, acrobot ``(0.5, 6.0)``)."""
    act = m.ROBOTS[m.check_robot(robot)]
    return tuple(float(active) if a else float(passive) for a in act)  # type: ignore[return-value]


def _count(value: Any) -> bool:
    """Whether ``value`` is a whole number >= 1 (not a bool)."""
    return (
        isinstance(value, (int, float))
        and not isinstance(value, bool)
        and math.isfinite(value)
        and float(value).is_integer()
        and value >= 1
    )


@dataclasses.dataclass(frozen=True)
class SafetySettings:
    """How the guard reacts (the limits and the period are the guard's arguments).

    Attributes:
        safe_torque: ``zero`` | ``damping`` (``-damping * dq``, clipped), the answer to a
            plan failure or an overrun stop. State faults are always answered with zero.
        damping: ``kd`` per joint [N m s/rad] of the ``damping`` safe torque.
        stale_calls: a state repeated for more than this many consecutive calls is stale
            (``None``: no limit by calls).
        stale_time: a state unchanged for longer than this [s of ``t``] is stale
            (``None``: no limit by time).
        stale_tolerance: largest change of any state entry still counted as "the same"
            [rad, rad/s]; 0 counts exact repetition only.
        overrun_calls: from this many overruns in a row on, the safe torque (>= 1).
    """

    safe_torque: str = "zero"
    damping: tuple[float, float] = (0.0, 0.0)
    stale_calls: int | None = 40
    stale_time: float | None = 0.2
    stale_tolerance: float = 0.0
    overrun_calls: int = 3

    def __post_init__(self) -> None:
        if self.safe_torque not in SAFE_TORQUES:
            raise ConfigError(
                f"safety.safe_torque {self.safe_torque!r} is unknown: choose one of "
                f"{', '.join(SAFE_TORQUES)}"
            )
        kd = tuple(float(v) for v in self.damping)
        if len(kd) != 2 or not all(v >= 0 and math.isfinite(v) for v in kd):
            raise ConfigError(
                f"safety.damping must be two numbers >= 0 [N m s/rad], got {self.damping!r}"
            )
        object.__setattr__(self, "damping", kd)
        if self.safe_torque == "damping" and not any(kd):
            raise ConfigError(
                "safety.safe_torque is 'damping' but safety.damping is zero: give kd per "
                "joint (e.g. damping: [0.1, 0.1]) or use safe_torque: zero"
            )
        if self.stale_calls is not None:
            if not _count(self.stale_calls):
                raise ConfigError(
                    f"safety.stale_calls must be an integer >= 1 or null, got {self.stale_calls!r}"
                )
            object.__setattr__(self, "stale_calls", int(self.stale_calls))
        if self.stale_time is not None and not (
            self.stale_time > 0 and math.isfinite(self.stale_time)
        ):
            raise ConfigError(
                f"safety.stale_time must be positive seconds or null, got {self.stale_time!r}"
            )
        if self.stale_calls is None and self.stale_time is None:
            raise ConfigError(
                "safety.stale_calls and safety.stale_time are both null: set at least one, "
                "or a frozen motor reply goes unnoticed"
            )
        if not (self.stale_tolerance >= 0 and math.isfinite(self.stale_tolerance)):
            raise ConfigError(f"safety.stale_tolerance must be >= 0, got {self.stale_tolerance!r}")
        if not _count(self.overrun_calls):
            raise ConfigError(
                f"safety.overrun_calls must be an integer >= 1, got {self.overrun_calls!r}"
            )
        object.__setattr__(self, "overrun_calls", int(self.overrun_calls))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None, where: str = "safety") -> SafetySettings:
        """Settings from a mapping in the YAML layout; unknown keys are a ``ConfigError``."""
        data = dict(data or {})
        names = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(data) - set(names))
        if unknown:
            raise ConfigError(
                f"unknown key(s) {[f'{where}.{k}' for k in unknown]}; valid keys here: "
                f"{', '.join(names)}"
            )
        hints = typing.get_type_hints(cls)
        values = {k: coerce_value(v, hints[k], f"{where}.{k}") for k, v in data.items()}
        return cls(**values)

    def to_dict(self) -> dict[str, Any]:
        """JSON/YAML-ready values (the stats file holds them)."""
        out = dataclasses.asdict(self)
        out["damping"] = list(self.damping)
        return out


def load_safety_settings(path: str | Path, section: str = "safety") -> SafetySettings:
    """:class:`SafetySettings` from the ``section`` mapping of the YAML file ``path``.

    Raises:
        ConfigError: a missing file or section, bad YAML, unknown keys or bad values.
    """
    path = Path(path)
    if not path.is_file():
        raise ConfigError(
            f"safety settings file {path} does not exist: copy the entry's safety.yaml "
            "beside it, or give the path of one"
        )
    data = read_yaml_file(path) or {}
    if not isinstance(data, Mapping) or section not in data:
        keys = ", ".join(map(str, data)) if isinstance(data, Mapping) else "none"
        raise ConfigError(
            f"{path} has no {section!r} section (top-level keys: {keys}): put the guard's "
            f"settings under '{section}:'"
        )
    raw = data[section]
    if raw is not None and not isinstance(raw, Mapping):
        raise ConfigError(f"{path}: section {section!r} must be a mapping, got {raw!r}")
    try:
        return SafetySettings.from_dict(raw, where=section)
    except ConfigError as err:
        raise ConfigError(f"{path}: {err}") from None


def entry_stats_path(entry_file: str | Path, environ: Mapping[str, str] | None = None) -> Path:
    """The stats file of a hardware entry's run: ``$VIMPPI_SAFETY_STATS``, else
    ``data/safety/<entry file stem>-<YYYYmmdd-HHMMSS>.json`` (relative: resolved against
    the working folder at the guard's first call, the official ``data/`` beside it)."""
    env = os.environ if environ is None else environ
    if env.get(ENV_STATS):
        return Path(env[ENV_STATS])
    return Path("data", "safety", f"{Path(entry_file).stem}-{time.strftime('%Y%m%d-%H%M%S')}.json")


def controller_dt(controller: Any) -> float | None:
    """The period a controller says it runs at: ``hardware_period``, ``config.controller_dt``
    or ``dt`` (the first positive number), else ``None``."""
    for getter in (
        lambda c: c.hardware_period,
        lambda c: c.config.controller_dt,
        lambda c: c.dt,
    ):
        try:
            value = getter(controller)
        except AttributeError:
            continue
        if isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0:
            return float(value)
    return None


class SafetyGuard(AbstractController):  # type: ignore[misc, valid-type]
    """The wrapped controller's torque, or a safe one on a fault; never beyond the limits.

    See the module docstring for the checks. Reading an attribute the guard does not have
    reads the wrapped controller's (``robot``, ``config``, ``model_params``, ...), so an
    entry's guarded ``controller`` reads like the controller it wraps.

    Args:
        controller: the wrapped controller (an ``AbstractController``: ready, goal set).
        torque_limit: per-joint limit [N m] of every torque that leaves the guard (the
            rules': :func:`rules_torque_limit`).
        period: the loop's period [s]; a call slower than this is an overrun. ``None``
            takes the controller's (:func:`controller_dt`).
        settings: :class:`SafetySettings` (default: its defaults).
        stats_path: a JSON file the stats are written to at interpreter exit, once the
            guard has been called (``None``: only :meth:`save_` writes them).
        clock: wall clock [s] that times the wrapped controller (a test's stand-in).
    """

    def __init__(
        self,
        controller: Any,
        torque_limit: Sequence[float],
        period: float | None = None,
        settings: SafetySettings | None = None,
        *,
        stats_path: str | Path | None = None,
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        super().__init__()
        self.inner = controller
        limit = tuple(float(v) for v in np.asarray(torque_limit, dtype=float).reshape(-1))
        if len(limit) != 2 or not all(v >= 0 and math.isfinite(v) for v in limit):
            raise ValueError(
                f"torque_limit must be two finite numbers >= 0 [N m], got {torque_limit!r}"
            )
        self.torque_limit: tuple[float, float] = limit  # type: ignore[assignment]
        self._lim = np.asarray(limit)
        dt = controller_dt(controller) if period is None else float(period)
        if dt is None or not (dt > 0 and math.isfinite(dt)):
            raise ValueError(
                f"cannot tell the period of {type(controller).__name__}: give period= "
                "(seconds, the entry's dt)"
                if dt is None
                else f"period must be positive seconds, got {period!r}"
            )
        self.period = dt
        self.settings = settings or SafetySettings()
        self.stats_path = None if stats_path is None else Path(stats_path)
        self.clock = clock
        self._exit_hook = False
        self._restart()

    # -- attribute reads fall through to the wrapped controller ---------------------------
    def __getattr__(self, name: str) -> Any:
        # only called for names the guard lacks; "inner" itself must not recurse (copy,
        # pickle and a half-built guard ask before __init__ set it)
        if name == "inner" or name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.inner, name)

    @property
    def hardware_period(self) -> float:
        """The period the guard checks against [s] (what the twin's loop runs at)."""
        return self.period

    # -- counting ----------------------------------------------------------------------
    def _restart(self) -> None:
        self.events = dict.fromkeys(EVENTS, 0)
        self.calls = 0
        self.safe_calls = 0
        self.clipped_calls = 0
        self.clipped_joint = [0, 0]
        self.stale_entries = 0
        self.overrun_stop_entries = 0
        self.max_call_s = 0.0
        self.max_overrun_streak = 0
        self.last_exception: str | None = None
        self._overrun_streak = 0
        self._last_x: np.ndarray | None = None
        self._repeats = 0
        self._t_same: float | None = None
        self._stale = False

    def stats(self) -> dict[str, Any]:
        """What the guard counted since the last ``init_`` / ``reset_``, as plain numbers.

        ``calls``: guarded calls; ``safe_calls``: answered with a safe torque; ``events``:
        counts by kind (``EVENTS``; one call can count under ``overrun`` and another kind);
        ``clipped_calls`` / ``clipped_joint``: calls (joints) clipped to ``torque_limit``;
        ``stale_entries`` / ``overrun_stop_entries``: how often a stale-state or overrun
        stop began; ``max_call_ms``: the slowest call of the wrapped controller.
        """
        return {
            "calls": self.calls,
            "safe_calls": self.safe_calls,
            "events": dict(self.events),
            "clipped_calls": self.clipped_calls,
            "clipped_joint": list(self.clipped_joint),
            "stale_entries": self.stale_entries,
            "overrun_stop_entries": self.overrun_stop_entries,
            "max_overrun_streak": self.max_overrun_streak,
            "max_call_ms": 1e3 * self.max_call_s,
            "last_exception": self.last_exception,
            "period_s": self.period,
            "torque_limit": list(self.torque_limit),
            "settings": self.settings.to_dict(),
        }

    def write_stats(self, path: str | Path) -> Path:
        """Write :meth:`stats` as JSON to ``path`` (folders created); returns the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.stats(), indent=1) + "\n")
        return path

    def _write_at_exit(self) -> None:
        if self.stats_path is not None:
            self.write_stats(self.stats_path)

    # -- the control law ---------------------------------------------------------------
    def _state_fault(self, x: np.ndarray, t: float | None) -> str | None:
        """``nonfinite_state`` | ``stale_state`` | ``None`` for this call's state."""
        if not np.all(np.isfinite(x)):
            self._last_x = None
            self._repeats = 0
            self._stale = False
            return "nonfinite_state"
        st = self.settings
        last = self._last_x
        same = last is not None and bool(np.all(np.abs(x - last) <= st.stale_tolerance))
        if same:
            self._repeats += 1
        else:
            self._last_x = x.copy()
            self._repeats = 0
            self._t_same = t
            self._stale = False
            return None
        stale = (st.stale_calls is not None and self._repeats > st.stale_calls) or (
            st.stale_time is not None
            and t is not None
            and self._t_same is not None
            and t - self._t_same > st.stale_time
        )
        if stale and not self._stale:
            self.stale_entries += 1
        self._stale = stale
        return "stale_state" if stale else None

    def _safe(self, x: np.ndarray | None) -> np.ndarray:
        """The safe torque for state ``x`` (``None``: the state is not to be trusted)."""
        st = self.settings
        if st.safe_torque == "zero" or x is None:
            return np.zeros(2)
        return -np.asarray(st.damping) * x[2:]

    def _guarded(self, call: Callable[[Any, Any], Any], x: Any, t: float | None) -> np.ndarray:
        if not self._exit_hook and self.stats_path is not None:
            # registered at the first call, not at import: importing an entry writes nothing
            self.stats_path = self.stats_path.resolve()
            atexit.register(self._write_at_exit)
            self._exit_hook = True
        xs = np.asarray(x, dtype=float)
        if xs.shape != (4,):
            raise ValueError(
                f"state must have shape (4,) = [q1, q2, dq1, dq2], got shape {xs.shape}"
            )
        self.calls += 1
        fault = self._state_fault(xs, None if t is None else float(t))
        if fault is not None:
            self.events[fault] += 1
            self.safe_calls += 1
            return self._clip(self._safe(None))
        start = self.clock()
        raised = False
        try:
            raw = call(x, t)
        except Exception as err:  # a failed plan must not stop the robot's loop
            raised = True
            self.last_exception = f"{type(err).__name__}: {err}"
        wall = self.clock() - start
        self.max_call_s = max(self.max_call_s, wall)
        if wall > self.period:
            self.events["overrun"] += 1
            self._overrun_streak += 1
            self.max_overrun_streak = max(self.max_overrun_streak, self._overrun_streak)
        else:
            self._overrun_streak = 0
        u = np.zeros(2)
        if raised:
            fault = "plan_exception"
        else:
            try:
                u = np.array(raw, dtype=float).reshape(-1)
            except (TypeError, ValueError):
                u = np.full(1, np.nan)
            if u.shape != (2,) or not np.all(np.isfinite(u)):
                fault = "plan_nonfinite"
        if fault is None and self._overrun_streak >= self.settings.overrun_calls:
            fault = "overrun_stop"
            if self._overrun_streak == self.settings.overrun_calls:
                self.overrun_stop_entries += 1
        if fault is not None:
            self.events[fault] += 1
            self.safe_calls += 1
            return self._clip(self._safe(xs))
        return self._clip(u)

    def _clip(self, u: np.ndarray) -> np.ndarray:
        over = np.abs(u) > self._lim
        if np.any(over):
            self.clipped_calls += 1
            self.clipped_joint[0] += int(over[0])
            self.clipped_joint[1] += int(over[1])
            u = np.clip(u, -self._lim, self._lim)
        return u

    def get_control_output_(self, x: Any, t: float | None = None) -> np.ndarray:
        """Torques ``(2,)`` [N m] from the wrapped ``get_control_output_`` (the reset
        wrapper's path), guarded."""
        return self._guarded(self.inner.get_control_output_, x, t)

    def get_control_output(self, x: Any, t: float | None = None) -> np.ndarray:
        """Torques ``(2,)`` [N m] from the wrapped ``get_control_output`` (its filter,
        compensation and logs included: the harness's path), guarded."""
        return self._guarded(self.inner.get_control_output, x, t)

    # -- forwarded hooks ---------------------------------------------------------------
    def init_(self) -> None:
        """A fresh count; the wrapped controller's ``init()`` (its logs, filter, compile)."""
        self._restart()
        self.inner.init()

    def reset_(self) -> None:
        """A fresh count; the wrapped controller's ``reset()``."""
        self._restart()
        self.inner.reset()

    def set_parameters(self, *args: Any, **kwargs: Any) -> None:
        self.inner.set_parameters(*args, **kwargs)

    def set_start(self, x: Any) -> None:
        self.inner.set_start(x)

    def set_goal(self, x: Any) -> None:
        self.inner.set_goal(x)

    def save_(self, save_dir: str | Path) -> None:
        """The wrapped controller's files, then ``safety_stats.json`` into ``save_dir``."""
        self.inner.save_(save_dir)
        self.write_stats(Path(save_dir) / STATS_FILE)

    def get_forecast(self) -> Any:
        return self.inner.get_forecast()

    def get_init_trajectory(self) -> Any:
        return self.inner.get_init_trajectory()
