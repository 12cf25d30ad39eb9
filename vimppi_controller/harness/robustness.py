"""The RealAIGym robustness leaderboard (``robustness_v2``) on the faithful simulator.

Protocol (SPEC section 9; official ``leaderboard/<robot>/robustness_v2/`` and
``analysis/benchmark.py``): 10 s from rest, RK4 at 0.002 s, goal upright. A run
succeeds when its *final* state, wrapped with ``wrap_angles_top``, lies strictly
within ``EPS = [0.35, 0.35, 1.0, 1.0]`` of ``[pi, 0, 0, 0]``. Six criteria, 722
runs per controller and robot:

==========================  =====================================================  =====
criterion                   varied                                                 runs
==========================  =====================================================  =====
``model``                   Ir, m1r1, I1, b1, cf1, m2r2, m2, I2, b2, cf2, 21 each  210
``velocity_noise``          velocity measurement noise sigma, 21 x 10 repetitions  210
``torque_noise``            torque noise sigma on the actuated joint, 21 x 10      210
``torque_step_response``    motor responsiveness 0.1 ... 2.0                       21
``time_delay``              measurement delay 0 ... 0.04 s (mode ``posvel``)       21
``perturbations``           3 random torque pulses per joint, 50 repetitions       50
==========================  =====================================================  =====

The plant changes, the controller keeps its own nominal model. Before every
run the controller's ``reset()`` and then ``init()`` are called, as upstream.
Scores: ``model`` pools its 210 runs; the two noise criteria count a value as
passed when more than half of its repetitions succeed; the others are
successes / runs. The overall score is the mean of the six.

The random criteria draw from explicit seeds (``RobustnessRun.seed``, derived
from a base seed, the criterion, the value and the repetition), so a stored
run can be reproduced; upstream draws from NumPy's unseeded global generator,
so only the distribution is the same, not the draws.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vimppi_controller import model as m
from vimppi_controller.harness.conditions import Conditions, random_pulses
from vimppi_controller.harness.simulator import DT, X0, Simulator
from vimppi_controller.model import ModelParams

#: Run length [s].
T_FINAL = 10.0
#: Goal state and the final-state tolerance of the success check.
GOAL = (math.pi, 0.0, 0.0, 0.0)
EPS = (0.35, 0.35, 1.0, 1.0)
#: Number of values per varied quantity.
N_VAR = 21
#: Repetitions of each noise value, and of the perturbation criterion.
NOISE_REPETITIONS = 10
PERTURBATION_REPETITIONS = 50
#: Perturbation settings (pulses per joint, min spacing [s], width and amplitude ranges).
PERTURBATION_SETTINGS: dict[str, Any] = {
    "n_per_joint": 3,
    "min_t_dist": 1.0,
    "sigma_minmax": (0.05, 0.1),
    "amplitude_minmax": (0.5, 5.0),
}
#: Delay mode of the delay criterion, noise mode of the velocity-noise criterion.
DELAY_MODE = "posvel"
#: Cost matrices of the official benchmarker (its ``free_cost``; no score uses it).
COST_Q = np.diag([1.0, 1.0, 0.01, 0.01])
COST_R = np.eye(2)
COST_QF = np.diag([100.0, 100.0, 10.0, 10.0])

#: The six criteria, in the order of the published tables.
CRITERIA: tuple[str, ...] = (
    "model",
    "velocity_noise",
    "torque_noise",
    "torque_step_response",
    "time_delay",
    "perturbations",
)
#: The model parameters varied by the model criterion, in the official order.
MODEL_PARAMETERS: tuple[str, ...] = (
    "Ir",
    "m1r1",
    "I1",
    "b1",
    "cf1",
    "m2r2",
    "m2",
    "I2",
    "b2",
    "cf2",
)
#: Names of the official ``benchmark_results.pkl`` sections.
OFFICIAL_SECTIONS: dict[str, str] = {
    "model": "model_robustness",
    "velocity_noise": "meas_noise_robustness",
    "torque_noise": "u_noise_robustness",
    "torque_step_response": "u_responsiveness_robustness",
    "time_delay": "delay_robustness",
    "perturbations": "perturbation_robustness",
}
_CRITERION_ID = {name: i for i, name in enumerate(CRITERIA)}


def check_criteria(names: Iterable[str]) -> list[str]:
    """Validate criterion names (in the given order, no duplicates)."""
    out = []
    for name in names:
        if name not in _CRITERION_ID:
            raise ValueError(f"unknown criterion {name!r}: choose from {', '.join(CRITERIA)}")
        if name in out:
            raise ValueError(f"criterion {name!r} is listed more than once")
        out.append(name)
    return out


def nominal_params(robot: str) -> ModelParams:
    """The nominal plant: design C.1 model 1.0 with Ir, b, cf = 0, limits [6, 0] / [0, 6]."""
    return m.make_params(robot)


def model_variation_lists(params: ModelParams, n: int = N_VAR) -> dict[str, list[float]]:
    """The official variation lists of the model criterion.

    ``Ir``: ``linspace(0, 1e-4, n)``; ``b``: ``linspace(-0.1, 0.1, n)``; ``cf``:
    ``linspace(-0.2, 0.2, n)``; the others ``x * linspace(0.75, 1.25, n)`` of the
    nominal ``x`` (``m1r1 = m1 r1``, ``m2r2 = m2 r2``; upstream ``get_par_list``).
    """
    rel = np.linspace(0.75, 1.25, n)
    p = params.as_floats()
    lists = {
        "Ir": np.linspace(0.0, 1e-4, n),
        "m1r1": (p.m1 * p.r1) * rel,
        "I1": p.I1 * rel,
        "b1": np.linspace(-0.1, 0.1, n),
        "cf1": np.linspace(-0.2, 0.2, n),
        "m2r2": (p.m2 * p.r2) * rel,
        "m2": p.m2 * rel,
        "I2": p.I2 * rel,
        "b2": np.linspace(-0.1, 0.1, n),
        "cf2": np.linspace(-0.2, 0.2, n),
    }
    return {k: [float(v) for v in lists[k]] for k in MODEL_PARAMETERS}


def varied_model(params: ModelParams, parameter: str, value: float) -> ModelParams:
    """The plant with one model parameter changed, as the official benchmarker builds it.

    ``m1r1`` and ``m2r2`` change only the CoM distance (``r = value / m``);
    ``m2`` changes only the mass; the others replace the parameter.
    """
    v = float(value)
    p = params.as_floats()
    if parameter == "m1r1":
        changes = {"r1": v / p.m1}
    elif parameter == "m2r2":
        changes = {"r2": v / p.m2}
    elif parameter in MODEL_PARAMETERS:
        changes = {parameter: v}
    else:
        raise ValueError(
            f"unknown model parameter {parameter!r}: choose from {', '.join(MODEL_PARAMETERS)}"
        )
    return params._replace(**{k: type(getattr(params, k))(val) for k, val in changes.items()})


@dataclass(frozen=True)
class RobustnessRun:
    """One run of the protocol.

    Attributes:
        criterion: one of ``CRITERIA``.
        parameter: the varied quantity (a model parameter name, ``sigma``,
            ``u_responsiveness``, ``delay``, or ``repetition`` for perturbations).
        index: index of ``value`` in its list.
        value: the value of ``parameter`` (the repetition number for perturbations).
        repetition: repetition of that value (0 for deterministic criteria).
        seed: noise / pulse seed (``None`` for deterministic criteria).
    """

    criterion: str
    parameter: str
    index: int
    value: float
    repetition: int = 0
    seed: int | None = None

    @property
    def key(self) -> str:
        """Unique name within a suite: ``criterion/parameter/index/repetition``."""
        return f"{self.criterion}/{self.parameter}/{self.index}/{self.repetition}"

    @property
    def random(self) -> bool:
        return self.seed is not None


def run_seed(base_seed: int, criterion: str, index: int, repetition: int) -> int:
    """A 32-bit seed from ``(base_seed, criterion, value index, repetition)``."""
    seq = np.random.SeedSequence(
        [int(base_seed), _CRITERION_ID[criterion], int(index), int(repetition)]
    )
    return int(seq.generate_state(1)[0])


def quick_indices(n: int = N_VAR) -> list[int]:
    """The value indices of ``--quick``: the ends, the middle and two more (5 of 21)."""
    return sorted({0, n // 4, n // 2, (3 * n) // 4, n - 1})


def protocol_runs(
    robot: str,
    criteria: Sequence[str] = CRITERIA,
    *,
    base_seed: int = 0,
    quick: bool = False,
    params: ModelParams | None = None,
) -> list[RobustnessRun]:
    """All runs of ``criteria`` (722 for the six), or the ``quick`` subset.

    ``quick``: 5 values per list, 2 repetitions per noise value, 5 perturbation
    runs (smoke tests; not the official score).
    """
    m.check_robot(robot)
    params = nominal_params(robot) if params is None else params
    idx = quick_indices() if quick else list(range(N_VAR))
    reps = 2 if quick else NOISE_REPETITIONS
    runs: list[RobustnessRun] = []
    for criterion in check_criteria(criteria):
        if criterion == "model":
            for name, values in model_variation_lists(params).items():
                runs += [RobustnessRun(criterion, name, i, values[i]) for i in idx]
        elif criterion in ("velocity_noise", "torque_noise"):
            hi = 0.5 if criterion == "velocity_noise" else 1.1
            values = [float(v) for v in np.linspace(0.0, hi, N_VAR)]
            for i in idx:
                for r in range(reps):
                    seed = run_seed(base_seed, criterion, i, r)
                    runs.append(RobustnessRun(criterion, "sigma", i, values[i], r, seed))
        elif criterion == "torque_step_response":
            values = [float(v) for v in np.linspace(0.1, 2.0, N_VAR)]
            runs += [RobustnessRun(criterion, "u_responsiveness", i, values[i]) for i in idx]
        elif criterion == "time_delay":
            values = [float(v) for v in np.linspace(0.0, 0.04, N_VAR)]
            runs += [RobustnessRun(criterion, "delay", i, values[i]) for i in idx]
        else:  # perturbations
            n = 5 if quick else PERTURBATION_REPETITIONS
            for r in range(n):
                seed = run_seed(base_seed, criterion, r, 0)
                runs.append(RobustnessRun(criterion, "repetition", r, float(r), 0, seed))
    return runs


def run_setup(
    robot: str, run: RobustnessRun, params: ModelParams | None = None
) -> tuple[ModelParams, Conditions, dict[str, Any]]:
    """The plant, the conditions and the pulse description of one run."""
    plant = nominal_params(robot) if params is None else params
    info: dict[str, Any] = {}
    c = run.criterion
    if c == "model":
        return varied_model(plant, run.parameter, run.value), Conditions(), info
    if c == "velocity_noise":
        s = run.value
        return plant, Conditions(meas_noise_sigmas=(0.0, 0.0, s, s), noise_seed=run.seed), info
    if c == "torque_noise":
        limit = np.asarray(plant.torque_limit, dtype=float)
        sig = tuple(run.value if limit[i] != 0.0 else 0.0 for i in range(2))
        return plant, Conditions(u_noise_sigmas=sig, noise_seed=run.seed), info
    if c == "torque_step_response":
        return plant, Conditions(u_responsiveness=run.value), info
    if c == "time_delay":
        return plant, Conditions(delay=run.value, delay_mode=DELAY_MODE), info
    if c == "perturbations":
        rng = np.random.default_rng(run.seed)
        pulses, info = random_pulses(rng, T_FINAL, DT, **PERTURBATION_SETTINGS)
        return plant, Conditions(perturbation=pulses), info
    raise ValueError(f"unknown criterion {c!r}: choose from {', '.join(CRITERIA)}")


def wrap_angles_top(x: Sequence[float]) -> np.ndarray:
    """``[q1 mod 2 pi, (q2 + pi) mod 2 pi - pi, dq1, dq2]`` (official ``wrap_angles_top``)."""
    y = np.array(x, dtype=float)
    y[0] = y[0] % (2.0 * np.pi)
    y[1] = (y[1] + np.pi) % (2.0 * np.pi) - np.pi
    return y


def final_state_success(x_final: Sequence[float]) -> bool:
    """Whether the wrapped final state lies strictly within ``EPS`` of ``GOAL``."""
    w = wrap_angles_top(x_final)
    return bool(all(abs(w[i] - GOAL[i]) < EPS[i] for i in range(4)))


def free_cost(X: Any, U: Any) -> float:
    """The official benchmarker's cost in ``free`` mode (unwrapped states; not scored).

    ``X (N, 4)``, ``U (N - 1, 2)``: ``sum x^T Q x / (N - 1) + sum u^T R u / (N - 1)
    + x_N^T Qf x_N`` with ``x = X - GOAL``.
    """
    X = np.asarray(X, dtype=float)
    U = np.asarray(U, dtype=float)
    goal = np.asarray(GOAL)
    E = X[:-1] - goal
    xf = X[-1] - goal
    n = len(X) - 1
    x_cost = np.einsum("jl, jk, lk", E.T, COST_Q, E) / n
    u_cost = np.einsum("jl, jk, lk", U.T, COST_R, U) / n
    return float(x_cost + u_cost + np.einsum("i, ij, j", xf, COST_QF, xf))


@dataclass(frozen=True)
class RobustnessResult:
    """The outcome of one run (see ``record`` for the stored form)."""

    run: RobustnessRun
    success: bool
    x_final: tuple[float, ...]
    free_cost: float
    wall_s: float
    steps: int
    pulses: dict[str, Any]
    T: np.ndarray | None = None
    X: np.ndarray | None = None
    U: np.ndarray | None = None
    X_meas: np.ndarray | None = None
    U_con: np.ndarray | None = None

    def record(self) -> dict[str, Any]:
        """JSON-ready per-run record."""
        r = self.run
        out: dict[str, Any] = {
            "key": r.key,
            "criterion": r.criterion,
            "parameter": r.parameter,
            "index": r.index,
            "value": r.value,
            "repetition": r.repetition,
            "seed": r.seed,
            "success": self.success,
            "x_final": list(self.x_final),
            "x_final_wrapped_top": wrap_angles_top(self.x_final).tolist(),
            "free_cost": self.free_cost if math.isfinite(self.free_cost) else None,
            "steps": self.steps,
            "wall_s": round(self.wall_s, 4),
        }
        if self.pulses:
            out["pulses"] = self.pulses
        return out


def run_robustness(
    controller: Any,
    robot: str,
    run: RobustnessRun,
    *,
    params: ModelParams | None = None,
    keep_trajectory: bool = False,
) -> RobustnessResult:
    """One run: ``reset()``, ``init()``, 10 s under the run's plant and conditions, scored.

    Args:
        controller: an ``AbstractController`` with its goal set (built once,
            reused for every run, as the official benchmarker does).
        robot: ``pendubot`` | ``acrobot``.
        run: the run.
        params: nominal plant (default ``nominal_params(robot)``).
        keep_trajectory: keep ``T, X, U, X_meas, U_con`` in the result.
    """
    plant, conditions, pulses = run_setup(robot, run, params)
    controller.reset()
    controller.init()
    wall0 = time.perf_counter()
    res = Simulator(plant, DT).simulate(controller, t_final=T_FINAL, x0=X0, conditions=conditions)
    wall = time.perf_counter() - wall0
    x_final = tuple(float(v) for v in res.X[-1])
    finite = bool(np.all(np.isfinite(res.X)))
    return RobustnessResult(
        run=run,
        success=finite and final_state_success(x_final),
        x_final=x_final,
        free_cost=free_cost(res.X, res.U) if finite else math.inf,
        wall_s=wall,
        steps=len(res.U),
        pulses=pulses,
        T=res.T if keep_trajectory else None,
        X=res.X if keep_trajectory else None,
        U=res.U if keep_trajectory else None,
        X_meas=(res.X_meas if res.X_meas is not None else res.X[:-1]) if keep_trajectory else None,
        U_con=(res.U_con if res.U_con is not None else res.U) if keep_trajectory else None,
    )


def criterion_score(criterion: str, records: Iterable[Mapping[str, Any]]) -> tuple[float, int, int]:
    """``(score, passed, counted)`` of one criterion from its run records.

    Noise criteria: a value passes when more than half of its repetitions
    succeed (``counted`` = values); the others: ``counted`` = runs.
    """
    recs = [r for r in records if r["criterion"] == criterion]
    if not recs:
        raise ValueError(f"no runs of criterion {criterion!r}")
    if criterion in ("velocity_noise", "torque_noise"):
        by_value: dict[int, list[bool]] = {}
        for r in recs:
            by_value.setdefault(int(r["index"]), []).append(bool(r["success"]))
        passed = sum(1 for s in by_value.values() if np.average(s) > 0.5)
        return passed / len(by_value), passed, len(by_value)
    passed = sum(1 for r in recs if r["success"])
    return passed / len(recs), passed, len(recs)


def official_results(records: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """The runs in the layout of the official ``benchmark_results.pkl`` (``benchmarker.res``).

    ``double_pendulum.analysis.benchmark_scores.get_scores`` reads this (its
    perturbation section as ``successes`` over the repetitions, as upstream writes it).
    """
    recs = sorted(
        records, key=lambda r: (r["criterion"], r["parameter"], r["index"], r["repetition"])
    )
    by: dict[str, list[Mapping[str, Any]]] = {}
    for r in recs:
        by.setdefault(r["criterion"], []).append(r)
    out: dict[str, Any] = {}

    def cost(r: Mapping[str, Any]) -> float:
        return float(r["free_cost"]) if r["free_cost"] is not None else math.inf

    if "model" in by:
        res: dict[str, Any] = {}
        for name in MODEL_PARAMETERS:
            rs = [r for r in by["model"] if r["parameter"] == name]
            if rs:
                res[name] = {
                    "values": [r["value"] for r in rs],
                    "free_costs": [cost(r) for r in rs],
                    "successes": [bool(r["success"]) for r in rs],
                }
        out["model_robustness"] = res
    for crit in ("velocity_noise", "torque_noise"):
        if crit not in by:
            continue
        idx = sorted({int(r["index"]) for r in by[crit]})
        values = [next(r["value"] for r in by[crit] if int(r["index"]) == i) for i in idx]
        grid = [[r for r in by[crit] if int(r["index"]) == i] for i in idx]
        succ = [[bool(r["success"]) for r in g] for g in grid]
        costs = [[cost(r) for r in g] for g in grid]
        if crit == "velocity_noise":
            out["meas_noise_robustness"] = {
                "None": {
                    "noise_sigma_list": values,
                    "free_costs": costs,
                    "successes": succ,
                    "noise_mode": "vel",
                },
            }
        else:
            out["u_noise_robustness"] = {
                "u_noise_sigma_list": values,
                "free_costs": costs,
                "successes": succ,
            }
    if "torque_step_response" in by:
        rs = by["torque_step_response"]
        out["u_responsiveness_robustness"] = {
            "u_responsivenesses": [r["value"] for r in rs],
            "free_costs": [cost(r) for r in rs],
            "successes": [bool(r["success"]) for r in rs],
        }
    if "time_delay" in by:
        rs = by["time_delay"]
        out["delay_robustness"] = {
            "delay_mode": DELAY_MODE,
            "measurement_delay": [r["value"] for r in rs],
            "free_costs": [cost(r) for r in rs],
            "successes": [bool(r["success"]) for r in rs],
        }
    if "perturbations" in by:
        rs = by["perturbations"]
        out["perturbation_robustness"] = {
            "mu_list": [r.get("pulses", {}).get("mu") for r in rs],
            "sigma_list": [r.get("pulses", {}).get("sigma") for r in rs],
            "amplitudes_list": [r.get("pulses", {}).get("amplitude") for r in rs],
            "free_costs": [cost(r) for r in rs],
            "successes": [bool(r["success"]) for r in rs],
        }
    return out
