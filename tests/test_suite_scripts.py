"""scripts/robustness.py and scripts/performance.py: outputs, resume, stale runs, fidelity."""

from __future__ import annotations

import csv
import json
import pickle
from pathlib import Path

import numpy as np
import pytest
from conftest import load_script, shared_file

from vimppi_controller.harness import performance as pf
from vimppi_controller.harness import robustness as rb
from vimppi_controller.harness.trajectory import read_csv
from vimppi_controller.leaderboard import robustness as lr
from vimppi_controller.leaderboard import runs as lb

robustness = load_script("scripts/robustness.py")
performance = load_script("scripts/performance.py")


def _policy() -> str:
    return str(shared_file("models", "ar_eapo_iros2024")) + "/{robot}"


def _rob_args(out: Path, *extra: str) -> list[str]:
    return [
        "--robot",
        "pendubot",
        "--controllers",
        "ar-eapo",
        "--policy",
        _policy(),
        "--set",
        "ar-eapo:vmax=20",
        "--criteria",
        "time_delay,perturbations",
        "--quick",
        "--workers",
        "1",
        "--no-progress",
        "--no-plots",
        "--out",
        str(out),
        *extra,
    ]


def test_robustness_quick_run_resumes_and_refuses_stale_runs(tmp_path: Path, capsys) -> None:
    assert robustness.main(_rob_args(tmp_path)) == 0
    folder = tmp_path / "pendubot" / "data" / "ar-eapo-iros2024"
    store = lr.read_store(folder)
    assert len(store) == 10  # 5 delays + 5 perturbation runs of the quick preset
    with (tmp_path / "pendubot" / "summary.csv").open() as f:
        rows = list(csv.reader(f))
    assert rows[0] == [
        "controller",
        "model",
        "velocity_noise",
        "torque_noise",
        "torque_step_response",
        "time_delay",
        "perturbations",
        "overall",
    ]
    row = dict(zip(rows[0], rows[1], strict=True))
    assert row["controller"] == "ar-eapo-iros2024"
    assert row["model"] == "" and row["overall"] == ""  # not run: empty, no overall
    delay = [r for r in store.values() if r["criterion"] == "time_delay"]
    assert float(row["time_delay"]) == pytest.approx(np.mean([r["success"] for r in delay]))
    # the official layout: what get_scores reads
    with (folder / "benchmark_results.pkl").open("rb") as f:
        res = pickle.load(f)
    assert set(res) == {"delay_robustness", "perturbation_robustness"}
    assert len(res["perturbation_robustness"]["successes"]) == 5
    assert res["delay_robustness"]["measurement_delay"] == [
        r["value"] for r in sorted(delay, key=lambda r: r["index"])
    ]
    # the per-run table
    with (folder / "runs.csv").open() as f:
        table = list(csv.DictReader(f))
    assert len(table) == 10 and {"criterion", "value", "repetition", "success", "q1_final"} <= set(
        table[0]
    )
    capsys.readouterr()
    # again: nothing to run, the store is unchanged
    assert robustness.main(_rob_args(tmp_path)) == 0
    assert "0 to run" in capsys.readouterr().out
    assert lr.read_store(folder) == store
    # another setting under the same row name is stale: refused, then recomputed with --force
    args = _rob_args(tmp_path)
    args[args.index("ar-eapo:vmax=20")] = "ar-eapo:vmax=25"
    assert robustness.main(args) == 2
    err = capsys.readouterr().err
    assert ": error: pendubot: 10 stored runs differ in config" in err
    assert "--force" in err and len(err.strip().splitlines()) == 1
    assert robustness.main([*args, "--force"]) == 0
    new = lr.read_store(folder)
    assert set(new) == set(store) and all(
        new[k]["fingerprint"] != store[k]["fingerprint"] for k in store
    )
    assert len((folder / "runs.jsonl").read_text().splitlines()) == 10  # compacted


def test_robustness_store_ignores_a_torn_last_line(tmp_path: Path) -> None:
    rec = {"key": "time_delay/delay/0/0", "criterion": "time_delay", "success": True}
    lr.append_store(tmp_path, rec)
    with (tmp_path / "runs.jsonl").open("a") as f:
        f.write('{"key": "time_delay/delay/1/0", "crit')
    assert list(lr.read_store(tmp_path)) == ["time_delay/delay/0/0"]


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--criteria", "model,speed"], "unknown criterion"),
        (["--label", "vimppi=x"], "not among the controllers"),
        (["--label", "ar-eapo=a b"], "may hold letters"),
        (["--set", "ar-eapo:vmx=3"], "vmx"),
        (["--policy", "/nonexistent/{robot}"], "does not exist"),
    ],
)
def test_robustness_bad_options_are_one_line_errors(
    tmp_path: Path, capsys, extra: list[str], message: str
) -> None:
    with pytest.raises(SystemExit) as err:
        robustness.main([*_rob_args(tmp_path), *extra])
    assert err.value.code == 2
    text = capsys.readouterr().err
    assert message in text and "Traceback" not in text


def test_default_label_marks_the_iros2024_policy() -> None:
    assert lb.default_label("ar-eapo", "../shared/models/ar_eapo_iros2024/pendubot") == (
        "ar-eapo-iros2024"
    )
    assert lb.default_label("ar-eapo", "../shared/models/ar_eapo/pendubot") == "ar-eapo"
    assert lb.default_label("ar-eapo", None) == "ar-eapo"


@pytest.mark.parametrize("robot", ["pendubot", "acrobot"])
def test_performance_reproduces_the_official_simulation_v2_scores(
    tmp_path: Path, robot: str
) -> None:
    ref_dir = shared_file("reference", "simulation_v2")
    args = [
        "--robot",
        robot,
        "--controllers",
        "ar-eapo",
        "--policy",
        _policy(),
        "--set",
        "ar-eapo:vmax=20",
        "--no-progress",
        "--out",
        str(tmp_path),
    ]
    assert performance.main(args) == 0
    folder = tmp_path / robot / "data" / "ar-eapo-iros2024"
    ours = pf.read_entry(folder / "leaderboard_entry.csv")
    official = pf.read_entry(ref_dir / f"{robot}_ar_eapo_iros2024_leaderboard_entry.csv")
    skip = {"Controller", "Short Controller Description", "Username"}
    assert {k: v for k, v in ours.items() if k not in skip} == {
        k: v for k, v in official.items() if k not in skip
    }
    ref = read_csv(ref_dir / f"{robot}_ar_eapo_iros2024_sim_swingup.csv.gz")
    run = read_csv(folder / "sim_swingup.csv")
    assert run.T.shape == ref.T.shape == (5000,)
    np.testing.assert_array_equal(run.T, ref.T)
    # a settled swing-up: the torques agree to the float32 policy's rounding
    np.testing.assert_allclose(run.U, ref.U, atol=5e-5)
    with (tmp_path / robot / "summary.csv").open() as f:
        rows = list(csv.reader(f))
    assert rows[0] == [
        "controller",
        "swingup_time",
        "energy",
        "tau_cost",
        "tau_smoothness",
        "velocity_cost",
        "realai_score",
    ]
    assert rows[1][0] == "ar-eapo-iros2024"
    assert round(float(rows[1][-1]), 3) == float(official["RealAI Score"])
    scores = json.loads((folder / "scores.json").read_text())
    assert scores["success"] == 1 and scores["n_samples"] == 5000


def test_v2_score_is_zero_without_a_swingup() -> None:
    T = np.arange(5000) * 0.002
    X = np.zeros((5000, 4))
    U = np.zeros((5000, 2))
    s = pf.v2_scores(T, X, U, "pendubot")
    assert s["success"] == 0 and s["realai_score"] == 0.0
    assert rb.CRITERIA[0] == "model"
