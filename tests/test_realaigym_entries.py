"""The drop-in entry files for the official harness (``scripts/realaigym/``).

Two layers: every entry file is imported with the controller's compilation
stubbed out (fast), to check what the official leaderboard scripts and the
hardware loop read from it; two of them are imported for real, with few
samples through the documented ``VIMPPI_OVERRIDES`` variable, to check the
ready controller and a short run through ``run_entry.py``.
"""

from __future__ import annotations

import json
import shutil
import sys
import warnings
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from conftest import load_script, shared_file

from vimppi_controller.config import ConfigError, load_config
from vimppi_controller.controller import VIMPPIController
from vimppi_controller.entry import make_leaderboard_config
from vimppi_controller.harness.perturbation import draw_schedule
from vimppi_controller.safety import (
    ENV_STATS,
    SafetyGuard,
    load_safety_settings,
    rules_torque_limit,
)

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
def test_hardware_entry_defines_dt_robot_and_limits(
    robot: str, stub_compile: list[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """What ``experiments/icra_2025/leaderboard_score_run.py`` reads: ``controller``, ``dt``,
    ``robot``, ``leaderboard_config`` (its ``name`` the file name minus ``con_`` and the
    robot, as the official AR-EAPO entries have it)."""
    monkeypatch.delenv(ENV_STATS, raising=False)
    path = HARDWARE[robot]
    module = run_entry.load_entry(path)
    _check_leaderboard_config(path, module.leaderboard_config)
    assert module.leaderboard_config["csv_path"] == "trajectory.csv"
    assert module.name == module.leaderboard_config["name"] == "vimppi"
    assert path.stem == f"con_{module.name}_{robot}"
    assert module.dt == 0.006
    assert module.t_final == 60.0
    assert module.robot == robot  # the score script saves under data/<design>/<robot>/
    # the rules' limits, enforced by the safety guard the controller is wrapped in
    limits = rules_torque_limit(robot)
    assert limits == ((6.0, 0.5) if robot == "pendubot" else (0.5, 6.0))
    assert module.torque_limit == list(limits)
    guard = module.controller
    assert isinstance(guard, SafetyGuard)
    assert guard.torque_limit == limits and guard.period == module.dt
    assert guard.settings == load_safety_settings(path.with_name("safety.yaml"))
    assert guard.stats_path.parent == Path("data", "safety")
    assert guard.stats_path.name.startswith(f"{path.stem}-")
    # the configuration it runs: one constant per entry
    planner = guard.inner
    assert isinstance(planner, VIMPPIController) and planner is module.planner
    assert f"{robot}_twin" == module.CONFIG
    assert planner.robot == guard.robot == robot
    assert planner.config == load_config(module.CONFIG, robot=robot)
    assert np.all(np.asarray(planner.model_params.torque_limit) <= np.asarray(limits))
    # the twin-tuned config: plans kept inside the loop's limit resets (|dq| > 20 rad/s),
    # the sample count whose call meets the period under load, the 6 ms loop, the LQR at the top
    m = planner.config.mppi
    assert 0 < m.velocity_bound < 20.0 and m.velocity_bound_weight > 0
    assert m.samples == 1024 and module.dt == 0.006
    assert planner.config.stabilizer.name == "lqr"
    assert stub_compile == ["init_"]


def test_hardware_entry_checks_its_safety_file_before_compiling(
    tmp_path: Path, stub_compile: list[str]
) -> None:
    copy = tmp_path / "con_mine_pendubot.py"
    shutil.copy(HARDWARE["pendubot"], copy)
    with pytest.raises(ConfigError, match=r"safety\.yaml does not exist"):
        run_entry.load_entry(copy)
    (tmp_path / "safety.yaml").write_text("safety:\n  overrun_call: 2\n")
    with pytest.raises(ConfigError, match=r"safety\.overrun_call"):
        run_entry.load_entry(copy)
    assert stub_compile == []  # nothing compiled
    (tmp_path / "safety.yaml").write_text("safety:\n  overrun_calls: 2\n")
    module = run_entry.load_entry(copy)
    assert module.name == "mine" and module.controller.settings.overrun_calls == 2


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


def test_copied_entry_takes_its_name_from_the_file(tmp_path: Path, stub_compile: list[str]) -> None:
    """The official scorer saves the run under data/<file name minus "con_">/."""
    copy = tmp_path / "con_my_vimppi.py"
    shutil.copy(SIM["pendubot", "vimppi"], copy)
    with pytest.warns(UserWarning, match=r"readmes/my_vimppi\.md"):
        module = run_entry.load_entry(copy)
    config = module.leaderboard_config
    assert module.name == config["name"] == "my_vimppi"
    assert config["csv_path"] == "my_vimppi/sim_swingup.csv"
    assert config["readme_path"] == "readmes/my_vimppi.md"
    assert config["simple_name"] == "VIMPPI"
    # with its readme beside it the copy imports without a word
    (tmp_path / "readmes").mkdir()
    shutil.copy(
        SIM["pendubot", "vimppi"].parent / "readmes" / "vimppi.md",
        tmp_path / "readmes" / "my_vimppi.md",
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _check_leaderboard_config(copy, run_entry.load_entry(copy).leaderboard_config)


@pytest.mark.parametrize(
    ("file_name", "message"),
    [
        ("vimppi_copy.py", r"not named con_<name>\.py.*con_vimppi_copy\.py"),
        ("con_.py", r"not named con_<name>\.py"),
        ("con_my.vimppi.py", r"letters, digits"),
    ],
)
def test_misnamed_entry_fails_at_import_before_compiling(
    tmp_path: Path, stub_compile: list[str], file_name: str, message: str
) -> None:
    copy = tmp_path / file_name
    shutil.copy(SIM["acrobot", "vimppi"], copy)
    with pytest.raises(ValueError, match=message):
        run_entry.load_entry(copy)
    assert stub_compile == []  # no controller was built


def test_leaderboard_config_checks_the_description(tmp_path: Path) -> None:
    entry = tmp_path / "con_x.py"
    (tmp_path / "readmes").mkdir()
    (tmp_path / "readmes" / "x.md").write_text("# x\n")
    ok = make_leaderboard_config(entry, simple_name="X", short_description="d", username="u")
    assert ok == {
        "csv_path": "x/sim_swingup.csv",
        "name": "x",
        "simple_name": "X",
        "short_description": "d",
        "readme_path": "readmes/x.md",
        "username": "u",
    }
    for bad in ("a, b", "x" * 101):
        with pytest.raises(ValueError, match="comma"):
            make_leaderboard_config(entry, simple_name="X", short_description=bad, username="u")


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
        # the hardware entries compile in test_hardware_entries.py
        return {"simulation": run_entry.load_entry(SIM["pendubot", "vimppi"])}


def _cache_size(controller: VIMPPIController) -> int | None:
    step = getattr(getattr(controller, "packed", None), "step", None)  # VIMPPI's jitted step
    size = getattr(step, "_cache_size", None)
    return size() if callable(size) else None


def test_entry_controller_is_ready(compiled: dict[str, ModuleType]) -> None:
    controller = compiled["simulation"].controller
    passive = 1 if controller.robot == "pendubot" else 0
    limit = np.asarray(controller.model_params.torque_limit)
    assert controller.config.mppi.samples == 64
    before = _cache_size(controller)
    rng = np.random.default_rng(0)
    t = 0.0
    for _ in range(20):
        x = np.concatenate([rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3.0, 3.0, 2)])
        u = controller.get_control_output(x, t)
        t += 0.002
        assert isinstance(u, np.ndarray) and u.shape == (2,)
        assert np.all(np.isfinite(u)) and np.all(np.abs(u) <= limit + 1e-6)
        assert u[passive] == 0.0
    assert before == 1  # compiled at import (the entry's init())
    assert _cache_size(controller) == before  # and the harness's calls found it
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


# -- the seeded official run (scripts/realaigym/seeded_official_run.py) -----------------

seeded = load_script(REALAIGYM / "seeded_official_run.py")

FAKE_SIM_PARAMETERS = """\
import numpy as np
mpar_nolim = "model parameters"
dt = 0.002
t_final = 60.0
t0 = 0.0
x0 = [0.0, 0.0, 0.0, 0.0]
goal = [np.pi, 0.0, 0.0, 0.0]
integrator = "runge_kutta"
"""
# draws from NumPy's global generator at import, as `import jax` does
FAKE_ENTRY = """\
import numpy as np
np.random.rand(5)
controller = "the entry's controller"
leaderboard_config = {"name": "fake"}
"""


class FakeWrapper:
    """Draws its schedule from np.random at construction, in the official order."""

    def __init__(self, controller, goal, n_disturbances, t_max, reset_length, mpar):
        self.controller, self.settings = controller, (n_disturbances, t_max, reset_length, mpar)
        n = n_disturbances
        self.random_states = np.random.uniform(0.0, 2.0 * np.pi, (10 * n + 1, 4)) - np.pi
        between = t_max / (n + 1)
        times = np.linspace(between, t_max - between, n) + 2.0 * (np.random.rand(n) - 0.5)
        self.reset_times = np.append(times, np.inf)


class FakeSimulator:
    def __init__(self, plant):
        self.plant = plant

    def simulate(self, t0, x0, tf, dt, controller, integrator):
        n = 5
        T = [t0 + dt * i for i in range(n + 1)]
        return T, [list(x0)] * (n + 1), [[0.0, 0.0]] * (n + 1)


def _fake_official(monkeypatch: pytest.MonkeyPatch, saved: list) -> None:
    fakes = {
        "double_pendulum.controller.global_policy_testing_controller": {
            "GlobalPolicyTestingControllerV2": FakeWrapper
        },
        "double_pendulum.model.plant": {"DoublePendulumPlant": lambda model_pars: model_pars},
        "double_pendulum.simulation.simulation": {"Simulator": FakeSimulator},
        "double_pendulum.utils.csv_trajectory": {
            "save_trajectory": lambda path, T, X_meas, U_con: (
                saved.append((path, T, X_meas, U_con)),
                Path(path).write_text("time\n"),
            )
        },
    }
    for name, attrs in fakes.items():
        module = ModuleType(name)
        module.__dict__.update(attrs)
        monkeypatch.setitem(sys.modules, name, module)


@pytest.fixture
def official_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A simulation_v3-like folder with sim_parameters.py and con_fake.py, as cwd."""
    (tmp_path / "sim_parameters.py").write_text(FAKE_SIM_PARAMETERS)
    (tmp_path / "con_fake.py").write_text(FAKE_ENTRY)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "path", list(sys.path))
    for name in ("sim_parameters", "con_fake"):
        monkeypatch.delitem(sys.modules, name, raising=False)
    yield tmp_path
    for name in ("sim_parameters", "con_fake"):
        sys.modules.pop(name, None)


def test_seeded_official_run_seeds_after_the_imports(
    official_folder: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    saved: list = []
    _fake_official(monkeypatch, saved)
    assert seeded.main(["con_fake.py", "--seed", "3"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    # the wrapper drew exactly this project's schedule of seed 3, although the entry
    # drew from np.random at import
    expected = draw_schedule(3, 15, 60.0)
    np.testing.assert_array_equal(summary["reset_times"], expected.reset_times)
    assert summary["csv"] == str(Path("data") / "fake" / "sim_swingup.csv")
    assert (official_folder / "data" / "fake" / "sim_swingup.csv").is_file()
    assert summary["steps"] == 6 and summary["t_final"] == 60.0
    path, T, X, U = saved[0]
    assert Path(path) == Path("data/fake/sim_swingup.csv") and len(T) == len(X) == len(U)
    # an existing run is kept without --force; --out and --t-final are honoured
    with pytest.raises(SystemExit) as exc:
        seeded.main(["con_fake.py", "--seed", "3"])
    assert exc.value.code == 2 and "--force" in capsys.readouterr().err
    assert seeded.main(["con_fake.py", "--seed", "0", "--out", "mine", "--t-final", "10"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    np.testing.assert_array_equal(summary["reset_times"], draw_schedule(0, 15, 10.0).reset_times)
    assert (official_folder / "mine" / "sim_swingup.csv").is_file()


def test_seeded_official_run_says_what_is_missing(
    official_folder: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    monkeypatch.setitem(sys.modules, "double_pendulum", None)  # not installed
    for name in seeded.OFFICIAL:
        monkeypatch.delitem(sys.modules, name, raising=False)
    with pytest.raises(SystemExit) as exc:
        seeded.main(["con_fake.py", "--seed", "0"])
    err = capsys.readouterr().err
    assert exc.value.code == 2
    assert "install the official double_pendulum package" in err and "run_entry.py" in err
    _fake_official(monkeypatch, [])
    (official_folder / "sim_parameters.py").unlink()
    with pytest.raises(SystemExit):
        seeded.main(["con_fake.py", "--seed", "0"])
    assert "leaderboard/<robot>/simulation_v3" in capsys.readouterr().err
    for argv, message in (
        (["con_fake.py"], "--seed"),
        (["fake.py", "--seed", "0"], "con_<name>.py"),
        (["con_fake.py", "--seed", "0", "--t-final", "0"], "positive"),
    ):
        with pytest.raises(SystemExit):
            seeded.main(argv)
        assert message in capsys.readouterr().err
