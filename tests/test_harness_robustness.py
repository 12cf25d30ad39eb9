"""robustness_v2: the official lists, the success check, scores and the fidelity fixtures."""

from __future__ import annotations

import json
import math
from functools import cache

import numpy as np
import pytest
from conftest import shared_file

from vimppi_controller import model as m
from vimppi_controller.harness import robustness as rb

ROBOTS = ("pendubot", "acrobot")


@cache
def fixture(robot: str) -> dict:
    path = shared_file("reference", "robustness_v2", f"{robot}_ar_eapo_iros2024_deterministic.json")
    return json.loads(path.read_text())


def fixture_runs(robot: str) -> dict[str, dict]:
    """Run key -> the official result of that run."""
    res = fixture(robot)["results"]
    out = {}
    for name, items in res["model_robustness"].items():
        out.update({f"model/{name}/{i}/0": r for i, r in enumerate(items)})
    for i, r in enumerate(res["u_responsiveness_robustness"]):
        out[f"torque_step_response/u_responsiveness/{i}/0"] = r
    for i, r in enumerate(res["delay_robustness"]):
        out[f"time_delay/delay/{i}/0"] = r
    return out


@pytest.mark.parametrize("robot", ROBOTS)
def test_protocol_has_722_runs_and_the_official_lists(robot: str) -> None:
    runs = rb.protocol_runs(robot)
    counts = {c: sum(r.criterion == c for r in runs) for c in rb.CRITERIA}
    assert counts == dict(zip(rb.CRITERIA, (210, 210, 210, 21, 21, 50), strict=True))
    assert len({r.key for r in runs}) == 722
    proto = fixture(robot)["protocol"]
    lists = rb.model_variation_lists(rb.nominal_params(robot))
    assert lists == proto["modelpar_var_lists"]  # exactly, to the last bit
    by = {c: [r.value for r in runs if r.criterion == c and r.repetition == 0] for c in rb.CRITERIA}
    assert by["torque_step_response"] == proto["u_responses"]
    assert by["time_delay"] == proto["delays"]
    skipped = proto["skipped_random_criteria_official_settings"]
    assert by["velocity_noise"] == skipped["meas_noise_sigma_list"]
    assert by["torque_noise"] == skipped["u_noise_sigma_list"]
    assert skipped["repetitions"] == rb.NOISE_REPETITIONS
    assert skipped["perturbation_repetitions"] == rb.PERTURBATION_REPETITIONS
    assert list(skipped["perturbation_sigma_minmax"]) == list(
        rb.PERTURBATION_SETTINGS["sigma_minmax"]
    )
    assert list(skipped["perturbation_amp_minmax"]) == list(
        rb.PERTURBATION_SETTINGS["amplitude_minmax"]
    )
    assert proto["eps"] == list(rb.EPS) and proto["delay_mode"] == rb.DELAY_MODE
    nominal = proto["nominal_model_used"]
    p = rb.nominal_params(robot).as_floats()
    assert [p.m1, p.m2, p.r1, p.r2, p.I1, p.I2] == [*nominal["m"], *nominal["r"], *nominal["I"]]
    assert [p.Ir, p.b1, p.b2, p.cf1, p.cf2] == [0.0] * 5
    assert list(p.torque_limit) == nominal["tl"]


def test_random_runs_have_distinct_reproducible_seeds() -> None:
    a = rb.protocol_runs("pendubot")
    b = rb.protocol_runs("pendubot")
    seeds = [r.seed for r in a if r.random]
    assert seeds == [r.seed for r in b if r.random] and len(set(seeds)) == len(seeds) == 470
    other = [r.seed for r in rb.protocol_runs("pendubot", base_seed=1) if r.random]
    assert not set(other) & set(seeds)
    assert all(r.seed is None for r in a if r.criterion in ("model", "time_delay"))


def test_model_variations_change_what_upstream_changes() -> None:
    p = rb.nominal_params("pendubot")
    v = rb.varied_model(p, "m1r1", 0.1)
    assert v.r1 == 0.1 / p.m1 and v.m1 == p.m1 and v.I1 == p.I1
    v = rb.varied_model(p, "m2", 0.7)
    assert v.m2 == 0.7 and v.r2 == p.r2 and v.I2 == p.I2
    assert rb.varied_model(p, "cf2", -0.2).cf2 == -0.2
    with pytest.raises(ValueError, match="choose from"):
        rb.varied_model(p, "l1", 0.3)


def test_torque_noise_only_on_the_actuated_joint() -> None:
    run = next(r for r in rb.protocol_runs("acrobot", ["torque_noise"]) if r.index == 3)
    _, cond, _ = rb.run_setup("acrobot", run)
    assert cond.u_noise_sigmas == (0.0, run.value) and cond.noise_seed == run.seed


@pytest.mark.parametrize("robot", ROBOTS)
def test_success_check_and_wrapping_agree_with_every_official_run(robot: str) -> None:
    for key, ref in fixture_runs(robot).items():
        wrapped = rb.wrap_angles_top(ref["x_final"])
        np.testing.assert_allclose(wrapped, ref["x_final_wrapped_top"], rtol=0, atol=1e-14)
        assert rb.final_state_success(ref["x_final"]) == ref["success"], key


def test_scores_from_the_official_layout_equal_the_fixture() -> None:
    for robot in ROBOTS:
        recs = [
            {"key": k, "criterion": k.split("/")[0], "parameter": k.split("/")[1],
             "index": int(k.split("/")[2]), "repetition": 0, "value": r.get("value",
             r.get("u_responsiveness", r.get("delay"))), "success": r["success"],
             "free_cost": r["free_cost"]}
            for k, r in fixture_runs(robot).items()
        ]  # fmt: skip
        res = rb.official_results(recs)
        model = res["model_robustness"]
        s = sum(sum(v["successes"]) for v in model.values()) / sum(
            len(v["successes"]) for v in model.values()
        )
        ref = fixture(robot)["scores_get_scores"]
        assert s == ref["model"]
        assert np.mean(res["delay_robustness"]["successes"]) == ref["delay"]
        assert np.mean(res["u_responsiveness_robustness"]["successes"]) == ref["u_responsiveness"]
        assert rb.criterion_score("model", recs)[0] == ref["model"]


def test_noise_criterion_passes_a_value_on_a_strict_majority() -> None:
    outcomes = [[1, 1, 0], [1, 0], [0, 0, 0]]
    recs = [
        {"criterion": "velocity_noise", "index": i, "success": s}
        for i, value in enumerate(outcomes)
        for s in value
    ]
    assert rb.criterion_score("velocity_noise", recs) == (1 / 3, 1, 3)


def _ar_eapo(robot: str):
    from vimppi_controller import registry

    policy = shared_file("models", "ar_eapo_iros2024", robot)
    return registry.make_controller("ar-eapo", robot, policy=str(policy), overrides=["vmax=20"])


#: A few runs per deterministic criterion, successes and failures of both robots.
SAMPLE = {
    "pendubot": ["model/Ir/0/0", "model/I2/0/0", "model/b2/3/0", "model/cf1/20/0",
                 "model/m2/20/0", "torque_step_response/u_responsiveness/20/0",
                 "time_delay/delay/14/0", "time_delay/delay/20/0"],
    "acrobot": ["model/Ir/20/0", "model/m1r1/0/0", "model/cf2/20/0", "model/b1/0/0",
                "torque_step_response/u_responsiveness/0/0", "time_delay/delay/10/0",
                "time_delay/delay/20/0"],
}  # fmt: skip


def _check_fidelity(robot: str, keys: list[str]) -> list[float]:
    """Run ``keys``; successes must equal the official ones. Returns the final-state errors
    of the runs that settled (the policy's float32 torques differ from torch's kernels in
    the last bit, about 4e-7 Nm, which a settled closed loop carries into its final state;
    measured over all 252 runs per robot: median 1.8e-6, 95 % below 1e-4, at most 3.2e-2
    (Coulomb friction's stick-slip, and the acrobot's slowest-settling delay run))."""
    ctrl = _ar_eapo(robot)
    crits = ["model", "torque_step_response", "time_delay"]
    runs = {r.key: r for r in rb.protocol_runs(robot, crits)}
    ref = fixture_runs(robot)
    errors = []
    for key in keys:
        res = rb.run_robustness(ctrl, robot, runs[key])
        official = ref[key]
        assert res.success == official["success"], key
        if official["success"]:
            err = float(np.max(np.abs(np.subtract(res.x_final, official["x_final"]))))
            assert err < 0.05, (key, err)
            assert res.free_cost == pytest.approx(official["free_cost"], rel=1e-3)
            errors.append(err)
    return errors


@pytest.mark.parametrize("robot", ROBOTS)
def test_ar_eapo_iros2024_reproduces_official_runs(robot: str) -> None:
    ref = fixture_runs(robot)
    keys = SAMPLE[robot]
    assert {ref[k]["success"] for k in keys} == {True, False}  # the sample has both outcomes
    errors = _check_fidelity(robot, keys)
    assert max(errors) < 1e-3  # no stick-slip or slow settling in the sample


@pytest.mark.slow
@pytest.mark.parametrize("robot", ROBOTS)
def test_ar_eapo_iros2024_reproduces_every_deterministic_official_run(robot: str) -> None:
    errors = np.asarray(_check_fidelity(robot, list(fixture_runs(robot))))
    assert np.median(errors) < 1e-5 and np.mean(errors < 1e-4) > 0.95


def test_free_cost_is_the_official_definition() -> None:
    X = np.array([[0.0, 0.0, 0.0, 0.0], [math.pi, 0.0, 1.0, 0.0], [math.pi, 0.1, 0.0, 0.0]])
    U = np.array([[1.0, 0.0], [0.0, 2.0]])
    e0 = np.array([-math.pi, 0.0, 0.0, 0.0])
    expected = (e0 @ rb.COST_Q @ e0 + 0.01) / 2 + (1.0 + 4.0) / 2 + 100 * 0.01
    assert rb.free_cost(X, U) == pytest.approx(expected, rel=1e-12)
    assert m.check_robot("pendubot") == "pendubot"
