"""The drop-in entry files for the official harness (``scripts/realaigym/``).

Two layers: every entry file is imported with the controller's compilation
stubbed out (fast), to check what the official leaderboard scripts and the
hardware loop read from it; two of them are imported for real, with few
samples through the documented ``VIMPPI_OVERRIDES`` variable, to check the
ready controller and a short run through ``run_entry.py``.
"""

from __future__ import annotations

import json
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from conftest import load_script, shared_file

from vimppi_controller.config import ConfigError, load_config
from vimppi_controller.controller import VIMPPIController

ROOT = Path(__file__).resolve().parents[1]
REALAIGYM = ROOT / "scripts" / "realaigym"
SIM = {
    (robot, entry): REALAIGYM / "leaderboard" / robot / "simulation_v3" / f"con_{entry}.py"
    for robot in ("pendubot", "acrobot")
    for entry in ("vimppi", "vimppi_ar_eapo")
}
HARDWARE = {
    "pendubot": REALAIGYM / "real_hardware" / "con_vimppi_pendubot.py",
    "acrobot": REALAIGYM / "real_hardware" / "con_vimppi_acrobot.py",
}
LEADERBOARD_KEYS = {
    "csv_path",
    "name",
    "simple_name",
    "short_description",
    "readme_path",
    "username",
}
FEW_SAMPLES = "samples=64;horizon=8"


run_entry = load_script(REALAIGYM / "run_entry.py")


@pytest.fixture
def stub_compile(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Replace compilation and the warm-up call by recorders; returns the call log."""
    calls: list[str] = []

    def init_(self: VIMPPIController) -> None:
        calls.append("init_")

    def output(self: VIMPPIController, x: object, t: float | None = None) -> np.ndarray:
        calls.append(f"call{np.asarray(x).shape},{type(t).__name__}")
        return np.zeros(2)

    monkeypatch.setattr(VIMPPIController, "init_", init_)
    monkeypatch.setattr(VIMPPIController, "get_control_output_", output)
    for var in ("VIMPPI_CONFIG", "VIMPPI_OVERRIDES", "VIMPPI_POLICY"):
        monkeypatch.delenv(var, raising=False)
    return calls


def _policy_env(monkeypatch: pytest.MonkeyPatch, robot: str) -> None:
    """The official AR-EAPO policy from ``../shared`` for the ar_eapo entries."""
    monkeypatch.setenv("VIMPPI_POLICY", str(shared_file("models", "ar_eapo", robot)))


def _check_leaderboard_config(path: Path, config: dict) -> None:
    assert set(config) == LEADERBOARD_KEYS
    assert all(isinstance(v, str) and v for v in config.values())
    description = config["short_description"]
    assert len(description) <= 100 and "," not in description
    assert config["readme_path"] == f"readmes/{config['name']}.md"
    assert (path.parent / config["readme_path"]).is_file()


# -- every file, compilation stubbed ---------------------------------------------------


@pytest.mark.parametrize(("robot", "entry"), sorted(SIM))
def test_simulation_entry_defines_what_the_scorer_reads(
    robot: str, entry: str, stub_compile: list[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    if entry == "vimppi_ar_eapo":
        _policy_env(monkeypatch, robot)
    path = SIM[robot, entry]
    module = run_entry.load_entry(path)
    config = module.leaderboard_config
    _check_leaderboard_config(path, config)
    # the scorer saves the run under data/<file name minus "con_"> and reads csv_path there
    assert config["name"] == path.stem[len("con_") :]
    assert config["csv_path"] == config["name"] + "/sim_swingup.csv"

    controller = module.controller
    assert isinstance(controller, VIMPPIController)
    assert controller.robot == robot
    np.testing.assert_allclose(np.asarray(controller.params.cost.goal), [np.pi, 0.0, 0.0, 0.0])
    # init (compile), one call with the harness's argument types, init again
    assert stub_compile == ["init_"]
    expected = load_config(robot, robot=robot)
    assert controller.config.mppi == expected.mppi
    assert controller.config.controller_dt == 0.002
    assert controller.config.warm_start.name == ("ar_eapo" if "ar_eapo" in entry else "zero")


@pytest.mark.parametrize("robot", sorted(HARDWARE))
def test_hardware_entry_defines_dt_robot_and_limits(robot: str, stub_compile: list[str]) -> None:
    path = HARDWARE[robot]
    module = run_entry.load_entry(path)
    _check_leaderboard_config(path, module.leaderboard_config)
    assert module.leaderboard_config["csv_path"] == "trajectory.csv"
    assert module.dt == 0.005
    assert module.t_final == 60.0
    assert module.robot == "double_pendulum"
    assert module.configuration == robot
    controller = module.controller
    assert controller.robot == robot
    assert controller.config == load_config(f"{robot}_hardware", robot=robot)
    assert module.torque_limit == ([5.0, 0.5] if robot == "pendubot" else [0.5, 5.0])
    # upstream hardware VIMPPI: sigma 0.075 on the pendubot, 0.2 on the acrobot
    assert controller.config.mppi.sigma == ((0.075, 0.075) if robot == "pendubot" else (0.2, 0.2))
    assert stub_compile == ["init_"]


def test_environment_chooses_config_and_overrides(
    stub_compile: list[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("VIMPPI_CONFIG", "pendubot_hardware")
    monkeypatch.setenv("VIMPPI_OVERRIDES", " samples=128 ; seed=3;lambda=25.0; ")
    controller = run_entry.load_entry(SIM["pendubot", "vimppi"]).controller
    assert controller.config.controller_dt == 0.005
    assert controller.config.mppi.samples == 128
    assert controller.config.mppi.seed == 3
    assert controller.config.mppi.lambda_ == 25.0


def test_environment_errors_say_what_is_wrong(
    stub_compile: list[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("VIMPPI_CONFIG", "acrobot")
    with pytest.raises(ConfigError, match="acrobot"):
        run_entry.load_entry(SIM["pendubot", "vimppi"])
    monkeypatch.delenv("VIMPPI_CONFIG")
    monkeypatch.setenv("VIMPPI_OVERRIDES", "sampels=64")
    with pytest.raises(ConfigError, match="sampels"):
        run_entry.load_entry(HARDWARE["acrobot"])


def test_load_entry_rejects_incomplete_files(tmp_path: Path) -> None:
    bad = tmp_path / "con_bad.py"
    bad.write_text("leaderboard_config = {'name': 'bad'}\n")
    with pytest.raises(ValueError, match="controller"):
        run_entry.load_entry(bad)
    bad.write_text("controller = None\nleaderboard_config = {'name': 'bad'}\n")
    with pytest.raises(ValueError, match="csv_path"):
        run_entry.load_entry(bad)
    with pytest.raises(FileNotFoundError):
        run_entry.load_entry(tmp_path / "con_missing.py")


def test_run_dir_follows_csv_path(tmp_path: Path) -> None:
    sim = {"csv_path": "vimppi/sim_swingup.csv", "name": "vimppi"}
    assert run_entry.run_dir(tmp_path, sim) == tmp_path / "vimppi"
    hardware = {"csv_path": "trajectory.csv", "name": "vimppi"}
    assert run_entry.run_dir(tmp_path, hardware) == tmp_path / "vimppi"


# -- two files for real (compiled, few samples) -----------------------------------------


@pytest.fixture(scope="module")
def compiled() -> dict[str, ModuleType]:
    with pytest.MonkeyPatch.context() as mp:
        mp.delenv("VIMPPI_CONFIG", raising=False)
        mp.setenv("VIMPPI_OVERRIDES", FEW_SAMPLES)
        return {
            "simulation": run_entry.load_entry(SIM["pendubot", "vimppi"]),
            "hardware": run_entry.load_entry(HARDWARE["acrobot"]),
        }


def _cache_size(controller: VIMPPIController) -> int | None:
    size = getattr(controller.planner.plan, "_cache_size", None)
    return size() if callable(size) else None


@pytest.mark.parametrize("stage", ["simulation", "hardware"])
def test_entry_controller_is_ready(compiled: dict[str, ModuleType], stage: str) -> None:
    controller = compiled[stage].controller
    passive = 1 if controller.robot == "pendubot" else 0
    limit = np.asarray(controller.model_params.torque_limit)
    assert controller.config.mppi.samples == 64
    before = _cache_size(controller)
    rng = np.random.default_rng(0)
    t = 0.0
    for _ in range(20):
        x = np.concatenate([rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3.0, 3.0, 2)])
        u = controller.get_control_output(x, t)
        t += compiled[stage].dt if stage == "hardware" else 0.002
        assert isinstance(u, np.ndarray) and u.shape == (2,)
        assert np.all(np.isfinite(u)) and np.all(np.abs(u) <= limit + 1e-6)
        assert u[passive] == 0.0
    if before is not None:  # the harness's calls found the step compiled at import
        assert _cache_size(controller) == before
    controller.init()


def test_run_entry_writes_the_scorer_layout(
    compiled: dict[str, ModuleType], tmp_path: Path
) -> None:
    module = compiled["simulation"]
    summary = run_entry.run_entry(module, tmp_path, seed=0, t_final=0.5, progress=False)
    run = tmp_path / module.leaderboard_config["csv_path"]
    assert Path(summary["out"]) == run.parent
    lines = run.read_text().splitlines()
    assert lines[0] == "time,pos_meas1,pos_meas2,vel_meas1,vel_meas2,tau_con1,tau_con2"
    assert len(lines) == 1 + 250
    scores = json.loads((run.parent / "scores.json").read_text())
    data = np.loadtxt(run, delimiter=",", skiprows=1)
    controlled = np.ones(len(data), bool)  # rows where the entry's controller acted
    for start, end in scores["disturbance_intervals"]:
        controlled &= ~((data[:, 0] >= start) & (data[:, 0] < (np.inf if end is None else end)))
    assert controlled.sum() > 50
    assert np.all(data[controlled, 6] == 0.0)  # the pendubot's passive joint
    assert scores["leaderboard_config"]["name"] == "vimppi"
    assert scores["robot"] == "pendubot"
    assert (run.parent / "vimppi_config.yaml").is_file()
    with pytest.raises(FileExistsError, match="--force"):
        run_entry.run_entry(module, tmp_path, t_final=0.5, progress=False)
    run_entry.run_entry(module, tmp_path, t_final=0.5, progress=False, force=True)


# -- the remaining files for real (slow) -------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize(
    "path",
    [
        SIM["acrobot", "vimppi"],
        SIM["pendubot", "vimppi_ar_eapo"],
        SIM["acrobot", "vimppi_ar_eapo"],
        HARDWARE["pendubot"],
    ],
    ids=lambda p: str(p.relative_to(REALAIGYM)),
)
def test_remaining_entries_compile_and_control(path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("VIMPPI_CONFIG", raising=False)
    monkeypatch.setenv("VIMPPI_OVERRIDES", FEW_SAMPLES)
    if "ar_eapo" in path.stem:
        _policy_env(monkeypatch, path.parents[1].name)
    controller = run_entry.load_entry(path).controller
    passive = 1 if controller.robot == "pendubot" else 0
    before = _cache_size(controller)
    for i in range(5):
        u = controller.get_control_output(np.array([0.3, -0.2, 1.0, 0.5]), 0.002 * i)
        assert u.shape == (2,) and np.all(np.isfinite(u)) and u[passive] == 0.0
    if before is not None:
        assert _cache_size(controller) == before
