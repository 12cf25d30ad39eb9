"""``scripts/benchmark_deadline.py``: pacing, misses, the load processes, one tiny run."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from conftest import load_script

bench = load_script("scripts/benchmark_deadline.py", "benchmark_deadline")


class StepClock:
    """A clock that advances by ``step`` at every reading."""

    def __init__(self, step: float) -> None:
        self.now = 0.0
        self.step = step

    def __call__(self) -> float:
        self.now += self.step
        return self.now


def test_calls_are_paced_like_the_hardware_loop():
    clock = StepClock(0.001)
    seen: list[tuple[float, np.ndarray]] = []
    states = np.arange(40.0).reshape(10, 4)

    def call(x, t):
        seen.append((t, x))
        clock.now += 0.0 if len(seen) != 3 else 0.012  # the third call is late

    walls, t = bench.paced_calls(call, states, 0.005, 5, t0=0.0, clock=clock)
    assert len(walls) == 5 and walls[2] > 0.005 > walls[0]
    times = [s[0] for s in seen]
    steps = np.diff([*times, t])
    # each step lasts its period (the busy wait) or the late call's time, never less
    assert np.all(steps >= 0.005) and steps[2] > 0.012
    # the state is the recording's row at the loop's time (0.002 s rows, wrapping around)
    for t_call, x in seen:
        np.testing.assert_array_equal(x, states[round(t_call / bench.STATES_DT) % 10])


def test_misses_are_calls_slower_than_the_period():
    walls = np.array([0.001, 0.004, 0.0051, 0.005, 0.02])
    s = bench.summarize(walls, 0.005)
    assert s["misses"] == 2 and s["miss_share"] == pytest.approx(0.4)
    assert s["median_ms"] == pytest.approx(5.0) and s["max_ms"] == pytest.approx(20.0)


def test_load_processes_burn_and_end():
    with bench.Load(2, nice=5, settle_s=0.2) as load:
        pids = [p.pid for p in load.procs]
        assert all(p.poll() is None for p in load.procs)
        assert all(os.getpriority(os.PRIO_PROCESS, pid) == 5 for pid in pids)
        procs = list(load.procs)
    assert all(p.returncode is not None for p in procs)
    with bench.Load(0) as none:
        assert none.procs == []


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--calls", "0"], "--calls must be positive"),
        (["--samples", "0"], "--samples must be positive"),
        (["--period", "-0.005"], "--period must be positive"),
    ],
)
def test_bad_options_say_what_is_wrong(argv, message, capsys):
    with pytest.raises(SystemExit) as exc:
        bench.main([*argv, "--no-write"])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err


def test_a_tiny_run_reports_both_loads(tmp_path, capsys):
    out = tmp_path / "deadline.md"
    argv = [
        "--config", "acrobot_hardware", "--samples", "16", "--calls", "6", "--rounds", "2",
        "--warmup", "2", "--load-procs", "1", "--override", "horizon=4",
        "--out", str(out), "--json",
    ]  # fmt: skip
    assert bench.main(argv) == 0
    result = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    (row,) = result["rows"]
    assert (row["robot"], row["samples"], row["horizon"], row["period_ms"]) == (
        "acrobot", 16, 4, 5.0,
    )  # fmt: skip
    for phase in ("idle", "loaded"):
        p = row[phase]
        assert p["calls"] == 12 and 0 <= p["misses"] <= 12
        assert 0 < p["median_ms"] <= p["p99_ms"] <= p["max_ms"]
    assert row["ratio_p99"] == pytest.approx(row["loaded"]["p99_ms"] / row["idle"]["p99_ms"])
    assert row["guard_safe_calls"] == 0  # the planner ran on every timed call
    assert result["machine"]["cores"] == os.cpu_count()
    text = out.read_text()
    assert "| acrobot_hardware | 16 | 4 | 5 | loaded |" in text and "benchmark_deadline.py" in text
    with pytest.raises(SystemExit):  # an existing summary is kept
        bench.main(argv)
