"""Robustness leaderboard runs (``robustness_v2``): store, execution, summaries and figures.

Layout of an output folder ``OUT`` (one sub-folder per robot)::

    OUT/<robot>/data/<label>/
        runs.jsonl               one line per finished run (fingerprint, success, final state)
        runs.csv                 the per-run table: criterion, parameter, value, repetition,
                                 success, final state (written with the summary)
        benchmark_results.pkl    the official ``benchmarker.res`` layout (``get_scores`` reads it)
        controller.json          what the runs were made with (options, resolved config)
    OUT/<robot>/summary.csv      controller,model,velocity_noise,...,overall (fractions)
    OUT/<robot>/summary.md       our rows beside the published ones, protocol, wall times
    OUT/<robot>/robustness_<criterion>.png   success (and cost) against the varied value

``label`` is the controller's registered name unless ``--label`` (or the
iros2024 policy, see ``runs.default_label``) names it otherwise. The store is
append-only and written by this process alone (workers return records), so an
interrupted suite resumes with the runs it lacks. A stored run is reused only
when its fingerprint (controller identity, run key and seed, protocol version,
code identity) equals the one the same command makes now; a run made by other
code is *stale* and recomputed only with ``force`` (or reused with
``accept_code_change``, which the summary notes).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import pickle
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from vimppi_controller.harness import robustness as rb
from vimppi_controller.leaderboard import pool
from vimppi_controller.leaderboard import runs as lb

#: Version of the protocol implementation (part of every fingerprint).
PROTOCOL_VERSION = "robustness_v2/1"
STORE_FILE = "runs.jsonl"
TABLE_FILE = "runs.csv"
PICKLE_FILE = "benchmark_results.pkl"
CONTROLLER_FILE = "controller.json"
SUMMARY_COLUMNS: tuple[str, ...] = ("controller", *rb.CRITERIA, "overall")

#: The published robustness_v2 leaderboards (SPEC section 9), fractions.
PUBLISHED: dict[str, dict[str, tuple[float, ...]]] = {
    "pendubot": {
        "AR-EAPO (iros2024 policy)": (0.876, 0.810, 1.0, 1.0, 0.810, 0.980, 0.913),
        "evolsac": (0.752, 0.571, 1.0, 1.0, 0.714, 0.680, 0.786),
        "History SAC": (0.681, 0.476, 1.0, 1.0, 1.0, 0.460, 0.770),
        "TVLQR": (0.629, 0.905, 1.0, 1.0, 0.429, 0.640, 0.767),
        "iLQR MPC stab.": (0.319, 0.905, 1.0, 1.0, 0.381, 0.440, 0.674),
        "mcpilco": (0.248, 0.762, 0.619, 0.952, 0.286, 0.820, 0.614),
        "iLQR Riccati": (0.052, 0.381, 0.095, 0.857, 0.143, 0.0, 0.255),
    },
    "acrobot": {
        "History SAC": (0.581, 0.238, 1.0, 1.0, 0.905, 0.780, 0.751),
        "AR-EAPO (iros2024 policy)": (0.676, 0.286, 1.0, 1.0, 0.762, 0.640, 0.727),
        "evolsac": (0.648, 0.238, 1.0, 1.0, 0.476, 0.760, 0.687),
        "TVLQR": (0.481, 0.190, 1.0, 0.952, 0.238, 0.780, 0.607),
        "iLQR MPC stab.": (0.067, 0.095, 0.905, 0.524, 0.048, 0.420, 0.343),
        "mcpilco": (0.090, 0.095, 0.190, 0.524, 0.048, 0.500, 0.241),
    },
}
#: Our row name -> the published row of the same controller.
PUBLISHED_MATCH: dict[str, str] = {"ar-eapo-iros2024": "AR-EAPO (iros2024 policy)"}
PUBLISHED_SOURCE = (
    "RealAIGym robustness_v2 leaderboard (published tables; VIMPPI has no published entry)"
)


@dataclass(frozen=True)
class SuiteController:
    """A controller of a suite: how it is built and the row name it gets."""

    spec: lb.ControllerSpec
    label: str


def data_dir(out: str | Path, robot: str, label: str) -> Path:
    return lb.robot_dir(out, robot) / lb.DATA_DIR / label


# ---------------------------------------------------------------------------
# Store
# ---------------------------------------------------------------------------


def read_store(folder: Path) -> dict[str, dict[str, Any]]:
    """``runs.jsonl`` -> key -> the last complete record (a torn last line is ignored)."""
    path = folder / STORE_FILE
    out: dict[str, dict[str, Any]] = {}
    if not path.is_file():
        return out
    with path.open() as f:
        for line in f:
            line = line.strip()
            if not line:
                continue
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue  # an interrupted write; the run is simply missing
            out[rec["key"]] = rec
    return out


def append_store(folder: Path, record: Mapping[str, Any]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    with (folder / STORE_FILE).open("a") as f:
        f.write(json.dumps(record, separators=(",", ":")) + "\n")
        f.flush()
        os.fsync(f.fileno())


def compact_store(folder: Path, keep: Mapping[str, Mapping[str, Any]]) -> None:
    """Rewrite ``runs.jsonl`` with exactly ``keep`` (after ``force`` replaced stale runs)."""
    tmp = folder / (STORE_FILE + ".tmp")
    with tmp.open("w") as f:
        for rec in sorted(keep.values(), key=_order):
            f.write(json.dumps(rec, separators=(",", ":")) + "\n")
    os.replace(tmp, folder / STORE_FILE)


def _order(rec: Mapping[str, Any]) -> tuple:
    return (
        rb.CRITERIA.index(rec["criterion"]),
        rec["parameter"],
        int(rec["index"]),
        int(rec["repetition"]),
    )


# ---------------------------------------------------------------------------
# Planning
# ---------------------------------------------------------------------------


def fingerprint(
    robot: str, controller: SuiteController, identity: Mapping[str, Any], run: rb.RobustnessRun
) -> tuple[str, dict[str, str]]:
    """``(fingerprint, {"config", "code"})`` of one run (see the module docstring)."""
    config_part = {
        "robot": robot,
        "controller": controller.spec.name,
        "identity": dict(identity),
        "overrides": list(controller.spec.overrides),
        "protocol": PROTOCOL_VERSION,
        "run": [run.criterion, run.parameter, run.index, run.value, run.repetition, run.seed],
    }
    parts = {
        "config": lb._sha256_json(config_part),
        "code": lb._sha256_json(dict(lb.code_identity())),
    }
    return lb._sha256_json(parts), parts


def stored_status(
    stored: Mapping[str, Any], fp: str, parts: Mapping[str, str], accept_code_change: bool
) -> str:
    """How a stored run's fingerprint compares with the command's: ``same``; ``other code``
    (the config matches and ``accept_code_change`` reuses it); else stale in ``code`` or
    ``config``. Shared by the robustness and performance stores."""
    if stored.get("fingerprint") == fp:
        return "same"
    same_config = (stored.get("fingerprint_parts") or {}).get("config") == parts["config"]
    if same_config and accept_code_change:
        return "other code"
    return "code" if same_config else "config"


@dataclass
class SuitePlan:
    """What a command must run, per (robot, controller label)."""

    todo: list[tuple[str, SuiteController, rb.RobustnessRun, str, dict[str, str]]] = field(
        default_factory=list
    )
    done: int = 0
    reused_other_code: int = 0
    stale: list[tuple[str, str, str]] = field(default_factory=list)


def plan_suite(
    out: str | Path,
    robot: str,
    controllers: Sequence[SuiteController],
    runs: Sequence[rb.RobustnessRun],
    *,
    force: bool = False,
    accept_code_change: bool = False,
    identities: dict[Any, dict[str, Any]] | None = None,
) -> SuitePlan:
    """Compare the wanted runs with the stores; build each controller once for its identity."""
    identities = identities if identities is not None else {}
    plan = SuitePlan()
    for ctrl in controllers:
        key = (robot, ctrl.spec)
        if key not in identities:
            identities[key] = lb.controller_identity(ctrl.spec.build(robot))
        stored = read_store(data_dir(out, robot, ctrl.label))
        for run in runs:
            fp, parts = fingerprint(robot, ctrl, identities[key], run)
            rec = stored.get(run.key)
            if rec is None:
                plan.todo.append((robot, ctrl, run, fp, parts))
                continue
            status = stored_status(rec, fp, parts, accept_code_change)
            if status in ("same", "other code"):
                plan.done += 1
                plan.reused_other_code += status == "other code"
            else:
                plan.stale.append((f"{robot}/{ctrl.label}/{run.key}", status, fp))
                if force:
                    plan.todo.append((robot, ctrl, run, fp, parts))
    return plan


# ---------------------------------------------------------------------------
# Running
# ---------------------------------------------------------------------------

_CACHE: dict[Any, Any] = {}


def _controller(robot: str, spec: lb.ControllerSpec) -> Any:
    """The process's controller for ``(robot, spec)``: built and compiled once, then reused."""
    key = (robot, spec)
    if key not in _CACHE:
        ctrl = spec.build(robot)
        ctrl.init()
        _CACHE[key] = ctrl
    return _CACHE[key]


def execute(
    robot: str,
    ctrl: SuiteController,
    run: rb.RobustnessRun,
    fp: str,
    parts: Mapping[str, str],
) -> dict[str, Any]:
    """One run in this process -> the record to store."""
    controller = _controller(robot, ctrl.spec)
    cpu0 = time.process_time()
    result = rb.run_robustness(controller, robot, run)
    rec = result.record()
    rec.update(
        robot=robot,
        controller=ctrl.spec.name,
        label=ctrl.label,
        fingerprint=fp,
        fingerprint_parts=dict(parts),
        cpu_s=round(time.process_time() - cpu0, 4),
        finished_utc=datetime.now(timezone.utc).isoformat(timespec="seconds"),
        pid=os.getpid(),
    )
    return rec


def write_controller_file(out: str | Path, robot: str, ctrl: SuiteController) -> Path:
    """``controller.json``: the options and resolved config the runs are made with."""
    folder = data_dir(out, robot, ctrl.label)
    folder.mkdir(parents=True, exist_ok=True)
    built = ctrl.spec.build(robot)
    info = {
        "label": ctrl.label,
        "controller": ctrl.spec.name,
        "options": {
            "config": ctrl.spec.config,
            "overrides": list(ctrl.spec.overrides),
            "policy": ctrl.spec.policy,
        },
        "resolved": lb._resolved_summary(lb.resolved_config(built)),
        "resolved_config": lb.resolved_config(built),
        "code": {**lb.code_identity(), "git": lb.git_state()},
        "machine": lb.machine_info(),
        "protocol": PROTOCOL_VERSION,
    }
    path = folder / CONTROLLER_FILE
    path.write_text(json.dumps(info, indent=1, default=str) + "\n")
    return path


@dataclass
class SuiteReport:
    done: int = 0
    failures: list[tuple[str, str]] = field(default_factory=list)
    wall_s: float = 0.0


def run_suite(
    out: str | Path,
    plan: SuitePlan,
    *,
    workers: int = 1,
    worker_env: Mapping[str, str] | None = None,
    progress: bool = True,
    on_done: Callable[[dict[str, Any]], None] | None = None,
) -> SuiteReport:
    """Run ``plan.todo`` (a tqdm bar over runs with the success rate so far) and store each run.

    ``workers > 1`` uses a ``spawn`` pool whose processes each build and compile
    a controller once and reuse it (``reset()`` + ``init()`` before every run).
    A failing run is reported and left missing, so the next command retries it.
    Runs replaced under ``force`` are rewritten into a compact store at the end.
    """
    from tqdm.auto import tqdm

    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    report = SuiteReport()
    todo = sorted(plan.todo, key=lambda item: (item[0], item[1].label))
    if not todo:
        return report
    stale = {name for name, _, _ in plan.stale}
    replaced = {(r, c.label) for r, c, run, _, _ in todo if f"{r}/{c.label}/{run.key}" in stale}
    bar = tqdm(total=len(todo), desc="robustness runs", unit="run", disable=not progress)
    ok = 0
    wall0 = time.perf_counter()

    def finished(rec: dict[str, Any]) -> None:
        nonlocal ok
        append_store(data_dir(out, rec["robot"], rec["label"]), rec)
        report.done += 1
        ok += bool(rec["success"])
        bar.set_postfix_str(
            f"{rec['label']} {rec['criterion']}: {ok}/{report.done} succeeded", refresh=False
        )
        bar.update()
        if on_done is not None:
            on_done(rec)

    try:
        outcomes = (
            pool.run_inline(execute, todo)
            if workers == 1
            else pool.run_unordered(execute, todo, workers=min(workers, len(todo)), env=worker_env)
        )
        with contextlib.closing(outcomes):  # an interruption here, too, stops the pool now
            for (robot, ctrl, run, *_), rec, err in outcomes:
                if err is not None:
                    report.failures.append((f"{robot}/{ctrl.label}/{run.key}", repr(err)))
                    bar.update()
                    continue
                finished(rec)
    finally:
        report.wall_s = time.perf_counter() - wall0
        bar.close()
        for robot, label in replaced:
            folder = data_dir(out, robot, label)
            compact_store(folder, read_store(folder))
    return report


# ---------------------------------------------------------------------------
# Summaries
# ---------------------------------------------------------------------------


def discover_labels(robot_dir: Path) -> list[str]:
    folder = robot_dir / lb.DATA_DIR
    if not folder.is_dir():
        return []
    return sorted(p.name for p in folder.iterdir() if (p / STORE_FILE).is_file())


def suite_scores(records: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Per criterion ``{score, passed, counted, runs}`` and ``overall`` (all six present)."""
    out: dict[str, Any] = {}
    for crit in rb.CRITERIA:
        recs = [r for r in records if r["criterion"] == crit]
        if not recs:
            continue
        score, passed, counted = rb.criterion_score(crit, recs)
        out[crit] = {"score": score, "passed": passed, "counted": counted, "runs": len(recs)}
    present = [c for c in rb.CRITERIA if c in out]
    out["overall"] = (
        float(np.mean([out[c]["score"] for c in rb.CRITERIA]))
        if len(present) == len(rb.CRITERIA)
        else None
    )
    return out


def complete(records: Sequence[Mapping[str, Any]], robot: str) -> dict[str, str | None]:
    """Per criterion: ``"full"`` (all official runs stored), ``"quick"`` (the ``--quick``
    subset stored) or ``None`` (runs missing)."""
    have = {r["key"] for r in records}
    out: dict[str, str | None] = {}
    for kind, quick in (("full", False), ("quick", True)):
        for run in rb.protocol_runs(robot, quick=quick):
            out.setdefault(f"{kind}:{run.criterion}", True)
            if run.key not in have:
                out[f"{kind}:{run.criterion}"] = False
    return {
        c: "full" if out[f"full:{c}"] else ("quick" if out[f"quick:{c}"] else None)
        for c in rb.CRITERIA
    }


def write_run_table(folder: Path, records: Sequence[Mapping[str, Any]]) -> Path:
    """``runs.csv``: one row per run (criterion, parameter, value, repetition, success, state)."""
    import csv

    path = folder / TABLE_FILE
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(
            ["criterion", "parameter", "index", "value", "repetition", "seed", "success",
             "q1_final", "q2_final", "dq1_final", "dq2_final", "free_cost", "wall_s"]
        )  # fmt: skip
        for r in sorted(records, key=_order):
            w.writerow(
                [r["criterion"], r["parameter"], r["index"], repr(float(r["value"])),
                 r["repetition"], "" if r["seed"] is None else r["seed"], int(r["success"]),
                 *(repr(float(v)) for v in r["x_final"]),
                 "" if r["free_cost"] is None else repr(float(r["free_cost"])), r["wall_s"]]
            )  # fmt: skip
    return path


def write_official_pickle(folder: Path, records: Sequence[Mapping[str, Any]]) -> Path:
    """``benchmark_results.pkl`` in the official layout (plain lists, dicts and floats)."""
    path = folder / PICKLE_FILE
    with path.open("wb") as f:
        pickle.dump(rb.official_results(records), f, protocol=4)
    return path


def _fmt(v: float | None, digits: int = 3) -> str:
    return "" if v is None else f"{v:.{digits}f}"


def write_summary(
    robot_dir: Path,
    robot: str,
    labels: Sequence[str] | None = None,
    *,
    plots: bool = True,
    notes: Sequence[str] = (),
) -> dict[str, Path]:
    """``summary.csv``/``summary.md``/``summary.json``, the per-run tables and the figures.

    Everything is computed from the stores; a criterion with missing runs is
    left empty in ``summary.csv`` (and marked incomplete in ``summary.md``), so
    a half-finished suite never shows as a score.
    """
    labels = list(labels) if labels is not None else discover_labels(robot_dir)
    rows: list[dict[str, Any]] = []
    per: dict[str, list[dict[str, Any]]] = {}
    for label in labels:
        folder = robot_dir / lb.DATA_DIR / label
        records = list(read_store(folder).values())
        if not records:
            continue
        per[label] = records
        write_run_table(folder, records)
        write_official_pickle(folder, records)
        full = complete(records, robot)
        scores = suite_scores([r for r in records if full[r["criterion"]] is not None])
        info_path = folder / CONTROLLER_FILE
        info = json.loads(info_path.read_text()) if info_path.is_file() else {}
        rows.append(
            {
                "controller": label,
                "scores": scores,
                "complete": full,
                "runs": len(records),
                "run_wall_s": float(sum(r["wall_s"] for r in records)),
                "run_cpu_s": float(sum(r.get("cpu_s", 0.0) for r in records)),
                "records": records,
                "resolved": info.get("resolved", {}),
                "machine": info.get("machine", {}),
                "partial": {
                    c: rb.criterion_score(c, [r for r in records if r["criterion"] == c])
                    for c in rb.CRITERIA
                    if full[c] is None and any(r["criterion"] == c for r in records)
                },
            }
        )
    robot_dir.mkdir(parents=True, exist_ok=True)
    files: dict[str, Path] = {}
    csv_path = robot_dir / "summary.csv"
    lines = [",".join(SUMMARY_COLUMNS)]
    for row in rows:
        s = row["scores"]
        cells = [row["controller"]]
        cells += [_fmt(s[c]["score"], 6) if c in s else "" for c in rb.CRITERIA]
        cells.append(_fmt(s["overall"], 6))
        lines.append(",".join(cells))
    csv_path.write_text("\n".join(lines) + "\n")
    files["csv"] = csv_path
    json_path = robot_dir / "summary.json"
    public = [{k: v for k, v in row.items() if k != "records"} for row in rows]
    json_path.write_text(json.dumps({"robot": robot, "rows": public}, indent=1, default=str) + "\n")
    files["json"] = json_path
    md_path = robot_dir / "summary.md"
    md_path.write_text(_markdown(robot, rows, notes))
    files["md"] = md_path
    if plots and per:
        files.update(write_figures(robot_dir, robot, per))
    return files


def _markdown(robot: str, rows: Sequence[Mapping[str, Any]], notes: Sequence[str]) -> str:
    head = "| controller | " + " | ".join(rb.CRITERIA) + " | overall |"
    sep = "|---|" + "---:|" * (len(rb.CRITERIA) + 1)
    out = [
        f"# robustness_v2: {robot}",
        "",
        "RealAIGym robustness leaderboard (v2) in this project's faithful harness: 10 s from "
        "rest, RK4 at 0.002 s, success = final state within [0.35, 0.35, 1.0, 1.0] of upright "
        "(angles wrapped); 722 runs per controller (SPEC section 9). Percent of runs (model, "
        "step response, delay, perturbations) or of values (noise: more than half of 10 "
        "repetitions) that succeed; overall = mean of the six. Random criteria are seeded "
        "(base seed 0); the published rows come from unseeded official runs.",
        "",
        "## Our runs",
        "",
        head,
        sep,
    ]
    for row in rows:
        s = row["scores"]
        cells = []
        for c in rb.CRITERIA:
            if c in s:
                quick = " quick" if row["complete"][c] == "quick" else ""
                cells.append(
                    f"{100 * s[c]['score']:.1f} ({s[c]['passed']}/{s[c]['counted']}{quick})"
                )
            elif c in row["partial"]:
                _sc, p, n = row["partial"][c]
                cells.append(f"incomplete: {p}/{n} so far")
            else:
                cells.append("not run")
        overall = s.get("overall")
        out.append(
            f"| {row['controller']} | " + " | ".join(cells) + f" | "
            f"{'**' + format(overall, '.3f') + '**' if overall is not None else ''} |"
        )
    out += ["", "## Published (percent; overall score)", "", head, sep]
    for name, vals in PUBLISHED.get(robot, {}).items():
        cells = [f"{100 * v:.1f}" for v in vals[:-1]]
        out.append(f"| {name} | " + " | ".join(cells) + f" | {vals[-1]:.3f} |")
    out += ["", f"Source: {PUBLISHED_SOURCE}.", ""]
    out += _against_published(robot, rows)
    out += _failure_kinds(rows)
    out += ["## Settings and wall time", ""]
    out.append(
        "| controller | settings | runs | run wall time [min] | per run [s] | CPU time [min] |"
    )
    out.append("|---|---|---:|---:|---:|---:|")
    for row in rows:
        res = row.get("resolved") or {}
        settings = ", ".join(f"{k} {v}" for k, v in res.items() if v is not None) or "-"
        n = row["runs"]
        out.append(
            f"| {row['controller']} | {settings} | {n} | {row['run_wall_s'] / 60:.1f} | "
            f"{row['run_wall_s'] / max(1, n):.2f} | {row['run_cpu_s'] / 60:.1f} |"
        )
    out += [
        "",
        "Machine: "
        + (
            "; ".join(
                sorted(
                    {
                        f"{r['machine'].get('cpu')}, {r['machine'].get('cores')} cores"
                        for r in rows
                        if r.get("machine")
                    }
                )
            )
            or "not recorded"
        )
        + ". Wall time is the sum of the simulation loops of the runs, CPU time the sum of their "
        "process CPU time (each run on one single-threaded worker process; several workers "
        "run in parallel, so a suite on 2 workers takes about half the summed time; on a "
        "loaded machine the wall time exceeds the CPU time).",
    ]
    if notes:
        out += ["", "## Notes", ""] + [f"- {n}" for n in notes]
    out += [
        "",
        "Per-run tables: `data/<controller>/runs.csv`; the official layout: "
        "`data/<controller>/benchmark_results.pkl` (`double_pendulum.analysis."
        'benchmark_scores.get_scores("data/<controller>", "benchmark_results.pkl")`).',
        "",
    ]
    return "\n".join(out)


def failure_kind(record: Mapping[str, Any]) -> str | None:
    """Why a run failed: ``moving`` (both angles within eps of upright, a velocity not),
    ``off`` (an angle outside eps: fallen or never up); ``None`` for a success."""
    if record["success"]:
        return None
    w = rb.wrap_angles_top(record["x_final"])
    upright = abs(w[0] - rb.GOAL[0]) < rb.EPS[0] and abs(w[1] - rb.GOAL[1]) < rb.EPS[1]
    return "moving" if upright else "off"


def _failure_kinds(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """Per controller and criterion: failed runs upright but moving, or off the goal."""
    out = [
        "## Why runs fail",
        "",
        "Failed runs by their final state: *moving* = both angles within eps of upright but a "
        "velocity of 1 rad/s or more (balancing, not settled), *off* = an angle outside eps "
        "(fallen, or never swung up).",
        "",
        "| controller | " + " | ".join(rb.CRITERIA) + " |",
        "|---|" + "---:|" * len(rb.CRITERIA),
    ]
    for row in rows:
        cells = []
        for c in rb.CRITERIA:
            recs = [r for r in row["records"] if r["criterion"] == c]
            kinds = [failure_kind(r) for r in recs]
            moving, off = kinds.count("moving"), kinds.count("off")
            cells.append(f"{moving} moving, {off} off of {len(recs)}" if recs else "-")
        out.append(f"| {row['controller']} | " + " | ".join(cells) + " |")
    return [*out, ""]


def two_proportion_z(p1: float, p2: float, n1: int, n2: int) -> float | None:
    """``(p1 - p2) / se`` with the unpooled standard error; ``None`` when it is zero."""
    se = math.sqrt(p1 * (1 - p1) / n1 + p2 * (1 - p2) / n2)
    return (p1 - p2) / se if se > 0 else None


def _against_published(robot: str, rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """Per criterion: ours, published, difference and its z (sampling error of both)."""
    out: list[str] = []
    for row in rows:
        name = PUBLISHED_MATCH.get(row["controller"])
        if name is None or name not in PUBLISHED.get(robot, {}):
            continue
        pub = dict(zip(rb.CRITERIA, PUBLISHED[robot][name], strict=False))
        out += [
            f"### {row['controller']} against the published {name} row",
            "",
            "The random criteria cannot match draw for draw (the official runs are unseeded). "
            "Both fractions are estimates from n values (noise: 21) or runs (perturbations: "
            "50); z is their difference over the unpooled standard error of the two "
            "(|z| < 2: within sampling error). The deterministic criteria must match exactly.",
            "",
            "| criterion | ours | published | difference | z |",
            "|---|---:|---:|---:|---:|",
        ]
        for c in rb.CRITERIA:
            sc = row["scores"].get(c)
            if sc is None or row["complete"].get(c) != "full":
                continue
            n = sc["counted"]
            z = two_proportion_z(sc["score"], pub[c], n, n)
            out.append(
                f"| {c} | {100 * sc['score']:.1f} | {100 * pub[c]:.1f} | "
                f"{100 * (sc['score'] - pub[c]):+.1f} | {'-' if z is None else f'{z:+.2f}'} |"
            )
        out.append("")
    return out


def _by_value(records: Sequence[Mapping[str, Any]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    values: dict[int, list[Mapping[str, Any]]] = {}
    for r in records:
        values.setdefault(int(r["index"]), []).append(r)
    idx = sorted(values)
    v = np.array([values[i][0]["value"] for i in idx])
    succ = np.array([np.mean([bool(r["success"]) for r in values[i]]) for i in idx])
    cost = np.array(
        [
            np.median([r["free_cost"] if r["free_cost"] is not None else np.inf for r in values[i]])
            for i in idx
        ]
    )
    return v, succ, cost


def write_figures(
    robot_dir: Path, robot: str, per: Mapping[str, Sequence[Mapping[str, Any]]]
) -> dict[str, Path]:
    """Success (top) and cost (bottom, log) against each varied value, one curve per controller.

    Like the official ``benchmark_plot.py``: one figure per criterion; the
    model criterion has one column per parameter; perturbations show the
    success rate per controller.
    """
    import matplotlib.pyplot as plt

    files: dict[str, Path] = {}
    labels = list(per)
    colors = {lab: plt.cm.tab10(i % 10) for i, lab in enumerate(labels)}
    for crit in rb.CRITERIA:
        have = {lab: [r for r in recs if r["criterion"] == crit] for lab, recs in per.items()}
        have = {lab: recs for lab, recs in have.items() if recs}
        if not have:
            continue
        if crit == "perturbations":
            fig, ax = plt.subplots(figsize=(max(4.0, 1.2 * len(have) + 2), 3.2))
            names = list(have)
            rates = [np.mean([bool(r["success"]) for r in have[n]]) for n in names]
            ax.bar(range(len(names)), rates, color=[colors[n] for n in names])
            ax.set_xticks(range(len(names)), names, rotation=20, ha="right")
            ax.set_ylim(0, 1.05)
            ax.set_ylabel("success rate")
            ax.set_title(f"{robot}: random torque pulses ({len(next(iter(have.values())))} runs)")
        else:
            params = (
                list(rb.MODEL_PARAMETERS)
                if crit == "model"
                else [have[next(iter(have))][0]["parameter"]]
            )
            fig, axes = plt.subplots(
                2, len(params), figsize=(max(4.5, 2.4 * len(params)), 4.6), squeeze=False,
                sharex="col",
            )  # fmt: skip
            for j, par in enumerate(params):
                for lab, recs in have.items():
                    sel = [r for r in recs if r["parameter"] == par]
                    if not sel:
                        continue
                    v, succ, cost = _by_value(sel)
                    axes[0, j].plot(v, succ, "o-", ms=3, color=colors[lab], label=lab)
                    axes[1, j].semilogy(v, cost, "o-", ms=3, color=colors[lab])
                axes[0, j].set_ylim(-0.05, 1.05)
                axes[0, j].set_title(par, fontsize=9)
                axes[1, j].set_xlabel(par, fontsize=8)
                axes[0, j].tick_params(labelsize=7)
                axes[1, j].tick_params(labelsize=7)
            axes[0, 0].set_ylabel("success")
            axes[1, 0].set_ylabel("cost (median)")
            axes[0, 0].legend(fontsize=7, loc="lower left")
            fig.suptitle(f"{robot}: {crit.replace('_', ' ')}", fontsize=10)
        fig.tight_layout()
        path = robot_dir / f"robustness_{crit}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        files[f"plot_{crit}"] = path
    return files
