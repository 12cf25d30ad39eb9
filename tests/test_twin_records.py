"""The real-robot records as read by ``twin.records``: columns, rows, grids and alignment."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import shared_file

from vimppi_controller.twin import records as rec
from vimppi_controller.twin.calibration import reported_torque_fir
from vimppi_controller.twin.model import POSITION_QUANTUM, VELOCITY_QUANTUM


@pytest.fixture(scope="module")
def root():
    return shared_file("reference", "real_hardware")


@pytest.fixture(scope="module")
def all_records(root):
    return [
        rec.load_record(robot, ctrl, exp, root)
        for robot in rec.ROBOTS
        for ctrl in rec.IROS_CONTROLLERS
        for exp in range(1, 11)
    ]


def test_columns_and_row_counts_match_the_readme(all_records):
    assert len(all_records) == 40
    for r in all_records:
        cols = rec.read_trajectory(r.path)
        assert tuple(cols) == rec.COLUMNS
        assert r.time[0] == 0.0 and np.all(np.diff(r.time) > 0)
        assert np.all(r.tau_fric == 0.0), r.name
        if r.controller == "mcpilco":
            assert r.rows == 330 and r.time[-1] == pytest.approx(9.970, abs=1e-3)
        elif r.name == "acrobot/ar_eapo/experiment08":
            assert r.rows == 3715 and r.time[-1] == pytest.approx(7.447, abs=1e-3)
        else:
            assert 4990 <= r.rows <= 4996 and r.time[-1] == pytest.approx(10.0, abs=3e-3)
        # the loop busy-waits: no loop is shorter than its period
        assert np.diff(r.time).min() >= r.dt
        # rows >= 1 hold backward differences of the angles (README)
        np.testing.assert_allclose(
            r.vel[1:], np.diff(r.pos, axis=0) / np.diff(r.time)[:, None], rtol=0, atol=1e-9
        )


def test_values_lie_on_the_driver_grids(all_records):
    g = rec.grid_report(all_records)
    assert g["angle_on_grid"] == 1.0
    assert g["smallest_angle_step_counts"] == pytest.approx(1.0)
    assert g["torque_on_grid"] == 1.0
    # row 0's motor velocity: the 12-bit +-22.5 rad/s grid, not +-76 rad/s
    assert g["velocity_row0_on_grid"] == 1.0
    v0 = np.array([r.vel[0] for r in all_records])
    assert rec.on_grid(v0, 152.0 / 4095.0) < 0.5  # the +-76 rad/s grid of SPEC section 10
    assert g["velocity_row0_motor2_values"] == [round(-0.5 * VELOCITY_QUANTUM, 6)]
    assert pytest.approx(3.815e-4, rel=1e-3) == POSITION_QUANTUM


def test_the_reply_to_a_command_does_not_show_it(root):
    """Row alignment: ``tau_meas[k]`` answers ``tau_con[k-1]`` but reports ``tau_con[k-2]``."""
    recs = rec.load_records("pendubot", ["mcpilco"], range(1, 11), root)
    for motor in range(2):
        taps = reported_torque_fir(recs, motor, 3)
        assert abs(taps[0]) < 0.05  # the reply to its own command
        assert taps[1] > 0.8  # one 30 ms loop later


def test_perturbation_index_follows_the_loop_start():
    n = 20
    time = np.concatenate([[0.0], 0.002 * np.arange(1, n) + 1e-6])
    time[10:] += 0.004  # one late loop shifts the later entries by two
    r = rec.Record(
        robot="pendubot",
        controller="ar_eapo",
        experiment=1,
        dt=0.002,
        time=time,
        pos=np.zeros((n, 2)),
        vel=np.zeros((n, 2)),
        tau_con=np.full((n, 2), 7.0),
        tau_fric=np.zeros((n, 2)),
        tau_meas=np.zeros((n, 2)),
        tau_pert=np.stack([np.arange(n), np.zeros(n)], 1).astype(float),
        path=Path("<test>"),
    )
    idx = r.perturbation_index()
    assert list(idx[:10]) == list(range(10))
    assert list(idx[10:15]) == [12, 13, 14, 15, 16]
    # clipped at 6 N m before the pulse is added
    np.testing.assert_array_equal(r.command()[:, 0], 6.0 + idx)


def test_icra2025_scores_match_the_readme(root):
    s = rec.load_icra2025_scores("pendubot", "ar_eapo", root)
    assert [x.experiment for x in s] == [1, 2, 3]
    assert np.mean([x.uptime for x in s]) == pytest.approx(41.756, abs=1e-3)
    a = rec.load_icra2025_scores("acrobot", "acados_mpc", root)
    assert np.mean([x.uptime for x in a]) == pytest.approx(45.277, abs=1e-3)
    assert [x.swingups for x in a] == [11, 10, 11]


def test_missing_records_say_where_to_look(tmp_path):
    with pytest.raises(rec.RecordsMissingError, match="pass --records"):
        rec.records_dir(tmp_path)
    with pytest.raises(ValueError, match="unknown controller"):
        rec.trajectory_path("pendubot", "lqr", 1, tmp_path)
