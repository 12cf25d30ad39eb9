"""End to end: run_episode / save_run, and the score.py and simulate.py scripts."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import load_script, shared_file

from vimppi_controller.abstract_controller import ZeroController
from vimppi_controller.harness.episode import run_episode, save_run
from vimppi_controller.harness.scoring import score_trajectory
from vimppi_controller.harness.trajectory import read_csv

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "scripts"


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, *args], cwd=ROOT, capture_output=True, text=True, timeout=300
    )


def _official_steps(t_final: float, dt: float = 0.002) -> int:
    """Steps of the official loop ``while t < t_final: t += dt`` (float round-off included)."""
    t, n = 0.0, 0
    while t < t_final:
        t += dt
        n += 1
    return n


def test_run_episode_and_save_run(tmp_path):
    res = run_episode(ZeroController(), "acrobot", seed=2, t_final=8.0)
    n = _official_steps(8.0)  # 4001: t accumulates to just below 8.0 after 4000 steps
    assert len(res.T) == n + 1 and res.U.shape == (n, 2)
    assert len(res.disturbance_intervals) == 15  # spread over the 8 s run, as upstream
    assert res.scores["n_samples"] == n and res.scores["t_final"] == 8.0
    assert len(res.latencies_s) == n - sum(
        round((b - a) / 0.002) for a, b in res.disturbance_intervals
    )
    files = save_run(res, tmp_path / "run", extra={"controller": "zero"})
    assert sorted(p.name for p in files.values()) == [
        "scores.json", "sim_swingup.csv", "timeseries.png",
    ]  # fmt: skip
    saved = json.loads(files["scores"].read_text())
    d = read_csv(files["csv"])
    again = score_trajectory(d.T, d.X, d.U, "acrobot", t_final=8.0)
    assert saved["uptime_s"] == again["uptime_s"] and saved["n_swingups"] == again["n_swingups"]
    assert saved["controller"] == "zero" and saved["seed"] == 2
    assert saved["disturbance_intervals"] == [list(iv) for iv in res.disturbance_intervals]
    with pytest.raises(FileExistsError, match="force"):
        save_run(res, tmp_path / "run")
    save_run(res, tmp_path / "run", force=True, plot=False)


def test_unperturbed_run_calls_the_full_controller_path():
    res = run_episode(ZeroController(), "pendubot", t_final=0.5, perturbed=False)
    assert res.disturbance_intervals == [] and res.seed is None
    np.testing.assert_array_equal(res.X, 0.0)
    assert len(res.latencies_s) == _official_steps(0.5)


def test_score_script_on_the_official_file():
    path = shared_file("reference", "acrobot_ar_eapo_seed0_sim_swingup.csv.gz")
    ref = json.loads(shared_file("reference", "acrobot_ar_eapo_seed0_scores.json").read_text())
    out = _run(str(SCRIPTS / "score.py"), str(path), "--robot", "acrobot")
    assert out.returncode == 0, out.stderr
    scores = json.loads(out.stdout.strip().splitlines()[-1])
    assert abs(scores["uptime_s"] - ref["uptime_s"]) < 1e-6
    assert scores["n_swingups"] == ref["n_swingups"]
    for key in ("realai_score", "swingup_time_s", "max_torque_nm", "integrated_torque_nms",
                "torque_smoothness_nm"):  # fmt: skip
        assert key in scores


def test_simulate_script_writes_refuses_and_forces(tmp_path, capsys):
    out_dir = tmp_path / "zero"
    cmd = [str(SCRIPTS / "simulate.py"), "--robot", "pendubot", "--controller", "zero",
           "--seed", "0", "--t-final", "5", "--out", str(out_dir)]  # fmt: skip
    first = _run(*cmd)
    assert first.returncode == 0, first.stderr
    for name in ("sim_swingup.csv", "scores.json", "timeseries.png"):
        assert (out_dir / name).is_file()
    scores = json.loads((out_dir / "scores.json").read_text())
    for key in ("uptime_s", "n_swingups", "realai_score", "robot", "controller", "seed",
                "t_final", "wall_s", "disturbance_intervals"):  # fmt: skip
        assert key in scores
    assert scores["robot"] == "pendubot" and scores["controller"] == "zero"
    assert len(read_csv(out_dir / "sim_swingup.csv").T) == _official_steps(5.0)

    # the same command again is refused (in-process: the script stops before simulating)
    simulate = load_script(SCRIPTS / "simulate.py")
    stamp = (out_dir / "sim_swingup.csv").stat().st_mtime_ns
    with pytest.raises(SystemExit) as exc:
        simulate.main(cmd[1:])
    assert exc.value.code != 0 and "--force" in capsys.readouterr().err
    assert (out_dir / "sim_swingup.csv").stat().st_mtime_ns == stamp

    assert simulate.main([*cmd[1:], "--force", "--no-perturbation", "--no-progress"]) == 0
    scores = json.loads((out_dir / "scores.json").read_text())
    assert scores["perturbed"] is False and scores["disturbance_intervals"] == []
    assert (out_dir / "sim_swingup.csv").stat().st_mtime_ns != stamp


def test_simulate_script_rejects_unknown_names(tmp_path, capsys):
    simulate = load_script(SCRIPTS / "simulate.py")
    for args, expected in [
        (["--controller", "nope"], "choose one of"),
        (["--robot", "cartpole"], "choose one of"),
        (["--set", "novalue"], "KEY=VALUE"),
    ]:
        with pytest.raises(SystemExit):
            simulate.main([*args, "--out", str(tmp_path / "x")])
        assert expected in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_simulate_overrides_from_convenience_flags():
    simulate = load_script(SCRIPTS / "simulate.py")
    argv = [
        "--out",
        "o",
        "--set",
        "lambda=25.0",
        "--samples",
        "512",
        "--horizon",
        "15",
        "--integrator",
        "euler",
    ]
    args = simulate.build_parser().parse_args(argv)
    assert simulate.overrides_from(args) == [
        "lambda=25.0", "samples=512", "horizon=15", "integrator=euler",
    ]  # fmt: skip
