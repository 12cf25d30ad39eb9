"""Trajectory files: the official CSV layout, round trips, gzip, scores.json."""

from __future__ import annotations

import gzip
import json
import math

import numpy as np
import pytest
from conftest import shared_file

from vimppi_controller.harness.trajectory import (
    CSV_COLUMNS,
    TrajectoryError,
    read_csv,
    read_scores_json,
    write_csv,
    write_scores_json,
)


def _run(n: int = 11):
    rng = np.random.default_rng(1)
    T = np.cumsum(np.full(n, 0.002)) - 0.002
    return T, rng.normal(size=(n, 4)) * 10, rng.normal(size=(n - 1, 2))


def test_round_trip_is_exact_and_truncated_to_the_torques(tmp_path):
    T, X, U = _run()
    path = write_csv(tmp_path / "sim_swingup.csv", T, X, U)
    lines = path.read_text().splitlines()
    assert lines[0] == ",".join(CSV_COLUMNS)
    assert lines[0] == "time,pos_meas1,pos_meas2,vel_meas1,vel_meas2,tau_con1,tau_con2"
    assert len(lines) == 1 + len(U)  # the final state is dropped, as upstream writes it
    d = read_csv(path)
    np.testing.assert_array_equal(d.T, T[:-1])
    np.testing.assert_array_equal(d.X, X[:-1])
    np.testing.assert_array_equal(d.U, U)


def test_gzip_files_are_written_and_read(tmp_path):
    T, X, U = _run()
    path = write_csv(tmp_path / "run.csv.gz", T, X, U)
    with gzip.open(path, "rt") as f:
        assert f.readline().strip() == ",".join(CSV_COLUMNS)
    np.testing.assert_array_equal(read_csv(path).X, X[:-1])


def test_reads_the_official_fixture():
    d = read_csv(shared_file("reference", "pendubot_ar_eapo_seed0_sim_swingup.csv.gz"))
    assert d.T.shape == (30000,) and d.X.shape == (30000, 4) and d.U.shape == (30000, 2)
    assert d.T[0] == 0.0 and d.T[-1] == pytest.approx(59.998)
    np.testing.assert_array_equal(d.X[0], 0.0)


def test_alternative_columns_and_errors(tmp_path):
    p = tmp_path / "alt.csv"
    p.write_text("time,pos1,pos2,vel1,vel2,tau1,tau2\n0,1,2,3,4,5,6\n0.1,1,2,3,4,5,6\n")
    d = read_csv(p)
    np.testing.assert_array_equal(d.X, [[1, 2, 3, 4]] * 2)
    np.testing.assert_array_equal(d.U, [[5, 6]] * 2)
    bad = tmp_path / "bad.csv"
    bad.write_text("time,a,b\n0,1,2\n")
    with pytest.raises(ValueError, match="pos_meas1"):
        read_csv(bad)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        read_csv(tmp_path / "missing.csv")


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("column", [0, 2, 6])  # time, pos_meas2, tau_con2
def test_non_finite_entries_are_refused_naming_row_and_column(tmp_path, bad, column):
    T, X, U = _run()
    data = np.column_stack([T[:-1], X[:-1], U])
    data[4, column] = bad
    path = write_csv(tmp_path / "run.csv", data[:, 0], data[:, 1:5], data[:, 5:])
    with pytest.raises(TrajectoryError) as err:
        read_csv(path)
    message = str(err.value)
    assert f"row 5 (line 6) has the non-finite value {float(bad)!r}" in message
    assert f"column {CSV_COLUMNS[column]!r}" in message and str(path) in message


def test_time_must_strictly_increase(tmp_path):
    T, X, U = _run()
    for value, row in ((T[3], 4), (T[2], 4), (T[3] - 1e-9, 4)):  # repeat, backwards, tiny
        times = T.copy()
        times[row] = value  # rows counted from 1: index 4 is row 5
        path = write_csv(tmp_path / "run.csv", times, X, U)
        with pytest.raises(TrajectoryError, match=r"time does not increase at row 5 \(line 6\)"):
            read_csv(path)
    assert len(read_csv(write_csv(tmp_path / "ok.csv", T, X, U)).T) == len(U)


def test_rows_that_are_not_numbers_are_named(tmp_path):
    p = tmp_path / "text.csv"
    p.write_text(",".join(CSV_COLUMNS) + "\n0,1,2,3,4,5,6\n0.002,1,x,3,4,5,6\n")
    with pytest.raises(TrajectoryError, match=r"row 2 \(line 3\) is not numbers: '0.002,1,x"):
        read_csv(p)
    p.write_text(",".join(CSV_COLUMNS) + "\n0,1,2,3,4,5,6\n0.002,1,2,3\n")
    with pytest.raises(TrajectoryError, match=r"row 2 \(line 3\) has 4 fields, the header 7"):
        read_csv(p)
    p.write_bytes(b"\x1f\x8b not really gzip")
    with pytest.raises(TrajectoryError, match="not a readable CSV"):
        read_csv(p)


def test_scores_json_handles_numpy_and_infinity(tmp_path):
    path = write_scores_json(
        tmp_path / "scores.json",
        {"uptime_s": np.float64(1.5), "n": np.int64(3), "t": math.inf, "iv": [(1.0, None)]},
    )
    data = json.loads(path.read_text())  # strict JSON: no Infinity
    assert data == {"uptime_s": 1.5, "n": 3, "t": None, "iv": [[1.0, None]]}
    assert read_scores_json(path) == data
