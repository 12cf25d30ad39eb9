"""Run a leaderboard entry file (``con_*.py``) in this project's faithful harness.

    python scripts/realaigym/run_entry.py \\
        scripts/realaigym/leaderboard/pendubot/simulation_v3/con_vimppi.py \\
        --seed 0 --t-final 60 --out runs/entries

It imports the entry the way the official ``calculate_leaderboard_score.py``
does (the file's folder first on ``sys.path``), takes its ready ``controller``
and its ``leaderboard_config``, and runs one simulation-stage episode: the
perturbation wrapper (15 resets of 0.2 s, the schedule of
``np.random.seed(seed)``) around the controller on the RK4 plant (dt 0.002 s).
The run is written where the official scorer would look for it,
``OUT/<csv_path>`` (``OUT/vimppi/sim_swingup.csv``), with ``scores.json``,
``timeseries.png`` and the controller's own files next to it; an entry whose
``csv_path`` is not a ``.../sim_swingup.csv`` (a hardware entry) is written to
``OUT/<name>/``. This shows the entry works without the official package.

The controller's own sampling seed is the one of the entry's config (set it
with ``VIMPPI_OVERRIDES="seed=N"``); ``--seed`` chooses the perturbations. An
existing run is refused unless ``--force``.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import matplotlib

matplotlib.use("Agg")

from vimppi_controller import model as m
from vimppi_controller.harness.episode import CSV_NAME, existing_run_files, run_episode, save_run
from vimppi_controller.twin import cli as twin_cli

#: Keys the official leaderboard scripts read from ``leaderboard_config``.
LEADERBOARD_KEYS = (
    "csv_path",
    "name",
    "simple_name",
    "short_description",
    "readme_path",
    "username",
)
SIMULATED_ROBOTS = ("pendubot", "acrobot")


def load_entry(path: str | Path) -> ModuleType:
    """Import the entry file ``path`` (its folder first on ``sys.path``) and check it.

    Raises:
        FileNotFoundError: ``path`` is not a file.
        ValueError: the module lacks ``controller`` or a complete ``leaderboard_config``.
    """
    path = Path(path).resolve()
    if not path.is_file():
        raise FileNotFoundError(f"entry file {path} does not exist")
    if path.suffix != ".py":
        raise ValueError(f"entry file must be a .py file (con_<name>.py), got {path.name}")
    folder = str(path.parent)
    sys.path.insert(0, folder)
    try:
        spec = importlib.util.spec_from_file_location(path.stem, path)
        if spec is None or spec.loader is None:  # pragma: no cover - .py files always load
            raise ValueError(f"cannot import {path}")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(folder)
    if not hasattr(module, "controller"):
        raise ValueError(f"{path.name} defines no `controller`: an entry must build one at import")
    config = getattr(module, "leaderboard_config", None)
    if not isinstance(config, dict):
        raise ValueError(f"{path.name} defines no `leaderboard_config` dict")
    missing = [k for k in LEADERBOARD_KEYS if k not in config]
    if missing:
        raise ValueError(f"{path.name}: leaderboard_config lacks {missing}")
    return module


def entry_robot(module: ModuleType, robot: str | None = None) -> str:
    """The robot to simulate: ``robot``, else what the entry says (pendubot | acrobot)."""
    if robot is not None:
        m.check_robot(robot)
        return robot
    candidates = (
        getattr(module, "configuration", None),
        getattr(module.controller, "robot", None),
        getattr(module, "robot", None),
    )
    for value in candidates:
        if value in SIMULATED_ROBOTS:
            return str(value)
    raise ValueError(
        f"cannot tell which robot {module.__name__} controls: pass --robot pendubot|acrobot"
    )


def run_dir(out: str | Path, leaderboard_config: dict[str, Any]) -> Path:
    """``OUT/<dir of csv_path>`` for a ``.../sim_swingup.csv`` path, else ``OUT/<name>``."""
    csv_path = Path(str(leaderboard_config["csv_path"]))
    if csv_path.name == CSV_NAME and csv_path.parent != Path("."):
        return Path(out) / csv_path.parent
    return Path(out) / str(leaderboard_config["name"])


def run_entry(
    module: ModuleType,
    out: str | Path,
    *,
    seed: int = 0,
    t_final: float = 60.0,
    robot: str | None = None,
    perturbed: bool = True,
    gif: bool = False,
    progress: bool = True,
    force: bool = False,
    protocol: Any = None,
) -> dict[str, Any]:
    """Run the entry's controller for one episode and save it under ``run_dir(out, ...)``.

    ``protocol``: ``None`` for the simulation stage, or a hardware protocol on the twin
    (``twin.protocols``), which runs the entry at its ``dt`` unless the protocol fixes a
    period.

    Returns:
        A summary: ``uptime_s``, ``n_swingups``, ``realai_score``, ``wall_s``, the
        run directory ``out`` and the files written.
    """
    if not t_final > 0:
        raise ValueError(f"t_final must be positive, got {t_final}")
    config = module.leaderboard_config
    target = run_dir(out, config)
    present = existing_run_files(target)
    if present and not force:
        raise FileExistsError(
            f"{target} already holds a run ({', '.join(p.name for p in present)}): "
            "pass --force to overwrite it, or choose another --out"
        )
    name = entry_robot(module, robot)
    controller = module.controller
    kwargs: dict[str, Any] = {}
    if protocol is not None:
        if protocol.period is None and getattr(module, "dt", None):
            protocol = dataclasses.replace(protocol, period=float(module.dt))
        kwargs["protocol"] = protocol
    result = run_episode(
        controller, name, seed=seed, t_final=t_final, perturbed=perturbed, progress=progress,
        call_init=protocol is None, **kwargs,  # the hardware loop does not call init()
    )  # fmt: skip
    extra = {
        "controller": config["name"],
        "entry": getattr(module, "__file__", None),
        "leaderboard_config": dict(config),
    }
    save_run(result, target, extra=extra, gif=gif, force=force)
    if hasattr(controller, "save"):
        controller.save(target)
    s = result.scores
    return {
        "uptime_s": round(s["uptime_s"], 3),
        "n_swingups": s["n_swingups"],
        "realai_score": round(s["realai_score"], 4),
        "wall_s": round(result.wall_s, 2),
        "out": str(target),
        "files": sorted(p.name for p in target.iterdir() if p.is_file()),
    }


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("entry", help="the entry file, e.g. .../simulation_v3/con_vimppi.py")
    parser.add_argument("--out", required=True, help="root folder; the run goes to OUT/<csv_path>")
    parser.add_argument("--seed", type=int, default=0, help="perturbation seed (default 0)")
    parser.add_argument("--t-final", type=float, default=60.0, help="run length [s] (default 60)")
    parser.add_argument("--robot", default=None, help="pendubot | acrobot (default: the entry's)")
    parser.add_argument(
        "--no-perturbation", action="store_true", help="plain simulation from rest, no resets"
    )
    parser.add_argument("--gif", action="store_true", help="also write sim_video.gif (slow)")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    parser.add_argument("--force", action="store_true", help="overwrite an existing run")
    parser.add_argument(
        "--protocol",
        default="simulation_v3",
        choices=["simulation_v3", *twin_cli.HARDWARE_PROTOCOLS],
        help="simulation_v3 (default), or a hardware stage on the calibrated twin of the real "
        "robot (the entry runs at its dt)",
    )
    twin_cli.add_twin_arguments(parser)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not args.t_final > 0:
        parser.error(f"--t-final must be positive, got {args.t_final}")
    if args.robot is not None:
        try:
            m.check_robot(args.robot)
        except ValueError as e:
            parser.error(str(e))
    try:
        module = load_entry(args.entry)
        robot = entry_robot(module, args.robot)
        protocols = twin_cli.hardware_protocols(args, [robot])
        summary = run_entry(
            module,
            args.out,
            seed=args.seed,
            t_final=args.t_final,
            robot=args.robot,
            perturbed=not args.no_perturbation,
            gif=args.gif,
            progress=not args.no_progress,
            force=args.force,
            protocol=None if protocols is None else protocols[robot],
        )
    except (FileNotFoundError, FileExistsError, ValueError) as e:
        parser.error(str(e))
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
