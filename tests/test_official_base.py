"""The project with the official ``double_pendulum`` package installed.

CI cannot install the official package, so ``tests/official_stand_in/`` holds a
stand-in that behaves like the current upstream ``AbstractController`` (its
``__init__`` assigns ``disturbance_intervals = []`` among others). The base class
of our controllers is chosen at import, so the drop-in paths run in a subprocess
with the stand-in first on ``PYTHONPATH`` (``official_stand_in/drop_in_checks.py``):
a perturbed episode, the leaderboard's ``execute_run``, a ``con_vimppi.py`` entry
and the AR-EAPO controller through the official-style ``get_control_output``.
The same runs made here on whatever base this process has must agree bit for bit.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import json
import os
import subprocess
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest

import ar_eapo_policy.controller
import vimppi_controller.controller
import vimppi_controller.harness.perturbation
from vimppi_controller import abstract_controller as ac
from vimppi_controller.abstract_controller import ZeroController
from vimppi_controller.config import load_config
from vimppi_controller.controller import VIMPPIController
from vimppi_controller.harness.episode import run_episode
from vimppi_controller.harness.perturbation import PerturbationWrapper, draw_schedule
from vimppi_controller.harness.simulator import DT
from vimppi_controller.leaderboard.runs import ControllerSpec, RunSpec, execute_run

ROOT = Path(__file__).resolve().parents[1]
STAND_IN = ROOT / "tests" / "official_stand_in"
STAND_IN_MODULE = STAND_IN / "double_pendulum" / "controller" / "abstract_controller.py"
CHECKS = STAND_IN / "drop_in_checks.py"


def _load(path: Path, name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# the stand-in loaded under a private name: importing it as ``double_pendulum`` here
# would change the base class for every test imported after this one
stand_in = _load(STAND_IN_MODULE, "_official_stand_in_abstract_controller")
checks = _load(CHECKS, "_official_stand_in_drop_in_checks")


class _Plain(stand_in.AbstractController):
    def get_control_output_(self, x: Any, t: float | None = None) -> np.ndarray:
        return np.array([1.0, 0.0])


def official_attribute_names() -> set[str]:
    """Every instance attribute the (stand-in) official base class assigns."""
    c = _Plain()
    c.init()
    c.set_goal([np.pi, 0.0, 0.0, 0.0])
    c.set_start([0.0, 0.0, 0.0, 0.0])
    c.get_control_output(np.zeros(4), 0.0)
    c.reset()
    return set(vars(c))


def project_controller_classes() -> list[type]:
    """Every subclass of our ``AbstractController`` defined in the project's packages."""
    assert vimppi_controller.controller and ar_eapo_policy.controller  # imported: registered
    assert vimppi_controller.harness.perturbation
    found: list[type] = []
    todo = [ac.AbstractController]
    while todo:
        cls = todo.pop()
        for sub in cls.__subclasses__():
            todo.append(sub)
            if sub.__module__.split(".")[0] in ("vimppi_controller", "ar_eapo_policy"):
                found.append(sub)
    return found


# -- the stand-in itself -------------------------------------------------------------


def test_stand_in_behaves_like_the_upstream_class(tmp_path: Path) -> None:
    c = _Plain()
    assert c.disturbance_intervals == [] and c.u_hist == [[0.0, 0.0]]
    assert c.filt is None and c.grav_plant is None and c.friction_terms.shape == (4,)
    with pytest.raises(AttributeError, match="filter"):  # the filter exists after init()
        c.get_control_output(np.zeros(4), 0.0)
    c.init()
    c.set_friction_compensation(damping=[0.1, 0.0], coulomb_fric=[0.0, 0.0])
    u = c.get_control_output(np.array([0.0, 0.0, 2.0, 0.0]), 0.0)
    np.testing.assert_allclose(u, [1.2, 0.0])  # get_control_output_ + b1 dq1
    assert len(c.x_hist) == len(c.x_filt_hist) == 1 and len(c.u_hist) == 2

    class ReadOnly(_Plain):
        def get_control_output_(self, x: Any, t: float | None = None) -> np.ndarray:
            u = np.zeros(2)
            u.flags.writeable = False
            return u

    r = ReadOnly()
    r.init()
    with pytest.raises(ValueError, match="read-only"):  # compensation is added in place
        r.get_control_output(np.zeros(4), 0.0)
    c.reset()
    assert c.friction_terms.tolist() == [0.0, 0.0, 0.0, 0.0]
    c.save(str(tmp_path))
    assert (tmp_path / "controller_abstract_parameters.yml").is_file()
    assert {"disturbance_intervals", "filter", "goal", "x0", "grav_plant"} <= (
        official_attribute_names()
    )


# -- what every project class must tolerate ----------------------------------------------


def test_every_project_controller_is_found() -> None:
    names = {c.__qualname__ for c in project_controller_classes()}
    assert {"ZeroController", "PerturbationWrapper", "VIMPPIController", "ArEapoController"} <= (
        names
    )


@pytest.mark.parametrize("cls", project_controller_classes(), ids=lambda c: c.__qualname__)
def test_no_project_class_blocks_what_the_official_base_assigns(cls: type) -> None:
    blocked = []
    for name in sorted(official_attribute_names()):
        try:
            attr = inspect.getattr_static(cls, name)
        except AttributeError:
            continue
        if isinstance(attr, property) and attr.fset is None:
            blocked.append(f"{name} (read-only property)")
        elif callable(attr) or isinstance(attr, (staticmethod, classmethod)):
            blocked.append(f"{name} (method: the assignment would shadow it)")
    assert not blocked, f"{cls.__qualname__} cannot take the official base's attributes: {blocked}"


def test_wrapper_accepts_the_official_assignment() -> None:
    w = PerturbationWrapper(ZeroController(), 0)
    w.disturbance_intervals = []  # what the official __init__ does
    assert w.disturbance_intervals == []
    w.disturbance_intervals = [(1.0, 1.2), (3.0, None)]
    assert w.disturbance_intervals == [(1.0, 1.2), (3.0, None)]


def test_vimppi_output_is_writable_in_float64() -> None:
    """The official get_control_output adds compensation torques in place."""
    cfg = load_config("pendubot", overrides=["samples=16", "horizon=3", "dtype=float64"])
    controller = VIMPPIController(cfg)
    u = controller.get_control_output_(np.array([0.1, 0.0, 0.0, 0.0]), 0.0)
    assert u.dtype == np.float64 and u.flags.writeable
    u += 1.0  # must not raise


# -- the drop-in paths on the official base (one subprocess) ----------------------------


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    out = tmp_path_factory.mktemp("official_stand_in")
    env = dict(os.environ)
    env.pop("VIMPPI_CONFIG", None)
    env.pop("VIMPPI_POLICY", None)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(STAND_IN), str(ROOT), *filter(None, [env.get("PYTHONPATH")])]
    )
    proc = subprocess.run(
        [sys.executable, str(CHECKS), str(out)],
        capture_output=True,
        text=True,
        env=env,
        cwd=out,
        timeout=600,
    )
    assert proc.returncode == 0, f"drop_in_checks.py failed:\n{proc.stdout}\n{proc.stderr}"
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_the_stand_in_is_the_base(report: dict[str, Any]) -> None:
    assert report["base"]["official"] is True
    assert report["base"]["module"] == "double_pendulum.controller.abstract_controller"
    assert Path(report["base"]["file"]) == STAND_IN_MODULE


def test_perturbed_episode_on_the_official_base(report: dict[str, Any]) -> None:
    settings = dict(checks.EPISODE)
    robot = settings.pop("robot")
    here = run_episode(ZeroController(), robot, **settings)
    got = report["episode"]
    # the same intervals and states as on this process's base, and on a second run
    expected = [list(iv) for iv in here.disturbance_intervals]
    assert got["intervals"][0] == got["intervals"][1] == expected
    assert got["X_sha256"][0] == got["X_sha256"][1] == checks.array_sha256(here.X)
    # the intervals follow the schedule: each reset starts at the first step at or after
    # its time (once the previous one is over) and lasts just over 0.2 s
    times = draw_schedule(settings["seed"], settings["n_disturbances"], settings["t_final"])
    assert len(expected) == settings["n_disturbances"]
    previous_end = 0.0
    for (start, end), when in zip(expected, times.reset_times, strict=True):
        due = max(when, previous_end + DT)
        assert due - 1e-9 <= start < due + DT + 1e-9
        assert 0.2 < end - start <= 0.2 + 2 * DT
        previous_end = end
    assert got["official_logs"] == {"u_hist": [[0.0, 0.0]], "has_filter": True}


def test_leaderboard_run_on_the_official_base(report: dict[str, Any], tmp_path: Path) -> None:
    s = checks.LEADERBOARD
    run = RunSpec(s["robot"], ControllerSpec(s["controller"]), s["seed"], s["t_final"])
    here = execute_run(run, tmp_path)
    got = report["leaderboard"]
    assert got["record"] == {k: here[k] for k in ("uptime_s", "n_swingups", "steps", "calls")}
    assert got["record"]["steps"] == 500
    csv = (Path(here["path"]) / "sim_swingup.csv").read_bytes()
    assert got["csv_sha256"] == hashlib.sha256(csv).hexdigest()
    assert {"sim_swingup.csv", "scores.json", "run.json"} <= set(got["files"])
    # the official save() writes its own parameter file beside ours
    assert "controller_abstract_parameters.yml" in got["files"]


def _check_official_calls(calls: list[dict[str, Any]], passive: int) -> None:
    assert len(calls) == len(checks.CALLS)
    for i, call in enumerate(calls):
        u = np.asarray(call["u"])
        assert u.shape == (2,) and np.all(np.isfinite(u)) and np.all(np.abs(u) <= 6.0)
        assert u[passive] == 0.0
        # the official flow logged the call: one torque, the same one, one filtered state
        assert call["logged"] == 1 and call["last_logged"] == call["u"]
        assert call["filtered_logged"] == i + 1
    assert any(call["u"][1 - passive] != 0.0 for call in calls)


def test_entry_on_the_official_base(report: dict[str, Any]) -> None:
    got = report["entry"]
    assert got["class_bases"][:2] == [
        "vimppi_controller.controller.VIMPPIController",
        "double_pendulum.controller.abstract_controller.AbstractController",
    ]
    assert (got["samples"], got["horizon"]) == (64, 5)  # VIMPPI_OVERRIDES reached it
    assert got["name"] == "vimppi"
    assert got["u_hist_after_init"] == [[0.0, 0.0]]  # the official init() ran
    _check_official_calls(got["calls"], passive=1)
    assert {"sim_swingup.csv", "scores.json", "vimppi_config.yaml"} <= set(got["run_entry_files"])


def test_ar_eapo_on_the_official_base(report: dict[str, Any]) -> None:
    got = report["ar_eapo"]
    assert got["goal"] == [np.pi, 0.0, 0.0, 0.0]
    _check_official_calls(got["calls"], passive=1)
