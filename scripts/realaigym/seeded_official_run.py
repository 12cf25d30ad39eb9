"""Run an entry in the *official* harness with the perturbation schedule of a seed.

From a robot's simulation_v3 folder of the official checkout, in the environment
where the official ``double_pendulum`` package and this project are installed::

    cd double_pendulum/leaderboard/pendubot/simulation_v3
    python /path/to/vimppi/scripts/realaigym/seeded_official_run.py con_vimppi.py --seed 0
    python calculate_leaderboard_score.py con_vimppi.py    # scores that run

Why a script: the official ``sim_parameters.py`` leaves ``np.random.seed`` commented
out, so every official run draws a new schedule; and ``import jax`` draws from
NumPy's global generator (``np.random.rand(5)`` at import), so a seed set before
the imports does not give the schedule of this project's ``--seed S``. This script
seeds after every import, right before the wrapper is built:

1. imports the official simulator, plant, wrapper and CSV writer (a clear error
   when the official package is missing), then the folder's ``sim_parameters``;
2. imports the entry file (which imports JAX and compiles its controller);
3. ``np.random.seed(seed)``, then builds ``GlobalPolicyTestingControllerV2`` with
   the settings of ``calculate_leaderboard_score.py`` (15 resets of 0.2 s over
   ``t_final``, ``mpar_nolim``), which draws the schedule;
4. runs the official ``Simulator.simulate`` (no video, so no ``ffmpeg`` is needed)
   and writes the official ``sim_swingup.csv`` with ``save_trajectory``.

The run goes to ``data/<name>/sim_swingup.csv`` (``<name>``: the file name minus
``con_``), the folder where ``calculate_leaderboard_score.py`` looks: it then finds
the data and scores it without simulating again. ``--out DIR`` writes to
``DIR/sim_swingup.csv`` instead. An existing file is refused without ``--force``.
The schedule equals this project's for the same seed (``scripts/simulate.py --seed
S``, ``run_entry.py --seed S``); the trajectories agree until float rounding in the
two RK4 implementations grows through the chaotic dynamics (about 2 s in).
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import json
import math
import sys
from pathlib import Path
from types import ModuleType, SimpleNamespace
from typing import Any

#: Official modules and the names taken from them.
OFFICIAL = {
    "double_pendulum.controller.global_policy_testing_controller": (
        "GlobalPolicyTestingControllerV2",
    ),
    "double_pendulum.model.plant": ("DoublePendulumPlant",),
    "double_pendulum.simulation.simulation": ("Simulator",),
    "double_pendulum.utils.csv_trajectory": ("save_trajectory",),
}
#: Names ``sim_parameters.py`` of a simulation_v3 folder defines and this script uses.
SIM_PARAMETERS = ("mpar_nolim", "dt", "t_final", "t0", "x0", "goal", "integrator")
#: Wrapper settings of the official ``calculate_leaderboard_score.py``.
N_DISTURBANCES = 15
RESET_LENGTH = 0.2
CSV_NAME = "sim_swingup.csv"
PREFIX = "con_"


class SetupError(Exception):
    """A missing package, file or setting, with what to do about it."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n")[0],
        epilog="Run it from leaderboard/<robot>/simulation_v3 of the official checkout.",
    )
    parser.add_argument("entry", help="the entry file in this folder, e.g. con_vimppi.py")
    parser.add_argument(
        "--seed", type=int, required=True, help="perturbation seed (this project's --seed S)"
    )
    parser.add_argument(
        "--out", default=None, help="folder for sim_swingup.csv (default: data/<name>/)"
    )
    parser.add_argument(
        "--t-final", type=float, default=None, help="run length [s] (default: sim_parameters')"
    )
    parser.add_argument("--force", action="store_true", help="overwrite an existing run")
    return parser


def entry_name(entry: Path) -> str:
    """``con_<name>.py`` -> ``<name>``, the official scorer's ``data/<name>/`` folder."""
    if entry.suffix != ".py" or not entry.stem.startswith(PREFIX) or entry.stem == PREFIX:
        raise SetupError(
            f"{entry.name} is not an entry file con_<name>.py: the official scorer saves "
            "the run under data/<file name minus 'con_'>/"
        )
    return entry.stem[len(PREFIX) :]


def output_csv(entry: Path, out: str | None, force: bool) -> Path:
    """Where the run goes; refuses an existing file unless ``force``."""
    folder = Path(out) if out is not None else Path("data") / entry_name(entry)
    path = folder / CSV_NAME
    if path.exists() and not force:
        raise SetupError(
            f"{path} exists: pass --force to overwrite it (the official scorer would "
            "score that file), or choose another --out"
        )
    return path


def import_official() -> SimpleNamespace:
    """The official classes and functions this script needs."""
    found: dict[str, Any] = {}
    for module_name, names in OFFICIAL.items():
        try:
            module = importlib.import_module(module_name)
        except ImportError as err:
            raise SetupError(
                f"cannot import {module_name} ({err}): this script runs in the official "
                "harness; install the official double_pendulum package from its checkout "
                "(pip install -e <checkout>) in this environment, or run the entry in this "
                "project's harness instead: python scripts/realaigym/run_entry.py ENTRY --seed S"
            ) from err
        for name in names:
            found[name] = getattr(module, name)
    return SimpleNamespace(**found)


def import_sim_parameters(folder: Path) -> ModuleType:
    """The folder's ``sim_parameters.py``, as the official scripts import it."""
    if not (folder / "sim_parameters.py").is_file():
        raise SetupError(
            f"no sim_parameters.py in {folder}: run this script from "
            "leaderboard/<robot>/simulation_v3 of the official checkout"
        )
    sys.path.insert(0, str(folder))
    module = importlib.import_module("sim_parameters")
    missing = [n for n in SIM_PARAMETERS if not hasattr(module, n)]
    if missing:
        raise SetupError(f"{folder / 'sim_parameters.py'} defines no {', '.join(missing)}")
    return module


def import_entry(entry: Path) -> ModuleType:
    """Import the entry file (its folder first on ``sys.path``) and check ``controller``."""
    if not entry.is_file():
        raise SetupError(f"entry file {entry} does not exist")
    sys.path.insert(0, str(entry.resolve().parent))
    spec = importlib.util.spec_from_file_location(entry.stem, entry.resolve())
    if spec is None or spec.loader is None:  # pragma: no cover - .py files always load
        raise SetupError(f"cannot import {entry}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[entry.stem] = module
    spec.loader.exec_module(module)
    if not hasattr(module, "controller"):
        raise SetupError(f"{entry.name} defines no `controller`")
    return module


def seeded_run(
    official: SimpleNamespace,
    sp: ModuleType,
    controller: Any,
    seed: int,
    t_final: float,
) -> tuple[Any, Any, Any, Any]:
    """Seed NumPy's global generator, build the official wrapper, simulate.

    Nothing may draw from ``np.random`` between the seed and the wrapper: it draws
    its reset states and times at construction, in the order this project's
    ``draw_schedule(seed)`` reproduces. Returns ``(T, X, U, wrapper)``.
    """
    import numpy as np

    np.random.seed(seed)
    wrapper = official.GlobalPolicyTestingControllerV2(
        controller,
        goal=sp.goal,
        n_disturbances=N_DISTURBANCES,
        t_max=t_final,
        reset_length=RESET_LENGTH,
        mpar=sp.mpar_nolim,
    )
    plant = official.DoublePendulumPlant(model_pars=sp.mpar_nolim)
    sim = official.Simulator(plant=plant)
    T, X, U = sim.simulate(
        t0=sp.t0, x0=sp.x0, tf=t_final, dt=sp.dt, controller=wrapper, integrator=sp.integrator
    )
    return T, X, U, wrapper


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.t_final is not None and not args.t_final > 0:
        parser.error(f"--t-final must be positive, got {args.t_final}")
    entry = Path(args.entry)
    try:
        csv = output_csv(entry, args.out, args.force)
        # every import first: the entry imports JAX, which draws from np.random
        official = import_official()
        sp = import_sim_parameters(Path.cwd())
        module = import_entry(entry)
        t_final = float(sp.t_final if args.t_final is None else args.t_final)
        T, X, U, wrapper = seeded_run(official, sp, module.controller, args.seed, t_final)
    except SetupError as err:
        parser.error(str(err))
    csv.parent.mkdir(parents=True, exist_ok=True)
    official.save_trajectory(str(csv), T=T, X_meas=X, U_con=U)
    # the official wrapper appends inf to its reset times
    reset_times = [float(t) for t in getattr(wrapper, "reset_times", []) if math.isfinite(t)]
    summary = {
        "csv": str(csv),
        "seed": args.seed,
        "t_final": t_final,
        "steps": len(U),
        "reset_times": reset_times,
    }
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
