"""The hardware-stage entries (``scripts/realaigym/real_hardware/``) driven through a
stand-in of the hardware loop: the twin's ``HardwareLoop`` on ``TwinModel()`` (model_1.0,
the motors' quantised replies) at the entry's ``dt``, with faults injected between the
loop and the entry's safety guard, and wrapped as the ICRA 2025 protocol wraps it.

Both entries are imported for real (compiled at import) with few samples through the
documented ``VIMPPI_OVERRIDES``; ``VIMPPI_SAFETY_STATS`` sends the guard's exit-time stats
file to a temporary folder.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from conftest import ROOT, load_script

from vimppi_controller.controller import VIMPPIController
from vimppi_controller.safety import ENV_STATS, EVENTS, STATS_FILE, SafetyGuard
from vimppi_controller.twin.loop import HardwareLoop, LoopSettings
from vimppi_controller.twin.model import POSITION_QUANTUM, TwinModel
from vimppi_controller.twin.protocols import ResetSettings, icra2025_hardware

HARDWARE = ROOT / "scripts" / "realaigym" / "real_hardware"
FEW_SAMPLES = "samples=64;horizon=8"
ROBOTS = ("pendubot", "acrobot")

run_entry = load_script("scripts/realaigym/run_entry.py")


@pytest.fixture(scope="module")
def entries(tmp_path_factory: pytest.TempPathFactory) -> dict[str, ModuleType]:
    stats = tmp_path_factory.mktemp("safety_stats")
    out = {}
    with pytest.MonkeyPatch.context() as mp:
        mp.delenv("VIMPPI_CONFIG", raising=False)
        mp.setenv("VIMPPI_OVERRIDES", FEW_SAMPLES)
        for robot in ROBOTS:
            mp.setenv(ENV_STATS, str(stats / f"{robot}.json"))
            out[robot] = run_entry.load_entry(HARDWARE / f"con_vimppi_{robot}.py")
    return out


def _cache_size(controller: VIMPPIController) -> int:
    return controller.packed.step._cache_size()


@pytest.mark.parametrize("robot", ROBOTS)
def test_entry_is_compiled_at_import(entries: dict[str, ModuleType], robot: str) -> None:
    module = entries[robot]
    guard, planner = module.controller, module.planner
    assert isinstance(guard, SafetyGuard) and guard.inner is planner
    assert planner.config.mppi.samples == 64 and planner.compile_s > 0
    before = _cache_size(planner)
    rng = np.random.default_rng(0)
    for k in range(20):
        x = np.concatenate([rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3.0, 3.0, 2)])
        u = guard.get_control_output_(x, k * module.dt)
        assert u.shape == (2,) and np.all(np.isfinite(u))
        assert np.all(np.abs(u) <= np.asarray(module.torque_limit))
    assert before == 1 and _cache_size(planner) == before  # the loop's calls found it
    guard.init()
    assert guard.stats()["calls"] == 0


class Faults:
    """Between the loop and the entry's guard: records what the loop passes and injects
    faults by call index, through the reset wrapper's path (``get_control_output_``).

    Windows (call indices): 100-104 a NaN velocity; 200-259 the reply of call 200 again
    and again; 300-309 a plan far beyond the limits; 400-409 a plan that raises; 450-455
    a plan that takes two periods.
    """

    NAN = range(100, 105)
    FROZEN = range(200, 260)
    OVER = range(300, 310)
    RAISES = range(400, 410)
    SLOW = range(450, 456)

    def __init__(self, module: ModuleType) -> None:
        self.guard = module.controller
        self.planner = module.planner
        self.dt = module.dt
        self.seen: list[tuple[float, np.ndarray]] = []
        self.kinds: list[set[str]] = []
        self._frozen: np.ndarray | None = None

    def _plan(self, k: int):
        original = type(self.planner).get_control_output_.__get__(self.planner)
        if k in self.OVER:
            return lambda x, t: np.array([50.0, -50.0])
        if k in self.RAISES:

            def raises(x, t):
                raise FloatingPointError("injected")

            return raises
        if k in self.SLOW:

            def slow(x, t):
                time.sleep(2.0 * self.dt)
                return original(x, t)

            return slow
        return None

    def get_control_output(self, x: np.ndarray, t: float) -> np.ndarray:
        k = len(self.seen)
        self.seen.append((t, np.array(x)))
        x = np.array(x)
        if k in self.NAN:
            x[2] = np.nan
        if k in self.FROZEN:
            if k == self.FROZEN.start:
                self._frozen = x.copy()
            x = self._frozen.copy()
        plan = self._plan(k)
        if plan is not None:
            self.planner.get_control_output_ = plan  # the instance's, for this call only
        before = dict(self.guard.events)
        try:
            return self.guard.get_control_output_(x, t)
        finally:
            if plan is not None:
                del self.planner.get_control_output_
            self.kinds.append({e for e in EVENTS if self.guard.events[e] > before[e]})


@pytest.mark.parametrize("robot", ROBOTS)
def test_entry_in_the_twins_hardware_loop(
    entries: dict[str, ModuleType], robot: str, tmp_path: Path
) -> None:
    module = entries[robot]
    guard = module.controller
    guard.init()  # a fresh run: plan and counts
    limits = np.asarray(module.torque_limit)
    active = 0 if robot == "pendubot" else 1
    faults = Faults(module)
    # no position stop here (its own test below): a 64-sample plan may wind a joint past 4 pi
    settings = LoopSettings(period=module.dt, t_final=5.0, safety_position_limit=np.inf)
    result = HardwareLoop(TwinModel(), settings).run(faults)
    T, X, U = result.T, result.X_meas, result.U_con
    n = len(faults.seen)
    assert n == len(T) == len(U)
    assert n > faults.SLOW.stop + 1, f"{n} calls: late steps left the last window out"
    assert result.safety_stop is None

    # the timing loop: t is the loop's clock, steps of at least the period; the slow plan
    # makes its steps late by the measured time
    t_seen = np.array([t for t, _ in faults.seen])
    np.testing.assert_array_equal(t_seen, T)
    steps = np.diff(T)
    assert np.all(steps >= module.dt - 1e-12)
    assert np.median(steps) == pytest.approx(module.dt)
    assert np.all(steps[list(faults.SLOW)] >= 2.0 * module.dt)
    assert result.late_steps >= len(faults.SLOW)
    # the state is the previous step's motor replies (quantised angles)
    np.testing.assert_array_equal(np.array([x for _, x in faults.seen]), X)
    counts = X[:, :2] / POSITION_QUANTUM + 0.5  # the driver's grid: quantum (k + 1/2)
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-6)

    kinds = faults.kinds
    safe = np.array([bool(k - {"overrun"}) for k in kinds])
    # every safe answer is the zero torque; every other command is within the limits
    np.testing.assert_array_equal(U[safe], 0.0)
    assert np.all(np.abs(U) <= limits)
    for k in faults.NAN:
        assert kinds[k] == {"nonfinite_state"}
    # the frozen reply: the controller runs on it until it is stale (more than 40 calls, or
    # more than 0.2 s of the loop's clock), then zero torque until the replies change
    f0 = faults.FROZEN.start
    stale_from = next(
        k for k in faults.FROZEN if k - f0 > 40 or T[k] - T[f0] > 0.2
    )  # fmt: skip
    for k in faults.FROZEN:
        assert ("stale_state" in kinds[k]) == (k >= stale_from), k
    assert stale_from < faults.FROZEN.stop and "stale_state" not in kinds[faults.FROZEN.stop]
    # beyond the limits: clipped to them, every one of those calls counted
    over = [k for k in faults.OVER if not safe[k]]
    assert len(over) >= len(faults.OVER) - 3
    np.testing.assert_array_equal(U[over], np.tile(np.array([1.0, -1.0]) * limits, (len(over), 1)))
    for k in faults.RAISES:
        assert "plan_exception" in kinds[k]
    # two periods per call: the first two overruns go out, the rest get the safe torque
    slow = list(faults.SLOW)
    assert all("overrun" in kinds[k] for k in slow)
    assert all("overrun_stop" in kinds[k] for k in slow[2:])
    assert U[slow[0], active] != 0.0
    # elsewhere only a run of slow calls on this loaded machine may stop a command
    windows = set().union(faults.NAN, faults.FROZEN, faults.OVER, faults.RAISES, faults.SLOW)
    others = [k for k in range(n) if k not in windows and safe[k]]
    assert all(kinds[k] == {"overrun", "overrun_stop"} for k in others)
    assert np.count_nonzero(U[~safe, active]) > 0.9 * np.count_nonzero(~safe)

    # the counts, in the run's statistics file
    stats = guard.stats()
    assert stats["calls"] == n
    assert stats["events"]["nonfinite_state"] == len(faults.NAN)
    assert stats["events"]["stale_state"] == faults.FROZEN.stop - stale_from
    assert stats["stale_entries"] == 1
    assert stats["events"]["plan_exception"] == len(faults.RAISES)
    assert stats["last_exception"] == "FloatingPointError: injected"
    assert stats["events"]["overrun_stop"] >= len(slow) - 2
    assert stats["clipped_calls"] >= len(over) and stats["clipped_joint"][1 - active] >= len(over)
    assert stats["safe_calls"] == int(safe.sum())
    guard.save(tmp_path / "run")
    saved = json.loads((tmp_path / "run" / STATS_FILE).read_text())
    assert saved["events"] == stats["events"] and saved["torque_limit"] == list(limits)
    assert (tmp_path / "run" / "vimppi_config.yaml").is_file()  # the planner's own files
    # the exit-time stats file: registered at the first call, under VIMPPI_SAFETY_STATS
    assert guard.stats_path.name == f"{robot}.json" and guard._exit_hook


@pytest.mark.parametrize("robot", ROBOTS)
def test_loop_safety_stop_ends_the_run_and_the_stats_remain(
    entries: dict[str, ModuleType], robot: str, tmp_path: Path
) -> None:
    module = entries[robot]
    guard = module.controller
    guard.init()
    settings = LoopSettings(period=module.dt, t_final=3.0, safety_velocity_limit=1.0)
    result = HardwareLoop(TwinModel(), settings).run(guard)
    # the swing-up passes 1 rad/s: the loop stops at the reply that did
    assert result.safety_stop is not None and result.safety_stop < 3.0
    assert result.T[-1] < result.safety_stop
    assert np.all(np.abs(result.X_meas[:, 2:]) <= 1.0)
    assert guard.stats()["calls"] == len(result.U_con)
    guard.save(tmp_path)
    assert json.loads((tmp_path / STATS_FILE).read_text())["calls"] == len(result.U_con)


@pytest.mark.parametrize("robot", ROBOTS)
def test_entry_in_the_icra2025_protocol(
    entries: dict[str, ModuleType], robot: str, tmp_path: Path
) -> None:
    """Wrapped as the ICRA 2025 hardware stage wraps it: resets by the motors, then the
    rules' limiter; the limiter never has to clip what the guard let out."""
    module = entries[robot]
    guard = module.controller
    guard.init()
    # a fixed 0.1 ms per call: with the measured one, a loaded machine's late calls change
    # the run (CI once saw the few-sample acrobot trip two limit resets)
    proto = icra2025_hardware(TwinModel(), t_final=5.0, latency=1e-4)
    proto = dataclasses.replace(
        proto, resets=dataclasses.replace(ResetSettings(), n_disturbances=1)
    )
    run = proto.run(guard, robot, seed=0)
    assert run.period == module.dt  # the protocol reads the period off the guard
    events = run.events()
    assert events["rules_clipped_calls"] == 0 and events["nonfinite_commands"] == 0
    calls = len(run.loop.U_con)
    reset = run.wrapper.disturbance_intervals
    # the one scheduled reset, ended; the few-sample planner may also trip the wrapper's
    # limit resets (|dq| > 20 rad/s or |q| > 3.5 pi), which add their own
    assert events["reset_causes"].count("schedule") == 1
    assert len(reset) == len(events["reset_causes"]) and reset[0][1] is not None
    stats = guard.stats()
    # the reset's second went to the reset PID, not to the guard
    assert 0 < stats["calls"] < calls - 0.9 / module.dt
    guard.save(tmp_path)
    assert json.loads((tmp_path / STATS_FILE).read_text())["calls"] == stats["calls"]
