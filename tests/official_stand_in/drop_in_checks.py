"""Run the project's drop-in paths on top of the stand-in official package.

Run by ``tests/test_official_base.py`` in a subprocess with
``tests/official_stand_in`` first on ``PYTHONPATH`` (the base class of
``vimppi_controller``'s controllers is chosen at import). It prints one JSON
object on its last stdout line; the test compares it with the same runs made
in the test process on the local base class.

    PYTHONPATH=tests/official_stand_in python tests/official_stand_in/drop_in_checks.py OUT_DIR

Checks (each a key of the JSON object):

* ``base``: which ``AbstractController`` the project uses;
* ``episode``: one perturbed episode (zero controller, ``EPISODE`` settings)
  run twice through ``run_episode`` (the second run re-initialises the wrapper);
* ``leaderboard``: ``execute_run`` of a tiny zero-controller run into OUT_DIR;
* ``entry``: ``con_vimppi.py`` (pendubot) imported with ``VIMPPI_OVERRIDES``
  (``ENTRY_OVERRIDES``), a few calls of the official-style
  ``get_control_output``, then a short ``run_entry`` into OUT_DIR;
* ``ar_eapo``: the ``ar-eapo`` controller with the project's own policy,
  through the official-style ``get_control_output``.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
#: run_episode settings of the perturbed episode: a few seconds, a few resets.
EPISODE: dict[str, Any] = {"robot": "pendubot", "seed": 1, "t_final": 3.0, "n_disturbances": 3}
#: execute_run settings of the leaderboard run.
LEADERBOARD: dict[str, Any] = {"robot": "acrobot", "controller": "zero", "seed": 1, "t_final": 1.0}
#: VIMPPI_OVERRIDES of the entry: small enough to compile in seconds.
ENTRY_OVERRIDES = "samples=64;horizon=5"
ENTRY = ROOT / "scripts/realaigym/leaderboard/pendubot/simulation_v3/con_vimppi.py"
#: States and times of the entry's and the AR-EAPO controller's calls.
CALLS = [
    ([0.0, 0.0, 0.0, 0.0], 0.0),
    ([0.3, -0.2, 1.0, 0.5], 0.002),
    ([2.9, 0.1, -0.4, 0.2], 0.004),
]


def array_sha256(a: Any) -> str:
    """Hash of a float64 array's bytes (bit-exact comparison across processes)."""
    return hashlib.sha256(np.ascontiguousarray(a, dtype=np.float64).tobytes()).hexdigest()


def base_info() -> dict[str, Any]:
    from vimppi_controller import abstract_controller as ac

    return {
        "official": ac.OFFICIAL_BASE,
        "module": ac.AbstractController.__module__,
        "file": str(sys.modules[ac.AbstractController.__module__].__file__),
    }


def episode() -> dict[str, Any]:
    from vimppi_controller.abstract_controller import ZeroController
    from vimppi_controller.harness.episode import run_episode

    controller = ZeroController()
    settings = dict(EPISODE)
    robot = settings.pop("robot")
    runs = [run_episode(controller, robot, **settings) for _ in range(2)]
    return {
        "intervals": [runs[0].disturbance_intervals, runs[1].disturbance_intervals],
        "X_sha256": [array_sha256(r.X) for r in runs],
        "n_steps": len(runs[0].U),
        "uptime_s": runs[0].scores["uptime_s"],
        "official_logs": {
            "u_hist": getattr(controller, "u_hist", None),
            "has_filter": hasattr(controller, "filter"),
        },
    }


def leaderboard(out: Path) -> dict[str, Any]:
    from vimppi_controller.leaderboard.runs import ControllerSpec, RunSpec, execute_run

    run = RunSpec(
        LEADERBOARD["robot"],
        ControllerSpec(LEADERBOARD["controller"]),
        LEADERBOARD["seed"],
        LEADERBOARD["t_final"],
    )
    record = execute_run(run, out / "leaderboard")
    folder = Path(record["path"])
    return {
        "record": {k: record[k] for k in ("uptime_s", "n_swingups", "steps", "calls")},
        "files": sorted(p.name for p in folder.iterdir()),
        "csv_sha256": hashlib.sha256((folder / "sim_swingup.csv").read_bytes()).hexdigest(),
    }


def _calls(controller: Any) -> list[dict[str, Any]]:
    out = []
    for x, t in CALLS:
        before = len(controller.u_hist)
        u = controller.get_control_output(np.array(x), t)
        out.append(
            {
                "u": [float(v) for v in u],
                "logged": len(controller.u_hist) - before,
                "last_logged": [float(v) for v in controller.u_hist[-1]],
                "filtered_logged": len(controller.x_filt_hist),
            }
        )
    return out


def entry(out: Path) -> dict[str, Any]:
    import importlib.util

    os.environ["VIMPPI_OVERRIDES"] = ENTRY_OVERRIDES
    script = ROOT / "scripts" / "realaigym" / "run_entry.py"
    spec = importlib.util.spec_from_file_location("run_entry", script)
    assert spec is not None and spec.loader is not None
    run_entry = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(run_entry)
    module = run_entry.load_entry(ENTRY)
    controller = module.controller
    result = {
        "class_bases": [f"{c.__module__}.{c.__qualname__}" for c in type(controller).__mro__],
        "samples": controller.config.mppi.samples,
        "horizon": controller.config.mppi.horizon,
        "name": module.leaderboard_config["name"],
        "u_hist_after_init": [list(map(float, u)) for u in controller.u_hist],
        "calls": _calls(controller),
    }
    summary = run_entry.run_entry(module, out / "entries", seed=0, t_final=0.5, progress=False)
    result["run_entry_files"] = summary["files"]
    return result


def ar_eapo() -> dict[str, Any]:
    from ar_eapo_policy.controller import make_ar_eapo_controller

    controller = make_ar_eapo_controller("pendubot")
    controller.init()
    return {"goal": [float(v) for v in controller.goal], "calls": _calls(controller)}


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print("usage: drop_in_checks.py OUT_DIR", file=sys.stderr)
        return 2
    out = Path(argv[0])
    out.mkdir(parents=True, exist_ok=True)
    report = {
        "base": base_info(),
        "episode": episode(),
        "leaderboard": leaderboard(out),
        "entry": entry(out),
        "ar_eapo": ar_eapo(),
    }
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
