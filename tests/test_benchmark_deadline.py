"""``scripts/benchmark_deadline.py`` and ``vimppi_controller.deadline``: pacing, misses, the
load processes, the priority and thread settings, one tiny run."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT, load_script

from vimppi_controller import compile_cache, deadline
from vimppi_controller.errors import UsageError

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


def test_a_reset_gap_before_every_nth_call():
    clock = StepClock(0.001)
    times: list[float] = []
    deadline.paced_calls(
        lambda x, t: times.append(t), np.zeros((10, 4)), 0.005, 7, t0=0.0, clock=clock,
        reset_every=3,
    )  # fmt: skip
    steps = np.diff(times)
    # the clock jumps by the reset's 1 s before calls 2 and 5, and only there
    jumped = steps > deadline.RESET_GAP
    assert jumped.tolist() == [False, True, False, False, True, False]
    assert np.all(steps[~jumped] < 0.01)
    mask = deadline.reset_calls(7, 3)
    assert np.flatnonzero(mask).tolist() == [2, 5]
    assert not deadline.reset_calls(7, 0).any()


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
        # SCHED_OTHER whatever this process's policy (a fifo benchmark's children inherit it)
        assert all(os.sched_getscheduler(pid) == os.SCHED_OTHER for pid in pids)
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
        (["--horizon", "0"], "--horizon must be positive"),
        (["--xla-threads", "0"], "--xla-threads must be positive"),
        (["--priority", "fifo"], "give normal, nice:N"),
        (["--force", "--append"], "give one"),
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
        "--warmup", "2", "--load-procs", "1", "--horizon", "4", "--xla-threads", "1",
        "--priority", "nice:19", "--out", str(out), "--json", "--reset-every", "3",
    ]  # fmt: skip
    assert bench.main(argv) == 0
    result = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    (row,) = result["rows"]
    # every 3rd timed call follows a reset's gap: 2 of each block's 6, 4 of a load's 12;
    # the planner's detector saw each of the 8 gaps
    assert row["reset_every"] == 3
    assert all(row[phase]["after_reset"]["calls"] == 4 for phase in ("idle", "loaded"))
    assert row["detections"] >= 8
    assert (row["robot"], row["samples"], row["horizon"], row["period_ms"]) == (
        "acrobot", 16, 4, 5.0,
    )  # fmt: skip
    assert (row["threads"], row["priority"]) == (1, "nice:19")  # what the child applied
    for phase in ("idle", "loaded"):
        p = row[phase]
        assert p["calls"] == 12 and 0 <= p["misses"] <= 12
        assert 0 < p["median_ms"] <= p["p99_ms"] <= p["max_ms"]
    assert row["ratio_p99"] == pytest.approx(row["loaded"]["p99_ms"] / row["idle"]["p99_ms"])
    assert row["guard_safe_calls"] == 0  # the planner ran on every timed call
    assert result["runs"][0]["machine"]["cores"] == os.cpu_count()
    text = out.read_text()
    assert "| acrobot_hardware | 16 | 4 | 5 | 1 | nice:19 | loaded |" in text
    assert "benchmark_deadline.py" in text and "What meets the target" in text
    # the calls after a reset, apart: median / max (misses / calls)
    assert re.search(r"\| [\d.]+ / [\d.]+ \(\d / 4\) \|", text)
    with pytest.raises(SystemExit):  # an existing summary is kept
        bench.main(argv)
    # --append adds a command's rows (here loaded blocks alone) to those in the JSON file
    more = [*argv, "--loaded-only", "--append"]
    more[more.index("--horizon") + 1] = "6"
    assert bench.main(more) == 0
    result = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert [r["horizon"] for r in result["rows"]] == [4, 6]
    assert "idle" not in result["rows"][1] and len(result["runs"]) == 2
    text = out.read_text()
    assert "| acrobot_hardware | 16 | 6 | 5 | 1 | nice:19 | loaded |" in text
    assert text.count("python scripts/benchmark_deadline.py") == 2
    # --summary-only redraws the summary from the JSON file alone
    out.write_text("")
    assert bench.main(["--out", str(out), "--summary-only"]) == 0
    assert out.read_text() == text


@pytest.mark.parametrize(
    ("text", "kind", "value", "shown"),
    [
        ("normal", "normal", 0, "normal"),
        ("nice:-20", "nice", -20, "nice:-20"),
        (" NICE:19 ", "nice", 19, "nice:19"),
        ("fifo:50", "fifo", 50, "fifo:50"),
        ("fifo:99", "fifo", 99, "fifo:99"),
    ],
)
def test_priorities_parse(text, kind, value, shown):
    p = deadline.parse_priority(text)
    assert (p.kind, p.value, str(p)) == (kind, value, shown)


@pytest.mark.parametrize("text", ["", "fifo", "fifo:0", "fifo:100", "nice:-21", "nice:20",
                                  "nice:x", "rr:10", "normal:0", "high"])  # fmt: skip
def test_bad_priorities_are_refused(text):
    with pytest.raises(UsageError, match="give normal, nice:N"):
        deadline.parse_priority(text)


def test_thread_env_sizes_the_xla_pool():
    assert deadline.THREAD_VARS == compile_cache.THREAD_VARS
    assert deadline.thread_env(None) == {}
    two = deadline.thread_env(2)
    assert two == {"PJRT_NPROC": "2", "NPROC": "2"}
    one = deadline.thread_env(1)
    assert one["PJRT_NPROC"] == one["NPROC"] == "1"
    assert "--xla_cpu_multi_thread_eigen=false" in one["XLA_FLAGS"]


def _child(code: str) -> subprocess.CompletedProcess[str]:
    """``code`` in a fresh interpreter (a priority applies to the whole process)."""
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )  # fmt: skip


def test_a_priority_is_applied_to_the_process_and_its_later_threads():
    # a lower priority needs no privilege
    out = _child(
        "import os, threading\n"
        "from vimppi_controller.deadline import apply_priority, parse_priority\n"
        "print(apply_priority(parse_priority('nice:19')))\n"
        "got = []\n"
        "t = threading.Thread(target=lambda: got.append(os.getpriority(os.PRIO_PROCESS, 0)))\n"
        "t.start(); t.join(); print(got[0])\n"
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["nice:19", "19"]


def test_a_refused_priority_says_why():
    # as an unprivileged user (root drops to nobody first) SCHED_FIFO is refused
    out = _child(
        "import os\n"
        "from vimppi_controller.deadline import apply_priority, parse_priority\n"
        "from vimppi_controller.errors import UsageError\n"
        "if os.geteuid() == 0:\n    os.setuid(65534)\n"
        "try:\n    apply_priority(parse_priority('fifo:50'))\n"
        "except UsageError as exc:\n    print(exc)\n"
    )
    assert out.returncode == 0, out.stderr
    assert "--priority fifo:50: cannot be applied" in out.stdout
    assert "CAP_SYS_NICE" in out.stdout


def test_meets_target_takes_the_largest_k_under_the_period():
    def row(k, p99, priority="fifo:50"):
        return {"config": "c", "horizon": 20, "period_ms": 5.0, "threads": 1,
                "priority": priority, "samples": k, "loaded": {"p99_ms": p99}}  # fmt: skip

    lines = bench.meets_target(
        [row(256, 1.0), row(1024, 4.9), row(2048, 5.1), row(256, 6.0, "nice:0"),
         row(512, 4.0), row(512, 5.5)]  # a K measured twice passes only if both do
    )  # fmt: skip
    assert "| c | 20 | 5 | 1 | fifo:50 | 256, 512, 1024, 2048 | 1024 |" in lines
    assert "| c | 20 | 5 | 1 | nice:0 | 256 | none |" in lines
