"""Trajectory files in the official RealAIGym CSV format, and ``scores.json``.

The official ``save_trajectory(path, T=T, X_meas=X, U_con=U)`` writes the header
``time,pos_meas1,pos_meas2,vel_meas1,vel_meas2,tau_con1,tau_con2`` with NumPy's
default ``%.18e`` format and truncates every column to the shortest one, the
torques, so a 60 s run (30001 states, 30000 torques) becomes 30000 rows. Row
``i`` holds the state at ``T[i]`` and the torque applied from ``T[i]`` to
``T[i+1]``. ``read_csv`` accepts gzip files (``.gz``) and the official
alternative column names (``pos1 ... tau2``), and refuses (``TrajectoryError``)
a file that would score as nonsense: non-numeric or non-finite entries, or a
time column that does not strictly increase; the message names the row.
"""

from __future__ import annotations

import gzip
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

#: Header of the official simulation trajectory file.
CSV_COLUMNS: tuple[str, ...] = (
    "time", "pos_meas1", "pos_meas2", "vel_meas1", "vel_meas2", "tau_con1", "tau_con2",
)  # fmt: skip

_STATE_COLUMNS = (
    ("pos_meas1", "pos_meas2", "vel_meas1", "vel_meas2"),
    ("pos1", "pos2", "vel1", "vel2"),
)
_TORQUE_COLUMNS = (("tau_con1", "tau_con2"), ("tau1", "tau2"))


class TrajectoryError(ValueError):
    """A trajectory file is malformed; the message names the file and the row."""


@dataclass(frozen=True)
class TrajectoryData:
    """A trajectory read from a file: ``T (N,)`` [s], ``X (N, 4)``, ``U (N, 2)`` [Nm] or None."""

    T: np.ndarray
    X: np.ndarray
    U: np.ndarray | None


def write_csv(path: str | Path, T: Any, X: Any, U: Any) -> Path:
    """Write the official CSV (gzip when ``path`` ends with ``.gz``).

    ``T (N,)``, ``X (N, 4)``, ``U (M, 2)``: every column is cut to
    ``min(N, M)`` rows, as the official writer does.
    """
    T = np.asarray(T, dtype=float).reshape(-1)
    X = np.asarray(X, dtype=float).reshape(-1, 4)
    U = np.asarray(U, dtype=float).reshape(-1, 2)
    n = min(len(T), len(X), len(U))
    data = np.column_stack([T[:n], X[:n], U[:n]])
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(path, data, delimiter=",", header=",".join(CSV_COLUMNS), comments="")
    return path


def _open_text(path: Path) -> Any:
    with path.open("rb") as f:
        magic = f.read(2)
    if magic == b"\x1f\x8b":
        return gzip.open(path, "rt")
    return path.open("r")


def read_csv(path: str | Path) -> TrajectoryData:
    """Read an official (or our) trajectory CSV, plain or gzip.

    States come from ``pos_meas*/vel_meas*`` (the columns the official scorer
    uses), else ``pos*/vel*``; torques from ``tau_con*``, else ``tau*``.

    Raises:
        FileNotFoundError: ``path`` does not exist.
        TrajectoryError: no ``time`` or state columns, no rows, a row that is
            not numbers, a non-finite entry in a column that is read, or a time
            that does not strictly increase. Rows are counted from 1 after the
            header (row ``r`` is line ``r + 1`` of the file).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"trajectory file {path} does not exist")
    try:
        with _open_text(path) as f:
            header = f.readline().strip().lstrip("#").strip()
            names = [h.strip() for h in header.split(",")]
            if "time" not in names:
                raise TrajectoryError(
                    f"{path}: no 'time' column in the header {header!r}; expected the "
                    f"official columns {','.join(CSV_COLUMNS)}"
                )
            data = np.loadtxt(f, delimiter=",", ndmin=2)
    except (UnicodeDecodeError, gzip.BadGzipFile, EOFError) as err:
        raise TrajectoryError(f"{path} is not a readable CSV text file ({err})") from None
    except TrajectoryError:
        raise
    except ValueError as err:
        raise TrajectoryError(f"{path}: {_first_bad_row(path) or err}") from None
    if data.shape[0] == 0:
        raise TrajectoryError(f"{path}: the file has a header but no rows")
    if data.shape[1] != len(names):
        raise TrajectoryError(f"{path}: {len(names)} header names but {data.shape[1]} columns")
    col = {name: i for i, name in enumerate(names)}
    T = data[:, col["time"]]
    for keys in _STATE_COLUMNS:
        if all(k in col for k in keys):
            X = data[:, [col[k] for k in keys]]
            break
    else:
        raise TrajectoryError(
            f"{path}: no state columns (need pos_meas1,pos_meas2,vel_meas1,vel_meas2 "
            f"or pos1,pos2,vel1,vel2); header is {header!r}"
        )
    used = ["time", *keys]
    U = None
    for keys in _TORQUE_COLUMNS:
        if all(k in col for k in keys):
            U = data[:, [col[k] for k in keys]]
            used += keys
            break
    _check_values(path, used, data[:, [col[k] for k in used]], T)
    return TrajectoryData(T=T, X=X, U=U)


def _first_bad_row(path: Path) -> str | None:
    """Describe the first data row that is not comma-separated numbers (None: none found)."""
    with _open_text(path) as f:
        width = len(f.readline().split(","))
        for row, line in enumerate(f, start=1):
            fields = line.strip().split(",")
            try:
                [float(v) for v in fields]
            except ValueError:
                return f"row {row} (line {row + 1}) is not numbers: {line.strip()[:80]!r}"
            if len(fields) != width:
                return f"row {row} (line {row + 1}) has {len(fields)} fields, the header {width}"
    return None


def _check_values(path: Path, names: list[str], values: np.ndarray, T: np.ndarray) -> None:
    """Raise a ``TrajectoryError`` at the first non-finite entry or non-increasing time.

    ``values (N, len(names))``: the columns read, named by ``names``; ``T (N,)`` [s].
    """
    finite = np.isfinite(values)
    if not finite.all():
        row, column = (int(i) for i in np.argwhere(~finite)[0])
        raise TrajectoryError(
            f"{path}: row {row + 1} (line {row + 2}) has the non-finite value "
            f"{float(values[row, column])!r} in column {names[column]!r}; a trajectory must be "
            "finite (a diverged simulation cannot be scored)"
        )
    steps = np.diff(T)
    if len(steps) and not (steps > 0).all():
        row = int(np.argmax(~(steps > 0))) + 1  # 0-based index of the offending row
        raise TrajectoryError(
            f"{path}: time does not increase at row {row + 1} (line {row + 2}): "
            f"t = {float(T[row])!r} s after {float(T[row - 1])!r} s in row {row}; rows must be in "
            "strictly increasing time"
        )


def to_jsonable(v: Any) -> Any:
    """``v`` with NumPy types as Python ones and non-finite floats as ``None``."""
    if isinstance(v, dict):
        return {str(k): to_jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [to_jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return to_jsonable(v.tolist())
    if isinstance(v, (np.bool_, bool)):
        return bool(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        v = float(v)
        return v if math.isfinite(v) else None
    if isinstance(v, Path):
        return str(v)
    return v


def write_scores_json(path: str | Path, scores: dict[str, Any]) -> Path:
    """Write ``scores`` as indented JSON (NumPy types converted, inf/NaN as null)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(to_jsonable(scores), indent=1) + "\n")
    return path


def read_scores_json(path: str | Path) -> dict[str, Any]:
    """Read a ``scores.json`` (ours or the fixtures')."""
    return json.loads(Path(path).read_text())
