"""The hardware-stage rows of a leaderboard table: the twin's counts and the real results.

A leaderboard run on a twin protocol (``twin.protocols``) stores in its ``scores.json``
what the loop counted (``hardware_events``: period, charged latency, late steps, limit
resets, safety stop, clipped and non-finite commands, the largest passive-joint torque).
:func:`markdown_lines` turns those into a table per controller, then lists the real
robot's published results of the same stage (``twin.published``) beside them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from vimppi_controller.twin.published import ICRA2025_REAL, IROS2024_REAL


def is_hardware(stages: Sequence[Mapping[str, Any]]) -> bool:
    """Whether the runs' protocol is a hardware stage on the twin."""
    return bool(stages) and all("twin" in s for s in stages)


def stage_text(stage: Mapping[str, Any]) -> str:
    """The protocol sentence of a twin protocol's ``to_dict()``."""
    twin = stage.get("twin") or {}
    latency = stage.get("latency")
    lat = "its measured computation time" if latency == "measured" else f"{latency} s"
    period = stage.get("period")
    per = "each controller at its own period" if period is None else f"a {period} s period"
    what = (
        f"{stage['n_disturbances']} resets of {stage['reset_length']:g} s (PID kp "
        f"{stage['resets']['kp']:g}, kd {stage['resets']['kd']:g}, limit resets at |q| > 3.5 pi "
        "or |dq| > 20 rad/s, the safety stop at |dq| > 25 rad/s or |q| > 4 pi)"
        if stage.get("resets")
        else f"{2 * stage['pulses']['n_per_joint']} Gaussian torque pulses"
        if stage.get("pulses")
        else "no perturbation"
    )
    draws = ", each run on a draw from its fitted uncertainty" if stage.get("draw_per_seed") else ""
    return (
        f"`{stage['name']}` on the twin '{twin.get('name', '?')}'{draws}: {what}; {per}, "
        f"its command acting after {lat}; rules' limits {stage.get('active_limit')} / "
        f"{stage.get('passive_limit')} N m (active / passive)"
    )


def _events(items: Sequence[Any]) -> list[Mapping[str, Any]]:
    return [r.scores.get("hardware_events") or {} for r in items]


def markdown_lines(
    robot: str, stages: Sequence[Mapping[str, Any]], runs: Mapping[str, Any]
) -> list[str]:
    """The hardware sections of ``summary.md``."""
    lines = [
        "",
        "### What the loop counted",
        "",
        "| controller | period [ms] | latency median / p99 [ms] | late steps per run "
        "| limit resets per run | safety stops | clipped calls per run "
        "| max passive torque [N m] |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name, items in runs.items():
        ev = _events(items)
        if not ev:
            continue
        period = sorted({round(1e3 * float(e.get("period_s", 0.0)), 3) for e in ev})
        med = [e["latency_median_ms"] for e in ev if e.get("latency_median_ms") is not None]
        p99 = [e["latency_p99_ms"] for e in ev if e.get("latency_p99_ms") is not None]
        passive = [
            e["passive_torque_max_nm"] for e in ev if e.get("passive_torque_max_nm") is not None
        ]
        stops = sum(1 for e in ev if e.get("safety_stop_s") is not None)
        cells = [
            name,
            "/".join(f"{p:g}" for p in period),
            f"{np.median(med):.3f} / {max(p99):.3f}" if med else "-",
            f"{np.mean([e.get('late_steps', 0) for e in ev]):.1f}",
            f"{np.mean([e.get('limit_resets', 0) for e in ev]):.2f}",
            f"{stops} of {len(ev)}",
            f"{np.mean([e.get('rules_clipped_calls', 0) for e in ev]):.1f}",
            f"{max(passive):.3f}" if passive else "-",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    names = {s.get("name") for s in stages}
    if "icra2025_hardware" in names:
        lines += [
            "",
            "### The real robot at ICRA 2025 (published, not run here)",
            "",
            "Three 60 s runs per entry on the real system (the organisers' leaderboard, SPEC "
            "section 10): the figures the twin's rows are checked against.",
            "",
            "| entry | runs | uptime [s] mean (best) | per run [s] | swing-ups | period [ms] "
            "| passive joint [N m] | how |",
            "|---|---:|---:|---|---|---:|---:|---|",
        ]
        for entry in ICRA2025_REAL[robot].values():
            lines.append(
                f"| {entry.label} | {len(entry.uptimes)} | {entry.mean:.2f} ({entry.best:.2f}) "
                f"| {', '.join(f'{u:.2f}' for u in entry.uptimes)} "
                f"| {', '.join(str(s) for s in entry.swingups)} | {entry.period_ms:g} "
                f"| {entry.passive_limit:g} | {entry.note} |"
            )
    if "iros2024_hardware" in names:
        lines += [
            "",
            "### RealAI score v2 (the IROS 2024 score: success-gated, of the recorded file)",
            "",
            "| controller | runs | successful swing-ups | best RealAI v2 | mean RealAI v2 "
            "| swing-up time median [s] |",
            "|---|---:|---:|---:|---:|---:|",
        ]
        for name, items in runs.items():
            v2 = [r.scores.get("v2") or {} for r in items]
            if not v2 or not all(v2):
                continue
            score = [float(v["realai_score"]) for v in v2]
            ok = sum(int(v["success"]) for v in v2)
            times = [float(v["swingup_time"]) for v in v2 if v["success"]]
            lines.append(
                f"| {name} | {len(v2)} | {ok}/{len(v2)} | {max(score):.3f} "
                f"| {np.mean(score):.3f} | {np.median(times) if times else float('nan'):.2f} |"
            )
        lines += [
            "",
            "### The real robot at IROS 2024 (published, not run here)",
            "",
            "| entry | successful swing-ups | best RealAI v2 | mean RealAI v2 |",
            "|---|---:|---:|---:|",
        ]
        for label, ok, best, mean in IROS2024_REAL[robot].values():
            lines.append(f"| {label} | {ok}/10 | {best:.3f} | {mean:.3f} |")
    return lines
