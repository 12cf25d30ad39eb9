"""The stage protocols: the simulation stage unchanged, the hardware-model stress run."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import load_script, shared_file

from vimppi_controller import model as m
from vimppi_controller.abstract_controller import ZeroController
from vimppi_controller.harness import Simulator, run_episode
from vimppi_controller.harness.stage import (
    HARDWARE_DEFAULTS,
    HARDWARE_MODEL,
    SIMULATION_V3,
    StageProtocol,
    hardware_model_protocol,
)
from vimppi_controller.leaderboard import runs as lb


class Counter:
    def __init__(self) -> None:
        self.calls: list[float] = []

    def get_control_output(self, x: np.ndarray, t: float) -> np.ndarray:
        self.calls.append(t)
        return np.array([np.sin(len(self.calls)), 0.0])


def test_hardware_model_is_the_identified_one() -> None:
    path = shared_file("reference", "design_C.1_model_1.0_model_parameters.yml")
    values = m.load_model_parameters(path)
    assert {k: values[k] for k in HARDWARE_MODEL} == HARDWARE_MODEL
    plant = hardware_model_protocol().plant_params()
    assert (plant.cf1, plant.cf2, plant.b1, plant.Ir) == (0.16, 0.12, 0.001, values["Ir"])
    assert list(plant.torque_limit) == [6.0, 6.0]


def test_defaults_are_stated_and_applied() -> None:
    p = hardware_model_protocol()
    assert p.control_every == 5 and p.control_dt == pytest.approx(0.005)
    assert (p.velocity_noise, p.delay, p.torque_response) == (
        HARDWARE_DEFAULTS["velocity_noise"],
        HARDWARE_DEFAULTS["delay"],
        HARDWARE_DEFAULTS["torque_response"],
    )
    c = p.conditions(3)
    assert c.delay_steps(p.dt) == 20 and c.meas_noise_sigmas == (0.0, 0.0, 0.05, 0.05)
    assert c.noise_seed == p.conditions(3).noise_seed != p.conditions(4).noise_seed
    assert "200 Hz" in p.describe() and SIMULATION_V3.official and not p.official


def test_controller_is_called_every_k_steps_and_its_command_held() -> None:
    ctrl = Counter()
    res = Simulator(m.plant_params(), 0.001).simulate(
        ctrl, t_final=0.1, control_every=5, conditions=hardware_model_protocol().conditions(0)
    )
    assert len(res.U) == 100 and len(ctrl.calls) == 20
    assert np.allclose(np.diff(ctrl.calls), 0.005)
    held = res.U_con[:, 0].reshape(20, 5)
    assert np.all(held == held[:, :1])
    # the motor lag: the applied torque moves half way toward the held command each step
    assert res.U[1, 0] == pytest.approx(res.U[0, 0] + 0.5 * (res.U_con[1, 0] - res.U[0, 0]))
    with pytest.raises(ValueError, match="positive integer"):
        Simulator().simulate(ctrl, t_final=0.01, control_every=0)


def test_stress_episode_is_reproducible_and_differs_from_the_stage() -> None:
    p = hardware_model_protocol()
    a = run_episode(ZeroController(), "pendubot", seed=2, t_final=3.0, protocol=p)
    b = run_episode(ZeroController(), "pendubot", seed=2, t_final=3.0, protocol=p)
    c = run_episode(ZeroController(), "pendubot", seed=2, t_final=3.0)
    assert np.array_equal(a.X, b.X) and not np.array_equal(a.X[:1501:2], c.X)
    # the official loop: while t < t_final with t accumulated in floats
    assert a.T[-2] < 3.0 <= a.T[-1] and np.allclose(np.diff(a.T), 0.001)
    assert a.disturbance_intervals and a.disturbance_intervals[0][0] == pytest.approx(
        c.disturbance_intervals[0][0], abs=0.005
    )


def test_bad_stress_settings_are_errors() -> None:
    with pytest.raises(ValueError, match="whole multiple"):
        hardware_model_protocol(control_dt=0.0025)
    with pytest.raises(ValueError, match="delay"):
        hardware_model_protocol(delay=-0.01)
    with pytest.raises(ValueError, match="control_every"):
        StageProtocol(control_every=0)


def test_simulation_stage_fingerprints_do_not_change() -> None:
    spec = lb.ControllerSpec("zero")
    identity = {"class": "x"}
    old, parts = lb.run_fingerprint("pendubot", spec, 0, 60.0, identity, code={})
    assert lb.run_fingerprint("pendubot", spec, 0, 60.0, identity, code={}, protocol=None)[0] == old
    assert (
        lb.run_fingerprint("pendubot", spec, 0, 60.0, identity, code={}, protocol=SIMULATION_V3)[0]
        == old
    )
    hw, hw_parts = lb.run_fingerprint(
        "pendubot", spec, 0, 60.0, identity, code={}, protocol=hardware_model_protocol()
    )
    assert hw != old and hw_parts["config"] != parts["config"]


def test_leaderboard_stress_options(tmp_path, capsys) -> None:
    leaderboard = load_script("scripts/leaderboard.py")
    with pytest.raises(SystemExit):
        leaderboard.main(["--controllers", "zero", "--delay", "0.01", "--out", str(tmp_path)])
    assert "--protocol hardware_model" in capsys.readouterr().err
    args = [
        "--robot",
        "pendubot",
        "--controllers",
        "zero",
        "--seeds",
        "0",
        "--t-final",
        "2",
        "--protocol",
        "hardware_model",
        "--delay",
        "0.01",
        "--workers",
        "1",
        "--no-plots",
        "--no-progress",
        "--out",
        str(tmp_path),
    ]
    assert leaderboard.main(args) == 0
    run = lb.read_run(lb.run_dir(tmp_path, "pendubot", "zero", 0))
    assert run["protocol"]["name"] == "hardware_model" and run["protocol"]["delay"] == 0.01
    assert "hardware-model stress run" in (tmp_path / "pendubot" / "summary.md").read_text()
