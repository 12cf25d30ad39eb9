"""Optuna studies over a search space: run, resume, report, re-score on held-out seeds.

The study lives in Optuna's storage (default ``sqlite:///DIR/study.db``; any
SQLAlchemy URL such as ``postgresql://user@host/db`` lets processes on many machines
work on one study). Each trial samples the space, then scores the configuration
seed by seed on the tuning seeds; after each seed it reports the running mean, so
Optuna's pruner can stop a trial that trails the others (single-objective studies;
Optuna does not prune multi-objective ones). ``trials`` is the study's total:
processes stop once that many trials have finished or been pruned, across every
process on the storage, and a command run again continues up to it. Trials of a
process that died are marked failed by the storage's heartbeat and retried with
the same parameters (their stored runs are reused).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vimppi_controller.tuning.objectives import UNITS, Evaluator, paired
from vimppi_controller.tuning.space import SearchSpace, config_yaml

PRUNERS: tuple[str, ...] = ("median", "percentile", "hyperband", "none")
STUDY_DB = "study.db"
MANIFEST = "tune.json"
#: Optuna's warning about its experimental multi-objective and heartbeat features.
_QUIET = ("ExperimentalWarning",)


def require_optuna() -> Any:
    """``optuna``, or a ``ValueError`` saying how to install it (one line)."""
    try:
        import optuna
    except ImportError:
        raise ValueError(
            'tune.py needs Optuna, which is not installed: pip install -e ".[tune]"'
        ) from None
    return optuna


def default_storage(out: str | Path) -> str:
    return f"sqlite:///{Path(out).resolve() / STUDY_DB}"


def make_storage(url: str) -> Any:
    """An ``RDBStorage`` for ``url`` (SQLite waits for locks instead of failing at once)."""
    optuna = require_optuna()
    kwargs: dict[str, Any] = {}
    if url.startswith("sqlite"):
        kwargs["engine_kwargs"] = {"connect_args": {"timeout": 60}}
    if hasattr(optuna.storages, "RetryHeartbeatStaleTrialCallback"):  # Optuna >= 4.9
        kwargs["heartbeat_stale_trial_callback"] = optuna.storages.RetryHeartbeatStaleTrialCallback(
            max_retry=2
        )
    else:
        kwargs["failed_trial_callback"] = optuna.storages.RetryFailedTrialCallback(max_retry=2)
    try:
        return optuna.storages.RDBStorage(url, heartbeat_interval=30, grace_period=120, **kwargs)
    except Exception as err:  # SQLAlchemy's errors for a bad URL or driver
        raise ValueError(f"cannot open the study storage {url!r}: {err}") from None


def make_pruner(name: str, n_seeds: int) -> Any:
    optuna = require_optuna()
    if name == "median":
        return optuna.pruners.MedianPruner(n_startup_trials=3, n_warmup_steps=0)
    if name == "percentile":
        return optuna.pruners.PercentilePruner(25.0, n_startup_trials=3)
    if name == "hyperband":
        return optuna.pruners.HyperbandPruner(min_resource=1, max_resource=max(1, n_seeds))
    if name == "none":
        return optuna.pruners.NopPruner()
    raise ValueError(f"unknown pruner {name!r}: choose from {', '.join(PRUNERS)}")


@dataclass(frozen=True)
class StudySettings:
    """What defines a study (stored with it; a resumed study must agree)."""

    robot: str
    controller: str
    objectives: tuple[str, ...]
    seeds: tuple[int, ...]
    t_final: float
    space_sha256: str
    fixed: tuple[str, ...]
    robustness: str

    def to_dict(self) -> dict[str, Any]:
        return {
            "robot": self.robot,
            "controller": self.controller,
            "objectives": list(self.objectives),
            "seeds": list(self.seeds),
            "t_final": self.t_final,
            "space_sha256": self.space_sha256,
            "fixed": list(self.fixed),
            "robustness": self.robustness,
        }


def space_sha256(space: SearchSpace) -> str:
    data = [
        (
            p.name,
            p.key,
            p.index,
            p.kind,
            p.low,
            p.high,
            p.log,
            p.step,
            list(p.choices),
            [list(w) for w in p.when],
        )
        for p in space.params
    ]
    return hashlib.sha256(json.dumps([space.base, data], default=str).encode()).hexdigest()


def open_study(
    name: str,
    storage: str,
    settings: StudySettings,
    sampler_seed: int,
    pruner: str,
    startup_trials: int = 5,
) -> Any:
    """Create the study or load it; a study of the same name with other settings is refused."""
    optuna = require_optuna()
    import warnings

    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    directions = ["maximize"] * len(settings.objectives)
    for attempt in range(6):  # processes starting together race to create the tables
        try:
            study = optuna.create_study(
                study_name=name,
                storage=make_storage(storage),
                directions=directions,
                sampler=optuna.samplers.TPESampler(
                    seed=sampler_seed, multivariate=True, n_startup_trials=startup_trials
                ),
                pruner=make_pruner(pruner, len(settings.seeds)),
                load_if_exists=True,
            )
            break
        except Exception as err:
            # creating tables, a study row or its attributes together: "already exists",
            # "database is locked", "UNIQUE constraint failed"; anything else still fails
            # after the last attempt, with the storage's own message
            if attempt == 5:
                raise ValueError(f"cannot open study {name!r} in {storage}: {err}") from None
            time.sleep(0.5 + attempt)
    stored = study.user_attrs.get("settings")
    mine = settings.to_dict()
    if stored is None:
        study.set_user_attr("settings", mine)
    elif stored != mine:
        diff = sorted(k for k in mine if stored.get(k) != mine.get(k))
        raise ValueError(
            f"study {name!r} in {storage} was made with other settings ({', '.join(diff)} "
            "differ): give another --study, or the same options as before"
        )
    return study


def enqueue_base(study: Any, params: Mapping[str, Any]) -> bool:
    """Queue ``params`` (``SearchSpace.base_params()``: the base config) as a trial unless
    the study already has it (queued, running or done, in any state); return whether it
    was queued.

    The base is then scored on the tuning seeds like any trial: a reference in the
    report's table, and a known point for TPE to model the space around.
    """
    params = dict(params)
    for t in study.get_trials(deepcopy=False):
        if params in (t.params, t.system_attrs.get("fixed_params")):  # run, or still queued
            return False
    study.enqueue_trial(params)
    return True


def record_command(study: Any, command: str) -> None:
    """Append ``command`` to the study's ``commands`` (the commands that ran its trials or
    its held-out check, listed by the report), unless it is already the last one."""
    commands = list(study.user_attrs.get("commands", []))
    if not commands or commands[-1] != command:
        study.set_user_attr("commands", [*commands, command])


def finished(study: Any) -> list[Any]:
    import optuna

    states = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    return study.get_trials(deepcopy=False, states=states)


def fail_stale(study: Any) -> None:
    """Mark trials whose process stopped beating (``grace_period``) as failed."""
    import contextlib

    import optuna

    with contextlib.suppress(AttributeError, ValueError):  # a storage without heartbeats
        optuna.storages.fail_stale_trials(study)


def best_trials(study: Any) -> list[Any]:
    """Single objective: ``[best]``; several: the Pareto front, best first objective first."""
    import optuna

    done = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    if not done:
        return []
    if len(study.directions) == 1:
        return [study.best_trial]
    return sorted(study.best_trials, key=lambda t: -t.values[0])


def run_trials(
    study: Any,
    space: SearchSpace,
    evaluator: Evaluator,
    objectives: Sequence[str],
    seeds: Sequence[int],
    trials: int,
    executor: Any,
    *,
    jobs: int = 1,
    progress: bool = True,
    log: Callable[[str], None] = print,
) -> int:
    """Run trials until the study has ``trials`` finished ones; return how many this call ran."""
    import optuna
    from tqdm.auto import tqdm

    if trials < 1:
        raise ValueError(f"--trials must be at least 1, got {trials}")
    single = len(objectives) == 1
    lock = threading.Lock()
    bar = tqdm(
        total=trials,
        initial=min(trials, len(finished(study))),
        unit="trial",
        desc=f"study {study.study_name}",
        disable=not progress,
    )
    ran = 0

    def objective(trial: Any) -> Any:
        values = space.sample(trial)
        overrides = space.overrides(values)
        trial.set_user_attr("overrides", overrides)
        per: dict[str, list[float]] = {o: [] for o in objectives}
        for step, seed in enumerate(seeds):
            for o in objectives:
                (score,) = evaluator.scores(o, [(overrides, seed)], executor)
                per[o].append(score)
            trial.set_user_attr("per_seed", {o: v for o, v in per.items()})
            trial.set_user_attr("seeds", list(seeds[: step + 1]))
            if single:
                trial.report(float(sum(per[objectives[0]]) / len(per[objectives[0]])), step)
                if step + 1 < len(seeds) and trial.should_prune():
                    raise optuna.TrialPruned(f"pruned after seed {seed}")
        means = [sum(v) / len(v) for v in per.values()]
        return means[0] if single else means

    def callback(st: Any, trial: Any) -> None:
        nonlocal ran
        with lock:
            ran += 1
            bar.n = min(trials, len(finished(st)))
            best = best_trials(st)
            if best:
                vals = best[0].values
                bar.set_postfix_str(
                    "best " + ", ".join(f"{v:.3f}" for v in vals) + f" (trial {best[0].number})",
                    refresh=False,
                )
            bar.refresh()

    todo = trials - len(finished(study))
    if todo <= 0:
        bar.close()
        log(f"study {study.study_name}: {trials} trials already finished")
        return 0
    stop = optuna.study.MaxTrialsCallback(
        trials, states=(optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    )
    try:
        study.optimize(
            objective,
            n_trials=todo,
            n_jobs=jobs,
            callbacks=[callback, stop],
            gc_after_trial=False,
            catch=(RuntimeError,),
        )
    finally:
        bar.close()
    return ran


# ---------------------------------------------------------------------------
# Held-out re-scoring
# ---------------------------------------------------------------------------


def heldout(
    evaluator: Evaluator,
    objectives: Sequence[str],
    overrides: Sequence[str],
    seeds: Sequence[int],
    executor: Any,
) -> dict[str, Any]:
    """Base and tuned config on ``seeds`` in one batch of runs: per objective ``paired``."""
    out: dict[str, Any] = {}
    for o in objectives:
        # seed by seed, tuned then base: an interrupted check leaves complete pairs stored
        configs = [c for s in seeds for c in ((tuple(overrides), s), ((), s))]
        scores = evaluator.scores(o, configs, executor)
        out[o] = {"seeds": list(seeds), **paired(scores[1::2], scores[0::2])}
    return out


def stored_heldout(out: Path, trial: Any, seeds: Sequence[int]) -> dict[str, Any] | None:
    """``OUT/heldout.json`` when it was made for ``trial``'s overrides on ``seeds``."""
    path = Path(out) / "heldout.json"
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    want = list(trial.user_attrs.get("overrides", []))
    results = {k: v for k, v in data.items() if isinstance(v, dict)}
    if data.get("overrides") != want or any(r["seeds"] != list(seeds) for r in results.values()):
        return None
    return results


def shipped(result: Mapping[str, Any], z: float = 2.0) -> bool:
    """Whether the tuned config beats its base: mean difference above ``z`` standard errors."""
    d, se = result["mean_diff"], result["se"]
    return d > 0 and (math.isnan(se) or d > z * se) if result["n"] > 1 else d > 0


# ---------------------------------------------------------------------------
# Report
# ---------------------------------------------------------------------------


def _manifest_storage(out: Path, storage: str) -> str:
    """The storage as the manifest records it: the folder's own ``study.db`` by its name
    (so that a copied, moved or cloned folder stays this study's), any other URL as given."""
    return STUDY_DB if storage == default_storage(out) else storage


def _same_storage(out: Path, recorded: Any, storage: str) -> bool:
    """Whether a manifest's storage is ``storage``; an absolute URL of a ``study.db`` in a
    folder of this name (a manifest written before the folder moved) is the folder's own."""
    rec = str(recorded)
    here = Path(rec.removeprefix("sqlite:///")).parts[-2:] == (out.resolve().name, STUDY_DB)
    legacy = rec.startswith("sqlite:///") and here
    return (STUDY_DB if legacy else rec) == _manifest_storage(out, storage)


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a file of this process's own, then rename it: a
    process reading ``path`` (another process of the same study checking ``tune.json``, or
    reading ``heldout.json``) sees the old file or the new one, never a half-written one."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def check_out(out: Path, study: str, storage: str, force: bool) -> None:
    """``DIR`` must be new, or this study's (its ``tune.json``, or its ``study.db`` where a
    committed folder has no manifest), unless ``force``."""
    manifest = out / MANIFEST
    if manifest.is_file():
        info = json.loads(manifest.read_text())
        same = info.get("study") == study and _same_storage(out, info.get("storage"), storage)
        if not same and not force:
            raise FileExistsError(
                f"{out} holds the study {info.get('study')!r} ({info.get('storage')}): "
                "choose another --out, the same --study/--storage, or pass --force"
            )
    # (a dot-file is another process's write in flight, see write_atomic)
    elif out.is_dir() and any(p.name != STUDY_DB and not p.name.startswith(".")
                              for p in out.iterdir()) and not force:  # fmt: skip
        if not (out / STUDY_DB).is_file():
            raise FileExistsError(
                f"{out} exists and is not a tuning folder: choose another --out or pass --force"
            )
        held = require_optuna().get_all_study_names(default_storage(out))
        if study not in held:
            raise FileExistsError(
                f"{out} holds the studies {held} in its {STUDY_DB}, not {study!r}: choose "
                "another --out, the same --study, or pass --force"
            )
    out.mkdir(parents=True, exist_ok=True)
    record = {"study": study, "storage": _manifest_storage(out, storage)}
    write_atomic(manifest, json.dumps(record, indent=1) + "\n")


def write_plots(study: Any, out: Path, objectives: Sequence[str]) -> dict[str, str]:
    """Optuna's matplotlib history, importance and slice plots (and the Pareto front)."""
    import warnings

    import matplotlib.pyplot as plt
    import optuna
    from optuna.visualization import matplotlib as ovm

    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    single = len(objectives) == 1
    target = None if single else (lambda t: t.values[0])
    name = UNITS[objectives[0]]
    jobs: dict[str, Callable[[], Any]] = {
        "history": lambda: ovm.plot_optimization_history(study, target=target, target_name=name),
        "importance": lambda: ovm.plot_param_importances(study, target=target, target_name=name),
        "slice": lambda: ovm.plot_slice(study, target=target, target_name=name),
    }
    if not single:
        jobs["pareto"] = lambda: ovm.plot_pareto_front(
            study, target_names=[UNITS[o] for o in objectives]
        )
    notes: dict[str, str] = {}
    for key, make in jobs.items():
        path = out / f"{key}.png"
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # importances of near-equal trials, and the like
                ax = make()
        except Exception as err:  # too few trials for importances, and the like
            notes[key] = f"not drawn: {type(err).__name__}: {err}"
            continue
        fig = (ax.flat[0] if hasattr(ax, "flat") else ax).figure
        fig.set_size_inches(max(fig.get_size_inches()[0], 7), max(fig.get_size_inches()[1], 4))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            fig.tight_layout()
        fig.savefig(path, dpi=90)
        plt.close(fig)
        notes[key] = path.name
    return notes


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def write_report(
    out: Path,
    study: Any,
    space: SearchSpace,
    settings: StudySettings,
    *,
    command: str,
    held: Mapping[str, Any] | None,
    heldout_seeds: Sequence[int],
    z: float,
    plots: bool = True,
    evaluator: Evaluator | None = None,
    wall_s: float = 0.0,
    report_only: bool = False,
) -> dict[str, Path]:
    """``summary.md``, ``trials.csv``, ``heldout.json``, the plots and the best config's YAML.

    ``command`` wrote the report; the commands that ran the study (``record_command``) head
    it, and ``report_only`` says that ``command`` ran nothing (no "this command" line).

    The best config is ``tuned.yaml`` when it beat its base on the held-out seeds,
    ``candidate.yaml`` (not shipped) otherwise or before the held-out runs.
    """
    import optuna

    objectives = list(settings.objectives)
    files: dict[str, Path] = {}
    trials = study.get_trials(deepcopy=False)
    names = [p.name for p in space.params]
    lines = ["number,state," + ",".join(objectives) + "," + ",".join(names)]
    for t in trials:
        vals = t.values or [None] * len(objectives)
        cells = [str(t.number), t.state.name] + ["" if v is None else repr(v) for v in vals]
        cells += [json.dumps(t.params.get(n, "")) if n in t.params else "" for n in names]
        lines.append(",".join(cells))
    files["trials"] = out / "trials.csv"
    write_atomic(files["trials"], "\n".join(lines) + "\n")
    best = best_trials(study)
    state = {s: sum(t.state == s for t in trials) for s in optuna.trial.TrialState}
    md = [
        f"# Tuning study `{study.study_name}`: {settings.controller} on the {settings.robot}",
        "",
        *_commands_text(study, command, report_only),
        "",
        f"- search space: `{space.path}` ({len(space.params)} parameters)"
        + (f": {space.description}" if space.description else ""),
        f"- base config: `{space.base or settings.robot}`, fixed overrides "
        f"`{' '.join(space.fixed) or 'none'}`",
        f"- objective(s), maximised: {', '.join(f'{o} ({UNITS[o]})' for o in objectives)}"
        + (f"; robustness runs: {settings.robustness}" if "robustness_v2" in objectives else ""),
        f"- tuning seeds {_seeds_text(settings.seeds)}"
        + (f", {settings.t_final:g} s runs" if "simulation_v3" in objectives else "")
        + "; held-out seeds "
        + _seeds_text(heldout_seeds),
        f"- trials: {state[optuna.trial.TrialState.COMPLETE]} complete, "
        f"{state[optuna.trial.TrialState.PRUNED]} pruned, "
        f"{state[optuna.trial.TrialState.FAIL]} failed, "
        f"{state[optuna.trial.TrialState.RUNNING]} running",
    ]
    if evaluator is not None and not report_only:
        md.append(
            f"- this command: {evaluator.ran} runs executed ({evaluator.cpu_s / 60:.1f} CPU min "
            f"in the episodes)"
            + (f", {evaluator.reused} copied from `{evaluator.reuse}`" if evaluator.reuse else "")
            + ", "
            f"{wall_s / 60:.1f} min wall"
        )
    md += ["", "## Trials", ""]
    md.append("| trial | state | " + " | ".join(objectives) + " | " + " | ".join(names) + " |")
    md.append("|---:|---|" + "---:|" * len(objectives) + "---|" * len(names))
    ranked = sorted(trials, key=lambda t: (t.values is None, -(t.values or [0])[0]))
    for t in ranked:
        vals = [f"{v:.3f}" for v in t.values] if t.values else ["-"] * len(objectives)
        if t.state == optuna.trial.TrialState.PRUNED and t.intermediate_values:
            step = max(t.intermediate_values)
            vals = [f"({t.intermediate_values[step]:.3f} after {step + 1} seed(s))"]
        cells = [_fmt(t.params[n]) if n in t.params else "" for n in names]
        md.append(
            f"| {t.number} | {t.state.name.lower()} | "
            + " | ".join(vals)
            + " | "
            + " | ".join(cells)
            + " |"
        )
    if len(objectives) > 1 and best:
        md += [
            "",
            "## Pareto front",
            "",
            "| trial | " + " | ".join(objectives) + " |",
            "|---:|" + "---:|" * len(objectives),
        ]
        md += [f"| {t.number} | " + " | ".join(f"{v:.3f}" for v in t.values) + " |" for t in best]
        md.append("")
        md.append("The best config below is the front's trial with the best first objective.")
    if plots:
        notes = write_plots(study, out, objectives)
        md += ["", "## Plots", ""]
        for key, note in notes.items():
            md.append(f"![{key}]({note})" if note.endswith(".png") else f"- {key}: {note}")
    if best:
        top = best[0]
        overrides = list(top.user_attrs.get("overrides", []))
        md += ["", "## Best config", "", f"Trial {top.number}: overrides `{' '.join(overrides)}`."]
        verdict = None
        if held is not None:
            md += ["", f"### Held-out seeds {_seeds_text(heldout_seeds)}: base against tuned", ""]
            md += [
                "Both configs run on the same seeds in the same command; differences are "
                "tuned minus base, per seed.",
                "",
            ]
            verdict = True
            for o, r in held.items():
                ok = shipped(r, z)
                verdict = verdict and ok
                md += [
                    f"**{o}** ({UNITS[o]}): base {r['base_mean']:.3f}, "
                    f"tuned {r['tuned_mean']:.3f}, "
                    f"paired difference {r['mean_diff']:+.3f} +- {r['se']:.3f} (standard error, "
                    f"{r['n']} seeds): "
                    + ("beats the base" if ok else "does not beat the base")
                    + f" (rule: difference > {z:g} standard errors).",
                    "",
                    "| seed | base | tuned | difference |",
                    "|---:|---:|---:|---:|",
                ]
                b = [v for v in r["diffs"]]
                for i, s in enumerate(r["seeds"]):
                    tuned = r["tuned"][i]
                    md.append(f"| {s} | {r['base'][i]:.3f} | {tuned:.3f} | {b[i]:+.3f} |")
                md.append("")
            files["heldout"] = out / "heldout.json"
            record = {"trial": top.number, "overrides": overrides, **held}
            write_atomic(files["heldout"], json.dumps(record, indent=1) + "\n")
        header = [
            f"Tuned by scripts/tune.py, study {study.study_name!r}, trial {top.number}: "
            + ", ".join(f"{o} {v:.4g}" for o, v in zip(objectives, top.values, strict=True))
            + f" on tuning seeds {_seeds_text(settings.seeds)}.",
            f"Evaluated with the overrides {' '.join(space.fixed) or '(none)'} on top "
            "(pass them as --set).",
        ]
        if verdict is None:
            header.append("NOT SHIPPED: not yet re-scored on the held-out seeds.")
        elif verdict:
            header.append(
                f"Beats its base on held-out seeds {_seeds_text(heldout_seeds)} (see summary.md)."
            )
        else:
            header.append(
                f"NOT SHIPPED: does not beat its base on held-out seeds "
                f"{_seeds_text(heldout_seeds)} (see summary.md)."
            )
        name = "tuned.yaml" if verdict else "candidate.yaml"
        for stale_name in ("tuned.yaml", "candidate.yaml"):
            if stale_name != name and (out / stale_name).is_file():
                (out / stale_name).unlink()  # written by an earlier command of this study
        files["config"] = out / name
        write_atomic(files["config"], config_yaml(space, overrides, header))
        md += [
            f"Config: [`{name}`]({name}) (`extends:` the base, only the changed keys)"
            + (
                "."
                if verdict
                else ": **not shipped**"
                + (
                    " (it does not beat its base on the held-out seeds)."
                    if verdict is False
                    else " (held-out seeds not run yet)."
                )
            ),
        ]
    files["md"] = out / "summary.md"
    write_atomic(files["md"], "\n".join(md) + "\n")
    return files


def _commands_text(study: Any, command: str, report_only: bool) -> list[str]:
    """The report's head: the commands that ran the study, and the one that wrote a report
    without running anything."""
    ran = list(study.user_attrs.get("commands", []))
    if not ran:  # a study made before commands were recorded
        return [f"Command: `{command}`"]
    lines = (
        [f"Command: `{ran[0]}`"]
        if len(ran) == 1
        else ["Commands, in the order they ran:", ""] + [f"- `{c}`" for c in ran]
    )
    if report_only and command not in ran:
        lines += ["", f"Report written by `{command}`."]
    return lines


def _seeds_text(seeds: Sequence[int]) -> str:
    seeds = list(seeds)
    if seeds and seeds == list(range(seeds[0], seeds[0] + len(seeds))) and len(seeds) > 2:
        return f"{seeds[0]}-{seeds[-1]}"
    return ",".join(map(str, seeds))


def timed() -> Callable[[], float]:
    t0 = time.perf_counter()
    return lambda: time.perf_counter() - t0
