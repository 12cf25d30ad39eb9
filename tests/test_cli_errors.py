"""Bad input to a script: one line ``<script>: error: <message>``, exit status 2, no traceback.

Each case is a mistake a user makes (a misspelt config key, a malformed YAML file, a
missing policy folder, a trajectory with NaN or with time going backwards); the
message must say what is wrong and where. Real bugs keep their traceback.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import load_script

from vimppi_controller import errors
from vimppi_controller.config import ConfigError
from vimppi_controller.harness.trajectory import write_csv

ROOT = Path(__file__).resolve().parents[1]

#: A YAML file whose flow sequence is never closed (the error shows at line 3).
MALFORMED = "robot: pendubot\nmppi:\n  samples: [1024\n  horizon: 20\n"


def _script(name: str, *args: str) -> subprocess.CompletedProcess:
    """Run ``python scripts/<name>.py ARGS`` from the repository root."""
    return subprocess.run(
        [sys.executable, str(ROOT / "scripts" / f"{name}.py"), *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )


def _one_error_line(stderr: str, prog: str) -> str:
    """The single line of ``stderr``, checked to be ``<prog>: error: ...``."""
    lines = stderr.strip().splitlines()
    assert "Traceback" not in stderr, stderr
    assert len(lines) == 1, stderr
    assert lines[0].startswith(f"{prog}: error: "), stderr
    return lines[0]


def _main_error(capsys, name: str, *args: str) -> str:
    """Call ``scripts/<name>.py``'s ``main(args)``; return its one error line."""
    module = load_script(Path("scripts") / f"{name}.py", f"{name}_under_test")
    with pytest.raises(SystemExit) as exit_:
        module.main(list(args))
    assert exit_.value.code == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and ": error: " in lines[0] and "Traceback" not in captured.err
    return lines[0]


@pytest.fixture
def malformed_yaml(tmp_path: Path) -> Path:
    path = tmp_path / "mine.yaml"
    path.write_text(MALFORMED)
    return path


def _trajectory(path: Path, *, nan_at: int | None = None, repeat_time_at: int | None = None):
    T = np.arange(10) * 0.002
    X = np.zeros((10, 4))
    U = np.zeros((10, 2))
    if nan_at is not None:
        X[nan_at, 0] = np.nan
    if repeat_time_at is not None:
        T[repeat_time_at] = T[repeat_time_at - 1]
    return write_csv(path, T, X, U)


# -- end to end, as a user runs them ----------------------------------------------------


def test_simulate_misspelt_key_is_one_line(tmp_path):
    proc = _script("simulate", "--controller", "vimppi", "--set", "sampels=1",
                   "--out", str(tmp_path / "run"))  # fmt: skip
    assert proc.returncode == 2
    line = _one_error_line(proc.stderr, "simulate.py")
    assert "unknown config key 'sampels'" in line and "mppi.samples" in line
    assert not (tmp_path / "run").exists()


def test_score_refuses_nan_and_backward_time_naming_the_row(tmp_path):
    nan = _trajectory(tmp_path / "nan.csv", nan_at=6)
    proc = _script("score", str(nan))
    assert proc.returncode == 2 and proc.stdout == ""
    line = _one_error_line(proc.stderr, "score.py")
    assert f"{nan}: row 7 (line 8) has the non-finite value nan in column 'pos_meas1'" in line

    backwards = _trajectory(tmp_path / "back.csv", repeat_time_at=3)
    proc = _script("score", str(backwards))
    assert proc.returncode == 2 and proc.stdout == ""
    line = _one_error_line(proc.stderr, "score.py")
    assert "time does not increase at row 4 (line 5)" in line and str(backwards) in line


# -- every script's main, in process -----------------------------------------------------


def test_simulate_malformed_yaml_names_file_and_line(capsys, malformed_yaml, tmp_path):
    line = _main_error(capsys, "simulate", "--controller", "vimppi",
                       "--config", str(malformed_yaml), "--out", str(tmp_path / "run"))  # fmt: skip
    assert f"{malformed_yaml}, line 4, column 10: invalid YAML" in line
    assert "flow sequence at line 3" in line


def test_simulate_missing_policy_folder(capsys, tmp_path):
    missing = tmp_path / "no_such_policy"
    for controller in ("ar-eapo", "vimppi-ar-eapo", "imppi-ar-eapo"):
        line = _main_error(capsys, "simulate", "--controller", controller,
                           "--policy", str(missing), "--out", str(tmp_path / "run"))  # fmt: skip
        assert f"policy path {missing} does not exist" in line


def test_simulate_bad_values(capsys, tmp_path):
    out = str(tmp_path / "run")
    line = _main_error(capsys, "simulate", "--controller", "vimppi", "--set", "samples=abc",
                       "--out", out)  # fmt: skip
    assert "mppi.samples: expected an integer, got 'abc'" in line
    line = _main_error(capsys, "simulate", "--controller", "vimppi", "--set", "Q=[1, 2",
                       "--out", out)  # fmt: skip
    assert "is not valid YAML" in line
    line = _main_error(capsys, "simulate", "--controller", "vimppi",
                       "--config", "configs/no_such.yaml", "--out", out)  # fmt: skip
    assert "neither a file nor a name" in line and "available: acrobot" in line


def test_score_missing_file(capsys, tmp_path):
    line = _main_error(capsys, "score", str(tmp_path / "missing.csv"))
    assert "does not exist" in line


def test_train_ar_eapo_malformed_and_misspelt(capsys, malformed_yaml, tmp_path):
    line = _main_error(capsys, "train_ar_eapo", "--config", str(malformed_yaml),
                       "--out", str(tmp_path / "train"))  # fmt: skip
    assert f"{malformed_yaml}, line 4" in line
    misspelt = tmp_path / "misspelt.yaml"
    misspelt.write_text("total_timestep: 10\n")
    line = _main_error(capsys, "train_ar_eapo", "--config", str(misspelt),
                       "--out", str(tmp_path / "train"))  # fmt: skip
    assert "unknown key(s) total_timestep" in line
    line = _main_error(capsys, "train_ar_eapo", "--config", "ar_eapo_nobody",
                       "--out", str(tmp_path / "train"))  # fmt: skip
    assert "ar_eapo_acrobot, " in line and "ar_eapo_pendubot" in line
    assert "ar_eapo_hardware" not in line  # controller configs are not training configs
    assert not (tmp_path / "train").exists()


def test_benchmark_ar_eapo_policy_missing_policy(capsys, tmp_path):
    line = _main_error(capsys, "benchmark_ar_eapo_policy", "--policy", str(tmp_path / "none"))
    assert "does not exist" in line


def test_leaderboard_reports_bad_config_in_its_error_line(capsys, malformed_yaml, tmp_path):
    module = load_script(Path("scripts") / "leaderboard.py", "leaderboard_under_test")
    for args, expected in (
        (["--set", "sampels=1"], "unknown config key 'sampels'"),
        (["--config", str(malformed_yaml)], f"{malformed_yaml}, line 4"),
    ):
        with pytest.raises(SystemExit) as exit_:
            module.main(["--robot", "pendubot", "--controllers", "vimppi", "--runs", "1",
                         "--out", str(tmp_path / "lb"), "--dry-run", *args])  # fmt: skip
        assert exit_.value.code == 2
        lines = capsys.readouterr().err.strip().splitlines()  # argparse's usage, then the error
        assert not any("Traceback" in line for line in lines)
        assert [line for line in lines if ": error: " in line] == lines[-1:]
        assert expected in lines[-1]


# -- the helper itself --------------------------------------------------------------------


def test_helper_passes_bugs_through_and_joins_lines(capsys):
    with pytest.raises(SystemExit) as exit_, errors.exit_on_input_error("tool"):
        raise ConfigError("first\n  second")
    assert exit_.value.code == 2
    assert capsys.readouterr().err == "tool: error: first; second\n"
    with pytest.raises(KeyError), errors.exit_on_input_error("tool"):
        raise KeyError("a bug keeps its traceback")
    with pytest.raises(ValueError), errors.exit_on_input_error("tool"):
        raise ValueError("a plain ValueError is not input by itself")
