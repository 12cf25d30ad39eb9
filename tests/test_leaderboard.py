"""The leaderboard: run folders, resume, fingerprints, summaries, the command line.

One tiny leaderboard (zero and vimppi at 32 samples x horizon 5, 2 runs x 1 s,
1 worker) is made once per module; tests that change a leaderboard work on a
copy of it.
"""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import load_script

from vimppi_controller.compile_cache import THREAD_VARS
from vimppi_controller.harness.scoring import score_trajectory
from vimppi_controller.harness.trajectory import CSV_COLUMNS, read_csv
from vimppi_controller.leaderboard import options, pool, recovery
from vimppi_controller.leaderboard import runs as lb
from vimppi_controller.leaderboard import summary as lbs
from vimppi_controller.leaderboard.options import SINGLE_THREAD_ENV
from vimppi_controller.leaderboard.paper import PAPER_RESULTS

ROOT = Path(__file__).resolve().parents[1]
TINY = [
    "--robot", "pendubot", "--controllers", "zero,vimppi", "--samples", "32", "--horizon", "5",
    "--runs", "2", "--t-final", "1", "--workers", "1", "--no-progress",
]  # fmt: skip


def _script():
    return load_script(ROOT / "scripts" / "leaderboard.py", "leaderboard_script")


@pytest.fixture(scope="module")
def script():
    return _script()


@pytest.fixture()
def executed(monkeypatch):
    """Labels of the runs executed (``execute_run`` calls) during a test."""
    labels: list[str] = []
    real = lb.execute_run

    def counting(run, *args, **kwargs):
        labels.append(run.label)
        return real(run, *args, **kwargs)

    monkeypatch.setattr(lb, "execute_run", counting)
    return labels


@pytest.fixture(scope="module")
def tiny(tmp_path_factory, script):
    out = tmp_path_factory.mktemp("leaderboard") / "lb"
    assert script.main([*TINY, "--out", str(out)]) == 0
    return out


@pytest.fixture()
def tiny_copy(tiny, tmp_path):
    out = tmp_path / "lb"
    shutil.copytree(tiny, out)
    return out


def _summary_rows(out: Path) -> list[dict[str, str]]:
    with (out / "pendubot" / "summary.csv").open() as f:
        return list(csv.DictReader(f))


def test_run_folders_hold_the_official_csv_scores_config_and_fingerprint(tiny):
    for name in ("zero", "vimppi"):
        for seed in (0, 1):
            folder = tiny / "pendubot" / "data" / name / f"seed_{seed}"
            with (folder / "sim_swingup.csv").open() as f:
                assert f.readline().strip() == ",".join(CSV_COLUMNS)
            traj = read_csv(folder / "sim_swingup.csv")
            assert len(traj.T) == 500  # 1 s at dt 0.002, the final state dropped
            scores = json.loads((folder / "scores.json").read_text())
            again = score_trajectory(traj.T, traj.X, traj.U, "pendubot", t_final=1.0)
            assert scores["uptime_s"] == pytest.approx(again["uptime_s"], abs=1e-9)
            assert scores["n_swingups"] == again["n_swingups"]
            run = json.loads((folder / "run.json").read_text())
            assert run["seed"] == seed and run["controller"] == name and run["t_final"] == 1.0
            assert scores["fingerprint"] == run["fingerprint"]
            assert set(run["fingerprint_parts"]) == {"config", "code"}
            assert run["uptime_curve"][0] == 0.0
            assert run["uptime_curve"][-1] == pytest.approx(scores["uptime_s"], abs=1e-3)
            assert len(run["uptime_curve"]) == 11
    folder = tiny / "pendubot" / "data" / "vimppi" / "seed_1"
    assert "samples: 32" in (folder / "vimppi_config.yaml").read_text()
    assert "seed: 1" in (folder / "vimppi_config.yaml").read_text()
    run = json.loads((folder / "run.json").read_text())
    assert run["resolved"]["samples"] == 32 and run["resolved"]["horizon"] == 5
    assert run["options"]["overrides"] == ["samples=32", "horizon=5"]


def test_same_seed_gives_every_controller_the_same_perturbation_schedule(tiny):
    data = tiny / "pendubot" / "data"
    a = json.loads((data / "zero" / "seed_1" / "scores.json").read_text())
    b = json.loads((data / "vimppi" / "seed_1" / "scores.json").read_text())
    c = json.loads((data / "vimppi" / "seed_0" / "scores.json").read_text())
    starts = [iv[0] for iv in a["disturbance_intervals"]]
    assert starts == [iv[0] for iv in b["disturbance_intervals"]]
    assert starts != [iv[0] for iv in c["disturbance_intervals"]]


def test_summary_files_columns_and_rows(tiny):
    robot = tiny / "pendubot"
    rows = _summary_rows(tiny)
    assert tuple(rows[0].keys()) == lbs.SUMMARY_COLUMNS
    for column in ("controller", "runs", "swingups_mean", "swingups_std", "uptime_mean",
                   "uptime_std", "realai_score_mean", "latency_ms_median"):  # fmt: skip
        assert column in lbs.SUMMARY_COLUMNS
    assert [r["controller"] for r in rows] == ["zero", "vimppi"]
    assert all(r["runs"] == "2" and r["seeds"] == "0-1" for r in rows)
    assert rows[1]["samples"] == "32" and rows[0]["samples"] == ""
    md = (robot / "summary.md").read_text()
    assert md.splitlines()[0] == lbs.GENERATED_MARK
    assert "**Protocol (pendubot).** 2 runs per controller, seeds 0-1" in md
    assert "1 s per run" in md and "vimppi 32 samples x 5 steps" in md and "commit" in md
    paper = PAPER_RESULTS["pendubot"]["vimppi"]
    assert f"{paper.uptime_mean:.2f} +- {paper.uptime_std:.2f}" in md
    assert "not comparable" in md  # 1 s runs against the paper's 60 s
    assert "data/<controller>/seed_<seed>/" in md and "leaderboard_scores" in md
    for name in ("uptime.png", "cumulative_uptime.png", "timeseries_zero.png",
                 "timeseries_vimppi.png"):  # fmt: skip
        assert (robot / name).stat().st_size > 1000
    assert json.loads((robot / "summary.json").read_text())["generator"] == lbs.GENERATOR


def test_summary_numbers_are_mean_and_std_of_the_run_scores(tiny):
    rows = {r["controller"]: r for r in _summary_rows(tiny)}
    for name in ("zero", "vimppi"):
        folders = sorted((tiny / "pendubot" / "data" / name).glob("seed_*"))
        scores = [json.loads((f / "scores.json").read_text()) for f in folders]
        up = np.array([s["uptime_s"] for s in scores])
        sw = np.array([s["n_swingups"] for s in scores], dtype=float)
        ra = np.array([s["realai_score"] for s in scores])
        lat = np.array([s["controller_latency_median_ms"] for s in scores])
        row = rows[name]
        assert float(row["uptime_mean"]) == pytest.approx(up.mean())
        assert float(row["uptime_std"]) == pytest.approx(up.std())
        assert float(row["swingups_mean"]) == pytest.approx(sw.mean())
        assert float(row["swingups_std"]) == pytest.approx(sw.std())
        assert float(row["realai_score_mean"]) == pytest.approx(ra.mean())
        assert float(row["latency_ms_median"]) == pytest.approx(np.median(lat))


def test_rerun_skips_finished_runs_and_resumes_missing_ones(script, tiny_copy, executed):
    assert script.main([*TINY, "--no-plots", "--out", str(tiny_copy)]) == 0
    assert executed == []
    shutil.rmtree(tiny_copy / "pendubot" / "data" / "vimppi" / "seed_1")
    leftover = tiny_copy / "pendubot" / "data" / "vimppi" / ".seed_1.tmp-999999999"
    leftover.mkdir()  # an interrupted run's temporary folder (its process is gone)
    assert script.main([*TINY, "--no-plots", "--out", str(tiny_copy)]) == 0
    assert executed == ["pendubot/vimppi/seed 1"]
    assert not leftover.exists()
    assert (tiny_copy / "pendubot" / "data" / "vimppi" / "seed_1" / "run.json").is_file()


def test_changed_override_is_refused_then_recomputed_with_force(
    script, tiny_copy, executed, capsys
):
    changed = [*TINY, "--set", "vimppi:lambda=25.0", "--no-plots", "--out", str(tiny_copy)]
    before = (tiny_copy / "pendubot" / "data" / "vimppi" / "seed_0" / "run.json").read_text()
    with pytest.raises(SystemExit) as err:
        script.main(changed)
    assert err.value.code == 2
    message = capsys.readouterr().err
    assert "pendubot/vimppi/seed 0: controller config, overrides or data changed" in message
    assert "--force" in message
    assert executed == []
    assert (
        tiny_copy / "pendubot" / "data" / "vimppi" / "seed_0" / "run.json"
    ).read_text() == before
    assert script.main([*changed, "--force"]) == 0
    assert sorted(executed) == ["pendubot/vimppi/seed 0", "pendubot/vimppi/seed 1"]
    cfg = (tiny_copy / "pendubot" / "data" / "vimppi" / "seed_0" / "vimppi_config.yaml").read_text()
    assert "lambda: 25.0" in cfg


def test_code_change_makes_runs_stale_unless_accepted(tiny):
    stored = json.loads((tiny / "pendubot" / "data" / "zero" / "seed_0" / "run.json").read_text())
    spec = lb.ControllerSpec("zero")
    identity = lb.controller_identity(spec.build("pendubot"))
    fp, parts = lb.run_fingerprint("pendubot", spec, 0, 1.0, identity)
    assert fp == stored["fingerprint"]
    other_code = {**lb.code_identity(), "source_hash": "0" * 64}
    fp2, parts2 = lb.run_fingerprint("pendubot", spec, 0, 1.0, identity, other_code)
    assert fp2 != fp and parts2["config"] == parts["config"] and parts2["code"] != parts["code"]
    run = lb.RunSpec("pendubot", spec, 0, 1.0, fp2, tuple(sorted(parts2.items())))
    plan = lb.plan_runs(tiny, [run])
    assert plan.todo == [] and plan.blocked and "code changed" in plan.stale[0][1]
    plan = lb.plan_runs(tiny, [run], force=True)
    assert plan.todo == [run]
    plan = lb.plan_runs(tiny, [run], accept_code_change=True)
    assert plan.done == [run] and plan.reused_other_code == [run] and not plan.blocked
    fp3, _ = lb.run_fingerprint("pendubot", spec, 1, 1.0, identity)
    assert fp3 != fp  # the seed is part of the fingerprint


def test_fingerprint_follows_a_policy_file_by_content_not_by_path(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    (a / "model.zip").write_bytes(b"weights-1")
    shutil.copytree(a, b)
    cfg = {"policy": str(a), "vmax": 30.0, "robot": "pendubot"}
    assert lb.with_file_hashes(cfg) == lb.with_file_hashes({**cfg, "policy": str(b)})
    (b / "model.zip").write_bytes(b"weights-2")
    assert lb.with_file_hashes(cfg) != lb.with_file_hashes({**cfg, "policy": str(b)})
    assert lb.with_file_hashes({"integrator": "pendubot"}) == {"integrator": "pendubot"}


def test_summary_only_regenerates_ours_and_refuses_a_users_summary(
    script, tiny_copy, executed, capsys
):
    robot = tiny_copy / "pendubot"
    (robot / "summary.csv").unlink()
    (robot / "uptime.png").unlink()
    assert script.main(["--robot", "pendubot", "--summary-only", "--out", str(tiny_copy)]) == 0
    assert executed == []
    assert [r["controller"] for r in _summary_rows(tiny_copy)] == ["vimppi", "zero"]
    assert (robot / "uptime.png").is_file()
    (robot / "summary.md").write_text("# my own notes\n")
    with pytest.raises(SystemExit):
        script.main(["--robot", "pendubot", "--summary-only", "--out", str(tiny_copy)])
    assert "--force" in capsys.readouterr().err
    assert (robot / "summary.md").read_text() == "# my own notes\n"
    with pytest.raises(SystemExit):  # a full command checks before running anything
        script.main([*TINY, "--out", str(tiny_copy)])
    args = [
        "--robot",
        "pendubot",
        "--summary-only",
        "--force",
        "--no-plots",
        "--out",
        str(tiny_copy),
    ]
    assert script.main(args) == 0
    assert (robot / "summary.md").read_text().startswith(lbs.GENERATED_MARK)


def test_foreign_run_folder_is_not_overwritten_without_force(script, tiny_copy, capsys):
    folder = tiny_copy / "pendubot" / "data" / "zero" / "seed_0"
    (folder / "run.json").unlink()
    with pytest.raises(SystemExit):
        script.main([*TINY, "--out", str(tiny_copy)])
    assert "no run.json" in capsys.readouterr().err
    assert (folder / "sim_swingup.csv").is_file()


def test_unknown_controller_error_lists_the_valid_names(script, tmp_path, capsys):
    with pytest.raises(SystemExit) as err:
        script.main(["--controllers", "vimppi,nope", "--out", str(tmp_path / "x")])
    assert err.value.code == 2
    message = capsys.readouterr().err
    assert "unknown controller 'nope'" in message
    for name in ("ar-eapo", "emppi", "ifmppi", "imppi", "imppi-ar-eapo", "vimppi", "vimppi-ar-eapo",
                 "zero"):  # fmt: skip
        assert name in message
    assert not (tmp_path / "x").exists()


def test_bad_options_say_what_to_do(script, tmp_path, capsys):
    cases = [
        (["--seeds", "3-1"], "LOW <= HIGH"),
        (["--seeds", "0-3", "--runs", "2"], "disagrees"),
        (["--robot", "both", "--policy", "/p/model.zip"], "{robot}"),
        (["--set", "emppi:lambda=2", "--controllers", "vimppi"], "not among the controllers"),
        (["--set", "lambda"], "KEY=VALUE"),
        (["--workers", "0"], "at least 1"),
    ]
    for extra, text in cases:
        with pytest.raises(SystemExit):
            script.main([*extra, "--out", str(tmp_path / "x"), "--dry-run"])
        assert text in capsys.readouterr().err, extra


def test_option_parsing_helpers():
    assert lb.parse_seeds("0-2,5,7-8") == [0, 1, 2, 5, 7, 8]
    assert lbs.format_seeds([8, 0, 1, 2, 5, 7]) == "0-2,5,7-8"
    with pytest.raises(ValueError, match="more than once"):
        lb.parse_seeds("0-3,2")
    robots = ["pendubot", "acrobot"]
    assert lb.parse_policy("pendubot=/a,acrobot=/b", robots) == {"pendubot": "/a", "acrobot": "/b"}
    assert lb.parse_policy("/m/{robot}", robots) == {
        "pendubot": "/m/pendubot",
        "acrobot": "/m/acrobot",
    }
    assert lb.parse_policy(None, robots) == {"pendubot": None, "acrobot": None}
    assert lb.parse_policy("/m/x", ["acrobot"]) == {"acrobot": "/m/x"}
    common, scoped = lb.split_scoped(
        ["samples=64", "emppi:lambda=2", "ar-eapo:vmax=30", "/a:b.yaml"], ["emppi", "ar-eapo"]
    )
    assert common == ["samples=64", "/a:b.yaml"]
    assert scoped == {"emppi": ["lambda=2"], "ar-eapo": ["vmax=30"]}
    specs = lb.make_specs(
        "acrobot",
        ["vimppi", "ar-eapo", "zero"],
        overrides=["samples=64"],
        scoped_overrides={"ar-eapo": ["vmax=30"]},
        config="configs/{robot}.yaml",
        policy="/m/acrobot",
    )
    assert specs[0] == lb.ControllerSpec("vimppi", "configs/acrobot.yaml", ("samples=64",), None)
    assert specs[1] == lb.ControllerSpec("ar-eapo", None, ("vmax=30",), "/m/acrobot")
    assert specs[2] == lb.ControllerSpec("zero")


def test_quick_preset_and_dry_run(script, tmp_path, capsys, executed):
    out = tmp_path / "q"
    assert script.main(["--quick", "--robot", "acrobot", "--dry-run", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "4 runs (1 robot(s) x 2 controller(s) x 2 seed(s), 10 s each)" in text
    assert "would run acrobot/emppi/seed 1" in text and "vimppi-ar-eapo" not in text
    assert executed == [] and not out.exists()
    args = script.build_parser().parse_args(["--quick", "--policy", "/m/{robot}"])
    opts = options.resolve_leaderboard(args)
    assert opts["controllers"] == ["vimppi", "vimppi-ar-eapo", "ar-eapo", "emppi"]
    assert opts["overrides"] == ["samples=256"] and opts["seeds"] == [0, 1]
    assert opts["out"] == Path("runs/leaderboard_quick") and opts["t_final"] == 10.0


def test_schedule_keeps_each_controller_in_one_worker_lane():
    def runs(robot, name, seeds):
        return [lb.RunSpec(robot, lb.ControllerSpec(name), s, 10.0) for s in seeds]

    todo = runs("pendubot", "vimppi", [0, 1]) + runs("pendubot", "emppi", [0, 1])
    todo += runs("acrobot", "vimppi", [0, 1]) + runs("acrobot", "emppi", [0, 1])
    ordered = lb.schedule(todo, 2)
    assert sorted(ordered, key=lambda r: r.label) == sorted(todo, key=lambda r: r.label)
    lanes = [{(r.robot, r.controller.name) for r in ordered[k::2]} for k in (0, 1)]
    assert len(lanes[0]) == len(lanes[1]) == 2 and not lanes[0] & lanes[1]
    one = lb.schedule(runs("acrobot", "vimppi", range(6)), 2)
    assert [r.seed for r in one] == [0, 3, 1, 4, 2, 5]  # one controller: split in two lanes


def test_incomplete_run_is_stale_and_examples_are_gzipped(tiny_copy, script, capsys):
    folder = tiny_copy / "pendubot" / "data" / "zero" / "seed_1"
    (folder / "scores.json").unlink()
    with pytest.raises(SystemExit):
        script.main([*TINY, "--out", str(tiny_copy)])
    assert "scores.json missing" in capsys.readouterr().err
    written = lb.gzip_first_runs(tiny_copy, "pendubot", ["zero", "vimppi"])
    assert [p.parent.name for p in written] == ["seed_0", "seed_0"]
    first = tiny_copy / "pendubot" / "data" / "vimppi" / "seed_0"
    (first / "sim_swingup.csv").rename(first / "moved.csv")
    traj = read_csv(first / "sim_swingup.csv.gz")
    assert np.array_equal(traj.X, read_csv(first / "moved.csv").X)
    stored = lbs.load_runs(tiny_copy / "pendubot", ["vimppi"])
    assert stored["vimppi"][0].trajectory_file() == first / "sim_swingup.csv.gz"


def test_the_pool_reports_each_failure_and_runs_the_rest_with_its_environment():
    """``pool``, the loop the leaderboard and robustness suites share: a failing call is an
    outcome, not the end of the others; workers get ``env`` before the calls, this
    process keeps its own."""
    items = [(4.0,), (-1.0,), (9.0,), (-4.0,)]
    finished = pool.run_unordered(math.sqrt, items, workers=2)
    outcomes = {args: (res, err) for args, res, err in finished}
    assert set(outcomes) == set(items)
    assert outcomes[(4.0,)] == (2.0, None) and outcomes[(9.0,)] == (3.0, None)
    for bad in ((-1.0,), (-4.0,)):
        assert outcomes[bad][0] is None and isinstance(outcomes[bad][1], ValueError)
    name = "VIMPPI_POOL_TEST_VALUE"
    assert name not in os.environ
    [(args, value, err)] = pool.run_unordered(os.getenv, [(name,)], workers=1, env={name: "on"})
    assert (args, value, err) == ((name,), "on", None) and name not in os.environ
    inline = list(pool.run_inline(math.sqrt, items))
    assert [a for a, _, _ in inline] == items  # in order, in this process
    assert [r for _, r, _ in inline] == [2.0, None, 3.0, None]
    assert [type(e) for _, _, e in inline] == [type(None), ValueError, type(None), ValueError]


@pytest.mark.slow
def test_worker_processes_store_the_same_runs_as_one_process(tmp_path):
    """Two spawned workers (single-threaded JAX) give bit-identical zero-controller runs."""
    spec = lb.ControllerSpec("zero")
    runs = lb.build_runs("pendubot", [spec], [0, 1], 0.5)
    report = lb.run_all(runs, tmp_path / "one", workers=1, progress=False)
    assert not report.failures
    env = {"XLA_FLAGS": "--xla_cpu_multi_thread_eigen=false"}
    report = lb.run_all(runs, tmp_path / "two", workers=2, worker_env=env, progress=False)
    assert not report.failures and len(report.records) == 2
    for seed in (0, 1):
        a = lb.run_dir(tmp_path / "one", "pendubot", "zero", seed) / "sim_swingup.csv"
        b = lb.run_dir(tmp_path / "two", "pendubot", "zero", seed) / "sim_swingup.csv"
        assert a.read_bytes() == b.read_bytes()
        run = lb.read_run(b.parent)
        assert run["workers"] == 2 and run["worker_env"] == env


def test_label_names_the_row_and_folder_without_changing_the_fingerprint(script, tiny, tmp_path):
    """``--label`` gives one controller its own row (ar-eapo with two policies); the run is
    the same run, so its fingerprint is the unlabelled one's."""
    out = tmp_path / "lb"
    args = ["--robot", "pendubot", "--controllers", "zero", "--label", "zero=zero-two", "--runs",
            "1", "--t-final", "1", "--workers", "1", "--no-progress", "--no-plots"]  # fmt: skip
    assert script.main([*args, "--out", str(out)]) == 0
    run = lb.read_run(lb.run_dir(out, "pendubot", "zero-two", 0))
    plain = lb.read_run(lb.run_dir(tiny, "pendubot", "zero", 0))
    assert run is not None and plain is not None
    assert run["controller"] == "zero" and run["row"] == "zero-two"
    assert run["fingerprint_parts"]["config"] == plain["fingerprint_parts"]["config"]
    assert [r["controller"] for r in _summary_rows(out)] == ["zero-two"]
    # the iros2024 policy names its row by default, the V3 policy does not
    specs = lb.make_specs(
        "pendubot", ["ar-eapo", "vimppi"], policy="../shared/models/ar_eapo_iros2024/pendubot"
    )
    assert [s.row for s in specs] == ["ar-eapo-iros2024", "vimppi"]
    specs = lb.make_specs("pendubot", ["ar-eapo"], policy="../shared/models/ar_eapo/pendubot")
    assert specs[0].row == "ar-eapo" and specs[0].label is None
    with pytest.raises(ValueError, match="not among the controllers run"):
        lb.parse_labels(["vimppi=x"], ["zero"])


def test_the_papers_ar_eapo_row_is_the_iros2024_policys(tiny):
    """The paper's AR-EAPO is the older policy (SPEC section 7): its columns sit beside
    ``ar-eapo-iros2024``; the summary names the paper rows that have no runs here."""
    for robot, uptime in (("pendubot", 39.54), ("acrobot", 21.4)):
        assert PAPER_RESULTS[robot]["ar-eapo-iros2024"].uptime_mean == uptime
        assert "ar-eapo" not in PAPER_RESULTS[robot]
    md = (tiny / "pendubot" / "summary.md").read_text()
    line = next(s for s in md.splitlines() if s.startswith("Paper rows not run here:"))
    assert "AR-EAPO (no `ar-eapo-iros2024` runs in this folder)" in line
    assert "VIMPPI (" not in line  # vimppi has runs in the tiny leaderboard
    for name in ("evolsac", "History SAC", "mcpilco", "TVLQR"):
        assert name in line


def test_recovery_segments_of_a_known_trajectory():
    """Up (upright) and down (hanging) stretches placed by hand: the segments' times."""

    T = np.round(np.arange(0.0, 10.0 + 1e-9, 0.01), 10)
    up = ((T >= 1.0) & (T < 4.0)) | ((T >= 4.5) & (T < 6.0)) | ((T >= 7.0) & (T < 9.0))
    X = np.zeros((len(T), 4))
    X[up, 0] = np.pi
    segs = recovery.segments(T, X, "pendubot", [3.0, 6.0], seed=7)
    assert [s.index for s in segs] == [0, 1, 2] and all(s.seed == 7 for s in segs)
    first, second, third = segs
    assert first.to_up_s == pytest.approx(1.0) and first.settled_s == pytest.approx(1.0)
    assert first.lost_s == pytest.approx(1.0, abs=0.011)
    assert second.t_start == pytest.approx(3.2) and second.to_up_s == pytest.approx(0.0)
    assert second.settled_s == pytest.approx(1.3) and second.lost_s == pytest.approx(0.5, abs=0.011)
    assert third.to_up_s == pytest.approx(0.8) and third.settled_s is None and not third.recovered
    assert third.lost_s == pytest.approx(1.8, abs=0.021)
    assert third.state == pytest.approx((-np.pi, 0.0, 0.0, 0.0))  # hanging, about the upright
    d = recovery.describe(segs)
    assert d["segments"] == 3 and d["failed"] == 1
    assert d["lost_failed_s"] == pytest.approx(third.lost_s)
    md = recovery.markdown("pendubot", {"a": segs, "b": [first, second]})
    assert "| a | 1 | 3 | 1 |" in md and "| b | 1 | 2 | 0 |" in md
    assert "## a: the states it did not recover from (1)" in md
    assert "| 7 | 2 | 6.20 | -3.14 | +0.00 | +0.00 | +0.00 | 0.80 | - |" in md
    # without a failed recovery, the slowest ones, by the time to settle
    slow = md.split("## b:")[1]
    assert "Every segment ends up. The 2 slowest recoveries" in slow
    assert slow.index("| 7 | 1 | 3.20 |") < slow.index("| 7 | 0 | 0.00 |")  # 1.30 s before 1.00


def test_recoveries_script_writes_its_table_and_keeps_a_users_file(tiny_copy):
    """``scripts/recoveries.py`` on a leaderboard folder (1 s runs: the 15 resets are
    squeezed into 1 s, 6 segments per run remain): the zero controller never recovers;
    rewritten on a second call, a recoveries.md it did not write kept without --force."""
    rec = load_script(ROOT / "scripts" / "recoveries.py", "recoveries_script")
    assert rec.main([str(tiny_copy), "--robot", "pendubot"]) == 0
    md = (tiny_copy / "pendubot" / "recoveries.md").read_text()
    assert md.startswith(rec.MARK)
    rows = {line.split("|")[1].strip(): line for line in md.splitlines() if line.startswith("| ")}
    assert rows["zero"].startswith("| zero | 2 | 12 | 12 |")  # hangs: no segment ends up
    assert rows["vimppi"].startswith("| vimppi | 2 | 12 |")
    assert "## zero: the states it did not recover from" in md
    assert rec.main([str(tiny_copy), "--robot", "pendubot"]) == 0
    (tiny_copy / "pendubot" / "recoveries.md").write_text("my notes\n")
    with pytest.raises(SystemExit):
        rec.main([str(tiny_copy), "--robot", "pendubot"])
    assert (tiny_copy / "pendubot" / "recoveries.md").read_text() == "my notes\n"
    assert rec.main([str(tiny_copy), "--robot", "pendubot", "--force"]) == 0


def test_runs_keep_their_segments_and_the_table_needs_no_trajectory(tiny_copy, script):
    """Every leaderboard run stores its segments (``recoveries.json``, equal to what its
    trajectory gives); without the trajectories (a checkout of the committed files) the
    script writes the same table, and the summary keeps the time series drawn before; a
    run with neither is refused unless --allow-missing."""
    rec = load_script(ROOT / "scripts" / "recoveries.py", "recoveries_script")
    data = tiny_copy / "pendubot" / "data"
    for name in ("zero", "vimppi"):
        for seed in (0, 1):
            folder = data / name / f"seed_{seed}"
            run = json.loads((folder / "run.json").read_text())
            stored = recovery.read_segments(folder)
            assert stored == recovery.run_segments(run, folder / "sim_swingup.csv")
            assert stored and {s.seed for s in stored} == {seed}
    assert rec.main([str(tiny_copy), "--robot", "pendubot"]) == 0
    md_path = tiny_copy / "pendubot" / "recoveries.md"
    before = md_path.read_text()
    for csv_file in data.glob("*/seed_*/sim_swingup.csv"):
        csv_file.unlink()
    assert rec.main([str(tiny_copy), "--robot", "pendubot"]) == 0
    assert md_path.read_text() == before
    assert script.main(["--robot", "pendubot", "--summary-only", "--out", str(tiny_copy)]) == 0
    summary = (tiny_copy / "pendubot" / "summary.md").read_text()
    assert "[vimppi (seed 0)](timeseries_vimppi.png)" in summary
    (tiny_copy / "pendubot" / "timeseries_zero.png").unlink()  # no figure, no trajectory
    assert script.main(["--robot", "pendubot", "--summary-only", "--out", str(tiny_copy)]) == 0
    summary = (tiny_copy / "pendubot" / "summary.md").read_text()
    assert "timeseries_zero.png" not in summary and "timeseries_vimppi.png" in summary
    (data / "zero" / "seed_1" / recovery.SEGMENTS_FILE).unlink()
    with pytest.raises(SystemExit):
        rec.main([str(tiny_copy), "--robot", "pendubot"])
    assert md_path.read_text() == before
    assert rec.main([str(tiny_copy), "--robot", "pendubot", "--controllers", "vimppi"]) == 0
    assert "| zero |" not in md_path.read_text()
    assert rec.main([str(tiny_copy), "--robot", "pendubot", "--allow-missing"]) == 0
    after = md_path.read_text()
    assert after.startswith(rec.MARK) and "| zero | 1 | " in after and "| vimppi | 2 | " in after
    assert "1 run(s) with neither a trajectory nor stored segments were left out." in after


SPLIT_LOOPS = """
import json, re, jax, jax.numpy as jnp
x = jnp.ones((1 << 20,), jnp.float32)
text = jax.jit(lambda x: jnp.sin(x) * jnp.cos(x) + jnp.exp(x)).lower(x).compile().as_text()
print(json.dumps(len(re.findall(r'outer_dimension_partitions":\\["', text))))
"""


def _split_loops(env: dict[str, str]) -> int:
    """How many loops XLA splits over its CPU threads in a process with ``env``."""
    full = {k: v for k, v in os.environ.items() if k not in THREAD_VARS} | env
    proc = subprocess.run(
        [sys.executable, "-c", SPLIT_LOOPS], env=full, capture_output=True, text=True,
        timeout=300, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_worker_environment_gives_xla_one_thread():
    """``SINGLE_THREAD_ENV`` makes XLA compile for one thread: it splits no loop.

    ``--xla_cpu_multi_thread_eigen=false`` alone does not (XLA's loops still went over
    every CPU, two workers on two cores ran four busy threads); ``PJRT_NPROC`` does.
    """
    # the control: with XLA's own thread count (and the workers' old XLA_FLAGS) the loop
    # is split, wherever XLA has several CPUs and reports its splits in the compiled text
    if not _split_loops({"XLA_FLAGS": "--xla_cpu_multi_thread_eigen=false"}):
        pytest.skip("this machine or XLA splits no loop over threads: nothing to compare")
    assert _split_loops(dict(SINGLE_THREAD_ENV)) == 0


def test_a_run_stored_meanwhile_by_another_process_stands(tmp_path: Path) -> None:
    """Two processes running the same run (a shared tuning study): the first folder stays."""

    def folder(name: str, fingerprint: str) -> Path:
        path = tmp_path / name
        path.mkdir()
        (path / lb.RUN_FILE).write_text(json.dumps({"fingerprint": fingerprint, "by": name}))
        return path

    final = tmp_path / "seed_0"
    lb._store(folder(".seed_0.tmp-1", "f"), final, False, "f")  # nothing there yet: renamed
    assert json.loads((final / lb.RUN_FILE).read_text())["by"] == ".seed_0.tmp-1"
    for replace in (False, True):  # the same run stored meanwhile: it stands, ours goes
        tmp = folder(".seed_0.tmp-2", "f")
        lb._store(tmp, final, replace, "f")
        assert not tmp.exists()
        assert json.loads((final / lb.RUN_FILE).read_text())["by"] == ".seed_0.tmp-1"
    tmp = folder(".seed_0.tmp-3", "g")  # another fingerprint, not asked to replace: stands
    lb._store(tmp, final, False, "g")
    assert json.loads((final / lb.RUN_FILE).read_text())["by"] == ".seed_0.tmp-1"
    lb._store(folder(".seed_0.tmp-4", "g"), final, True, "g")  # a stale run replaced
    assert json.loads((final / lb.RUN_FILE).read_text())["by"] == ".seed_0.tmp-4"
