"""The real robot's published results in ``twin.published`` against the organisers' records."""

from __future__ import annotations

import csv

import pytest

from tests.conftest import shared_file
from vimppi_controller.twin.published import ICRA2025_REAL, IROS2024_REAL


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_icra2025_runs_match_the_records(robot):
    for name, entry in ICRA2025_REAL[robot].items():
        for k, (uptime, swingups) in enumerate(zip(entry.uptimes, entry.swingups, strict=True)):
            path = shared_file(
                "reference", "real_hardware", "icra2025", robot, name,
                f"experiment{k + 1:02d}", "scores_v3.csv",
            )  # fmt: skip
            with path.open() as f:
                row = next(csv.DictReader(f))
            assert float(row["Uptime [s]"]) == uptime, (robot, name, k)
            assert int(float(row["#swingups"])) == swingups, (robot, name, k)
            assert float(row["RealAI Score"]) == pytest.approx(uptime / 60.0, rel=1e-6)


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_icra2025_leaderboard_lists_the_best_run_and_mean_score(robot):
    path = shared_file(
        "reference", "real_hardware", "icra2025", f"ICRA_2025_{robot}_real_system_results.csv"
    )
    with path.open() as f:
        rows = {r["Username"]: r for r in csv.DictReader(f)}
    users = {"acados_mpc": "maranderine", "ar_eapo": "rnilva", "mcpilco": "turcato-niccolo"}
    for name, entry in ICRA2025_REAL[robot].items():
        row = rows[users[name]]
        assert float(row["Uptime [s]"]) == pytest.approx(entry.best, abs=5e-4)
        assert float(row["Average RealAI Score"]) == pytest.approx(entry.mean / 60.0, abs=5e-4)


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_iros2024_results_match_the_leaderboard(robot):
    path = shared_file("reference", "real_hardware", "iros2024", f"IROS_2024_{robot}_results.csv")
    with path.open() as f:
        rows = {r["Username"]: r for r in csv.DictReader(f)}
    users = {"ar_eapo": "rnilva", "mcpilco": "turcato-niccolo"}
    for name, (_, ok, best, mean) in IROS2024_REAL[robot].items():
        row = rows[users[name]]
        assert row["Swingup Success"] == f"{ok}/10"
        assert float(row["Best RealAI Score"]) == best
        assert float(row["Average RealAI Score"]) == mean
