"""Latency of the full VIMPPI control call ``get_control_output(x, t)``, against a baseline.

    python scripts/benchmark_controller.py                     # 4096 x 20 variational (+ euler)
    python scripts/benchmark_controller.py --all --baseline 8a2b697 --force   # -> results/...md
    python scripts/benchmark_controller.py --samples 1024 --integrator rk4 --json --no-write
    python scripts/benchmark_controller.py --samples 1024 --variant knots5=noise_knots=5

What is timed: one ``VIMPPIController`` per (samples, integrator), built from the
robot's config with ``samples=``, ``horizon=`` and ``integrator=`` overrides,
compiled by ``init()`` and warmed up, then each call of
``get_control_output(x, t)`` (NumPy state in, NumPy torque out: conversion,
dispatch and the jitted step) is timed with ``time.perf_counter`` (wall) and
``time.process_time`` (CPU time of the process, all threads). The states replay
a recorded swing-up (``../shared/reference/<robot>_ar_eapo_seed0_sim_swingup.csv.gz``
when present, else ``--states FILE``, else random states near the swing-up path)
and ``t`` advances by 0.002 s per call, as in the harness, so no disturbance is
detected and the plan shifts as in a real run.

The controllers alternate call by call (``--rounds R``: blocks of ``calls / R``
calls), the order rotating each round, so that load changes on this shared
machine hit all of them alike; ratios are medians of the paired per-round
ratios of the same run. A fixed NumPy workload (the *load probe*) is timed once
per round: its median says how loaded the machine was.

``--baseline REV`` (a git revision of this repository, extracted with ``git
archive`` into a temporary folder, or the path of a checkout) times the same
controllers of that code in the same run: each in a child process
(``scripts/benchmark_worker.py`` with the baseline first on ``PYTHONPATH``) that
takes its turn in the rotation, one call per request, so the baseline is
interleaved call by call too; its rows carry ``"code": "baseline"`` and each
current row its ``speedup_vs_baseline``. The current code's controllers then run in
child processes of their own as well (from this checkout), so that both sides of a
speed-up are timed the same way: in this process the same code measured 3-6 % faster
than in a child. ``--in-process`` keeps them here. ``--variant NAME=KEY=VALUE[,KEY=VALUE]``
adds rows of the current code with more overrides (e.g. ``noise_knots=5``).
``--cpu N`` runs every controller (current, variants, baseline) in a child process
confined to CPU ``N``, as ``taskset -c N`` would: XLA then runs one thread, and the
caller's, JAX's and XLA's threads hand the call over on one CPU (README, "One CPU, in
a control loop").

``--profile`` (on with ``--all``) breaks one call into jitted pieces of the
``Planner`` (noise sampling, rollout, cost, weighting/update, the rest of the
jitted step, Python/dispatch). The experiments behind the rollout's speed
(rollout forms, transcendental functions, other noise generators, XLA settings)
and what they concluded are in the manual (``docs/guides/performance.md``) and
``results/controller_experiments.md``.

``--json`` prints one JSON object on the last line: the first requested row's
``samples``, ``horizon``, ``integrator``, ``median_ms``, ``p99_ms``, ``hz`` at
the top level and every row under ``"rows"``, with ``"machine"``,
``"jax_version"``, ``"load_average"``, the targets, the profile and
``"upstream_references"``: upstream VIMPPI's latencies stored from other
machines, printed as references with their machines, never divided by this
run's times. The Markdown summary goes to ``--out`` (default
``results/benchmark_controller.md``); an existing file is kept unless
``--force`` (``--no-write`` writes nothing). A benchmark is not resumable by
design: its numbers are only comparable within one run.

The timing machinery (replay, baseline worker, interleaved measurement, profile) is
``vimppi_controller.benchmarking``; this script holds the targets, the report and the
command line.
"""

from __future__ import annotations

import argparse
import datetime as dt_
import json
import math
import os
import shlex
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import jax
import numpy as np

from vimppi_controller import compile_cache, integrators
from vimppi_controller.benchmarking import (
    BASELINE,
    CALL_DT,
    baseline_checkout,
    cell,
    describe_baseline,
    find_row,
    load_average,
    load_states,
    machine,
    measure,
    parse_variants,
    profile,
)
from vimppi_controller.errors import exit_on_input_error

REPO = Path(__file__).resolve().parents[1]
#: Where the recorded swing-ups live (``../shared/reference`` next to the checkout).
REFERENCE_DIR = REPO.parent / "shared" / "reference"
#: The full grid of ``--all``.
GRID_SAMPLES = (4096, 1024)
GRID_INTEGRATORS = tuple(integrators.INTEGRATORS)
#: Upstream VIMPPI's latency per call, stored references measured elsewhere (the
#: project's spec, sections 7 and 8) and never by this script: a ratio to this run's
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
DEFAULT_OUT = "results/benchmark_controller.md"

# ---------------------------------------------------------------------------
# Targets
# ---------------------------------------------------------------------------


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


def _yes(met: bool | None) -> str:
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


def _load_sentence(result: dict[str, Any], machine: dict[str, Any]) -> str:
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


def _cpu_sentence(parallelism: float | None) -> str:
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


def _code(row: dict[str, Any]) -> str:
    """The code column: current, a variant's name, or the baseline."""
    if row.get("code") == "baseline":
        return "baseline"
    return f"variant `{row['variant']}`" if row.get("variant") else "current"


def _baseline_sentence(settings: dict[str, Any]) -> str:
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
        _load_sentence(result, m),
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
        + _cpu_sentence(cpu_parallelism(result["rows"]))
        + " The ratio to `euler` (same sample count) is the "
        "median over the rounds of the paired ratio, robust to the load drifting, with its "
        "interquartile range; *CPU ratio* the same for CPU times. "
        + _baseline_sentence(s)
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
            f"| {r['samples']} | {r['horizon']} | `{r['integrator']}` | {_code(r)} | "
            f"{r['median_ms']:.2f} | {r['p99_ms']:.2f} | {r['hz']:.1f} | {r['p10_ms']:.2f} | "
            f"{r['cpu_ms']:.2f} | {r['cpu_hz']:.1f} | {cell(r.get('ratio_to_euler'))} | {iqr} | "
            f"{cell(r.get('cpu_ratio_to_euler'))} | {cell(r.get('speedup_vs_baseline'))} | "
            f"{sp_iqr} | {cell(r.get('cpu_speedup_vs_baseline'))} | {r['compile_s']:.1f} |"
        )
    bad = [r for r in result["rows"] if r["detections"] or r["invalid_plans"]]
    if bad:
        L += ["", "Note: some controllers detected disturbances or rejected plans during the run:"]
        L += [
            f"- {r['samples']} `{r['integrator']}` ({_code(r)}): {r['detections']} detections, "
            f"{r['invalid_plans']} invalid plans"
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
        f"| {t['target']} | {t['measured'] or '-'} | {_yes(t['met'])} | "
        f"{t.get('idle_estimate') or '-'} | "
        f"{_yes(t.get('idle_met')) if t.get('idle_estimate') else '-'} |"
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
        L += _profile_markdown(prof)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(L) + "\n")


def _profile_markdown(prof: dict[str, Any]) -> list[str]:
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


# ---------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--robot", default="pendubot", help="pendubot | acrobot")
    parser.add_argument(
        "--samples", type=int, nargs="+", default=None, help="K (default 4096; --all: 4096 1024)"
    )
    parser.add_argument("--horizon", type=int, default=20, help="H")
    parser.add_argument(
        "--integrator",
        nargs="+",
        default=None,
        help="integrator names (default variational; --all: every one); euler is always added",
    )
    parser.add_argument("--all", action="store_true", help="the full grid, with --profile")
    parser.add_argument(
        "--no-euler", action="store_true", help="no euler rows (and no ratio to euler)"
    )
    parser.add_argument("--calls", type=int, default=200, help="timed calls per controller")
    parser.add_argument("--warmup", type=int, default=20, help="untimed calls after init()")
    parser.add_argument(
        "--rounds",
        type=int,
        default=None,
        help="interleaved rounds (default: one per call, the controllers alternating call by call)",
    )
    parser.add_argument("--states", default=None, help="trajectory CSV to replay")
    parser.add_argument("--start-time", type=float, default=0.0, help="replay from this time [s]")
    parser.add_argument("--config", default=None, help="config file or name (default: robot's)")
    parser.add_argument(
        "--override", action="append", default=[], metavar="KEY=VALUE", help="config override"
    )
    prof = parser.add_mutually_exclusive_group()
    prof.add_argument("--profile", action="store_true", help="add the profile")
    prof.add_argument("--no-profile", action="store_true", help="no profile (even with --all)")
    parser.add_argument("--profile-samples", type=int, default=None, help="default: first K")
    parser.add_argument("--profile-integrator", default="variational")
    parser.add_argument("--repeats", type=int, default=40, help="profile repeats per piece")
    parser.add_argument(
        "--baseline",
        default=None,
        metavar="REV_OR_PATH",
        help="also time this code (a git revision of this repository, or a checkout's path) in "
        "child processes, interleaved call by call",
    )
    parser.add_argument(
        "--in-process",
        action="store_true",
        help="with --baseline: time the current code in this process (default: in a child "
        "process of its own, as the baseline, so that both are timed the same way)",
    )
    parser.add_argument(
        "--variant",
        action="append",
        default=[],
        metavar="NAME=KEY=VALUE[,KEY=VALUE]",
        help="extra rows of the current code with these overrides (repeatable)",
    )
    parser.add_argument(
        "--cpu",
        type=int,
        default=None,
        help="run every controller in a child process on this CPU only (XLA: one thread)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument("--out", default=DEFAULT_OUT, help="Markdown summary")
    parser.add_argument("--force", action="store_true", help="overwrite an existing --out")
    parser.add_argument("--no-write", action="store_true", help="write no Markdown")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    args = parser.parse_args(argv)
    if args.rounds is None:
        args.rounds = args.calls
    for name in ("calls", "warmup", "rounds", "repeats", "horizon"):
        value = getattr(args, name)
        if value < (0 if name == "warmup" else 1):
            parser.error(f"--{name.replace('_', '-')} must be positive, got {value}")
    if args.cpu is not None:
        if args.in_process:
            parser.error("--cpu runs the controllers in child processes: drop --in-process")
        if not hasattr(os, "sched_getaffinity"):
            parser.error("--cpu needs CPU affinity (Linux): run without it")
        allowed = sorted(os.sched_getaffinity(0))
        if args.cpu not in allowed:
            parser.error(f"--cpu {args.cpu}: this process may run on CPUs {allowed} only")
    if args.samples is None:
        args.samples = list(GRID_SAMPLES) if args.all else [4096]
    if any(k < 1 for k in args.samples):
        parser.error(f"--samples must be positive, got {args.samples}")
    if args.integrator is None:
        args.integrator = list(GRID_INTEGRATORS) if args.all else ["variational"]
    for name in [*args.integrator, args.profile_integrator]:
        try:
            integrators.check_integrator(name)
        except ValueError as err:
            parser.error(str(err))
    if args.profile_samples is None:
        args.profile_samples = args.samples[0]
    args.do_profile = (args.all or args.profile) and not args.no_profile
    try:
        args.variants = parse_variants(args.variant)
    except ValueError as err:
        parser.error(str(err))
    if not args.no_write and Path(args.out).exists() and not args.force:
        parser.error(
            f"{args.out} exists: pass --force to overwrite it, --out PATH to write elsewhere, "
            "or --no-write"
        )
    return args


def grid(args: argparse.Namespace) -> list[tuple[int, str]]:
    """``(samples, integrator)`` pairs to measure: euler first at each K (unless
    ``--no-euler``), then the rest."""
    names = [] if args.no_euler else [BASELINE]
    names += [n for n in dict.fromkeys(args.integrator) if n != BASELINE or args.no_euler]
    return [(k, n) for k in dict.fromkeys(args.samples) for n in names]


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    with exit_on_input_error("benchmark_controller.py"):
        return run(args, argv)


def run(args: argparse.Namespace, argv: Sequence[str] | None) -> int:
    """Measure, write and print what ``args`` ask for (``main`` after parsing)."""
    progress = not args.no_progress
    command = "python scripts/benchmark_controller.py " + shlex.join(
        list(argv) if argv is not None else sys.argv[1:]
    )
    load_start = load_average()
    info = machine(REPO)
    states, source = load_states(args.robot, args.states, args.start_time, REFERENCE_DIR)
    configs = grid(args)
    isolated = (args.baseline is not None or args.cpu is not None) and not args.in_process
    with baseline_checkout(args.baseline, REPO) as base:
        rows, probe = measure(
            configs,
            baseline=base,
            isolate=REPO if isolated else None,
            cpu=args.cpu,
            variants=args.variants,
            robot=args.robot,
            horizon=args.horizon,
            states=states,
            calls=args.calls,
            warmup=args.warmup,
            rounds=args.rounds,
            config=args.config,
            overrides=args.override,
            progress=progress,
        )
    prof = None
    if args.do_profile:
        prof = profile(
            robot=args.robot,
            samples=args.profile_samples,
            horizon=args.horizon,
            integrator=args.profile_integrator,
            states=states,
            repeats=args.repeats,
            warmup=args.warmup,
            config=args.config,
            overrides=args.override,
            progress=progress,
        )
    per_round = max(1, math.ceil(args.calls / args.rounds))
    primary = find_row(rows, args.samples[0], args.integrator[0]) or rows[0]
    result: dict[str, Any] = {
        **{
            k: primary[k] for k in ("samples", "horizon", "integrator", "median_ms", "p99_ms", "hz")
        },
        "rows": rows,
        "machine": info,
        "jax_version": jax.__version__,
        "numpy_version": np.__version__,
        "load_average": load_start,
        "load_average_end": load_average(),
        "load_probe": probe,
        "date": dt_.datetime.now(dt_.timezone.utc).isoformat(timespec="seconds"),
        "settings": {
            "command": command.strip(),
            "robot": args.robot,
            "states": source,
            "calls": per_round * args.rounds,
            "warmup": args.warmup,
            "rounds": args.rounds,
            "per_round": per_round,
            "call_dt": CALL_DT,
            "overrides": list(args.override),
            "config": args.config,
            "baseline": describe_baseline(args.baseline, REPO),
            "isolated": isolated,
            "cpu": args.cpu,
            "variants": {k: list(v) for k, v in args.variants.items()},
        },
        "targets": targets(rows),
        "upstream_references": [dict(r) for r in UPSTREAM_REFERENCES],
        "profile": prof,
    }
    if args.json:
        print(json.dumps(result), flush=True)
    if not args.no_write:
        write_markdown(Path(args.out), result)
    if not args.json:
        for r in rows:
            print(
                f"{r['samples']:>6} x {r['horizon']:<3} {r['integrator']:<13} {_code(r):<18} "
                f"median {r['median_ms']:8.2f} ms  p99 {r['p99_ms']:8.2f} ms  "
                f"{r['hz']:7.1f} Hz  ratio {cell(r.get('ratio_to_euler'))}  "
                f"speed-up vs baseline {cell(r.get('speedup_vs_baseline'))}"
            )
        for t in result["targets"]:
            print(f"target {t['target']}: {t['measured'] or '-'} ({_yes(t['met'])})")
        print(upstream_sentence())
        if not args.no_write:
            print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
