"""Scores of a trajectory, with the official RealAIGym definitions (SPEC section 3).

* up: end-effector height ``> 0.9 (l1 + l2)`` (0.45 m for the competition model);
* uptime: ``sum(diff(T, prepend=0)[up])`` [s] (reset phases count too);
* swing-ups: rising edges into up, counted only when more than 1.0 s has passed
  since the last *counted* one;
* RealAI score (v3): ``uptime / t_final``.

Extras, as the official leaderboard utilities define them: swing-up time (with
``has_to_stay``: the start of the final up phase), max torque, integrated
torque, torque smoothness (std of torque changes), energy, torque cost and
velocity cost; plus ``first_up_time_s`` (first time up), which is ours.

The official scorer reads the CSV file, which holds one row fewer than the
simulation (the final state is dropped): score ``T[:len(U)], X[:len(U)]`` to
get its numbers from an in-memory run (``score_trajectory`` does that when
``U`` is one shorter than ``T``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from vimppi_controller import model as m
from vimppi_controller.model import ModelParams

#: Fraction of ``l1 + l2`` the end effector must exceed to count as up.
UP_HEIGHT_FRACTION = 0.9
#: Minimum time between two counted swing-ups [s].
SWINGUP_DEADTIME = 1.0


def _params(params: ModelParams | str | None) -> ModelParams:
    if params is None:
        return m.make_params("pendubot")
    if isinstance(params, str):
        return m.make_params(params)
    return params


def _check_tx(T: Any, X: Any) -> tuple[np.ndarray, np.ndarray]:
    T = np.asarray(T, dtype=float)
    X = np.asarray(X, dtype=float)
    if T.ndim != 1 or X.ndim != 2 or X.shape[1] != 4 or len(T) != len(X):
        raise ValueError(f"need T of shape (N,) and X of shape (N, 4), got {T.shape} and {X.shape}")
    return T, X


def up_mask(X: Any, params: ModelParams | str | None = None) -> np.ndarray:
    """``(N,)`` bool: end-effector height above ``0.9 (l1 + l2)``.

    ``X`` is ``(N, 4)``; the height comes from ``model.ee_height_terms``.
    """
    p = _params(params)
    X = np.asarray(X, dtype=float)
    height = m.ee_height_terms(p, X[:, 0], X[:, 1], np)
    return height > UP_HEIGHT_FRACTION * (float(p.l1) + float(p.l2))


def uptime(T: Any, X: Any, params: ModelParams | str | None = None) -> float:
    """Time spent up [s]: ``sum(diff(T, prepend=0)[up])``."""
    T, X = _check_tx(T, X)
    return float(np.sum(np.diff(T, prepend=0.0)[up_mask(X, params)]))


def number_of_swingups(
    T: Any, X: Any, params: ModelParams | str | None = None, deadtime: float = SWINGUP_DEADTIME
) -> int:
    """Rising edges into up, at least ``deadtime`` [s] after the last counted one."""
    T, X = _check_tx(T, X)
    up = up_mask(X, params)
    rising = np.flatnonzero(up & ~np.concatenate([[False], up[:-1]]))
    last = -deadtime
    count = 0
    for i in rising:
        if T[i] - last > deadtime:
            count += 1
            last = T[i]
    return count


def swingup_time(
    T: Any, X: Any, params: ModelParams | str | None = None, t_final: float | None = None
) -> float:
    """Official swing-up time with ``has_to_stay``: start of the final up phase [s].

    As upstream: ``inf`` when the run is shorter than ``0.99 t_final``; the scan
    runs backwards from the second-to-last sample, so a run that is not up
    near its end gets ``T[-1]``.
    """
    T, X = _check_tx(T, X)
    if t_final is not None and T[-1] < 0.99 * t_final:
        return math.inf
    up = up_mask(X, params)
    index = len(T) - 1
    for i in range(len(up) - 2, 0, -1):
        if up[i]:
            index = i
        else:
            break
    return float(T[index])


def first_up_time(T: Any, X: Any, params: ModelParams | str | None = None) -> float:
    """First time the end effector is up [s]; ``inf`` if never."""
    T, X = _check_tx(T, X)
    up = np.flatnonzero(up_mask(X, params))
    return float(T[up[0]]) if len(up) else math.inf


def max_torque(U: Any) -> float:
    """``max |U|`` [Nm]."""
    return float(np.max(np.abs(np.asarray(U, dtype=float))))


def integrated_torque(T: Any, U: Any) -> float:
    """``sum_j sum_i |U[i, j]| (T[i+1] - T[i])`` [Nm s] (``U`` and ``T`` of equal length)."""
    T = np.asarray(T, dtype=float)
    U = np.asarray(U, dtype=float)
    dt = np.diff(T)
    return float(np.sum(np.abs(U[:-1, 0]) * dt) + np.sum(np.abs(U[:-1, 1]) * dt))


def torque_smoothness(U: Any) -> float:
    """``std(diff(U[:, 0])) + std(diff(U[:, 1]))`` [Nm]."""
    U = np.asarray(U, dtype=float)
    return float(np.std(np.diff(U[:, 0])) + np.std(np.diff(U[:, 1])))


def mechanical_energy(X: Any, U: Any) -> float:
    """``sum_j sum_i |diff(q_j)[i] U[i, j]|`` [J] (official ``get_energy``)."""
    X = np.asarray(X, dtype=float)
    U = np.asarray(U, dtype=float)
    e0 = np.sum(np.abs(np.diff(X[:, 0]) * U[:-1, 0]))
    e1 = np.sum(np.abs(np.diff(X[:, 1]) * U[:-1, 1]))
    return float(e0 + e1)


def torque_cost(T: Any, U: Any) -> float:
    """``sum_i U_i^T U_i dt_i`` [N^2 m^2 s] (official ``get_torque_cost``, R = I)."""
    T = np.asarray(T, dtype=float)
    U = np.asarray(U, dtype=float)
    return float(np.einsum("ij,i,ij", U[:-1], np.diff(T), U[:-1]))


def velocity_cost(T: Any, X: Any) -> float:
    """``sum_i dq_i^T dq_i dt_i`` [rad^2/s] (official ``get_velocity_cost``, Q = I)."""
    T = np.asarray(T, dtype=float)
    V = np.asarray(X, dtype=float)[:, 2:]
    return float(np.einsum("ij,i,ij", V[:-1], np.diff(T), V[:-1]))


def balance_spread(T: Any, X: Any, U: Any, t_from: float) -> dict[str, float]:
    """How calmly a controller holds the pendulum from ``t_from`` on.

    ``T (N,)``, ``X (N, 4)``, ``U (N, 2)`` or ``(N - 1, 2)`` (an in-memory run:
    the final state is dropped). Returns ``max |dq1|``, ``max |dq2|`` [rad/s] and
    the torque std of the actuated joint(s) ``std(U)`` summed over joints [Nm]
    over the samples with ``T >= t_from``; a balancing controller that chatters
    shows large values although it stays up.
    """
    T = np.asarray(T, dtype=float)
    X = np.asarray(X, dtype=float)
    U = np.asarray(U, dtype=float)
    if len(U) == len(T) - 1:
        T, X = T[:-1], X[:-1]
    sel = np.greater_equal(T, t_from)
    if not np.any(sel):
        raise ValueError(f"no samples at or after t = {t_from} s (the run ends at {T[-1]} s)")
    return {
        "max_abs_dq1": float(np.max(np.abs(X[sel, 2]))),
        "max_abs_dq2": float(np.max(np.abs(X[sel, 3]))),
        "torque_std_nm": float(np.sum(np.std(U[sel], axis=0))),
    }


def score_trajectory(
    T: Any,
    X: Any,
    U: Any | None = None,
    params: ModelParams | str | None = None,
    t_final: float | None = None,
) -> dict[str, Any]:
    """All scores of a trajectory as a JSON-ready dict.

    Args:
        T: ``(N,)`` time [s].
        X: ``(N, 4)`` measured states.
        U: ``(N, 2)`` or ``(N - 1, 2)`` torques [Nm] (optional: without it the
            torque extras are omitted). When ``U`` is one shorter than ``T``
            (an in-memory run) the final state is dropped first, as the
            official file writer does, so the numbers equal the official
            scorer's on the saved file.
        params: model (or robot name) for the link lengths; default pendubot.
        t_final: run length [s] that normalises the RealAI score and the
            swing-up time check; default ``T[-1] + (T[1] - T[0])`` (60 s for an
            official 30000-row file).

    Returns:
        ``uptime_s``, ``n_swingups``, ``realai_score``, ``swingup_time_s``,
        ``first_up_time_s``, ``n_samples``, ``t_final`` and, with ``U``,
        ``max_torque_nm``, ``integrated_torque_nms``, ``torque_smoothness_nm``,
        ``energy_j``, ``torque_cost``, ``velocity_cost``. Non-finite times are
        ``None`` (JSON has no infinity).
    """
    T, X = _check_tx(T, X)
    if U is not None:
        U = np.asarray(U, dtype=float)
        if U.ndim != 2 or U.shape[1] != 2:
            raise ValueError(f"U must have shape (N, 2), got {U.shape}")
        if len(U) == len(T) - 1:
            T, X = T[:-1], X[:-1]
        elif len(U) != len(T):
            raise ValueError(f"U has {len(U)} rows; T has {len(T)} (need N or N - 1)")
    if len(T) < 2:
        raise ValueError("a trajectory needs at least two samples to be scored")
    if t_final is None:
        t_final = round(float(T[-1] + (T[1] - T[0])), 9)
    up_s = uptime(T, X, params)
    scores: dict[str, Any] = {
        "uptime_s": up_s,
        "n_swingups": number_of_swingups(T, X, params),
        "realai_score": up_s / t_final,
        "swingup_time_s": _finite(swingup_time(T, X, params, t_final)),
        "first_up_time_s": _finite(first_up_time(T, X, params)),
        "n_samples": len(T),
        "t_final": t_final,
    }
    if U is not None:
        scores.update(
            max_torque_nm=max_torque(U),
            integrated_torque_nms=integrated_torque(T, U),
            torque_smoothness_nm=torque_smoothness(U),
            energy_j=mechanical_energy(X, U),
            torque_cost=torque_cost(T, U),
            velocity_cost=velocity_cost(T, X),
        )
    return scores


def _finite(v: float) -> float | None:
    return v if math.isfinite(v) else None
