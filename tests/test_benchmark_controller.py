"""The controller benchmark script: JSON shape, Markdown, refusal, grid, and its helpers.

Tiny settings keep it fast; no timing assertions (speed is measured by the script).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from conftest import load_script, shared_file

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "benchmark_controller.py"


bench = load_script(SCRIPT)

TINY = [
    "--samples", "64", "--horizon", "5", "--calls", "6", "--warmup", "2", "--rounds", "2",
    "--no-progress", "--json",
]  # fmt: skip


def _run(argv: list[str]) -> dict:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert bench.main(argv) == 0
    return json.loads(buf.getvalue().strip().splitlines()[-1])


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    out = tmp_path_factory.mktemp("bench") / "benchmark_controller.md"
    return _run([*TINY, "--out", str(out)]), out


def test_json_shape(run: tuple[dict, Path]) -> None:
    result, _ = run
    for key in ("samples", "horizon", "integrator", "median_ms", "p99_ms", "hz"):
        assert key in result
    assert (result["samples"], result["horizon"], result["integrator"]) == (64, 5, "variational")
    assert {"rows", "machine", "jax_version", "load_average", "targets", "settings"} <= set(result)
    assert result["jax_version"] == jax.__version__
    assert result["machine"]["cores"] >= 1 and result["machine"]["cpu"]
    rows = result["rows"]
    assert [(r["samples"], r["integrator"]) for r in rows] == [(64, "euler"), (64, "variational")]
    for r in rows:
        assert r["horizon"] == 5 and r["calls"] == 6
        assert 0 < r["min_ms"] <= r["p10_ms"] <= r["median_ms"] <= r["p99_ms"] <= r["max_ms"]
        assert r["hz"] == pytest.approx(1000.0 / r["median_ms"])
        assert math.isfinite(r["ratio_to_euler"]) and r["ratio_to_euler"] > 0
        assert r["ratio_p25"] <= r["ratio_to_euler"] <= r["ratio_p75"]
        assert r["cpu_ms"] > 0 and r["cpu_hz"] == pytest.approx(1000.0 / r["cpu_ms"])
        assert r["cpu_ratio_to_euler"] > 0
        assert len(r["round_medians_ms"]) == 2
        # t advances by 0.002 s per call: no call gap, no rejected plan
        assert r["detections"] == 0 and r["invalid_plans"] == 0
    assert rows[0]["ratio_to_euler"] == 1.0
    assert result["median_ms"] == rows[1]["median_ms"]
    # 64 x 5 is none of the target sizes
    assert all(t["met"] is None for t in result["targets"])
    assert result["profile"] is None and result["env"] is None
    assert [r["ms"] for r in result["upstream_references"]] == [91.0, 51.5, 13.8]
    assert result["settings"]["calls"] == 6 and result["settings"]["per_round"] == 3


def test_markdown_written(run: tuple[dict, Path]) -> None:
    text = run[1].read_text()
    assert text.startswith("# VIMPPI controller: latency of `get_control_output`")
    assert "| 64 | 5 | `euler` |" in text and "| 64 | 5 | `variational` |" in text
    for phrase in (
        "load average at start", "JAX", "NumPy", "cores", "1-min load average", "## Targets",
        "CPU [ms]", "idle-machine estimate",
    ):  # fmt: skip
        assert phrase in text
    assert "not measured" in text
    assert bench.upstream_sentence() in text and "x faster" not in text
    assert "## Profile" not in text


def test_refuses_to_overwrite(run: tuple[dict, Path]) -> None:
    out = run[1]
    before = out.read_text()
    with pytest.raises(SystemExit) as exc:
        bench.main([*TINY, "--out", str(out)])
    assert exc.value.code == 2
    assert out.read_text() == before


def test_all_grid_and_bad_arguments() -> None:
    args = bench.parse_args(["--all", "--no-write"])
    configs = bench.grid(args)
    assert len(configs) == 10 and args.do_profile
    assert [k for k, _ in configs] == [4096] * 5 + [1024] * 5
    assert configs[0] == (4096, "euler") and configs[5] == (1024, "euler")
    assert {n for _, n in configs} == set(bench.GRID_INTEGRATORS)
    assert not bench.parse_args(["--all", "--no-profile", "--no-write"]).do_profile
    assert args.rounds == args.calls  # default: controllers alternate call by call
    with pytest.raises(SystemExit):
        bench.parse_args(["--integrator", "leapfrog", "--no-write"])
    with pytest.raises(SystemExit):
        bench.parse_args(["--calls", "0", "--no-write"])


def _row(samples: int, integ: str, median: float, ratio: float | None) -> dict:
    return {
        "samples": samples,
        "horizon": 20,
        "integrator": integ,
        "median_ms": median,
        "hz": 1000.0 / median,
        "ratio_to_euler": ratio,
    }


def test_cpu_time_is_an_idle_estimate_only_on_one_thread() -> None:
    one = {**_row(4096, "variational", 6.0, 1.0), "cpu_ms": 6.3, "cpu_hz": 1000 / 6.3}
    two = {**_row(4096, "variational", 6.0, 1.0), "cpu_ms": 10.5, "cpu_hz": 1000 / 10.5}
    assert bench.cpu_parallelism([one]) == pytest.approx(1.05)
    assert bench.cpu_parallelism([two]) == pytest.approx(1.75)
    rate = ">= 150 Hz at 4096 x 20, variational rollouts"
    assert {t["target"]: t.get("idle_estimate") for t in bench.targets([one])}[rate] == "158.7 Hz"
    assert {t["target"]: t.get("idle_estimate") for t in bench.targets([two])}[rate] is None
    assert "more than one thread" in bench._cpu_sentence(1.75)
    assert "one thread" in bench._cpu_sentence(1.0) and "idle machine" in bench._cpu_sentence(1.0)
    busy = bench._load_sentence({"load_average": [5.0], "load_average_end": [1.0]}, {"cores": 2})
    calm = bench._load_sentence({"load_average": [0.5], "load_average_end": [1.0]}, {"cores": 2})
    assert "exceeded the 2 cores" in busy and "upper bounds" in busy
    assert "stayed within the 2 cores" in calm


def test_targets() -> None:
    rows = [
        _row(4096, "euler", 5.0, 1.0),
        {**_row(4096, "variational", 6.0, 1.2), "cpu_hz": 120.0, "cpu_ratio_to_euler": 1.6},
        _row(1024, "euler", 1.0, 1.0),
        _row(1024, "variational", 2.5, 2.5),
    ]
    found = bench.targets(rows)
    result = {t["target"]: t["met"] for t in found}
    idle = {t["target"]: t.get("idle_met") for t in found}
    assert idle[">= 150 Hz at 4096 x 20, variational rollouts"] is False
    assert idle["variational <= 1.5 x euler at 4096 x 20"] is False
    assert idle[">= 500 Hz at 1024 x 20, variational rollouts"] is None
    assert result[">= 150 Hz at 4096 x 20, variational rollouts"] is True  # 166.7 Hz
    assert result[">= 500 Hz at 1024 x 20, variational rollouts"] is False  # 400 Hz
    assert result["variational <= 1.5 x euler at 4096 x 20"] is True
    assert result["variational <= 1.5 x euler at 1024 x 20"] is False
    # upstream's latency is a stored number from other machines: no target, no ratio
    assert not any("upstream" in t["target"] for t in found)


def test_upstream_latency_is_a_stored_reference_with_its_machine() -> None:
    text = bench.upstream_sentence()
    assert text.startswith("Stored references, not measured in this run")
    assert "91 ms at 4096 x 20" in text and "2-core AMD EPYC" in text
    assert "2-core Intel Xeon, measured back to back with this project" in text
    assert "51.5 ms at 4096 x 20 (this project 3.19 ms)" in text
    assert "13.8 ms at 1024 x 20 (this project 1.57 ms)" in text
    assert "faster" not in text


def test_states(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    path = shared_file("reference", "pendubot_ar_eapo_seed0_sim_swingup.csv.gz")
    X, source = bench.load_states("pendubot", None, 1.0)
    assert path.name in source and X.shape == (29500, 4)
    monkeypatch.setattr(bench, "REFERENCE_DIR", tmp_path)
    X, source = bench.load_states("pendubot", None, 0.0)
    assert "random" in source and X.shape[1] == 4 and np.all(np.isfinite(X))
    with pytest.raises(SystemExit, match="no such file"):
        bench.load_states("pendubot", str(tmp_path / "missing.csv"), 0.0)


def test_make_rollout_chunks_match_planner() -> None:
    ctrl = bench.build_vimppi("pendubot", "vimppi", overrides=["samples=8", "horizon=3"])
    planner, model = ctrl.planner, ctrl.params.model
    x = jnp.asarray([0.3, -0.2, 1.0, 0.5], jnp.float32)
    V = (
        jax.random.normal(jax.random.key(0), (3, 2, 8), jnp.float32)
        * model.actuation[None, :, None]
    )
    ref = planner._rollout(model, x, V)
    rollout = bench.make_rollout(planner.step, planner.mppi_dt, unroll=planner.unroll, chunk=4)
    for a, b in zip(jax.jit(rollout)(model, x, V), ref, strict=True):
        np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-5, atol=1e-5)
    with pytest.raises(ValueError, match="multiple"):
        bench.make_rollout(planner.step, planner.mppi_dt, chunk=3)(model, x, V)


@pytest.fixture(scope="module")
def realistic() -> tuple:
    """A 64 x 20 variational controller after a few replayed calls, and its next samples."""
    ctrl = bench.make_controller("pendubot", 64, 20, "variational")
    states, _ = bench.load_states("pendubot", None, 1.0)
    _, x, _, key = bench.realistic_inputs(ctrl, states, 3)
    V, _ = ctrl.planner.sample(ctrl.params, key, ctrl.state.U)
    return ctrl, x, V


def test_configured_form_is_read_from_the_planner(realistic: tuple) -> None:
    ctrl, _, _ = realistic
    planner = ctrl.planner
    name, options = bench.planner_integrator(planner)
    assert name == "variational"
    # the controller adds coulomb (False: the competition model has cf1 = cf2 = 0)
    assert options == {**ctrl.config.mppi.integrator_options(), "coulomb": False}
    assert bench.configured_form(planner) == {"trig": "poly", "coulomb": False, "unroll": 20}


def test_rollout_forms_on_realistic_inputs(realistic: tuple) -> None:
    ctrl, x, V = realistic
    planner, model = ctrl.planner, ctrl.params.model
    forms = bench.rollout_forms(planner, model)
    # 64 samples: no chunk rows
    assert list(forms) == [
        "current", "old", "old_poly", "old_no_coulomb", "old_unrolled", "euler_old",
        "euler_current",
    ]  # fmt: skip
    assert forms["current"][1] == planner._rollout
    assert '`trig="poly"`, `coulomb=False`, `unroll=20`' in forms["current"][0]
    assert "the library before the speed-up" in forms["old"][0]
    assert '`trig="xla"`, `coulomb=True`, `unroll=1`' in forms["old"][0]
    assert all("explicit Euler" in forms[k][0] for k in ("euler_old", "euler_current"))

    # what the forms trace: XLA sin/cos and the Coulomb atan only where the options say so
    def prims(fn) -> dict:
        return bench.jaxpr_primitives(jax.make_jaxpr(fn)(model, x, V))

    old, current = prims(forms["old"][1]), prims(forms["current"][1])
    poly, no_coulomb = prims(forms["old_poly"][1]), prims(forms["old_no_coulomb"][1])
    assert old["sin"] > 0 and old["cos"] > 0 and old["atan"] > 0
    assert current["sin"] == current["cos"] == current["atan"] == 0
    assert poly["sin"] == poly["cos"] == 0 and poly["atan"] == old["atan"]
    assert no_coulomb["atan"] == 0 and no_coulomb["sin"] == old["sin"]

    # "current" is planner._rollout itself: its jitted form is the reference
    ref = [np.asarray(c) for c in planner.rollout(model, x, V)]
    out = {
        k: [np.asarray(c) for c in jax.jit(fn)(model, x, V)]
        for k, (_, fn) in forms.items()
        if k != "current"
    }
    assert all(np.all(np.isfinite(c)) for c in ref)
    for name in ("old", "old_poly", "old_no_coulomb", "old_unrolled"):
        for a, b in zip(out[name], ref, strict=True):
            # 20 float32 steps, XLA vs polynomial sin/cos: rounding-level differences grown
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-3, err_msg=name)
    # dropping the Coulomb term is exact on this model (unrolling is not bit-exact: XLA
    # fuses, and so rounds, the unrolled steps differently)
    for a, b in zip(out["old_no_coulomb"], out["old"], strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-5)
    for a, b in zip(out["euler_old"], out["euler_current"], strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-3)
    # Euler really is another integrator
    assert max(np.max(np.abs(a - b)) for a, b in zip(out["euler_current"], ref, strict=True)) > 0


def test_rollout_sentences_name_the_fastest_form() -> None:
    def row(desc: str, ms: float) -> dict:
        return {"description": desc, "ms": ms, "vs_current": ms / 2.0, "cpu_vs_current": ms / 2.0}

    roll = {
        "current": row("configured", 2.0),
        "old": row("old form", 5.0),
        "chunk_512": row("chunks", 2.5),
        "euler_current": row("euler", 1.0),  # faster, but another integrator: left out
    }
    lines = bench.rollout_sentences(roll)
    assert "the configured one (configured) is the fastest: 2.00 ms" in lines[0]
    assert "before the speed-up takes 5.00 ms (2.50 x the configured one" in lines[1]
    roll["chunk_512"] = row("chunks", 1.5)
    lines = bench.rollout_sentences(roll)
    assert "chunks is the fastest: 1.50 ms vs 2.00 ms for the configured one (0.75 x)" in lines[0]


def test_transcendentals() -> None:
    ms, err = bench.transcendentals(2000, repeats=1)
    assert set(ms) == {
        "jnp_sincos", "poly_sincos", "numpy_sincos", "jnp_arctan", "poly_arctan", "numpy_arctan",
    }  # fmt: skip
    assert all(v > 0 for v in ms.values())
    # float32 against float64 NumPy: the library's sincos and this script's arctan
    assert err["poly_sincos"] < 1e-6 and err["jnp_sincos"] < 1e-6
    assert err["poly_arctan"] < 1e-5 and err["jnp_arctan"] < 1e-5


def test_poly_arctan() -> None:
    x = np.random.default_rng(0).uniform(-40.0, 40.0, 5000)
    y = np.concatenate([100.0 * x, x / 40.0, [0.0, 1.0, -1.0, 1e-30, -1e30]]).astype(np.float32)
    got = np.asarray(bench.poly_arctan(jnp.asarray(y)))
    np.testing.assert_allclose(got, np.arctan(y.astype(np.float64)), rtol=0, atol=1e-5)
    assert got.dtype == np.float32


def test_primitive_counts_old_form(realistic: tuple) -> None:
    ctrl, _, _ = realistic
    counts = bench.primitive_counts(ctrl.planner, ctrl.params.model)
    assert set(counts) == set(bench.integrators.INTEGRATORS)
    for name, c in counts.items():  # every step uses XLA sin/cos and the Coulomb atan
        assert c["sin"] > 0 and c["cos"] > 0 and c["atan"] > 0, name
    configured = bench.count_primitives(ctrl.planner.step, ctrl.params.model, 0.02)
    assert configured["sin"] == configured["cos"] == configured["atan"] == 0


def test_noise_generators() -> None:
    key = jax.random.key(3)
    z = np.asarray(bench.box_muller(key, (5, 1, 4001), jnp.float32))
    assert z.shape == (5, 1, 4001)
    assert abs(z.mean()) < 0.05 and abs(z.std() - 1.0) < 0.05
    gens = bench.noise_generators((4, 1, 1000), jnp.float32)
    assert "threefry_normal" in gens
    for name in ("rbg_normal", "threefry_box_muller", "threefry_antithetic", "bank_offset"):
        _, fn, k = gens[name]
        out = np.asarray(fn(k))
        assert out.shape == (4, 1, 1000), name
        assert abs(out.mean()) < 0.1 and abs(out.std() - 1.0) < 0.08, name
    anti = np.asarray(gens["threefry_antithetic"][1](gens["threefry_antithetic"][2]))
    np.testing.assert_allclose(anti[..., :500], -anti[..., 500:])


def test_count_primitives_walks_nested_jaxprs() -> None:
    @jax.jit
    def inner(a):
        return jnp.sin(a) / jnp.cos(a)

    def step(model, s, u, dt):
        return inner(s[0]), jnp.arctan(s[1]), jnp.sin(s[2]), s[3] / dt

    assert bench.count_primitives(step, None, 0.1) == {"sin": 2, "cos": 1, "atan": 1, "div": 2}


@pytest.mark.slow
def test_profile_and_env(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(bench.ENV_VARIANTS, "bad", ("bad flag", {"XLA_FLAGS": "--xla_no_such=1"}))
    out = tmp_path / "b.md"
    argv = [*TINY, "--profile", "--repeats", "2", "--env-variants", "default", "bad"]
    result = _run([*argv, "--env-rounds", "1", "--env-calls", "4", "--out", str(out)])
    prof = result["profile"]
    assert set(prof["breakdown_ms"]) == {
        "sample", "rollout", "cost", "update", "rest_of_step", "python_dispatch",
    }  # fmt: skip
    assert sum(prof["breakdown_ms"].values()) == pytest.approx(prof["pieces_ms"]["call"])
    assert prof["rollouts"]["current"]["max_abs_diff"] == 0.0
    assert "threefry_normal" in prof["noise"]
    env = result["env"]["variants"]
    assert env["default"]["runs"] == 1 and env["default"]["speedup_p10"] == 1.0
    assert "error" in env["bad"]
    text = out.read_text()
    assert "## Profile" in text and "### Noise generation" in text and "failed" in text
