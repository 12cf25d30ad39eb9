"""Scores of one controller configuration on one seed, through the leaderboards' run stores.

``simulation_v3``
    One simulation-stage run of ``t_final`` seconds with the seed's perturbation
    schedule (and MPPI noise), scored by its uptime [s].
``robustness_v2``
    The robustness suite's runs of ``criteria`` (the ``--quick`` subset unless
    ``full``) with the seed as the random criteria's base seed and as ``mppi.seed``,
    scored by the mean of the criteria's success fractions.
``performance_v2``
    The 10 s swing-up with the seed as ``mppi.seed``, scored by the RealAI score.

Every objective is maximised. Runs are stored under ``STORE/<config hash>/`` in the
leaderboards' layouts with their fingerprints, so a trial that samples a
configuration already run, or a study that resumes, reuses the stored runs; a
stored run made by other code is refused (``force`` recomputes it,
``accept_code_change`` reuses it). ``reuse``: a leaderboard folder
(``results/leaderboard``) whose simulation-stage runs of the same controller
config are copied in (without trajectories) instead of being run again.
"""

from __future__ import annotations

import json
import shutil
import threading
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vimppi_controller.leaderboard import runs as lb

OBJECTIVES: tuple[str, ...] = ("simulation_v3", "robustness_v2", "performance_v2")
#: What each objective's value is (for tables and plots).
UNITS: dict[str, str] = {
    "simulation_v3": "mean uptime [s]",
    "robustness_v2": "mean robustness success fraction",
    "performance_v2": "mean RealAI score",
}
_LABEL = "tuned"
_NO_COPY = frozenset({lb.CSV_FILE, lb.CSV_FILE + ".gz"})


def parse_objectives(text: str) -> list[str]:
    """``"simulation_v3,robustness_v2"`` -> the objectives, checked."""
    names = [n.strip() for n in str(text).split(",") if n.strip()]
    if not names:
        raise ValueError(f"no objective given: choose from {', '.join(OBJECTIVES)}")
    for n in names:
        if n not in OBJECTIVES:
            raise ValueError(f"unknown objective {n!r}: choose from {', '.join(OBJECTIVES)}")
    if len(set(names)) != len(names):
        raise ValueError(f"objective listed twice in {text!r}")
    return names


@dataclass
class Evaluator:
    """Scores configurations of ``controller`` on ``robot`` (see the module docstring).

    Attributes:
        robot, controller: what is tuned.
        base: the base config (name or path), ``None`` for the robot's.
        fixed: overrides of every configuration (before the trial's own).
        store: folder of the run stores.
        t_final: simulation_v3 run length [s].
        criteria, full: the robustness_v2 runs.
        force, accept_code_change: what to do with stale stored runs.
        reuse: a leaderboard output folder to copy matching simulation-stage runs from.
    """

    robot: str
    controller: str
    base: str | None
    fixed: tuple[str, ...]
    store: Path
    t_final: float = 60.0
    criteria: tuple[str, ...] = ()
    full: bool = False
    force: bool = False
    accept_code_change: bool = False
    reuse: Path | None = None
    reused: int = 0
    ran: int = 0
    cpu_s: float = 0.0
    _identities: dict = field(default_factory=dict)
    _lock: threading.Lock = field(default_factory=threading.Lock)

    def spec(self, overrides: Sequence[str] = (), seed: int | None = None) -> lb.ControllerSpec:
        """The controller spec of a configuration (``seed``: also ``seed=<seed>``)."""
        items = [*self.fixed, *overrides] + ([f"seed={int(seed)}"] if seed is not None else [])
        return lb.ControllerSpec(self.controller, config=self.base, overrides=tuple(items))

    def store_for(self, overrides: Sequence[str]) -> Path:
        """``STORE/<12 hex digits>``: one folder per configuration (``params.json`` says which)."""
        ident = {
            "robot": self.robot,
            "controller": self.controller,
            "base": self.base,
            "overrides": [*self.fixed, *overrides],
        }
        folder = self.store / lb._sha256_json(ident)[:12]
        folder.mkdir(parents=True, exist_ok=True)
        info = folder / "params.json"
        if not info.is_file():
            info.write_text(json.dumps(ident, indent=1) + "\n")
        return folder

    # -- the objectives ------------------------------------------------------

    def scores(
        self, objective: str, configs: Sequence[tuple[Sequence[str], int]], executor: Any
    ) -> list[float]:
        """The score of each ``(overrides, seed)``, running what is not stored (in parallel)."""
        fn = {
            "simulation_v3": self._simulation,
            "robustness_v2": self._robustness,
            "performance_v2": self._performance,
        }[objective]
        return fn(configs, executor)

    def _stale_error(self, what: str, reason: str) -> FileExistsError:
        return FileExistsError(
            f"stored run {what} differs from this study ({reason}): pass --force to recompute, "
            "--accept-code-change to reuse runs whose config matches, or choose another --out"
        )

    def _simulation(self, configs: Sequence[tuple[Sequence[str], int]], executor: Any) -> list:
        items = []
        todo: list[tuple[lb.RunSpec, str, bool]] = []
        for overrides, seed in configs:
            out = self.store_for(overrides)
            with self._lock:
                (run,) = lb.build_runs(
                    self.robot,
                    [self.spec(overrides)],
                    [seed],
                    self.t_final,
                    identities=self._identities,
                )
            plan = lb.plan_runs(
                out, [run], force=self.force, accept_code_change=self.accept_code_change
            )
            reusable = plan.todo and self.reuse is not None and not plan.blocked
            if reusable and self._copy_matching(run, out):
                plan = lb.plan_runs(out, [run], accept_code_change=self.accept_code_change)
            if plan.blocked and not self.force:
                why = plan.stale[0][1] if plan.stale else "no run.json"
                raise self._stale_error(run.label + f" in {out}", why)
            for r in plan.todo:
                if all(r.fingerprint != t[0].fingerprint or t[1] != str(out) for t in todo):
                    todo.append((r, str(out), bool(plan.blocked)))
            items.append((out, run))
        context = {"executor": executor.name, "tuning": True}
        args = [(r, out, replace, context) for r, out, replace in todo]
        for (run, _, _, _), rec, err in executor.map_unordered(lb._execute_in_worker, args):
            if err is not None:
                raise RuntimeError(f"run {run.label} failed: {type(err).__name__}: {err}")
            with self._lock:
                self.ran += 1
                self.cpu_s += float(rec.get("episode_cpu_s") or 0.0)
        out_scores = []
        for out, run in items:
            path = lb.run_dir(out, run.robot, run.controller.name, run.seed) / lb.SCORES_FILE
            out_scores.append(float(json.loads(path.read_text())["uptime_s"]))
        return out_scores

    def _copy_matching(self, run: lb.RunSpec, out: Path) -> bool:
        """Copy ``reuse``'s run of the same config (trajectories left out); ``True`` if copied."""
        src = lb.run_dir(self.reuse, run.robot, run.controller.name, run.seed)
        stored = lb.read_run(src)
        if stored is None or not (src / lb.SCORES_FILE).is_file():
            return False
        parts = dict(run.parts)
        old = stored.get("fingerprint_parts") or {}
        if old.get("config") != parts["config"]:
            return False
        if old.get("code") != parts["code"] and not self.accept_code_change:
            return False
        dst = lb.run_dir(out, run.robot, run.controller.name, run.seed)
        tmp = dst.parent / f".{dst.name}.copy"
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.copytree(src, tmp, ignore=lambda _d, names: [n for n in names if n in _NO_COPY])
        record = json.loads((tmp / lb.RUN_FILE).read_text())
        record["copied_from"] = str(src)
        (tmp / lb.RUN_FILE).write_text(json.dumps(record, indent=1) + "\n")
        tmp.rename(dst)
        with self._lock:
            self.reused += 1
        return True

    def _suite_controller(self, overrides: Sequence[str], seed: int) -> Any:
        from vimppi_controller.leaderboard.robustness import SuiteController

        return SuiteController(self.spec(overrides, seed=seed), _LABEL)

    def _performance(self, configs: Sequence[tuple[Sequence[str], int]], executor: Any) -> list:
        from vimppi_controller.leaderboard import performance as lp

        folders, todo = [], []
        for overrides, seed in configs:
            out = self.store_for(overrides) / f"performance_seed_{int(seed)}"
            ctrl = self._suite_controller(overrides, seed)
            with self._lock:
                p = lp.plan(
                    out,
                    self.robot,
                    [ctrl],
                    force=self.force,
                    accept_code_change=self.accept_code_change,
                )
            if p.stale and not self.force:
                raise self._stale_error(f"{p.stale[0][0]} in {out}", p.stale[0][1])
            todo += [(str(out), *item) for item in p.todo if (str(out), *item) not in todo]
            folders.append(lp.data_dir(out, self.robot, _LABEL))
        for args, rec, err in executor.map_unordered(lp.execute, todo):
            if err is not None:
                raise RuntimeError(f"performance run {args[0]} failed: {type(err).__name__}: {err}")
            with self._lock:
                self.ran += 1
                self.cpu_s += float(rec.get("episode_cpu_s") or 0.0)
        return [
            float(json.loads((f / lb.SCORES_FILE).read_text())["realai_score"]) for f in folders
        ]

    def _robustness(self, configs: Sequence[tuple[Sequence[str], int]], executor: Any) -> list:
        from vimppi_controller.harness import robustness as rb
        from vimppi_controller.leaderboard import robustness as lr

        criteria = list(self.criteria or rb.CRITERIA)
        wanted, todo, stale_folders, outs = [], [], set(), {}
        for overrides, seed in configs:
            out = self.store_for(overrides) / f"robustness_seed_{int(seed)}"
            ctrl = self._suite_controller(overrides, seed)
            runs = rb.protocol_runs(self.robot, criteria, base_seed=int(seed), quick=not self.full)
            with self._lock:
                plan = lr.plan_suite(
                    out,
                    self.robot,
                    [ctrl],
                    runs,
                    force=self.force,
                    accept_code_change=self.accept_code_change,
                    identities=self._identities,
                )
            if plan.stale and not self.force:
                raise self._stale_error(f"{plan.stale[0][0]} in {out}", plan.stale[0][1])
            if plan.stale:
                stale_folders.add(lr.data_dir(out, self.robot, _LABEL))
            if plan.todo and ctrl.spec not in outs:
                lr.write_controller_file(out, self.robot, ctrl)
                todo += plan.todo
            outs[ctrl.spec] = out
            wanted.append((lr.data_dir(out, self.robot, _LABEL), {r.key for r in runs}))
        for (robot, ctrl, run, _, _), rec, err in executor.map_unordered(lr.execute, todo):
            if err is not None:
                raise RuntimeError(f"robustness run {run.key} failed: {type(err).__name__}: {err}")
            lr.append_store(lr.data_dir(outs[ctrl.spec], robot, ctrl.label), rec)
            with self._lock:
                self.ran += 1
                self.cpu_s += float(rec.get("cpu_s") or 0.0)
        for folder in stale_folders:
            lr.compact_store(folder, lr.read_store(folder))
        scores = []
        for folder, keys in wanted:
            records = [r for k, r in lr.read_store(folder).items() if k in keys]
            per = lr.suite_scores(records)
            scores.append(float(np.mean([per[c]["score"] for c in criteria])))
        return scores


def paired(base: Sequence[float], tuned: Sequence[float]) -> dict[str, Any]:
    """Paired comparison: per-seed differences ``tuned - base``, their mean and standard error."""
    b, t = np.asarray(base, float), np.asarray(tuned, float)
    if b.shape != t.shape or b.size == 0:
        raise ValueError("paired scores need the same, non-zero number of seeds")
    d = t - b
    se = float(d.std(ddof=1) / np.sqrt(d.size)) if d.size > 1 else float("nan")
    return {
        "n": int(d.size),
        "base_mean": float(b.mean()),
        "tuned_mean": float(t.mean()),
        "base": [float(v) for v in b],
        "tuned": [float(v) for v in t],
        "diffs": [float(v) for v in d],
        "mean_diff": float(d.mean()),
        "se": se,
    }
