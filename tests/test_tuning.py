"""The tuner (``vimppi_controller.tuning``, ``scripts/tune.py``) and the run executors.

Spaces and statistics are checked without runs; the study tests use tiny runs (16
samples, a 5-step horizon, 1-2 s episodes) and still exercise the real run stores.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from tests.conftest import ROOT, load_script
from vimppi_controller.config import ConfigError, load_config
from vimppi_controller.leaderboard import executor as lx
from vimppi_controller.tuning import objectives as tobj
from vimppi_controller.tuning import space as tspace

optuna = pytest.importorskip("optuna")

TINY_FIXED = ["samples=16", "horizon=5", "rollout_unroll=1"]


def _space(**params: dict) -> dict:
    return {"robot": "acrobot", "fixed": list(TINY_FIXED), "params": params}


# ---------------------------------------------------------------------------
# Spaces
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"mppi.lamda": {"low": 1.0, "high": 2.0}}, "unknown key 'lamda' in section 'mppi'"),
        ({"lamda": {"low": 1.0, "high": 2.0}}, "unknown config key 'lamda'"),
        ({"mppi.sigma": {"low": 0.5, "high": 0.1}}, "low 0.5 must be below high 0.1"),
        ({"mppi.lambda": {"low": 0.0, "high": 10.0, "log": True}}, "a log range needs low > 0"),
        ({"mppi.mppi_dt": {"low": 0.0, "high": 0.02}}, "value 0.0 is refused"),
        ({"mppi.horizon": {"low": 4.5, "high": 10}}, "integer key"),
        ({"mppi.Q[4]": {"low": 1.0, "high": 2.0}}, "has 4 elements"),
        ({"mppi.lambda[0]": {"low": 1.0, "high": 2.0}}, "is not a vector"),
        ({"detector.name": {"choices": []}}, "non-empty list"),
        ({"detector.name": {"choices": ["call_gap", "nope"]}}, "unknown detector 'nope'"),
        ({"mppi.sigma": {"low": 0.1}}, "needs both low and high"),
        ({"mppi.sigma": {"low": 0.1, "high": 0.2, "choices": [0.1]}}, "either low and high"),
        ({"mppi.sigma": {"low": 0.1, "high": 0.2, "when": {"later": "x"}}}, "listed before it"),
        ({"mppi.sigma": {"low": 0.1, "high": 0.2, "lg": True}}, "unknown field(s) ['lg']"),
        ({"horizon": {"low": 4, "high": 8}}, "mppi.horizon is also fixed ('horizon=5')"),
    ],
)
def test_bad_space_is_a_config_error_naming_the_parameter(params: dict, message: str) -> None:
    with pytest.raises(ConfigError) as err:
        tspace.load_space(_space(**params))
    assert message in str(err.value)
    assert "params." in str(err.value)


def test_space_robot_must_agree(tmp_path: Path) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(_space(**{"mppi.sigma": {"low": 0.1, "high": 0.2}})))
    with pytest.raises(ConfigError, match="a space for the acrobot, not the pendubot"):
        tspace.load_space(path, robot="pendubot")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        tspace.load_space(tmp_path / "missing.yaml")


def test_shipped_spaces_load_for_both_robots() -> None:
    for robot in ("acrobot", "pendubot"):
        space = tspace.load_space(ROOT / "configs" / "tune" / f"vimppi_{robot}.yaml", robot=robot)
        keys = {p.key for p in space.params}
        wanted = {
            "mppi.lambda",
            "mppi.ess_target",
            "mppi.sigma",
            "mppi.Q",
            "mppi.R",
            "mppi.P",
            "mppi.terminal_coeff",
            "mppi.horizon",
            "mppi.mppi_dt",
            "detector.threshold",
            "mppi.smoothing_window",
            "stabilizer.name",
            "estimator.velocity_filter",
        }
        assert wanted <= keys
        assert space.fixed == ("samples=1024",)


def test_the_base_as_a_point_of_the_space_is_the_base_config() -> None:
    shipped = [("acrobot", "vimppi_acrobot.yaml"), ("pendubot", "vimppi_pendubot.yaml"),
               ("pendubot", "vimppi_pendubot_focused.yaml")]  # fmt: skip
    for robot, name in shipped:
        space = tspace.load_space(ROOT / "configs" / "tune" / name, robot=robot)
        point = space.base_params()
        # Table I: a fixed temperature of 50, sigma 0.2 filling both joints, no LQR
        assert point["mppi.lambda"] == 50.0 and point["mppi.sigma"] == 0.2
        assert point["mppi.horizon"] == 20 and point["stabilizer.name"] == "none"
        assert point.get("temperature", "fixed") == "fixed"
        assert "mppi.ess_target" not in point and "stabilizer.enter" not in point
        # every value is the base's: the trial's config is the base config itself
        assert tspace.changed_keys(space, space.overrides(point)) == {}
    # a switch takes the first choice whose parameters the base fits
    space = tspace.load_space(
        _space(
            s={"choices": ["a", "b"], "virtual": True},
            **{
                "mppi.lambda": {"low": 100.0, "high": 1000.0, "when": {"s": "a"}},
                "mppi.sigma": {"low": 0.1, "high": 0.3, "when": {"s": "b"}},
            },
        )
    )
    assert space.base_params() == {"s": "b", "mppi.sigma": 0.2}


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"mppi.sigma": {"low": 0.3, "high": 0.6}}, "base value 0.2 is outside the range"),
        ({"mppi.smoothing_window": {"low": 2, "high": 6, "step": 2}}, "outside the range"),
        ({"mppi.horizon": {"low": 7, "high": 31, "step": 4}}, "not on the grid 7 \\+ 4 k"),
        ({"mppi.mppi_dt": {"choices": [0.01, 0.03]}}, "not among the choices"),
        ({"s": {"choices": ["a"], "virtual": True},
          "mppi.lambda": {"low": 100.0, "high": 1000.0, "when": {"s": "a"}}},
         "params.s: no choice of this switch fits the base"),
    ],
)  # fmt: skip
def test_a_base_outside_the_space_cannot_be_a_trial(params: dict, message: str) -> None:
    space = tspace.load_space({"robot": "acrobot", "fixed": ["samples=16"], "params": params})
    with pytest.raises(ConfigError, match=message):
        space.base_params()


def test_the_base_is_queued_once_and_runs_first(tmp_path: Path) -> None:
    from vimppi_controller.tuning import study as tst

    space = tspace.load_space(_space(**{"mppi.sigma": {"choices": [0.1, 0.2, 0.3]}}))
    settings = tst.StudySettings("acrobot", "vimppi", ("simulation_v3",), (100,), 1.0,
                                 tst.space_sha256(space), space.fixed, "quick")  # fmt: skip
    study = tst.open_study("s", tst.default_storage(tmp_path), settings, sampler_seed=0,
                           pruner="none")  # fmt: skip
    point = space.base_params()
    assert point == {"mppi.sigma": 0.2}
    assert tst.enqueue_base(study, point)
    assert not tst.enqueue_base(study, point)  # already queued
    ev = _ScoresBySigma()
    tst.run_trials(study, space, ev, ["simulation_v3"], [100], 2, lx.InlineExecutor(),
                   progress=False)  # fmt: skip
    assert ev.calls[0] == ("0.2", 100)  # the base ran first
    assert study.trials[0].params == point and study.trials[0].value == pytest.approx(3.0)
    assert not tst.enqueue_base(study, point)  # already run: not queued again


def test_conditions_element_folding_and_best_config_round_trip(tmp_path: Path) -> None:
    space = tspace.load_space(
        _space(
            temperature={"choices": ["fixed", "adaptive"], "virtual": True},
            **{
                "mppi.lambda": {
                    "low": 5.0,
                    "high": 500.0,
                    "log": True,
                    "when": {"temperature": "fixed"},
                },
                "mppi.ess_target": {"low": 4.0, "high": 12.0, "when": {"temperature": "adaptive"}},
                "mppi.Q[0]": {"low": 1.0, "high": 50.0},
                "mppi.Q[2]": {"low": 0.01, "high": 1.0},
                "mppi.smoothing_window": {"low": 1, "high": 5, "step": 2},
            },
        )
    )
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=3))
    seen = set()
    for _ in range(12):
        values = space.sample(study.ask())
        # exactly one temperature key is sampled, by the switch
        assert ("mppi.lambda" in values) == (values["temperature"] == "fixed")
        assert ("mppi.ess_target" in values) == (values["temperature"] == "adaptive")
        assert values["mppi.smoothing_window"] in (1, 3, 5)
        seen.add(values["temperature"])
    assert seen == {"fixed", "adaptive"}
    values = {"temperature": "fixed", "mppi.lambda": 123.5, "mppi.Q[0]": 7.0, "mppi.Q[2]": 0.5,
              "mppi.smoothing_window": 3}  # fmt: skip
    overrides = space.overrides(values)
    # both elements land in one override of the whole vector, the others from the base
    assert "mppi.Q=[7.0, 1.0, 0.5, 0.1]" in overrides
    assert not any(o.startswith("temperature") for o in overrides)
    text = tspace.config_yaml(space, overrides, ["header"])
    data = yaml.safe_load(text)
    assert data == {
        "extends": "acrobot.yaml",
        "mppi": {"lambda": 123.5, "Q": [7.0, 1.0, 0.5, 0.1], "smoothing_window": 3},
    }
    path = tmp_path / "best.yaml"
    path.write_text(text)
    tuned = load_config(path, overrides=TINY_FIXED)
    direct = load_config("acrobot", overrides=[*TINY_FIXED, *overrides])
    assert tuned == direct
    assert tuned != load_config("acrobot", overrides=TINY_FIXED)


def test_paired_statistics_and_the_shipping_rule() -> None:
    from vimppi_controller.tuning.study import shipped

    r = tobj.paired([10.0, 20.0, 30.0, 40.0], [12.0, 21.0, 33.0, 42.0])
    assert r["diffs"] == [2.0, 1.0, 3.0, 2.0]
    assert r["mean_diff"] == pytest.approx(2.0)
    assert r["se"] == pytest.approx((2.0 / 3.0) ** 0.5 / 2.0)  # std (ddof 1) / sqrt(4)
    assert shipped(r)
    noisy = tobj.paired([10.0, 20.0, 30.0], [15.0, 16.0, 31.0])  # +1.33 +- 2.6
    assert not shipped(noisy)
    assert not shipped(tobj.paired([1.0, 2.0], [0.5, 1.5]))
    with pytest.raises(ValueError):
        tobj.paired([1.0], [1.0, 2.0])


def test_objectives_and_executors_are_checked() -> None:
    assert tobj.parse_objectives("simulation_v3,robustness_v2") == ["simulation_v3",
                                                                    "robustness_v2"]  # fmt: skip
    with pytest.raises(ValueError, match="unknown objective 'uptime'"):
        tobj.parse_objectives("uptime")
    with pytest.raises(ValueError, match="unknown executor"):
        lx.check_executor("dask")
    with pytest.raises(ValueError, match="--ray-address applies to --executor ray only"):
        lx.check_executor("local", "auto")


def test_ray_missing_is_a_one_line_error(monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
    with pytest.raises(ValueError, match=r'pip install -e "\.\[cluster\]"'):
        lx.check_executor("ray")
    lbs = load_script("scripts/leaderboard.py", "leaderboard_script")
    with pytest.raises(SystemExit) as exit_:
        lbs.main(["--robot", "acrobot", "--controllers", "vimppi", "--executor", "ray",
                  "--dry-run", "--out", "unused"])  # fmt: skip
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "needs Ray, which is not installed" in err


def test_tune_options_are_checked_with_what_to_fix(tmp_path: Path) -> None:
    from vimppi_controller.tuning import options as topt

    parser = load_script("scripts/tune.py", "tune_script").build_parser()
    base = ["--robot", "acrobot", "--space", "s.yaml", "--out", str(tmp_path)]
    checked = topt.check_options(parser.parse_args([*base, "--criteria", "model,time_delay"]))
    assert (checked.robot, checked.objectives) == ("acrobot", ["simulation_v3"])
    assert checked.seeds == [100, 101, 102] and checked.heldout == list(range(20))
    assert checked.criteria == ("model", "time_delay") and checked.workers >= 1
    for extra, message in (
        (["--seeds", "19-21"], "overlap the leaderboards' seeds"),
        (["--seeds", "100", "--heldout-seeds", "100"], "overlap --heldout-seeds"),
        (["--controller", "ar-eapo"], "has no config to tune"),
        (["--set", "lambda"], "--set expects KEY=VALUE"),
        (["--reuse-runs", str(tmp_path / "none")], "is not a folder"),
    ):
        with pytest.raises(ValueError, match=message):
            topt.check_options(parser.parse_args([*base, *extra]))
    with pytest.raises(ValueError, match="one robot"):
        topt.check_options(parser.parse_args([*base[2:], "--robot", "both"]))


def test_tune_rejects_leaderboard_seeds(tmp_path: Path, capsys) -> None:
    tune = load_script("scripts/tune.py", "tune_script")
    space = tmp_path / "s.yaml"
    space.write_text(yaml.safe_dump(_space(**{"mppi.sigma": {"low": 0.1, "high": 0.2}})))
    with pytest.raises(SystemExit):
        tune.main(["--robot", "acrobot", "--space", str(space), "--seeds", "3-5",
                   "--out", str(tmp_path / "o")])  # fmt: skip
    assert "overlap the leaderboards' seeds 0-19" in capsys.readouterr().err
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(_space(**{"mppi.sigmaa": {"low": 0.1, "high": 0.2}})))
    with pytest.raises(SystemExit) as exit_:
        tune.main(["--robot", "acrobot", "--space", str(bad), "--out", str(tmp_path / "o")])
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "unknown key 'sigmaa'" in err
    assert not (tmp_path / "o").exists()
    # --enqueue-base with a base outside the space: refused before the study exists
    outside = tmp_path / "outside.yaml"
    outside.write_text(yaml.safe_dump(_space(**{"mppi.sigma": {"low": 0.3, "high": 0.6}})))
    with pytest.raises(SystemExit) as exit_:
        tune.main(["--robot", "acrobot", "--space", str(outside), "--enqueue-base",
                   "--out", str(tmp_path / "o")])  # fmt: skip
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "base value 0.2 is outside the range [0.3, 0.6]" in err
    assert not (tmp_path / "o").exists()


# ---------------------------------------------------------------------------
# Studies with tiny runs
# ---------------------------------------------------------------------------


def _tune_cmd(space: Path, out: Path, *extra: str) -> list[str]:
    return [sys.executable, str(ROOT / "scripts" / "tune.py"), "--robot", "pendubot",
            "--space", str(space), "--out", str(out), "--t-final", "2", "--seeds", "100",
            "--workers", "1", "--no-progress", "--no-plots", "--startup-trials", "2",
            *extra]  # fmt: skip


def _uptime(store: Path, overrides: list[str], seed: int) -> float:
    ev = tobj.Evaluator("pendubot", "vimppi", None, tuple(TINY_FIXED), store)
    folder = ev.store_for(overrides) / "pendubot" / "data" / "vimppi" / f"seed_{seed}"
    return json.loads((folder / "scores.json").read_text())["uptime_s"]


def test_two_processes_share_one_sqlite_study_and_a_rerun_reuses_every_run(
    tmp_path: Path,
) -> None:
    space = tmp_path / "space.yaml"
    space.write_text(yaml.safe_dump({
        "robot": "pendubot", "fixed": TINY_FIXED,
        "params": {"mppi.sigma": {"choices": [0.15, 0.3]}, "mppi.Q[0]": {"choices": [5.0, 10.0]}},
    }))  # fmt: skip
    out = tmp_path / "study"
    # one compilation cache for the three commands: the trials differ in parameters, not in
    # the compiled step, so only the first two processes compile it
    env = {**os.environ, "XLA_FLAGS": "--xla_cpu_multi_thread_eigen=false",
           "VIMPPI_COMPILATION_CACHE": str(tmp_path / "jax_cache")}  # fmt: skip
    cmd = _tune_cmd(space, out, "--trials", "4", "--no-heldout")
    procs = [subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              text=True) for _ in range(2)]  # fmt: skip
    logs = [p.communicate(timeout=600)[0] for p in procs]
    assert all(p.returncode == 0 for p in procs), [log[-1500:] for log in logs]
    study = optuna.load_study(study_name="tune-pendubot-space",
                              storage=f"sqlite:///{out / 'study.db'}")  # fmt: skip
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert len(done) >= 4
    # both processes worked on the study
    assert all("0 of 4 trials" in log or "of 4 trials finished" in log for log in logs)
    for t in done:  # each value is the stored run's uptime (one tuning seed)
        assert t.value == pytest.approx(_uptime(out / "runs", t.user_attrs["overrides"], 100))
    # the same command again: nothing to run, held-out runs of base and best on seeds 0,1
    again = subprocess.run(
        _tune_cmd(space, out, "--trials", "4", "--heldout-seeds", "0,1"),
        env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert again.returncode == 0, again.stdout + again.stderr
    assert "4 trials already finished" in again.stdout
    held = json.loads((out / "heldout.json").read_text())["simulation_v3"]
    best = study.best_trial.user_attrs["overrides"]
    for i, seed in enumerate((0, 1)):
        assert held["base"][i] == pytest.approx(_uptime(out / "runs", [], seed))
        assert held["tuned"][i] == pytest.approx(_uptime(out / "runs", best, seed))
        assert held["diffs"][i] == pytest.approx(held["tuned"][i] - held["base"][i])
    summary = (out / "summary.md").read_text()
    assert "paired difference" in summary
    name = "tuned.yaml" if (out / "tuned.yaml").exists() else "candidate.yaml"
    cfg = load_config(out / name, overrides=TINY_FIXED)
    assert cfg == load_config("pendubot", overrides=[*TINY_FIXED, *best])
    # a third run of the same command runs nothing: every run is in the store
    third = subprocess.run(
        _tune_cmd(space, out, "--trials", "4", "--heldout-seeds", "0,1"),
        env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert third.returncode == 0
    assert "this command: 0 runs executed" in (out / "summary.md").read_text()
    # another study's folder is refused without --force
    other = subprocess.run(
        _tune_cmd(space, out, "--trials", "1", "--study", "other"),
        env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert other.returncode == 2 and "holds the study 'tune-pendubot-space'" in other.stderr


TIMING_KEYS = {"wall_s", "us_per_step", "controller_latency_median_ms",
               "controller_latency_p99_ms", "controller_latency_max_ms"}  # fmt: skip


def test_local_and_ray_executors_give_identical_scores(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    common = [sys.executable, str(ROOT / "scripts" / "leaderboard.py"), "--robot", "pendubot",
              "--controllers", "vimppi", "--seeds", "0,1", "--t-final", "1.5", "--no-plots",
              "--no-progress", "--workers", "2"]  # fmt: skip
    common += [a for o in TINY_FIXED for a in ("--set", o)]
    # one compilation cache for both commands: the Ray workers load the step the local ones
    # compiled (the same executable, so the same runs) instead of compiling it again
    env = {**os.environ, "VIMPPI_COMPILATION_CACHE": str(tmp_path / "jax_cache")}
    for name in ("local", "ray"):
        res = subprocess.run([*common, "--executor", name, "--out", str(tmp_path / name)],
                             capture_output=True, text=True, timeout=600, env=env)  # fmt: skip
        assert res.returncode == 0, res.stdout + res.stderr
    for seed in (0, 1):
        runs = {n: tmp_path / n / "pendubot" / "data" / "vimppi" / f"seed_{seed}"
                for n in ("local", "ray")}  # fmt: skip
        a, b = (json.loads((p / "scores.json").read_text()) for p in runs.values())
        assert {k: v for k, v in a.items() if k not in TIMING_KEYS} == {
            k: v for k, v in b.items() if k not in TIMING_KEYS
        }
        assert a["integrated_torque_nms"] > 0  # the runs did something
        assert json.loads((runs["ray"] / "run.json").read_text())["executor"] == "ray"
        assert a["fingerprint"] == b["fingerprint"]


def test_multi_objective_report_lists_the_pareto_front(tmp_path: Path) -> None:
    from optuna.distributions import CategoricalDistribution
    from optuna.trial import create_trial

    from vimppi_controller.tuning import study as tst

    space = tspace.load_space(_space(**{"mppi.sigma": {"choices": [0.1, 0.2, 0.3, 0.4]}}))
    study = optuna.create_study(directions=["maximize", "maximize"])
    dist = {"mppi.sigma": CategoricalDistribution([0.1, 0.2, 0.3, 0.4])}
    # (uptime, robustness): trial 2 is dominated by trial 1; 0, 1 and 3 form the front
    for sigma, values in ((0.1, [50.0, 0.2]), (0.2, [40.0, 0.5]), (0.3, [30.0, 0.4]),
                          (0.4, [20.0, 0.9])):  # fmt: skip
        attrs = {"overrides": space.overrides({"mppi.sigma": sigma})}
        study.add_trial(create_trial(params={"mppi.sigma": sigma}, distributions=dist,
                                     values=values, user_attrs=attrs))  # fmt: skip
    assert [t.number for t in tst.best_trials(study)] == [0, 1, 3]
    settings = tst.StudySettings("acrobot", "vimppi", ("simulation_v3", "robustness_v2"), (100,),
                                 1.0, tst.space_sha256(space), space.fixed, "quick")  # fmt: skip
    files = tst.write_report(tmp_path, study, space, settings, command="test", held=None,
                             heldout_seeds=[0, 1], z=2.0, plots=False)  # fmt: skip
    md = files["md"].read_text()
    front = md.split("## Pareto front")[1].split("##")[0]
    assert "| 0 | 50.000 | 0.200 |" in front and "| 3 | 20.000 | 0.900 |" in front
    assert "| 2 |" not in front
    # the best config is the front's best first objective, not shipped before the check
    assert files["config"].name == "candidate.yaml"
    text = files["config"].read_text()
    assert "NOT SHIPPED" in text and yaml.safe_load(text)["mppi"]["sigma"] == [0.1, 0.1]


def test_the_report_names_the_commands_that_ran_the_study_not_a_report_only_one(
    tmp_path: Path,
) -> None:
    from optuna.distributions import CategoricalDistribution
    from optuna.trial import create_trial

    from vimppi_controller.tuning import study as tst

    space = tspace.load_space(_space(**{"mppi.sigma": {"choices": [0.1, 0.2]}}))
    study = optuna.create_study(direction="maximize")
    dist = {"mppi.sigma": CategoricalDistribution([0.1, 0.2])}
    study.add_trial(
        create_trial(
            params={"mppi.sigma": 0.1},
            distributions=dist,
            value=1.0,
            user_attrs={"overrides": space.overrides({"mppi.sigma": 0.1})},
        )
    )
    settings = tst.StudySettings("acrobot", "vimppi", ("simulation_v3",), (100,), 1.0,
                                 tst.space_sha256(space), space.fixed, "quick")  # fmt: skip

    def head(command: str, report_only: bool) -> str:
        files = tst.write_report(tmp_path, study, space, settings, command=command, held=None,
                                 heldout_seeds=[0], z=2.0, plots=False,
                                 report_only=report_only)  # fmt: skip
        return files["md"].read_text().split("## Trials")[0]

    # a study from before commands were recorded: the report's own command, as before
    assert "Command: `tune --report-only`" in head("tune --report-only", True)
    tst.record_command(study, "tune --trials 4")
    tst.record_command(study, "tune --trials 4")  # the same command again: listed once
    md = head("tune --report-only", True)
    assert "Command: `tune --trials 4`" in md and "Report written by `tune --report-only`" in md
    tst.record_command(study, "tune --trials 8")
    md = head("tune --trials 8", False)
    assert "- `tune --trials 4`\n- `tune --trials 8`" in md and "Report written" not in md
    assert study.user_attrs["commands"] == ["tune --trials 4", "tune --trials 8"]


class _ScoresBySigma:
    """An evaluator stand-in: the score of a configuration is a function of its sigma."""

    def __init__(self) -> None:
        self.calls: list[tuple[str, int]] = []

    def scores(self, objective: str, configs: list, executor: object) -> list[float]:
        out = []
        for overrides, seed in configs:
            sigma = float(next(o for o in overrides if o.startswith("mppi.sigma")).split("=")[1])
            self.calls.append((f"{sigma:g}", seed))
            out.append(10.0 * sigma + 0.01 * seed)
        return out


def test_trials_are_pruned_seed_by_seed_and_the_study_stops_at_its_total(tmp_path: Path) -> None:
    from vimppi_controller.tuning import study as tst

    space = tspace.load_space(_space(**{"mppi.sigma": {"choices": [0.1, 0.2, 0.3, 0.4]}}))
    settings = tst.StudySettings("acrobot", "vimppi", ("simulation_v3",), (100, 101, 102), 1.0,
                                 tst.space_sha256(space), space.fixed, "quick")  # fmt: skip
    storage = tst.default_storage(tmp_path)
    study = tst.open_study("s", storage, settings, sampler_seed=0, pruner="median")
    # the first trials high, then a low one: the median pruner stops it after its first seed
    for sigma in (0.4, 0.4, 0.3, 0.1):
        study.enqueue_trial({"mppi.sigma": sigma})
    ev = _ScoresBySigma()
    ran = tst.run_trials(study, space, ev, ["simulation_v3"], [100, 101, 102], 4,
                         lx.InlineExecutor(), progress=False)  # fmt: skip
    assert ran == 4
    states = [t.state.name for t in study.trials]
    assert states == ["COMPLETE", "COMPLETE", "COMPLETE", "PRUNED"]
    assert [c for c in ev.calls if c[0] == "0.1"] == [("0.1", 100)]  # one seed, then pruned
    assert study.trials[0].value == pytest.approx(4.0 + 0.01 * 101)  # mean over the seeds
    # the total is the study's: a second call runs nothing; other settings are refused
    again = tst.run_trials(study, space, ev, ["simulation_v3"], [100, 101, 102], 4,
                           lx.InlineExecutor(), progress=False, log=lambda _m: None)  # fmt: skip
    assert again == 0
    other = tst.StudySettings(**{**settings.__dict__, "seeds": (100,)})
    with pytest.raises(ValueError, match="other settings \\(seeds differ\\)"):
        tst.open_study("s", storage, other, sampler_seed=0, pruner="median")


def test_robustness_and_performance_objectives_score_from_their_stores(tmp_path: Path) -> None:
    from vimppi_controller.leaderboard import robustness as lr

    ev = tobj.Evaluator("pendubot", "vimppi", None, tuple(TINY_FIXED), tmp_path,
                        criteria=("time_delay",))  # fmt: skip
    ex = lx.InlineExecutor()
    (rob,) = ev.scores("robustness_v2", [((), 100)], ex)
    folder = ev.store_for(()) / "robustness_seed_100" / "pendubot" / "data" / "tuned"
    records = list(lr.read_store(folder).values())
    assert len(records) == 5  # the quick subset of the delay criterion
    assert rob == pytest.approx(lr.suite_scores(records)["time_delay"]["score"])
    assert all(r["fingerprint_parts"] for r in records)
    (perf,) = ev.scores("performance_v2", [((), 100)], ex)
    scores = json.loads((ev.store_for(()) / "performance_seed_100" / "pendubot" / "data" / "tuned"
                         / "scores.json").read_text())  # fmt: skip
    assert perf == scores["realai_score"]
    cpu = json.loads((ev.store_for(()) / "performance_seed_100" / "pendubot" / "data" / "tuned"
                      / "run.json").read_text())["episode_cpu_s"]  # fmt: skip
    assert cpu > 0.0 and ev.cpu_s >= cpu  # the swing-up's CPU time counts in the report
    ran = ev.ran
    assert ev.scores("robustness_v2", [((), 100)], ex) == [rob]  # stored: nothing runs again
    assert ev.scores("performance_v2", [((), 100)], ex) == [perf] and ev.ran == ran


def test_a_local_ray_start_that_times_out_is_tried_again(capsys) -> None:
    """Ray waits a fixed 30 s for its raylet; a busy machine can exceed it. The executor
    shuts the half-started instance down and tries again, up to RAY_START_ATTEMPTS times;
    other errors, and a cluster address, are not retried."""

    class FakeRay:
        def __init__(
            self, failures: int, message: str = "The current node timed out during startup."
        ) -> None:
            self.failures, self.message, self.inits, self.shutdowns = failures, message, 0, 0

        def init(self, **kwargs) -> None:
            self.inits += 1
            if self.inits <= self.failures:
                raise Exception(self.message)

        def shutdown(self) -> None:
            self.shutdowns += 1

    ray = FakeRay(failures=2)
    lx._init_ray(ray, {"num_cpus": 2}, local=True)
    assert (ray.inits, ray.shutdowns) == (3, 2)
    assert "trying again" in capsys.readouterr().err
    ray = FakeRay(failures=lx.RAY_START_ATTEMPTS)
    with pytest.raises(RuntimeError, match="did not start in 3 tries"):
        lx._init_ray(ray, {}, local=True)
    for fake, local in ((FakeRay(1, "something else"), True), (FakeRay(1), False)):
        with pytest.raises(Exception) as err:
            lx._init_ray(fake, {}, local=local)
        assert fake.inits == 1 and not isinstance(err.value, RuntimeError)


def test_two_processes_opening_one_study_folder_never_see_a_half_written_manifest(
    tmp_path: Path,
) -> None:
    from vimppi_controller.tuning import study as tst

    out = tmp_path / "study"
    out.mkdir()
    # another process's manifest write in flight: its temporary dot-file, no tune.json yet
    (out / f".{tst.MANIFEST}.99999.tmp").write_text('{"stu')
    tst.check_out(out, "s", tst.default_storage(out), force=False)
    info = json.loads((out / tst.MANIFEST).read_text())
    assert info["study"] == "s"
    # written through a file of its own, renamed: nothing of this process is left behind
    assert sorted(p.name for p in out.iterdir()) == [f".{tst.MANIFEST}.99999.tmp", tst.MANIFEST]
    tst.check_out(out, "s", tst.default_storage(out), force=False)  # the same study again
    with pytest.raises(FileExistsError, match="holds the study 's'"):
        tst.check_out(out, "other", tst.default_storage(out), force=False)


def test_a_study_folder_stays_its_study_when_copied_or_committed(tmp_path: Path) -> None:
    """The manifest names the folder's own ``study.db`` by name, so a copy, a clone or a
    moved folder resumes; a committed folder without a manifest is recognised by its
    ``study.db``; another study's folder is still refused."""
    import shutil

    optuna = pytest.importorskip("optuna")
    from vimppi_controller.tuning import study as tst

    first = tmp_path / "a" / "study_x"
    tst.check_out(first, "s", tst.default_storage(first), force=False)
    assert json.loads((first / tst.MANIFEST).read_text()) == {"study": "s", "storage": "study.db"}
    optuna.create_study(study_name="s", storage=tst.default_storage(first))
    (first / "summary.md").write_text("report\n")
    copied = tmp_path / "b" / "study_x"
    shutil.copytree(first, copied)
    tst.check_out(copied, "s", tst.default_storage(copied), force=False)  # a copy resumes
    with pytest.raises(FileExistsError, match="holds the study 's'"):
        tst.check_out(copied, "other", tst.default_storage(copied), force=False)
    # a manifest of an earlier version recorded the absolute URL of where the folder was
    legacy = {"study": "s", "storage": tst.default_storage(first)}
    (copied / tst.MANIFEST).write_text(json.dumps(legacy))
    tst.check_out(copied, "s", tst.default_storage(copied), force=False)
    with pytest.raises(FileExistsError, match="holds the study"):
        tst.check_out(copied, "s", "sqlite:////elsewhere/study.db", force=False)
    # committed without its manifest: the study.db says whose folder it is
    (copied / tst.MANIFEST).unlink()
    tst.check_out(copied, "s", tst.default_storage(copied), force=False)
    (copied / tst.MANIFEST).unlink()
    with pytest.raises(FileExistsError, match=r"holds the studies \['s'\]"):
        tst.check_out(copied, "other", tst.default_storage(copied), force=False)
    plain = tmp_path / "plain"
    plain.mkdir()
    (plain / "notes.txt").write_text("mine\n")
    with pytest.raises(FileExistsError, match="not a tuning folder"):
        tst.check_out(plain, "s", tst.default_storage(plain), force=False)
