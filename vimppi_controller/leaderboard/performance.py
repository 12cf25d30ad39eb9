"""Performance leaderboard runs (``simulation_v2``): store, execution and summaries.

Layout of an output folder ``OUT``::

    OUT/<robot>/data/<label>/
        sim_swingup.csv (.gz)    the official trajectory file (5000 rows); the .gz is committed
        scores.json              the v2 criteria and RealAI score, the run's settings
        leaderboard_entry.csv    the official ``leaderboard_scores`` row for this controller
        run.json                 fingerprint, code, machine, timings
        vimppi_config.yaml | ar_eapo_controller.yaml   the resolved controller config
    OUT/<robot>/summary.csv      controller,swingup_time,energy,tau_cost,tau_smoothness,
                                 velocity_cost,realai_score
    OUT/<robot>/summary.md       our rows beside the published ones
    OUT/<robot>/performance.png  the criteria per controller; timeseries_<label>.png

A run folder appears only once complete (written under a temporary name, then
renamed). It is reused when its fingerprint matches the command's, refused as
stale otherwise (``force`` recomputes, ``accept_code_change`` reuses a run whose
config matches).
"""

from __future__ import annotations

import gzip
import json
import os
import shutil
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from vimppi_controller.harness import performance as pf
from vimppi_controller.leaderboard import runs as lb
from vimppi_controller.leaderboard.robustness import SuiteController, data_dir, stored_status

PROTOCOL_VERSION = "simulation_v2/1"
SUMMARY_COLUMNS: tuple[str, ...] = ("controller", *pf.CRITERIA, "realai_score")
#: Published simulation_v2 RealAI scores (SPEC section 9).
PUBLISHED: dict[str, dict[str, float]] = {
    "pendubot": {
        "History SAC": 0.682,
        "AR-EAPO (iros2024 policy)": 0.659,
        "evolsac": 0.596,
        "iLQR Riccati": 0.536,
        "TVLQR": 0.526,
        "mcpilco": 0.48,
    },
    "acrobot": {
        "History SAC": 0.655,
        "AR-EAPO (iros2024 policy)": 0.633,
        "evolsac": 0.524,
        "TVLQR": 0.504,
        "iLQR Riccati": 0.396,
        "mcpilco": 0.316,
    },
}


def fingerprint(
    robot: str, ctrl: SuiteController, identity: Mapping[str, Any]
) -> tuple[str, dict[str, str]]:
    config_part = {
        "robot": robot,
        "controller": ctrl.spec.name,
        "identity": dict(identity),
        "overrides": list(ctrl.spec.overrides),
        "protocol": PROTOCOL_VERSION,
    }
    parts = {
        "config": lb._sha256_json(config_part),
        "code": lb._sha256_json(dict(lb.code_identity())),
    }
    return lb._sha256_json(parts), parts


@dataclass
class PerformancePlan:
    todo: list[tuple[str, SuiteController, str, dict[str, str]]] = field(default_factory=list)
    done: int = 0
    reused_other_code: int = 0
    stale: list[tuple[str, str]] = field(default_factory=list)


def plan(
    out: str | Path,
    robot: str,
    controllers: Sequence[SuiteController],
    *,
    force: bool = False,
    accept_code_change: bool = False,
) -> PerformancePlan:
    result = PerformancePlan()
    for ctrl in controllers:
        fp, parts = fingerprint(robot, ctrl, lb.controller_identity(ctrl.spec.build(robot)))
        run_file = data_dir(out, robot, ctrl.label) / lb.RUN_FILE
        if not run_file.is_file():
            result.todo.append((robot, ctrl, fp, parts))
            continue
        status = stored_status(json.loads(run_file.read_text()), fp, parts, accept_code_change)
        if status in ("same", "other code"):
            result.done += 1
            result.reused_other_code += status == "other code"
        else:
            result.stale.append((f"{robot}/{ctrl.label}", status))
            if force:
                result.todo.append((robot, ctrl, fp, parts))
    return result


def execute(
    out: str | Path, robot: str, ctrl: SuiteController, fp: str, parts: Mapping[str, str]
) -> dict[str, Any]:
    """Run one controller's swing-up and store its folder; return the scores."""
    from vimppi_controller.harness.trajectory import write_csv, write_scores_json

    final = data_dir(out, robot, ctrl.label)
    tmp = final.parent / f".{final.name}.tmp-{os.getpid()}"
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    wall0 = time.perf_counter()
    controller = ctrl.spec.build(robot)
    controller.init()
    compile_s = time.perf_counter() - wall0
    cpu0 = time.process_time()
    res, scores = pf.run_performance(controller, robot)
    episode_cpu_s = time.process_time() - cpu0
    csv_path = write_csv(tmp / lb.CSV_FILE, res.T, res.X, res.U)
    with csv_path.open("rb") as src, gzip.open(tmp / (lb.CSV_FILE + ".gz"), "wb", 9) as dst:
        shutil.copyfileobj(src, dst)
    record = {
        "controller": ctrl.spec.name,
        "label": ctrl.label,
        "robot": robot,
        "protocol": PROTOCOL_VERSION,
        "options": {
            "config": ctrl.spec.config,
            "overrides": list(ctrl.spec.overrides),
            "policy": ctrl.spec.policy,
        },
        **scores,
    }
    write_scores_json(tmp / lb.SCORES_FILE, record)
    (tmp / "leaderboard_entry.csv").write_text(
        pf.ENTRY_HEADER
        + "\n"
        + pf.entry_row(ctrl.label, f"{ctrl.spec.name} (vimppi project)", "vimppi", scores)
        + "\n",
        encoding="utf-8",
    )
    controller.save(tmp)
    run = {
        "fingerprint": fp,
        "fingerprint_parts": dict(parts),
        "resolved": lb._resolved_summary(lb.resolved_config(controller)),
        "code": {**lb.code_identity(), "git": lb.git_state()},
        "machine": lb.machine_info(),
        "started_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "compile_s": compile_s,
        "episode_wall_s": res.wall_s,
        "episode_cpu_s": episode_cpu_s,
        "steps": len(res.U),
    }
    (tmp / lb.RUN_FILE).write_text(json.dumps(run, indent=1, default=str) + "\n")
    if final.exists():
        shutil.rmtree(final)
    os.replace(tmp, final)
    return {**record, "episode_cpu_s": episode_cpu_s}


def write_summary(
    robot_dir: Path,
    robot: str,
    labels: Sequence[str] | None = None,
    *,
    plots: bool = True,
    notes: Sequence[str] = (),
) -> dict[str, Path]:
    """``summary.csv``/``summary.md``/``summary.json`` and figures from the stored runs."""
    folder = robot_dir / lb.DATA_DIR
    if labels is None:
        labels = sorted(p.name for p in folder.glob("*") if (p / lb.RUN_FILE).is_file())
    rows = []
    for label in labels:
        path = folder / label / lb.SCORES_FILE
        if (folder / label / lb.RUN_FILE).is_file() and path.is_file():
            rows.append(json.loads(path.read_text()))
    rows.sort(key=lambda r: -r["realai_score"])
    robot_dir.mkdir(parents=True, exist_ok=True)
    files: dict[str, Path] = {}
    lines = [",".join(SUMMARY_COLUMNS)]
    for r in rows:
        lines.append(
            ",".join(
                [r["label"], *(f"{r[c]:.6g}" for c in pf.CRITERIA), f"{r['realai_score']:.6f}"]
            )
        )
    files["csv"] = robot_dir / "summary.csv"
    files["csv"].write_text("\n".join(lines) + "\n")
    files["json"] = robot_dir / "summary.json"
    files["json"].write_text(json.dumps({"robot": robot, "rows": rows}, indent=1) + "\n")
    md = [
        f"# simulation_v2 (performance): {robot}",
        "",
        "RealAIGym performance leaderboard (v2) in this project's faithful harness: a 10 s "
        "swing-up from rest, RK4 at 0.002 s, nominal model, no disturbances; RealAI score v2 "
        "= success (1 - mean_i tanh(pi c_i / n_i)) with n = (20 s, 60 J, 20, 0.1, 400) "
        "(SPEC section 9). The numbers are those of the official scorer on our "
        "`sim_swingup.csv` (same rounding).",
        "",
        "| controller | swing-up | swing-up time [s] | energy [J] | torque cost | "
        "torque smoothness [Nm] | velocity cost | RealAI score |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        md.append(
            f"| {r['label']} | {r['success']}/1 | {round(r['swingup_time'], 2)} | "
            f"{round(r['energy'], 2)} | {round(r['tau_cost'], 2)} | "
            f"{round(r['tau_smoothness'], 3)} | {round(r['velocity_cost'], 2)} | "
            f"**{round(r['realai_score'], 3)}** |"
        )
    md += _balance_table(robot_dir, rows)
    md += [
        "",
        "Published RealAI scores (simulation_v2 leaderboard):",
        "",
        "| controller | RealAI score |",
        "|---|---:|",
    ]
    md += [f"| {k} | {v:.3f} |" for k, v in PUBLISHED.get(robot, {}).items()]
    if notes:
        md += ["", "Notes:", ""] + [f"- {n}" for n in notes]
    md += [
        "",
        "Per run: `data/<controller>/sim_swingup.csv(.gz)` (official format), "
        "`scores.json`, `leaderboard_entry.csv` (the official scorer's row).",
        "",
    ]
    files["md"] = robot_dir / "summary.md"
    files["md"].write_text("\n".join(md))
    if plots and rows:
        files.update(_figures(robot_dir, robot, rows))
    return files


def _balance_table(robot_dir: Path, rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """Velocity and torque spread over seconds 5-10 of each stored run (balancing only)."""
    from vimppi_controller.harness.scoring import balance_spread
    from vimppi_controller.harness.trajectory import read_csv

    out = [
        "",
        "Balancing, seconds 5-10 of the same runs (all controllers are up by then): a calm "
        "controller holds the velocities near 0 with little torque.",
        "",
        "| controller | max abs dq1 [rad/s] | max abs dq2 [rad/s] | torque std [Nm] |",
        "|---|---:|---:|---:|",
    ]
    for r in rows:
        folder = robot_dir / lb.DATA_DIR / r["label"]
        src = next((f for f in (folder / lb.CSV_FILE, folder / (lb.CSV_FILE + ".gz"))
                    if f.is_file()), None)  # fmt: skip
        if src is None:
            continue
        traj = read_csv(src)
        b = balance_spread(traj.T, traj.X, traj.U, 5.0)
        out.append(
            f"| {r['label']} | {b['max_abs_dq1']:.3f} | {b['max_abs_dq2']:.3f} | "
            f"{b['torque_std_nm']:.3f} |"
        )
    return out


def _figures(robot_dir: Path, robot: str, rows: Sequence[Mapping[str, Any]]) -> dict[str, Path]:
    import matplotlib.pyplot as plt

    from vimppi_controller import model as m
    from vimppi_controller.harness import plots
    from vimppi_controller.harness.trajectory import read_csv

    files: dict[str, Path] = {}
    names = [r["label"] for r in rows]
    fig, axes = plt.subplots(1, len(pf.CRITERIA) + 1, figsize=(14, 3.0))
    for ax, key in zip(axes, [*pf.CRITERIA, "realai_score"], strict=True):
        ax.bar(
            range(len(rows)),
            [r[key] for r in rows],
            color=[plt.cm.tab10(i % 10) for i in range(len(rows))],
        )
        ax.set_title(key.replace("_", " "), fontsize=9)
        ax.set_xticks(range(len(rows)), names, rotation=30, ha="right", fontsize=7)
        ax.tick_params(axis="y", labelsize=7)
    fig.suptitle(f"{robot}: simulation_v2 criteria", fontsize=10)
    fig.tight_layout()
    files["plot"] = robot_dir / "performance.png"
    fig.savefig(files["plot"], dpi=90)
    plt.close(fig)
    for r in rows:
        folder = robot_dir / lb.DATA_DIR / r["label"]
        src = folder / lb.CSV_FILE
        src = src if src.is_file() else folder / (lb.CSV_FILE + ".gz")
        if not src.is_file():
            continue
        traj = read_csv(src)
        path = robot_dir / f"timeseries_{r['label']}.png"
        plots.plot_timeseries(
            traj.T,
            traj.X,
            traj.U,
            m.make_params(robot),
            [],
            f"{robot} {r['label']}: RealAI {r['realai_score']:.3f}",
            path,
        )
        files[f"timeseries_{r['label']}"] = path
    return files
