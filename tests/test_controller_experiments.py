"""The speed experiments script: rollout forms, transcendentals, noise generators, settings.

Tiny settings keep it fast; no timing assertions.
"""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from conftest import load_script

from vimppi_controller import benchmarking as bm
from vimppi_controller.controller import build_vimppi

exps = load_script(Path(__file__).resolve().parents[1] / "scripts" / "controller_experiments.py")


def test_make_rollout_chunks_match_planner() -> None:
    ctrl = build_vimppi("pendubot", "vimppi", overrides=["samples=8", "horizon=3"])
    planner, model = ctrl.planner, ctrl.params.model
    x = jnp.asarray([0.3, -0.2, 1.0, 0.5], jnp.float32)
    V = (
        jax.random.normal(jax.random.key(0), (3, 2, 8), jnp.float32)
        * model.actuation[None, :, None]
    )
    ref = planner._rollout(model, x, V)
    rollout = exps.make_rollout(planner.step, planner.mppi_dt, unroll=planner.unroll, chunk=4)
    for a, b in zip(jax.jit(rollout)(model, x, V), ref, strict=True):
        np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-5, atol=1e-5)
    with pytest.raises(ValueError, match="multiple"):
        exps.make_rollout(planner.step, planner.mppi_dt, chunk=3)(model, x, V)


HORIZON = 8


@pytest.fixture(scope="module")
def realistic() -> tuple:
    """A 64 x 8 variational controller after a few replayed calls, and its next samples
    (8 steps, not the configured 20: the forms' compilation grows with the unrolled steps)."""
    ctrl = bm.make_controller("pendubot", 64, HORIZON, "variational")
    states, _ = bm.load_states("pendubot", None, 1.0, exps.REFERENCE_DIR)
    _, x, _, key = bm.realistic_inputs(ctrl, states, 3)
    V, _ = ctrl.planner.sample(ctrl.params, key, ctrl.state.U)
    return ctrl, x, V


def test_configured_form_is_read_from_the_planner(realistic: tuple) -> None:
    ctrl, _, _ = realistic
    planner = ctrl.planner
    name, options = exps.planner_integrator(planner)
    assert name == "variational"
    # the controller adds coulomb (False: the competition model has cf1 = cf2 = 0)
    assert options == {**ctrl.config.mppi.integrator_options(), "coulomb": False}
    assert exps.configured_form(planner) == {"trig": "poly", "coulomb": False, "unroll": HORIZON}


def test_rollout_forms_on_realistic_inputs(realistic: tuple) -> None:
    ctrl, x, V = realistic
    planner, model = ctrl.planner, ctrl.params.model
    forms = exps.rollout_forms(planner, model)
    # 64 samples: no chunk rows
    assert list(forms) == [
        "current", "old", "old_poly", "old_no_coulomb", "old_unrolled", "euler_old",
        "euler_current",
    ]  # fmt: skip
    assert forms["current"][1] == planner._rollout
    assert f'`trig="poly"`, `coulomb=False`, `unroll={HORIZON}`' in forms["current"][0]
    assert "the library before the speed-up" in forms["old"][0]
    assert '`trig="xla"`, `coulomb=True`, `unroll=1`' in forms["old"][0]
    assert all("explicit Euler" in forms[k][0] for k in ("euler_old", "euler_current"))

    # what the forms trace: XLA sin/cos and the Coulomb atan only where the options say so
    def prims(fn) -> dict:
        return exps.jaxpr_primitives(jax.make_jaxpr(fn)(model, x, V))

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
            # 8 float32 steps, XLA vs polynomial sin/cos: rounding-level differences grown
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
    lines = exps.rollout_sentences(roll)
    assert "the configured one (configured) is the fastest: 2.00 ms" in lines[0]
    assert "before the speed-up takes 5.00 ms (2.50 x the configured one" in lines[1]
    roll["chunk_512"] = row("chunks", 1.5)
    lines = exps.rollout_sentences(roll)
    assert "chunks is the fastest: 1.50 ms vs 2.00 ms for the configured one (0.75 x)" in lines[0]


def test_transcendentals() -> None:
    ms, err = exps.transcendentals(2000, repeats=1)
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
    got = np.asarray(exps.poly_arctan(jnp.asarray(y)))
    np.testing.assert_allclose(got, np.arctan(y.astype(np.float64)), rtol=0, atol=1e-5)
    assert got.dtype == np.float32


def test_primitive_counts_old_form(realistic: tuple) -> None:
    ctrl, _, _ = realistic
    counts = exps.primitive_counts(ctrl.planner, ctrl.params.model)
    assert set(counts) == set(exps.integrators.INTEGRATORS)
    for name, c in counts.items():  # every step uses XLA sin/cos and the Coulomb atan
        assert c["sin"] > 0 and c["cos"] > 0 and c["atan"] > 0, name
    configured = exps.count_primitives(ctrl.planner.step, ctrl.params.model, 0.02)
    assert configured["sin"] == configured["cos"] == configured["atan"] == 0


def test_noise_generators() -> None:
    key = jax.random.key(3)
    z = np.asarray(exps.box_muller(key, (5, 1, 4001), jnp.float32))
    assert z.shape == (5, 1, 4001)
    assert abs(z.mean()) < 0.05 and abs(z.std() - 1.0) < 0.05
    gens = exps.noise_generators((4, 1, 1000), jnp.float32)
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

    assert exps.count_primitives(step, None, 0.1) == {"sin": 2, "cos": 1, "atan": 1, "div": 2}


@pytest.mark.slow
def test_experiments_and_env(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(exps.ENV_VARIANTS, "bad", ("bad flag", {"XLA_FLAGS": "--xla_no_such=1"}))
    out = tmp_path / "e.md"
    argv = [
        "--samples", "64", "--horizon", "5", "--warmup", "2", "--repeats", "2",
        "--env-variants", "default", "bad", "--env-rounds", "1", "--env-calls", "4",
        "--no-progress", "--json", "--out", str(out),
    ]  # fmt: skip
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert exps.main(argv) == 0
    result = json.loads(buf.getvalue().strip().splitlines()[-1])
    prof = result["experiments"]
    assert prof["rollouts"]["current"]["max_abs_diff"] == 0.0
    assert {"threefry_normal", "fused_normal"} <= set(prof["noise"])
    env = result["env"]["variants"]
    assert env["default"]["runs"] == 1 and env["default"]["speedup_p10"] == 1.0
    assert "error" in env["bad"]
    text = out.read_text()
    assert "### Noise generation" in text and "failed" in text
