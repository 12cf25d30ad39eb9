"""The safety guard (``vimppi_controller.safety``): every fault injected, its answer, the
limits and the counts."""

from __future__ import annotations

import dataclasses
import json
import math
import time
from pathlib import Path

import numpy as np
import pytest

from vimppi_controller.abstract_controller import AbstractController
from vimppi_controller.config import ConfigError
from vimppi_controller.harness.perturbation import PerturbationWrapper
from vimppi_controller.safety import (
    EVENTS,
    STATS_FILE,
    SafetyGuard,
    SafetySettings,
    load_safety_settings,
    rules_torque_limit,
)
from vimppi_controller.twin import protocols

PENDUBOT = rules_torque_limit("pendubot")
PERIOD = 0.005
X0 = np.array([0.1, -0.2, 0.3, -0.4])


class Scripted(AbstractController):  # type: ignore[misc, valid-type]
    """Returns ``u`` (or what ``behaviour(x, t)`` gives) and records its calls and hooks."""

    def __init__(self, u=(1.0, 0.0), behaviour=None):
        super().__init__()
        self.u = np.asarray(u, dtype=float)
        self.behaviour = behaviour
        self.calls: list[tuple[np.ndarray, float | None]] = []
        self.hooks: list[str] = []
        self.robot = "pendubot"

    def get_control_output_(self, x, t=None):
        self.calls.append((np.array(x), t))
        if self.behaviour is not None:
            return self.behaviour(x, t)
        return self.u.copy()

    def init_(self):
        self.hooks.append("init_")

    def reset_(self):
        self.hooks.append("reset_")

    def set_goal(self, x):
        self.hooks.append(f"set_goal{list(x)}")

    def set_start(self, x):
        self.hooks.append(f"set_start{list(x)}")

    def set_parameters(self, *pars):
        self.hooks.append(f"set_parameters{pars}")

    def save_(self, save_dir):
        self.hooks.append("save_")
        (Path(save_dir) / "inner.txt").write_text("inner\n")

    def get_forecast(self):
        return [1.0], [2.0], [3.0]

    def get_init_trajectory(self):
        return [4.0], [5.0], [6.0]


class FakeClock:
    """A wall clock that advances by the next entry of ``durations`` at every call pair."""

    def __init__(self):
        self.now = 0.0
        self.next_duration = 0.0
        self._started = False

    def __call__(self):
        if self._started:  # the end of a timed call
            self.now += self.next_duration
        self._started = not self._started
        return self.now


def moving(k: int) -> np.ndarray:
    """A state that changes on every call ``k``."""
    return X0 + 1e-3 * k


def guard_with(inner=None, settings=None, **kw):
    inner = inner or Scripted()
    return SafetyGuard(inner, PENDUBOT, PERIOD, settings or SafetySettings(), **kw), inner


# -- the limits ---------------------------------------------------------------------------
def test_rules_limits_are_the_protocols():
    assert rules_torque_limit("pendubot") == (protocols.ACTIVE_LIMIT, protocols.PASSIVE_LIMIT)
    assert rules_torque_limit("acrobot") == (protocols.PASSIVE_LIMIT, protocols.ACTIVE_LIMIT)
    assert rules_torque_limit("acrobot", active=5.0) == (0.5, 5.0)
    with pytest.raises(ValueError, match="unknown robot 'pendulum'"):
        rules_torque_limit("pendulum")


@pytest.mark.parametrize(
    ("u", "expected", "joints"),
    [
        ((7.5, 0.0), (6.0, 0.0), [1, 0]),
        ((-9.0, 0.7), (-6.0, 0.5), [1, 1]),
        ((2.0, -3.0), (2.0, -0.5), [0, 1]),
        ((6.0, 0.5), (6.0, 0.5), [0, 0]),  # at the limit: not a clip
    ],
)
def test_commands_beyond_the_limits_are_clipped_and_counted(u, expected, joints):
    guard, _ = guard_with(Scripted(u))
    out = guard.get_control_output_(X0, 0.0)
    np.testing.assert_array_equal(out, expected)
    stats = guard.stats()
    assert stats["clipped_joint"] == joints
    assert stats["clipped_calls"] == int(any(joints))
    assert stats["safe_calls"] == 0


def test_no_torque_ever_leaves_beyond_the_limits():
    """Huge, tiny, NaN and raising outputs, a huge damping torque: always within limits."""
    rng = np.random.default_rng(0)

    def behaviour(x, t):
        k = rng.integers(4)
        if k == 0:
            raise RuntimeError("plan failed")
        if k == 1:
            return np.array([np.nan, 1.0])
        return rng.normal(0.0, 50.0, 2)

    settings = SafetySettings(safe_torque="damping", damping=(100.0, 100.0))
    guard, _ = guard_with(Scripted(behaviour=behaviour), settings)
    for k in range(400):
        x = moving(k) * rng.normal(0.0, 30.0, 4)
        for call in (guard.get_control_output, guard.get_control_output_):
            u = call(x, 0.005 * k)
            assert u.shape == (2,) and np.all(np.isfinite(u))
            assert np.all(np.abs(u) <= np.asarray(PENDUBOT))
    stats = guard.stats()
    assert stats["events"]["plan_exception"] > 0 and stats["events"]["plan_nonfinite"] > 0
    assert stats["clipped_calls"] > 0


# -- faults of the state ------------------------------------------------------------------
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("index", range(4))
def test_nonfinite_state_gives_zero_without_calling_the_controller(bad, index):
    settings = SafetySettings(safe_torque="damping", damping=(0.5, 0.5))
    guard, inner = guard_with(Scripted((2.0, 0.0)), settings)
    x = X0.copy()
    x[index] = bad
    np.testing.assert_array_equal(guard.get_control_output_(x, 0.0), [0.0, 0.0])
    assert inner.calls == []
    np.testing.assert_array_equal(guard.get_control_output_(X0, 0.005), [2.0, 0.0])
    assert len(inner.calls) == 1
    stats = guard.stats()
    assert stats["events"]["nonfinite_state"] == 1
    assert stats["calls"] == 2 and stats["safe_calls"] == 1


def test_repeated_state_beyond_stale_calls_gives_zero_until_it_changes():
    settings = SafetySettings(stale_calls=3, stale_time=None)
    guard, inner = guard_with(Scripted((2.0, 0.0)), settings)
    outputs = [guard.get_control_output_(X0, None)[0] for _ in range(7)]
    # the first state and 3 repetitions go to the controller; the 4th repetition is stale
    assert outputs == [2.0, 2.0, 2.0, 2.0, 0.0, 0.0, 0.0]
    assert len(inner.calls) == 4
    # a changed reply: the controller again, and a new count
    assert guard.get_control_output_(moving(1), None)[0] == 2.0
    assert [guard.get_control_output_(moving(1), None)[0] for _ in range(4)] == [2.0] * 3 + [0.0]
    stats = guard.stats()
    assert stats["events"]["stale_state"] == 4
    assert stats["stale_entries"] == 2
    assert stats["safe_calls"] == 4


def test_stale_by_time_and_tolerance():
    settings = SafetySettings(stale_calls=None, stale_time=0.02, stale_tolerance=1e-6)
    guard, _ = guard_with(Scripted((2.0, 0.0)), settings)
    out = []
    for k in range(8):  # changes of 1e-7 count as the same state
        out.append(guard.get_control_output_(X0 + 1e-7 * (k % 2), 0.005 * k)[0])
    # unchanged since t = 0: stale once more than 0.02 s have passed (t = 0.025 s on)
    assert out == [2.0] * 5 + [0.0] * 3
    assert guard.stats()["events"]["stale_state"] == 3
    # a real change (above the tolerance) ends it
    assert guard.get_control_output_(X0 + 1e-3, 0.04)[0] == 2.0


def test_a_nonfinite_state_breaks_a_repetition():
    guard, _ = guard_with(settings=SafetySettings(stale_calls=2, stale_time=None))
    for _ in range(3):
        guard.get_control_output_(X0, None)
    guard.get_control_output_(np.full(4, np.nan), None)
    assert guard.get_control_output_(X0, None)[0] == 1.0  # the count starts afresh
    assert guard.stats()["events"]["stale_state"] == 0


# -- faults of the plan -------------------------------------------------------------------
def test_slow_controller_counts_overruns_and_stops_after_n_in_a_row():
    clock = FakeClock()
    guard, inner = guard_with(
        Scripted((2.0, 0.0)), SafetySettings(overrun_calls=3, safe_torque="zero"), clock=clock
    )
    durations = [0.001, 0.006, 0.006, 0.006, 0.007, 0.004, 0.006, 0.006, 0.001]
    out = []
    for k, d in enumerate(durations):
        clock.next_duration = d
        out.append(guard.get_control_output_(moving(k), 0.005 * k)[0])
    # overruns 1 and 2 still go out; the 3rd and 4th in a row get the safe torque; the fast
    # call goes out again; a new streak of 2 goes out
    assert out == [2.0, 2.0, 2.0, 0.0, 0.0, 2.0, 2.0, 2.0, 2.0]
    assert len(inner.calls) == len(durations)  # the controller is called throughout
    stats = guard.stats()
    assert stats["events"]["overrun"] == 6
    assert stats["events"]["overrun_stop"] == 2
    assert stats["overrun_stop_entries"] == 1
    assert stats["max_overrun_streak"] == 4
    assert stats["max_call_ms"] == pytest.approx(7.0)


def test_overrun_stop_answers_with_the_damping_torque():
    clock = FakeClock()
    settings = SafetySettings(overrun_calls=1, safe_torque="damping", damping=(2.0, 1.0))
    guard, _ = guard_with(Scripted((2.0, 0.0)), settings, clock=clock)
    clock.next_duration = 0.010
    x = np.array([0.0, 0.0, 1.0, -0.2])
    np.testing.assert_allclose(guard.get_control_output_(x, 0.0), [-2.0, 0.2])
    x = np.array([0.0, 0.0, -5.0, 3.0])  # -kd dq beyond the limits: clipped
    np.testing.assert_allclose(guard.get_control_output_(x, 0.005), [6.0, -0.5])
    assert guard.stats()["events"]["overrun_stop"] == 2
    assert guard.stats()["clipped_joint"] == [1, 1]


def test_a_really_slow_controller_is_measured_by_the_wall_clock():
    def slow(x, t):
        time.sleep(0.004)
        return np.array([1.0, 0.0])

    guard = SafetyGuard(Scripted(behaviour=slow), PENDUBOT, period=0.001)
    for k in range(3):
        guard.get_control_output_(moving(k), 0.001 * k)
    stats = guard.stats()
    assert stats["events"]["overrun"] == 3
    assert stats["events"]["overrun_stop"] == 1  # the default: the 3rd in a row
    assert stats["max_call_ms"] >= 4.0


def test_controller_raising_gives_the_safe_torque_and_the_message():
    calls = {"n": 0}

    def flaky(x, t):
        calls["n"] += 1
        if calls["n"] == 2:
            raise FloatingPointError("singular mass matrix")
        return np.array([3.0, 0.0])

    settings = SafetySettings(safe_torque="damping", damping=(0.5, 0.0))
    guard, _ = guard_with(Scripted(behaviour=flaky), settings)
    x = np.array([0.0, 0.0, 2.0, 1.0])
    assert guard.get_control_output_(x, 0.0)[0] == 3.0
    np.testing.assert_allclose(guard.get_control_output_(x + 1e-3, 0.005), [-1.0005, 0.0])
    assert guard.get_control_output_(x + 2e-3, 0.01)[0] == 3.0
    stats = guard.stats()
    assert stats["events"]["plan_exception"] == 1
    assert stats["last_exception"] == "FloatingPointError: singular mass matrix"


def test_keyboard_interrupt_is_not_swallowed():
    def interrupt(x, t):
        raise KeyboardInterrupt

    guard, _ = guard_with(Scripted(behaviour=interrupt))
    with pytest.raises(KeyboardInterrupt):
        guard.get_control_output_(X0, 0.0)


@pytest.mark.parametrize(
    "returned",
    [
        np.array([np.nan, 0.0]),
        np.array([0.0, np.inf]),
        np.array([1.0, 2.0, 3.0]),
        None,
        "torque",
    ],
    ids=["nan", "inf", "three", "none", "text"],
)
def test_controller_returning_no_valid_torque_gives_zero(returned):
    guard, _ = guard_with(Scripted(behaviour=lambda x, t: returned))
    np.testing.assert_array_equal(guard.get_control_output_(X0, 0.0), [0.0, 0.0])
    stats = guard.stats()
    assert stats["events"]["plan_nonfinite"] == 1
    assert stats["safe_calls"] == 1 and stats["clipped_calls"] == 0


def test_both_paths_are_guarded():
    """``get_control_output`` goes through the wrapped controller's own full path (its
    friction compensation here), ``get_control_output_`` through its hook."""
    inner = Scripted((5.9, 0.0))
    inner.set_friction_compensation(damping=(0.0, 0.0), coulomb_fric=(1.0, 1.0))
    guard, _ = guard_with(inner)
    x = np.array([0.0, 0.0, 1.0, 1.0])  # compensation ~ +1.56 N m on each joint
    np.testing.assert_array_equal(guard.get_control_output(x, 0.0), [6.0, 0.5])
    np.testing.assert_array_equal(guard.get_control_output_(x + 1e-3, 0.005), [5.9, 0.0])
    assert len(inner.u_hist) == 1  # the full path logged its call
    assert guard.stats()["clipped_joint"] == [1, 1]


def test_wrong_state_shape_is_a_programming_error():
    guard, _ = guard_with()
    with pytest.raises(ValueError, match=r"shape \(4,\)"):
        guard.get_control_output_(np.zeros(3), 0.0)


# -- stats, hooks, settings ---------------------------------------------------------------
def test_save_writes_the_stats_file_beside_the_controllers(tmp_path):
    guard, inner = guard_with(Scripted((9.0, 0.0)))
    guard.get_control_output_(X0, 0.0)
    guard.get_control_output_(np.full(4, np.nan), 0.005)
    guard.save(tmp_path / "run")  # the base class's save: makes the folder, calls save_
    saved = json.loads((tmp_path / "run" / STATS_FILE).read_text())
    assert saved == json.loads(json.dumps(guard.stats()))
    assert saved["events"] == {**dict.fromkeys(EVENTS, 0), "nonfinite_state": 1}
    assert saved["clipped_calls"] == 1 and saved["torque_limit"] == [6.0, 0.5]
    assert saved["period_s"] == PERIOD and saved["settings"]["stale_calls"] == 40
    assert (tmp_path / "run" / "inner.txt").is_file() and "save_" in inner.hooks


def test_stats_path_is_written_at_exit_once_called(tmp_path, monkeypatch):
    registered = []
    monkeypatch.setattr("vimppi_controller.safety.atexit.register", registered.append)
    guard, _ = guard_with(stats_path=tmp_path / "stats" / "run.json")
    assert registered == []  # building (importing an entry) registers nothing
    guard.get_control_output_(X0, 0.0)
    guard.get_control_output_(moving(1), 0.005)
    assert len(registered) == 1
    registered[0]()
    assert json.loads((tmp_path / "stats" / "run.json").read_text())["calls"] == 2


def test_hooks_are_forwarded_and_init_starts_a_fresh_count():
    guard, inner = guard_with(Scripted((9.0, 0.0)))
    guard.get_control_output_(np.full(4, np.nan), 0.0)
    guard.get_control_output_(X0, 0.0)
    assert guard.stats()["calls"] == 2
    guard.init()
    assert inner.hooks == ["init_"]
    assert guard.stats()["calls"] == 0 and guard.stats()["clipped_calls"] == 0
    guard.get_control_output_(X0, 0.0)
    guard.reset()
    assert guard.stats()["calls"] == 0
    guard.set_goal([np.pi, 0.0, 0.0, 0.0])
    guard.set_start([0.0, 0.0, 0.0, 0.0])
    guard.set_parameters(1, 2)
    assert inner.hooks[1:] == [
        "reset_",
        f"set_goal{[np.pi, 0.0, 0.0, 0.0]}",
        "set_start[0.0, 0.0, 0.0, 0.0]",
        "set_parameters(1, 2)",
    ]
    assert guard.get_forecast() == ([1.0], [2.0], [3.0])
    assert guard.get_init_trajectory() == ([4.0], [5.0], [6.0])
    # reads fall through to the wrapped controller; the twin's loop reads the period
    assert guard.robot == "pendubot" and guard.inner is inner
    assert protocols.controller_period(guard) == PERIOD
    with pytest.raises(AttributeError, match="no_such_thing"):
        guard.no_such_thing  # noqa: B018


def test_inside_the_reset_wrapper():
    """The official reset wrapper calls the hook path; resets never reach the guard."""
    guard, inner = guard_with(Scripted((8.0, 0.0)))
    wrapper = PerturbationWrapper(guard, seed=0, n_disturbances=1, t_max=2.0, reset_length=0.5)
    wrapper.init()
    for k in range(400):
        wrapper.get_control_output(moving(k), 0.005 * k)
    stats = guard.stats()
    assert 0 < stats["calls"] < 400 and stats["calls"] == len(inner.calls)
    assert stats["clipped_calls"] == stats["calls"]


def test_period_comes_from_the_controller_or_must_be_given():
    inner = Scripted()
    inner.dt = 0.002
    assert SafetyGuard(inner, PENDUBOT).period == 0.002
    with pytest.raises(ValueError, match="period="):
        SafetyGuard(Scripted(), PENDUBOT)
    with pytest.raises(ValueError, match="positive"):
        SafetyGuard(Scripted(), PENDUBOT, period=-1.0)
    with pytest.raises(ValueError, match="torque_limit"):
        SafetyGuard(Scripted(), (6.0, math.nan), period=0.005)


def test_settings_from_a_yaml_section(tmp_path):
    path = tmp_path / "safety.yaml"
    path.write_text(
        "other: 1\nsafety:\n  safe_torque: damping\n  damping: 0.2\n  stale_calls: null\n"
        "  stale_time: 5e-2\n  overrun_calls: 2\n"
    )
    settings = load_safety_settings(path)
    assert settings == SafetySettings(
        safe_torque="damping", damping=(0.2, 0.2), stale_calls=None, stale_time=0.05,
        overrun_calls=2,
    )  # fmt: skip
    assert SafetySettings.from_dict(settings.to_dict()) == settings
    with pytest.raises(dataclasses.FrozenInstanceError):
        settings.overrun_calls = 5  # type: ignore[misc]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("safety:\n  stale_call: 3\n", r"unknown key\(s\) \['safety.stale_call'\].*stale_calls"),
        ("safety:\n  safe_torque: brake\n", r"safe_torque 'brake' is unknown.*zero, damping"),
        ("safety:\n  safe_torque: damping\n", r"damping is zero"),
        ("safety:\n  damping: [0.1, -1]\n", r"damping must be two numbers >= 0"),
        ("safety:\n  stale_calls: 0\n", r"stale_calls must be an integer >= 1"),
        ("safety:\n  stale_calls: 2.5\n", r"safety.stale_calls: expected an integer"),
        ("safety:\n  stale_time: -1\n", r"stale_time must be positive"),
        ("safety:\n  stale_calls: null\n  stale_time: null\n", r"both null"),
        ("safety:\n  overrun_calls: 0\n", r"overrun_calls must be an integer >= 1"),
        ("safety:\n  stale_tolerance: -0.1\n", r"stale_tolerance must be >= 0"),
        ("safety: [1, 2]\n", r"must be a mapping"),
        ("guard:\n  stale_calls: 3\n", r"no 'safety' section \(top-level keys: guard\)"),
    ],
)
def test_bad_settings_say_what_is_wrong(tmp_path, text, message):
    path = tmp_path / "safety.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message):
        load_safety_settings(path)


def test_missing_settings_file_says_what_to_do(tmp_path):
    with pytest.raises(ConfigError, match=r"does not exist: copy the entry's safety\.yaml"):
        load_safety_settings(tmp_path / "nope.yaml")


@pytest.mark.parametrize(
    "kwargs",
    [{"stale_calls": 2.5}, {"stale_calls": True}, {"overrun_calls": 0}, {"overrun_calls": 1.5}],
)
def test_counts_in_settings_are_whole_numbers(kwargs):
    with pytest.raises(ConfigError, match="must be an integer >= 1"):
        SafetySettings(**kwargs)
    assert SafetySettings(stale_calls=3.0, overrun_calls=2.0).stale_calls == 3
