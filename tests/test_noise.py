"""Sampling noise: the fused normal equals ``jax.random.normal`` bit for bit; knot noise."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from vimppi_controller import noise
from vimppi_controller.config import ConfigError, load_config
from vimppi_controller.controller import VIMPPIController
from vimppi_controller.mppi import Planner

SHAPES = [(20, 1, 4096), (7, 2, 33), (1,), (3, 5)]


@pytest.mark.parametrize("dtype", [jnp.float32, jnp.float64])
@pytest.mark.parametrize("shape", SHAPES)
def test_fused_normal_is_jax_random_normal_bit_for_bit(shape, dtype):
    fused = jax.jit(lambda k: noise.normal(k, shape, dtype))
    for seed in range(6):
        key = jax.random.split(jax.random.PRNGKey(seed))[1]
        want = np.asarray(jax.random.normal(key, shape, dtype))
        got = np.asarray(fused(key))
        assert got.dtype == want.dtype
        assert np.array_equal(got.view(np.uint8), want.view(np.uint8)), (shape, seed)


def test_fused_normal_takes_typed_keys_and_falls_back_for_others():
    f32 = jnp.float32
    key = jax.random.key(3)
    want = jax.random.normal(key, (4, 5), f32)
    np.testing.assert_array_equal(noise.normal(key, (4, 5), f32), want)
    rbg = jax.random.key(3, impl="rbg")  # not threefry: jax.random.normal itself
    want = jax.random.normal(rbg, (4, 5), f32)
    np.testing.assert_array_equal(noise.normal(rbg, (4, 5), f32), want)


def test_threefry_bits_are_jax_random_bits():
    key = jax.random.PRNGKey(11)
    b1, b2 = noise.threefry_bits(key[0], key[1], (6, 7))
    want = jax.random.bits(key, (6, 7), jnp.uint32)
    np.testing.assert_array_equal(np.asarray(b1 ^ b2), np.asarray(want))


@pytest.mark.parametrize("kind", noise.INTERPOLATIONS)
def test_interpolation_keeps_the_knots_and_constants(kind):
    A = noise.interpolation_matrix(5, 20, kind)
    assert A.shape == (20, 5)
    np.testing.assert_allclose(A.sum(1), 1.0, atol=1e-12)  # a constant stays constant
    knots = np.round(noise.knot_times(5, 20)).astype(int)
    if kind != "zero":  # the knots fall on grid steps only at the ends here
        np.testing.assert_allclose(A[[0, 19]], np.eye(5)[[0, 4]], atol=1e-12)
    else:
        assert set(np.unique(A)) <= {0.0, 1.0} and knots[0] == 0
    eps = jnp.asarray(np.random.default_rng(0).normal(size=(5, 1, 8)))
    out = np.asarray(noise.interpolate_knots(eps, A))
    np.testing.assert_allclose(out[0], np.asarray(eps)[0])
    np.testing.assert_allclose(out[-1], np.asarray(eps)[-1], atol=1e-12)


def test_linear_interpolation_is_linear_between_knots():
    A = noise.interpolation_matrix(3, 9, "linear")  # knots at 0, 4, 8
    y = A @ np.array([0.0, 4.0, 0.0])
    np.testing.assert_allclose(y, [0, 1, 2, 3, 4, 3, 2, 1, 0])
    C = noise.interpolation_matrix(3, 9, "cubic")
    np.testing.assert_allclose(C @ np.array([1.0, 2.0, 3.0]), 1.0 + np.arange(9) / 4.0)


def test_bad_knots_and_interpolation_say_what_is_valid():
    with pytest.raises(ValueError, match="between 2 and the horizon"):
        Planner(samples=8, horizon=5, mppi_dt=0.02, actuated=(0,), noise_knots=6)
    with pytest.raises(ValueError, match="zero, linear, cubic"):
        noise.interpolation_matrix(3, 5, "quadratic")
    with pytest.raises(ConfigError, match="noise_knots"):
        load_config(robot="pendubot", overrides=["noise_knots=1"])
    with pytest.raises(ConfigError, match="noise_interpolation"):
        load_config(robot="pendubot", overrides=["noise_interpolation=spline"])


def test_default_config_has_no_knot_keys_in_its_dict():
    """The new keys are left out at their defaults: stored fingerprints stay valid."""
    assert "noise_knots" not in load_config(robot="pendubot").to_dict()["mppi"]
    cfg = load_config(robot="pendubot", overrides=["noise_knots=4"])
    assert cfg.to_dict()["mppi"]["noise_knots"] == 4


def test_knot_noise_controller_runs_within_limits():
    cfg = load_config(
        robot="pendubot",
        overrides=["samples=64", "horizon=10", "noise_knots=4", "noise_interpolation=cubic"],
    )
    c = VIMPPIController(cfg)
    c.init()
    U = jnp.zeros((10, 2), c.dtype)
    V, _ = c.planner.sample(c.params, jax.random.PRNGKey(0), U)
    assert V.shape == (10, 2, 64) and np.all(np.asarray(V)[:, 1] == 0.0)
    # the sampled torques of each sample are smooth: a cubic through 4 knots
    d2 = np.diff(np.asarray(V)[:, 0, :], 2, axis=0)
    rough = np.diff(np.asarray(jax.random.normal(jax.random.PRNGKey(0), (10, 64))), 2, axis=0)
    assert np.abs(d2).mean() < 0.5 * 0.2 * np.abs(rough).mean()
    for i in range(5):
        u = c.get_control_output(np.array([0.1, 0.0, 0.0, 0.0]), 0.002 * i)
        assert abs(u[0]) <= 6.0 and u[1] == 0.0


def _bank_controller(m: int = 4, seed: int = 0) -> VIMPPIController:
    cfg = load_config(
        robot="pendubot",
        overrides=["samples=32", "horizon=5", f"noise_bank={m}", f"seed={seed}"],
    )
    c = VIMPPIController(cfg)
    c.init()
    return c


def test_noise_bank_config_is_checked_and_left_out_of_the_default_fingerprint():
    assert "noise_bank" not in load_config(robot="pendubot").to_dict()["mppi"]
    assert (
        load_config(robot="pendubot", overrides=["noise_bank=8"]).to_dict()["mppi"]["noise_bank"]
        == 8
    )
    for bad in (1, -2):
        with pytest.raises(ConfigError, match=r"mppi.noise_bank must be 0 .* or at least 2"):
            load_config(robot="pendubot", overrides=[f"noise_bank={bad}"])


def test_noise_bank_reads_a_signed_contiguous_stretch_of_the_bank():
    c = _bank_controller(m=4)
    per_call, chunk, length = c.planner.bank_layout()
    assert (per_call, chunk, length) == (5 * 32, 40, 640)  # 16 chunks: 4 calls' worth
    bank = np.asarray(c.state.bank)
    assert bank.shape == (length,) and abs(bank.mean()) < 0.15 and 0.85 < bank.std() < 1.15
    signs = set()
    for seed in range(12):
        eps = np.asarray(c.planner.bank_noise(c.state.bank, jax.random.PRNGKey(seed)))
        assert eps.shape == (5, 1, 32)
        flat = eps.ravel()
        hits = [
            (o, s)
            for o in range(length - per_call + 1)
            for s in (1.0, -1.0)
            if np.array_equal(flat, s * bank[o : o + per_call])
        ]
        assert len(hits) == 1, seed  # one offset and sign: the call's normals are the bank's
        signs.add(hits[0][1])
    assert signs == {1.0, -1.0}


def test_noise_bank_redraws_one_rotating_chunk_per_call_and_is_seeded():
    c = _bank_controller(m=4)
    chunk = c.planner.bank_layout()[1]
    x = np.array([0.1, 0.0, 0.0, 0.0])
    first = np.asarray(c.state.bank)
    for i in range(18):  # past one full turn of the 16 chunks
        before = np.asarray(c.state.bank)
        c.get_control_output(x, 0.002 * i)
        after = np.asarray(c.state.bank)
        changed = np.flatnonzero(before != after)
        start = (i % 16) * chunk
        assert changed.min() >= start and changed.max() < start + chunk, i
        assert len(changed) > 0.9 * chunk
    same = _bank_controller(m=4)
    other = _bank_controller(m=4, seed=1)
    assert np.array_equal(np.asarray(same.state.bank), first)
    assert not np.array_equal(np.asarray(other.state.bank), first)
    twin = _bank_controller(m=4)
    assert [same.get_control_output(x, 0.002 * i)[0] for i in range(4)] == [
        twin.get_control_output(x, 0.002 * i)[0] for i in range(4)
    ]
    c.reset()  # a reset draws the seed's bank again
    assert np.array_equal(np.asarray(c.state.bank), first)


def test_a_planner_with_a_bank_needs_the_bank():
    c = _bank_controller(m=2)
    with pytest.raises(ValueError, match="pass the state's bank"):
        c.planner.sample(c.params, jax.random.PRNGKey(0), c.state.U)
    with pytest.raises(ValueError, match="noise_bank must be 0"):
        Planner(samples=4, horizon=3, mppi_dt=0.02, actuated=(0,), noise_bank=1)
