"""The RealAIGym performance leaderboard (``simulation_v2``): a 10 s swing-up, scored by cost.

Protocol (SPEC section 9; official ``leaderboard/<robot>/simulation_v2/``): 10 s
from rest, RK4 at 0.002 s on the nominal plant (design C.1 model 1.0 with
Ir, b, cf = 0, torque limit [6, 0] / [0, 6]), no disturbances. The official
scorer (``analysis/leaderboard.py``, ``leaderboard_scores(score_version="v2")``)
reads the saved file (5000 rows, the final state dropped) and computes:

* swing-up time: start of the final up phase (end effector above 0.9 (l1 + l2));
  the swing-up succeeds when that is before the last row;
* energy ``sum |dq U|`` [J], torque cost ``sum U^2 dt``, torque smoothness
  ``std(diff U)`` summed over joints [Nm], velocity cost ``sum dq^2 dt``;
* RealAI score v2 ``success (1 - 1/5 sum_i tanh(pi w_i c_i / n_i))`` with weights
  ``w = 1`` and the normalisations ``NORMALIZE``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from vimppi_controller import model as m
from vimppi_controller.harness import scoring
from vimppi_controller.harness.simulator import DT, X0, SimulationResult, Simulator
from vimppi_controller.model import ModelParams

#: Run length [s].
T_FINAL = 10.0
#: The v2 criteria in the official order, with their weights and normalisations.
CRITERIA: tuple[str, ...] = (
    "swingup_time",
    "energy",
    "tau_cost",
    "tau_smoothness",
    "velocity_cost",
)
WEIGHTS: dict[str, float] = {c: 1.0 for c in CRITERIA} | {"max_tau": 0.0, "integ_tau": 0.0}
NORMALIZE: dict[str, float] = {
    "swingup_time": 20.0,
    "energy": 60.0,
    "tau_cost": 20.0,
    "tau_smoothness": 0.1,
    "velocity_cost": 400.0,
    "max_tau": 1.0,
    "integ_tau": 10.0,
}
#: Header of the official ``leaderboard_entry.csv`` for these weights.
ENTRY_HEADER = (
    "Controller,Short Controller Description,Swingup Success,Swingup Time [s],Energy [J],"
    "Torque Cost[N²m²],Torque Smoothness [Nm],Velocity Cost [m²/s²],RealAI Score,Username"
)


def nominal_params(robot: str) -> ModelParams:
    """The simulation_v2 plant (the robustness_v2 nominal model)."""
    return m.make_params(robot)


def v2_scores(T: Any, X: Any, U: Any, params: ModelParams | str) -> dict[str, Any]:
    """The simulation_v2 criteria and RealAI score of a saved trajectory.

    Args:
        T: ``(N,)`` time [s]; X: ``(N, 4)`` measured states; U: ``(N, 2)``
            commanded torques [Nm] (the file's rows). An in-memory run with
            ``N + 1`` states is cut to the file's ``N`` rows first.
        params: the model or the robot name (link lengths for the height line).
    """
    T = np.asarray(T, dtype=float)
    X = np.asarray(X, dtype=float)
    U = np.asarray(U, dtype=float)
    if len(T) == len(U) + 1:
        T, X = T[:-1], X[:-1]
    if not (len(T) == len(X) == len(U)) or len(T) < 2:
        raise ValueError(
            f"T, X and U need the same number of rows (>= 2), got {len(T)}, {len(X)}, {len(U)}"
        )
    p = m.make_params(params) if isinstance(params, str) else params
    crit = {
        "swingup_time": scoring.swingup_time(T, X, p),
        "energy": scoring.mechanical_energy(X, U),
        "tau_cost": scoring.torque_cost(T, U),
        "tau_smoothness": scoring.torque_smoothness(U),
        "velocity_cost": scoring.velocity_cost(T, X),
        "max_tau": scoring.max_torque(U),
        "integ_tau": scoring.integrated_torque(T, U),
    }
    success = int(crit["swingup_time"] < T[-1])
    nonzero = sum(1 for w in WEIGHTS.values() if w != 0.0)
    penalty = sum(math.tanh(math.pi * WEIGHTS[k] * crit[k] / NORMALIZE[k]) for k in WEIGHTS)
    return {
        **{k: float(v) for k, v in crit.items()},
        "success": success,
        "realai_score": success * (1.0 - penalty / nonzero),
        "n_samples": len(T),
    }


def run_performance(
    controller: Any, robot: str, *, params: ModelParams | None = None
) -> tuple[SimulationResult, dict[str, Any]]:
    """``reset()``, ``init()``, the 10 s swing-up, and its v2 scores (of the file's rows)."""
    plant = nominal_params(robot) if params is None else params
    controller.reset()
    controller.init()
    res = Simulator(plant, DT).simulate(controller, t_final=T_FINAL, x0=X0)
    return res, v2_scores(res.T, res.X, res.U, m.make_params(robot))


def entry_row(name: str, description: str, username: str, scores: Mapping[str, Any]) -> str:
    """One line of the official ``leaderboard_entry.csv`` (the official rounding)."""
    cells = [
        name,
        description.replace(",", ";"),
        f"{int(scores['success'])}/1",
        str(round(scores["swingup_time"], 2)),
        str(round(scores["energy"], 2)),
        str(round(scores["tau_cost"], 2)),
        str(round(scores["tau_smoothness"], 3)),
        str(round(scores["velocity_cost"], 2)),
        str(round(scores["realai_score"], 3)),
        username,
    ]
    return ",".join(cells)


def read_entry(path: str | Path) -> dict[str, str]:
    """The data row of an official ``leaderboard_entry.csv`` as header -> text."""
    lines = Path(path).read_text(encoding="utf-8").strip().splitlines()
    if len(lines) < 2:
        raise ValueError(f"{path}: expected a header and one row")
    return dict(zip(lines[0].split(","), lines[1].split(","), strict=True))
