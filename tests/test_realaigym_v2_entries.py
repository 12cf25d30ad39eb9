"""The robustness_v2 and simulation_v2 drop-in entries (``scripts/realaigym/leaderboard/``)."""

from __future__ import annotations

import ast
import os
from pathlib import Path

import pytest
from conftest import load_script

from vimppi_controller.config import load_config
from vimppi_controller.harness import performance as pf
from vimppi_controller.harness import robustness as rb

ROOT = Path(__file__).resolve().parents[1]
BASE = ROOT / "scripts" / "realaigym" / "leaderboard"
ENTRIES = sorted(BASE.glob("*/*_v2/con_*.py"))
COMMANDS = {
    "robustness_v2": "python benchmark_controller.py",
    "simulation_v2": "python calculate_leaderboard_score.py",
}


def test_every_robot_and_leaderboard_has_both_entries() -> None:
    found = {(p.parts[-3], p.parts[-2], p.stem) for p in ENTRIES}
    assert found == {
        (robot, board, f"con_{name}")
        for robot in ("pendubot", "acrobot")
        for board in COMMANDS
        for name in ("vimppi", "vimppi_ar_eapo")
    } | {
        (robot, board, f"con_vimppi_{variant}")
        for robot in ("pendubot", "acrobot")
        for board, variant in (("robustness_v2", "robust"), ("simulation_v2", "efficient"))
    }


@pytest.mark.parametrize("path", ENTRIES, ids=lambda p: "/".join(p.parts[-3:]))
def test_entry_names_its_robot_its_readme_and_its_command(path: Path) -> None:
    robot, board = path.parts[-3], path.parts[-2]
    tree = ast.parse(path.read_text())
    doc = ast.get_docstring(tree) or ""
    assert f"{COMMANDS[board]} {path.name}" in doc
    consts = {
        n.targets[0].id: n.value.value
        for n in tree.body
        if isinstance(n, ast.Assign)
        and isinstance(n.targets[0], ast.Name)
        and isinstance(n.value, ast.Constant)
    }
    variant = path.stem.rsplit("_", 1)[-1]
    config = f"{robot}_{variant}" if variant in ("robust", "efficient") else robot
    assert consts["ROBOT"] == robot and consts["DEFAULT_CONFIG"] == config
    assert (path.parent / "readmes" / f"{path.stem[len('con_') :]}.md").is_file()
    if "ar_eapo" in path.stem:
        assert 'variant="vimppi-ar-eapo"' in path.read_text()


@pytest.mark.parametrize("board", ["robustness_v2", "simulation_v2"])
def test_entry_controller_runs_the_protocol(board: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("VIMPPI_OVERRIDES", "samples=32;horizon=6")
    entry = load_script(BASE / "acrobot" / board / "con_vimppi.py", f"con_vimppi_{board}")
    assert entry.leaderboard_config["name"] == entry.name == "vimppi"
    assert entry.leaderboard_config["csv_path"] == "vimppi/sim_swingup.csv"
    ctrl = entry.controller
    assert ctrl.config.mppi.samples == 32 and ctrl.robot == "acrobot"
    if board == "robustness_v2":
        run = rb.protocol_runs("acrobot", ["time_delay"])[5]
        result = rb.run_robustness(ctrl, "acrobot", run)
        assert result.steps == 5000 and len(result.x_final) == 4
    else:
        res, scores = pf.run_performance(ctrl, "acrobot")
        assert len(res.U) == 5000 and 0.0 <= scores["realai_score"] <= 1.0
        assert all(u == 0.0 for u in res.U[:, 0])  # the acrobot's shoulder is passive
    assert os.environ["VIMPPI_OVERRIDES"] == "samples=32;horizon=6"


def test_robust_entry_is_the_robust_controller(monkeypatch: pytest.MonkeyPatch) -> None:
    """``con_vimppi_robust.py`` builds ``vimppi-robust``: the LQR and the estimator are on."""
    monkeypatch.setenv("VIMPPI_OVERRIDES", "samples=32;horizon=6")
    path = BASE / "pendubot" / "robustness_v2" / "con_vimppi_robust.py"
    entry = load_script(path, "con_vimppi_robust")
    assert entry.name == "vimppi_robust"
    cfg = entry.controller.config
    assert cfg == load_config("pendubot_robust", overrides=["samples=32", "horizon=6"])
    assert cfg.stabilizer.name == "lqr" and cfg.estimator.delay_estimate
    run = rb.protocol_runs("pendubot", ["time_delay"])[10]  # 0.02 s delay
    assert rb.run_robustness(entry.controller, "pendubot", run).steps == 5000
    stats = entry.controller.stats()
    assert stats["calls"] == 5000 and 0.0 <= stats["estimated_delay_s"] <= 0.05


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_efficient_entry_is_the_tuned_controller(
    robot: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``con_vimppi_efficient.py`` builds ``vimppi-efficient``: the tuned config, which
    differs from Table I and holds the top with the LQR."""
    small = ["samples=64", "horizon=4"]  # the tuned 32 steps would compile for half a minute
    monkeypatch.setenv("VIMPPI_OVERRIDES", ";".join(small))
    path = BASE / robot / "simulation_v2" / "con_vimppi_efficient.py"
    entry = load_script(path, f"con_vimppi_efficient_{robot}")
    assert entry.name == "vimppi_efficient"
    cfg = entry.controller.config
    assert cfg == load_config(f"{robot}_efficient", overrides=small)
    assert cfg != load_config(robot, overrides=small)
    assert cfg.robot == robot and cfg.stabilizer.name == "lqr"
