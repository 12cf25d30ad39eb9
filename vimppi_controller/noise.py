"""Sampling noise for MPPI: a fused form of ``jax.random.normal`` and knot interpolation.

``normal(key, shape, dtype)`` returns exactly the numbers of ``jax.random.normal``
for a threefry key (bit for bit, ``tests/test_noise.py``), but faster on CPU: JAX
lowers the threefry hash on CPU as a loop over its five groups of rounds
(``use_rolled_loops=True`` in ``jax._src.random.threefry2x32``), so each group
is a separate kernel that reads and writes the whole array. Written out here as
straight-line integer operations, XLA fuses the hash, the uniform conversion and
``erf_inv`` into one element-wise loop (about 4x less time for the bits at
20 x 4096 on the benchmark CPU). The same counters (the flat index, as
``jax_threefry_partitionable``, JAX's default since 0.5, lays them out), the same
rounds, the same float conversion: integer arithmetic is exact, and the float
steps are the same operations in the same order. Other key types, the older
non-partitionable layout, or arrays of ``2**32`` elements or more fall back to
``jax.random.normal``.

``interpolate_knots`` spreads noise drawn on a few knots over the horizon
(zero-order hold, linear or cubic), as hydrax's spline controllers do: fewer
normals and smoother torque perturbations. It changes the sampling
distribution (an option, off by default: ``mppi.noise_knots``).
"""

from __future__ import annotations

import math
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

# rotation constants of threefry-2x32 (Salmon et al. 2011), as in JAX
_ROTATIONS = ((13, 15, 26, 6), (17, 29, 16, 24))
_KS_PARITY = np.uint32(0x1BD11BDA)

#: knot interpolations of ``interpolate_knots``
INTERPOLATIONS = ("zero", "linear", "cubic")


def _rotl(x: Any, d: int) -> Any:
    return (x << np.uint32(d)) | (x >> np.uint32(32 - d))


def _key_words(key: Any) -> tuple[Any, Any] | None:
    """The two uint32 words of a threefry key (raw ``(2,)`` uint32 or typed), else None."""
    if jnp.issubdtype(key.dtype, jax.dtypes.prng_key):
        if "threefry" not in str(jax.random.key_impl(key)):
            return None
        key = jax.random.key_data(key)
    elif not jax.config.jax_default_prng_impl.startswith("threefry"):
        return None
    if key.shape != (2,) or key.dtype != jnp.uint32:
        return None
    return key[0], key[1]


def threefry_bits(k1: Any, k2: Any, shape: tuple[int, ...]) -> tuple[Any, Any]:
    """Both output words of threefry-2x32 on the counters ``(0, i)``, ``i`` the flat index.

    The counters of ``jax.random.bits`` under ``jax_threefry_partitionable`` for
    fewer than ``2**32`` elements (the high word of the 64-bit index is 0).
    """
    n = math.prod(shape)
    ks = (k1, k2, k1 ^ k2 ^ _KS_PARITY)
    x0 = jnp.broadcast_to(ks[0], shape)
    x1 = lax.iota(jnp.uint32, n).reshape(shape) + ks[1]
    for group in range(5):
        for r in _ROTATIONS[group % 2]:
            x0 = x0 + x1
            x1 = x0 ^ _rotl(x1, r)
        x0 = x0 + ks[(group + 1) % 3]
        x1 = x1 + ks[(group + 2) % 3] + np.uint32(group + 1)
    return x0, x1


def _uniform_open(bits: Any, dtype: Any) -> Any:
    """``jax.random.uniform(key, shape, dtype, nextafter(-1, 0), 1)`` from its random bits."""
    finfo = jnp.finfo(dtype)
    uint = jnp.uint32 if finfo.bits == 32 else jnp.uint64
    one = np.array(1.0, dtype).view(uint)
    mant = lax.shift_right_logical(bits, jnp.asarray(finfo.bits - finfo.nmant, uint))
    floats = lax.bitcast_convert_type(mant | one, dtype) - jnp.asarray(1.0, dtype)
    lo = np.nextafter(np.array(-1.0, dtype), np.array(0.0, dtype), dtype=dtype)
    hi = np.array(1.0, dtype)
    return lax.max(jnp.asarray(lo, dtype), floats * jnp.asarray(hi - lo, dtype) + lo)


def normal(key: Any, shape: tuple[int, ...], dtype: Any = jnp.float32) -> Any:
    """Standard normals, bit for bit those of ``jax.random.normal(key, shape, dtype)``.

    Args:
        key: a threefry PRNG key (raw ``(2,)`` uint32, as ``jax.random.PRNGKey``, or typed).
        shape: output shape.
        dtype: float32 or float64 (float64 needs JAX's x64 mode).

    Returns:
        ``shape`` array of ``dtype``.
    """
    dtype = jnp.dtype(dtype)
    words = _key_words(jnp.asarray(key) if not hasattr(key, "dtype") else key)
    fused = (
        words is not None
        and jax.config.jax_threefry_partitionable
        and dtype in (jnp.dtype(jnp.float32), jnp.dtype(jnp.float64))
        and math.prod(shape) < 2**32
    )
    if not fused:
        return jax.random.normal(key, shape, dtype)
    assert words is not None
    b1, b2 = threefry_bits(words[0], words[1], tuple(shape))
    if dtype == jnp.float32:
        bits = b1 ^ b2
    else:
        bits = (b1.astype(jnp.uint64) << np.uint64(32)) | b2.astype(jnp.uint64)
    u = _uniform_open(bits, dtype)
    return jnp.asarray(np.sqrt(2), dtype) * lax.erf_inv(u)


def knot_times(knots: int, horizon: int) -> np.ndarray:
    """Positions of ``knots`` knots on the horizon's grid ``0 .. horizon - 1`` (evenly spaced)."""
    if knots < 2:
        raise ValueError(f"noise knots must be >= 2 (the first and the last step), got {knots}")
    return np.linspace(0.0, horizon - 1.0, knots)


def interpolation_matrix(knots: int, horizon: int, kind: str) -> np.ndarray:
    """``(horizon, knots)`` matrix ``A`` with ``noise_steps = A @ noise_knots``.

    ``zero``: each step takes the value of the last knot at or before it;
    ``linear``: piecewise linear between knots; ``cubic``: the natural cubic
    spline through the knots (linear in the knot values, so also a matrix). Rows
    at the knots are unit vectors: the knots' values are kept exactly (up to
    rounding for ``cubic``).
    """
    if kind not in INTERPOLATIONS:
        raise ValueError(
            f"unknown noise interpolation {kind!r}: choose one of {', '.join(INTERPOLATIONS)}"
        )
    tk = knot_times(knots, horizon)
    t = np.arange(horizon, dtype=float)
    eye = np.eye(knots)
    if kind == "zero":
        idx = np.searchsorted(tk, t + 1e-9, side="right") - 1
        return eye[np.clip(idx, 0, knots - 1)]
    if kind == "linear":
        return np.stack([np.interp(t, tk, eye[j]) for j in range(knots)], -1)
    return np.stack([_natural_cubic(tk, eye[j], t) for j in range(knots)], -1)


def _natural_cubic(tk: np.ndarray, yk: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Natural cubic spline through ``(tk, yk)`` evaluated at ``t`` (NumPy, build time)."""
    n = len(tk)
    h = np.diff(tk)
    A = np.zeros((n, n))
    rhs = np.zeros(n)
    A[0, 0] = A[-1, -1] = 1.0
    for i in range(1, n - 1):
        A[i, i - 1], A[i, i], A[i, i + 1] = h[i - 1], 2.0 * (h[i - 1] + h[i]), h[i]
        rhs[i] = 6.0 * ((yk[i + 1] - yk[i]) / h[i] - (yk[i] - yk[i - 1]) / h[i - 1])
    m = np.linalg.solve(A, rhs)  # second derivatives
    i = np.clip(np.searchsorted(tk, t, side="right") - 1, 0, n - 2)
    a, b = tk[i + 1] - t, t - tk[i]
    hi = h[i]
    return (
        m[i] * a**3 / (6 * hi) + m[i + 1] * b**3 / (6 * hi)
        + (yk[i] / hi - m[i] * hi / 6) * a + (yk[i + 1] / hi - m[i + 1] * hi / 6) * b
    )  # fmt: skip


def interpolate_knots(eps: Any, matrix: Any) -> Any:
    """Noise ``(knots, n, K)`` on the knots -> ``(H, n, K)`` on the horizon.

    ``matrix``: ``(H, knots)``, from ``interpolation_matrix``.
    """
    return jnp.einsum("hk,knj->hnj", jnp.asarray(matrix, eps.dtype), eps)


__all__ = [
    "INTERPOLATIONS",
    "interpolate_knots",
    "interpolation_matrix",
    "knot_times",
    "normal",
    "threefry_bits",
]
