"""Recoveries after the resets of leaderboard runs: how long each took, and which failed.

A simulation-stage run is 16 segments: the start from rest, then one after each of the 15
resets of 0.2 s (``harness.perturbation``). A segment runs from the end of its reset (0 for
the start) to the next reset, or the end of the run. Per segment, from the stored trajectory:

* ``state``: the state where the controller takes over (after the reset), with the angles
  wrapped around the upright (``q1 - pi``, ``q2`` in ``[-pi, pi)``);
* ``to_up_s``: time to the first upright sample (the official uptime's test, the
  end-effector above 0.9 of the arm's length), ``None`` if never;
* ``settled_s``: time from which the pendulum stays up to the segment's end, ``None``
  when it is not up at the end (it fell, or never came up);
* ``lost_s``: the segment's time not up, what the segment costs the uptime.

A **failed recovery** is a segment that does not end up. ``python scripts/recoveries.py OUT``
writes the table of a leaderboard folder's runs, with the states the plan did not recover
from, and a figure of the worst segments (``OUT/<robot>/recoveries.md``, ``recoveries.png``).
The trajectories (``sim_swingup.csv``) are not in git, so each run folder also keeps its
segments in ``recoveries.json`` (a few kB: written by the leaderboard after the run, and by
the script for a run whose trajectory it reads), and the table can be made again from a
checkout that has only the committed files.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vimppi_controller.harness import scoring
from vimppi_controller.harness.perturbation import N_DISTURBANCES, RESET_LENGTH, draw_schedule
from vimppi_controller.harness.trajectory import read_csv

RECOVERIES_MD = "recoveries.md"
RECOVERIES_PLOT = "recoveries.png"
#: Per run folder: the run's segments (``write_segments``), kept in git with ``run.json``.
SEGMENTS_FILE = "recoveries.json"
#: Version of the ``recoveries.json`` layout.
SEGMENTS_FORMAT = 1


@dataclass(frozen=True)
class Segment:
    """One segment of a run (see the module docstring)."""

    seed: int
    index: int  # 0: the start from rest; k: after reset k
    t_start: float
    t_end: float
    state: tuple[float, float, float, float]
    to_up_s: float | None
    settled_s: float | None
    lost_s: float

    @property
    def recovered(self) -> bool:
        return self.settled_s is not None


def wrapped_state(x: Sequence[float]) -> tuple[float, float, float, float]:
    """``(q1 - pi, q2, dq1, dq2)`` with both angles in ``[-pi, pi)``: 0 is the upright."""
    q1 = (float(x[0]) - math.pi + math.pi) % (2.0 * math.pi) - math.pi
    q2 = (float(x[1]) + math.pi) % (2.0 * math.pi) - math.pi
    return (q1, q2, float(x[2]), float(x[3]))


def segments(
    T: Any,
    X: Any,
    robot: str,
    reset_times: Sequence[float],
    *,
    seed: int = 0,
    reset_length: float = RESET_LENGTH,
) -> list[Segment]:
    """The segments of one run's trajectory ``T (N,)``, ``X (N, 4)`` with its scheduled
    ``reset_times`` (each reset lasting ``reset_length``)."""
    T = np.asarray(T, dtype=float)
    X = np.asarray(X, dtype=float)
    up = scoring.up_mask(X, robot)
    dt = np.diff(T, prepend=0.0)
    starts = [0.0] + [float(t) + reset_length for t in reset_times]
    ends = [float(t) for t in reset_times] + [float(T[-1])]
    out = []
    for k, (t0, t1) in enumerate(zip(starts, ends, strict=True)):
        i0 = int(np.searchsorted(T, t0 - 1e-9))
        i1 = int(np.searchsorted(T, t1 - 1e-9))
        if i1 <= i0:
            continue
        seg_up = up[i0:i1]
        first = np.flatnonzero(seg_up)
        to_up = float(T[i0 + first[0]] - t0) if first.size else None
        down = np.flatnonzero(~seg_up)
        if not seg_up[-1]:
            settled = None
        elif down.size == 0:
            settled = 0.0
        else:
            settled = float(T[i0 + down[-1] + 1] - t0)
        lost = float(np.sum(dt[i0:i1][~seg_up]))
        out.append(Segment(seed, k, t0, t1, wrapped_state(X[i0]), to_up, settled, lost))
    return out


def run_segments(run: Mapping[str, Any], trajectory: Path) -> list[Segment]:
    """The segments of a stored leaderboard run (``run``: its ``run.json``)."""
    data = read_csv(trajectory)
    t_final = float(run["t_final"])
    stage = run.get("protocol") or {}
    n = int(stage.get("n_disturbances", N_DISTURBANCES))
    reset_length = float(stage.get("reset_length", RESET_LENGTH))
    schedule = draw_schedule(int(run["seed"]), n, t_final)
    return segments(
        data.T, data.X, str(run["robot"]), schedule.reset_times,
        seed=int(run["seed"]), reset_length=reset_length,
    )  # fmt: skip


def write_segments(run_dir: Path, segs: Sequence[Segment]) -> Path:
    """Store ``segs`` as ``run_dir/recoveries.json``; returns its path."""
    path = Path(run_dir) / SEGMENTS_FILE
    record = {"format": SEGMENTS_FORMAT, "segments": [asdict(s) for s in segs]}
    path.write_text(json.dumps(record, indent=1) + "\n")
    return path


def read_segments(run_dir: Path) -> list[Segment] | None:
    """The segments stored in ``run_dir/recoveries.json``; ``None`` when there are none
    (no file, or a layout this code does not read)."""
    path = Path(run_dir) / SEGMENTS_FILE
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(record, dict) or record.get("format") != SEGMENTS_FORMAT:
        return None
    return [
        Segment(**{**s, "state": tuple(float(v) for v in s["state"])}) for s in record["segments"]
    ]


def describe(segs: Sequence[Segment]) -> dict[str, Any]:
    """Counts and medians over segments: what the table of one controller shows."""
    recovered = [s for s in segs if s.recovered]
    to_up = [s.to_up_s for s in segs if s.to_up_s is not None]
    settled = [s.settled_s for s in recovered if s.settled_s is not None]
    return {
        "segments": len(segs),
        "failed": len(segs) - len(recovered),
        "to_up_median_s": float(np.median(to_up)) if to_up else None,
        "settled_median_s": float(np.median(settled)) if settled else None,
        "lost_s": float(sum(s.lost_s for s in segs)),
        "lost_failed_s": float(sum(s.lost_s for s in segs if not s.recovered)),
    }


def _fmt(v: float | None, spec: str = ".2f") -> str:
    return "-" if v is None else format(v, spec)


def markdown(robot: str, per_controller: Mapping[str, Sequence[Segment]]) -> str:
    """``recoveries.md``: per controller the counts, then every failed recovery's state."""
    lines = [
        f"# Recoveries after the resets: {robot}",
        "",
        "Generated by `python scripts/recoveries.py` from the runs' trajectories or their "
        "stored segments (see "
        "`vimppi_controller/leaderboard/recovery.py`): a segment runs from the end of a reset "
        "(or the start) to the next reset; it *recovers* when it ends up (the official uptime "
        "test); *to up*: time to the first upright sample; *settled*: time from which it stays "
        "up; *lost*: its time not up.",
        "",
        "| controller | runs | segments | failed recoveries | to up, median [s] "
        "| settled, median [s] | lost [s per run] | lost in failed ones [s per run] |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name, segs in per_controller.items():
        d = describe(segs)
        n = max(len({s.seed for s in segs}), 1)
        lines.append(
            f"| {name} | {n} | {d['segments']} | {d['failed']} | {_fmt(d['to_up_median_s'])} "
            f"| {_fmt(d['settled_median_s'])} | {d['lost_s'] / n:.2f} "
            f"| {d['lost_failed_s'] / n:.2f} |"
        )
    for name, segs in per_controller.items():
        failed = sorted((s for s in segs if not s.recovered), key=lambda s: -s.lost_s)
        lines += ["", f"## {name}: the states it did not recover from ({len(failed)})", ""]
        if failed:
            lines += _state_table(failed, "sorted by the time lost")
        else:
            slow = sorted(segs, key=lambda s: -(s.settled_s or 0.0))[:SLOWEST]
            lines += [
                f"Every segment ends up. The {len(slow)} slowest recoveries (what bounds the "
                "uptime when none fails):",
                "",
                *_state_table(slow, "sorted by the time to settle"),
            ]
    return "\n".join(lines) + "\n"


#: Segments listed for a controller without a failed recovery.
SLOWEST = 5


def _state_table(segs: Sequence[Segment], order: str) -> list[str]:
    lines = [
        f"State where the controller takes over, angles about the upright [rad, rad/s]; {order}.",
        "",
        "| seed | segment | t [s] | q1 - pi | q2 | dq1 | dq2 | to up [s] | settled [s] "
        "| lost [s] |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for s in segs:
        q1, q2, d1, d2 = s.state
        lines.append(
            f"| {s.seed} | {s.index} | {s.t_start:.2f} | {q1:+.2f} | {q2:+.2f} | {d1:+.2f} "
            f"| {d2:+.2f} | {_fmt(s.to_up_s)} | {_fmt(s.settled_s)} | {s.lost_s:.2f} |"
        )
    return lines


def plot_worst(
    robot: str,
    worst: Sequence[tuple[str, Segment, np.ndarray, np.ndarray]],
    path: Path,
) -> Path:
    """The end-effector height over the failed segments ``(controller, segment, T, X)``,
    time from the segment's start: what the plan did instead of recovering."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vimppi_controller import model as m

    p = m.make_params(robot).as_floats()
    reach = float(p.l1 + p.l2)
    fig, ax = plt.subplots(figsize=(8.0, 4.5))
    for name, seg, T, X in worst:
        t = np.asarray(T, dtype=float)
        x = np.asarray(X, dtype=float)
        keep = (t >= seg.t_start) & (t <= seg.t_end)
        h = m.ee_height_terms(p, x[keep, 0], x[keep, 1], np) / reach
        ax.plot(t[keep] - seg.t_start, h, lw=1.0,
                label=f"{name}, seed {seg.seed}, segment {seg.index}")  # fmt: skip
    ax.axhline(scoring.UP_HEIGHT_FRACTION, color="k", lw=0.8, ls="--", label="up threshold")
    ax.set_xlabel("time since the reset ended [s]")
    ax.set_ylabel("end-effector height / (l1 + l2)")
    ax.set_title(f"{robot}: the failed recoveries that lost the most time")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
