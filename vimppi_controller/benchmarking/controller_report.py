"""What the controller benchmark (``scripts/benchmark_controller.py``) reports from its
timings: the targets and whether they are met, the stored upstream references, and the
Markdown summary.

The timings themselves come from :mod:`vimppi_controller.benchmarking.timing`; a row is one
of its ``measure`` dictionaries (``samples``, ``horizon``, ``integrator``, ``median_ms``,
``cpu_ms``, ``ratio_to_euler``, ``speedup_vs_baseline``, ...), and ``result`` the JSON object
the script prints with ``--json``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vimppi_controller import compile_cache
from vimppi_controller.benchmarking.timing import CALL_DT, cell, find_row

#: Upstream VIMPPI's latency per call, stored references measured elsewhere (the
#: project's spec, sections 7 and 8) and never by the benchmark: a ratio to this run's
#: numbers would compare two machines, so none is drawn. ``ours_ms``: this project,
#: timed back to back with upstream on that machine.
UPSTREAM_REFERENCES: tuple[dict[str, Any], ...] = (
    {
        "samples": 4096,
        "horizon": 20,
        "ms": 91.0,
        "machine": "the project's earlier 2-core AMD EPYC machine",
        "ours_ms": None,
    },
    {
        "samples": 4096,
        "horizon": 20,
        "ms": 51.5,
        "machine": "a 2-core Intel Xeon",
        "ours_ms": 3.19,
    },
    {
        "samples": 1024,
        "horizon": 20,
        "ms": 13.8,
        "machine": "a 2-core Intel Xeon",
        "ours_ms": 1.57,
    },
)
#: Targets (horizon 20): issue 13's rates (the paper's GPU rate at 4096 samples) and
#: speed-up over the baseline, and issue 2's cost of variational over Euler rollouts.
TARGET_HORIZON = 20
TARGET_HZ_4096 = 600.0
TARGET_HZ_1024 = 1500.0
TARGET_SPEEDUP = 2.0
TARGET_RATIO = 1.5


#: CPU time above this multiple of the wall time means the call ran on several threads
MULTI_THREAD_RATIO = 1.2


def cpu_parallelism(rows: Sequence[dict[str, Any]]) -> float | None:
    """Median over the rows of CPU time / wall time per call (about 1: one thread)."""
    ratios = [r["cpu_ms"] / r["median_ms"] for r in rows if r.get("cpu_ms") and r["median_ms"]]
    return float(np.median(ratios)) if ratios else None


def targets(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """The issue's targets, each with the measured value and ``met`` (``None``: not measured).

    The idle-machine estimate of a rate (``1000 / CPU ms``) holds only for a call
    that runs on one thread; where the CPU time exceeds ``MULTI_THREAD_RATIO``
    times the wall time it is left out (``None``). CPU-time ratios stay valid.
    """
    out: list[dict[str, Any]] = []
    h20 = [r for r in rows if r["horizon"] == TARGET_HORIZON]
    for samples, goal in ((4096, TARGET_HZ_4096), (1024, TARGET_HZ_1024)):
        v = find_row(h20, samples, "variational")
        cpu_hz = None if v is None else v.get("cpu_hz")
        if v is not None and v.get("cpu_ms") and v["cpu_ms"] > MULTI_THREAD_RATIO * v["median_ms"]:
            cpu_hz = None  # several threads: CPU time is no idle-machine wall time
        out.append(
            {
                "target": f">= {goal:.0f} Hz at {samples} x 20, variational rollouts",
                "measured": None if v is None else f"{v['hz']:.1f} Hz",
                "met": None if v is None else v["hz"] >= goal,
                "idle_estimate": None if cpu_hz is None else f"{cpu_hz:.1f} Hz",
                "idle_met": None if cpu_hz is None else cpu_hz >= goal,
            }
        )
    for samples in sorted({r["samples"] for r in h20}, reverse=True):
        v = find_row(h20, samples, "variational")
        if v is None or v.get("speedup_vs_baseline") is None:
            continue
        out.append(
            {
                "target": f">= {TARGET_SPEEDUP:g} x the baseline at {samples} x 20, variational",
                "measured": f"{v['speedup_vs_baseline']:.2f} x",
                "met": v["speedup_vs_baseline"] >= TARGET_SPEEDUP,
                "idle_estimate": f"{v['cpu_speedup_vs_baseline']:.2f} x",
                "idle_met": v["cpu_speedup_vs_baseline"] >= TARGET_SPEEDUP,
            }
        )
    for samples in sorted({r["samples"] for r in h20}, reverse=True):
        v = find_row(h20, samples, "variational")
        if v is None or v.get("ratio_to_euler") is None:
            continue
        cpu_ratio = v.get("cpu_ratio_to_euler")
        out.append(
            {
                "target": f"variational <= {TARGET_RATIO} x euler at {samples} x 20",
                "measured": f"{v['ratio_to_euler']:.2f} x",
                "met": v["ratio_to_euler"] <= TARGET_RATIO,
                "idle_estimate": None if cpu_ratio is None else f"{cpu_ratio:.2f} x",
                "idle_met": None if cpu_ratio is None else cpu_ratio <= TARGET_RATIO,
            }
        )
    return out


def upstream_sentence() -> str:
    """The stored upstream latencies with their machines (``UPSTREAM_REFERENCES``)."""
    machines: dict[str, list[dict[str, Any]]] = {}
    for r in UPSTREAM_REFERENCES:
        machines.setdefault(r["machine"], []).append(r)
    parts = []
    for where_run, refs in machines.items():
        paired = any(r["ours_ms"] is not None for r in refs)
        values = [
            f"{r['ms']:g} ms at {r['samples']} x {r['horizon']}"
            + (f" (this project {r['ours_ms']:.2f} ms)" if r["ours_ms"] is not None else "")
            for r in refs
        ]
        where = f"on {where_run}" + (", measured back to back with this project" if paired else "")
        parts.append(f"{where}: {' and '.join(values)}")
    return (
        "Stored references, not measured in this run (the upstream code timed on other "
        "machines): upstream VIMPPI per call "
        + "; ".join(parts)
        + ". Compare this run's times with them only on the same machine."
    )


# ---------------------------------------------------------------------------
# Report
# ---------------------------------------------------------------------------


def met_text(met: bool | None) -> str:
    """A target's status for the tables: met, not met, or not measured (``None``)."""
    return "not measured" if met is None else ("**met**" if met else "**not met**")


def limits_text(prof: dict[str, Any]) -> list[str]:
    """Plain sentences saying what limits the speed, from the profile's numbers."""
    b = prof["breakdown_ms"]
    call = prof["pieces_ms"]["call"]
    share = {k: v / call for k, v in b.items()}
    top = max(("sample", "rollout", "cost", "update"), key=lambda k: b[k])
    cpu_call = max(prof["pieces_cpu_ms"]["call"], 1e-9)
    cpu_roll = prof["breakdown_cpu_ms"]["rollout"]
    lines = [
        f"At {prof['samples']} x {prof['horizon']} with `{prof['integrator']}` rollouts one call "
        f"takes {call:.2f} ms; the largest part is the {top} ({b[top]:.2f} ms, "
        f"{100 * share[top]:.0f} %), then noise sampling {100 * share['sample']:.0f} %, "
        f"cost {100 * share['cost']:.0f} %, weighting/update {100 * share['update']:.0f} %; "
        f"Python/dispatch of `get_control_output` is {b['python_dispatch']:.2f} ms "
        f"({100 * share['python_dispatch']:.0f} %).",
        f"Its CPU time is {cpu_call:.2f} ms (about {1000 / cpu_call:.0f} Hz on an idle core), "
        f"of which the rollout takes {cpu_roll:.2f} ms ({100 * cpu_roll / cpu_call:.0f} %).",
        f"The rollout costs {prof['rollout_ns_per_sample_step']:.0f} ns per sample and step "
        "(wall median).",
    ]
    lines.append(
        "The experiments behind these forms (rollout options, transcendental functions, other "
        "noise generators, XLA settings) are in `results/controller_experiments.md` and the "
        "manual's performance guide (`docs/guides/performance.md`)."
    )
    return lines


def load_sentence(result: dict[str, Any], machine: dict[str, Any]) -> str:
    """What the load average says about the absolute times."""
    loads = [v[0] for v in (result.get("load_average"), result.get("load_average_end")) if v]
    cores = machine.get("cores") or 1
    if loads and max(loads) > cores:
        return (
            f"**The 1-min load average exceeded the {cores} cores** during the run (other "
            "processes, or this process's own threads), so the absolute times are upper bounds "
            "of what the code does on an idle machine; the ratios, measured in the same "
            "interleaved run, matter more."
        )
    return (
        f"The 1-min load average stayed within the {cores} cores. The ratios, measured in the "
        "same interleaved run, are steadier than the absolute times."
    )


def cpu_sentence(parallelism: float | None) -> str:
    """How to read the CPU column, given the CPU / wall ratio of the calls."""
    if parallelism is not None and parallelism > MULTI_THREAD_RATIO:
        return (
            f"Here the calls ran on more than one thread (CPU time {parallelism:.1f} times the "
            "wall time, median over the rows): XLA spreads the work over the cores, so the CPU "
            "time is the work done, not an idle-machine wall time, and *Hz (CPU)* roughly the "
            "rate of one core alone."
        )
    return (
        "The calls ran on one thread, so the CPU time leaves out only the time the process "
        "waited for a core: it estimates the wall time on an idle machine."
    )


def code_label(row: dict[str, Any]) -> str:
    """The code column: current, a variant's name, or the baseline."""
    if row.get("code") == "baseline":
        return "baseline"
    return f"variant `{row['variant']}`" if row.get("variant") else "current"


def baseline_sentence(settings: dict[str, Any]) -> str:
    """How the baseline and the variants were timed (empty without them)."""
    parts = []
    if settings.get("isolated") and not settings.get("baseline"):
        parts.append(
            "The controllers run each in a child process of its own from this checkout "
            "(`scripts/benchmark_worker.py`), one call per request."
        )
    if settings.get("baseline"):
        where = (
            "The current code's controllers (and the variants) run the same way, each in a "
            "child process of its own from this checkout (a controller in the benchmark's own "
            "process measured 3-6 % faster than the same code in a child; `--in-process` "
            "times it there)."
            if settings.get("isolated")
            else "The current code's controllers run in this process (`--in-process`), which "
            "favours them by 3-6 % against the same code in a child."
        )
        parts.append(
            f"*Baseline* rows are the same controllers of {settings['baseline']}, each in a child "
            "process (`scripts/benchmark_worker.py`) taking its turns in the same rotation. "
            f"{where} *Speed-up vs baseline* is the median over the rounds of "
            "the paired ratio baseline / current (IQR beside it), *CPU speed-up* the same for "
            "CPU times."
        )
    for name, items in (settings.get("variants") or {}).items():
        parts.append(f"Variant `{name}`: the current code with `{' '.join(items)}`.")
    return " ".join(parts)


def console_lines(result: dict[str, Any]) -> list[str]:
    """What the script prints without ``--json``: a line per row, per target, and the stored
    upstream references."""
    lines = [
        f"{r['samples']:>6} x {r['horizon']:<3} {r['integrator']:<13} {code_label(r):<18} "
        f"median {r['median_ms']:8.2f} ms  p99 {r['p99_ms']:8.2f} ms  "
        f"{r['hz']:7.1f} Hz  ratio {cell(r.get('ratio_to_euler'))}  "
        f"speed-up vs baseline {cell(r.get('speedup_vs_baseline'))}"
        for r in result["rows"]
    ]
    lines += [
        f"target {t['target']}: {t['measured'] or '-'} ({met_text(t['met'])})"
        for t in result["targets"]
    ]
    return [*lines, upstream_sentence()]


def write_markdown(path: Path, result: dict[str, Any]) -> None:
    """The summary: settings, table, targets, profile."""
    m = result["machine"]
    s = result["settings"]
    L: list[str] = [
        "# VIMPPI controller: latency of `get_control_output`",
        "",
        f"Command: `{s['command']}`",
        "",
        f"Machine: {m['cpu']}, {m['cores']} cores, {m['platform']}; Python {m['python']}, "
        f"JAX {m['jax']} on {m['device']}, NumPy {m['numpy']}"
        + (
            f", XLA CPU threads {m['xla_cpu_threads']}"
            if s.get("cpu") is None
            else f"; every controller in a child process on CPU {s['cpu']} only (`--cpu`), "
            f"XLA CPU threads there {compile_cache.xla_cpu_threads(cpus=1)}"
        )
        + (f", `XLA_FLAGS={m['xla_flags']}`" if m["xla_flags"] else "")
        + f". Library: commit {m['library']}. Run {result['date']}; "
        f"load average at start {result['load_average']}, "
        f"at the end {result['load_average_end']}; load probe (a fixed NumPy workload timed "
        f"between the blocks) median {result['load_probe']['median_ms']:.2f} ms.",
        "",
        load_sentence(result, m),
        "",
        f"Settings: robot `{s['robot']}`, its config (`configs/{s['robot']}.yaml`, float32) "
        f"with `samples`, `horizon`, `integrator` overridden"
        + (f" and `{' '.join(s['overrides'])}`" if s["overrides"] else "")
        + f"; states replayed from {s['states']}, `t` advancing by {CALL_DT} s per call; "
        f"per controller `init()` (compile), {s['warmup']} warm-up calls, then "
        + (
            f"{s['calls']} timed calls, the controllers alternating call by call (the order "
            "rotating each round)"
            if s["per_round"] == 1
            else f"{s['calls']} timed calls in {s['rounds']} interleaved rounds (blocks of "
            f"{s['per_round']} calls, the order rotating)"
        )
        + ". Median, p10 and p99 of the wall time over the calls; Hz = 1000 / median. "
        "*CPU* is the median process CPU time per call (`time.process_time`, all threads), "
        "*Hz (CPU)* = 1000 / CPU. "
        + cpu_sentence(cpu_parallelism(result["rows"]))
        + " The ratio to `euler` (same sample count) is the "
        "median over the rounds of the paired ratio, robust to the load drifting, with its "
        "interquartile range; *CPU ratio* the same for CPU times. "
        + baseline_sentence(s)
        + " *compile* is `init()`'s time; the controllers use JAX's persistent compilation "
        "cache (`vimppi_controller/compile_cache.py`), so a step compiled by an earlier "
        "process loads in a fraction of it.",
        "",
        "| samples | horizon | integrator | code | median [ms] | p99 [ms] | Hz | p10 [ms] "
        "| CPU [ms] | Hz (CPU) | ratio to euler | ratio IQR | CPU ratio | speed-up vs baseline "
        "| speed-up IQR | CPU speed-up | compile [s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in result["rows"]:
        iqr = (
            f"{r['ratio_p25']:.2f} - {r['ratio_p75']:.2f}"
            if r.get("ratio_to_euler") is not None
            else "-"
        )
        sp_iqr = (
            f"{r['speedup_p25']:.2f} - {r['speedup_p75']:.2f}"
            if r.get("speedup_vs_baseline") is not None
            else "-"
        )
        L.append(
            f"| {r['samples']} | {r['horizon']} | `{r['integrator']}` | {code_label(r)} | "
            f"{r['median_ms']:.2f} | {r['p99_ms']:.2f} | {r['hz']:.1f} | {r['p10_ms']:.2f} | "
            f"{r['cpu_ms']:.2f} | {r['cpu_hz']:.1f} | {cell(r.get('ratio_to_euler'))} | {iqr} | "
            f"{cell(r.get('cpu_ratio_to_euler'))} | {cell(r.get('speedup_vs_baseline'))} | "
            f"{sp_iqr} | {cell(r.get('cpu_speedup_vs_baseline'))} | {r['compile_s']:.1f} |"
        )
    bad = [r for r in result["rows"] if r["detections"] or r["invalid_plans"]]
    if bad:
        L += ["", "Note: some controllers detected disturbances or rejected plans during the run:"]
        L += [
            f"- {r['samples']} `{r['integrator']}` ({code_label(r)}): {r['detections']} "
            f"detections, {r['invalid_plans']} invalid plans"
            for r in bad
        ]
    L += [
        "",
        upstream_sentence(),
        "",
        "## Targets",
        "",
        "Status from the wall-clock medians; the idle-machine estimate uses the CPU times "
        "instead (for a rate only where the call ran on one thread).",
        "",
        "| target | measured (wall) | status | idle-machine estimate (CPU) | status there |",
        "|---|---|---|---|---|",
    ]
    L += [
        f"| {t['target']} | {t['measured'] or '-'} | {met_text(t['met'])} | "
        f"{t.get('idle_estimate') or '-'} | "
        f"{met_text(t.get('idle_met')) if t.get('idle_estimate') else '-'} |"
        for t in result["targets"]
    ]
    met = [t for t in result["targets"] if t["met"]]
    missed = [t for t in result["targets"] if t["met"] is False]
    L += [
        "",
        f"Met: {', '.join(t['target'] for t in met) or 'none'}. "
        f"Not met: {', '.join(t['target'] for t in missed) or 'none'}.",
    ]
    prof = result.get("profile")
    if prof:
        L += profile_markdown(prof)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(L) + "\n")


def profile_markdown(prof: dict[str, Any]) -> list[str]:
    """The profile's section of the summary (``timing.profile``'s dictionary): the table of
    pieces and what limits the speed."""
    b = prof["breakdown_ms"]
    call = prof["pieces_ms"]["call"]
    desc = {
        "sample": "noise sampling: `planner.sample` (normals, clip)",
        "rollout": "rollout: `planner._rollout` under `jax.jit`",
        "cost": "cost: `costs.trajectory_cost`",
        "update": "weighting and update: `planner.update` (softmax, weighted noise, clip)",
        "rest_of_step": "rest of the jitted step: `planner.plan` minus the four pieces "
        "(shift, detector, warm-start branch, predicted trajectory, diagnostics; "
        "negative where fusion across the pieces saves time)",
        "python_dispatch": "Python/dispatch: `get_control_output` minus `planner.plan`",
    }
    L = [
        "",
        f"## Profile: one {prof['samples']} x {prof['horizon']} `{prof['integrator']}` call",
        "",
        f"Each piece jitted on its own and timed round-robin ({prof['repeats']} repeats; "
        "median, and the minimum, the run least disturbed by other work) with realistic "
        "inputs (the controller's plan after the warm-up calls). The pieces are separate "
        "jitted calls, so their sum need not equal `planner.plan`; the two derived rows "
        "carry the noise of both terms.",
        "",
        "| part | median [ms] | min [ms] | CPU [ms] | share of the call (CPU) |",
        "|---|---|---|---|---|",
    ]
    bmin, bcpu = prof["breakdown_min_ms"], prof["breakdown_cpu_ms"]
    pm, pmin, pcpu = prof["pieces_ms"], prof["pieces_min_ms"], prof["pieces_cpu_ms"]
    ccpu = max(pcpu["call"], 1e-9)
    L += [
        f"| {desc[k]} | {v:.3f} | {bmin[k]:.3f} | {bcpu[k]:.3f} | {100 * bcpu[k] / ccpu:.0f} % |"
        for k, v in b.items()
    ]
    L += [
        f"| **the full call** `get_control_output` | **{call:.3f}** | {pmin['call']:.3f} "
        f"| **{pcpu['call']:.3f}** | 100 % |",
        f"| (jitted `planner.plan` alone) | {pm['plan']:.3f} | {pmin['plan']:.3f} | "
        f"{pcpu['plan']:.3f} | {100 * pcpu['plan'] / ccpu:.0f} % |",
        f"| (`planner.predict`, part of the rest) | {pm['predict']:.3f} | "
        f"{pmin['predict']:.3f} | {pcpu['predict']:.3f} | {100 * pcpu['predict'] / ccpu:.0f} % |",
        "",
        "What limits the speed:",
        "",
    ]
    L += [f"- {line}" for line in limits_text(prof)]
    return L
