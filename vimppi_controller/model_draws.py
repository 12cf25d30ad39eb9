"""Model parameters drawn per MPPI sample (robust rollouts).

A draw multiplies a parameter by a factor (``relative`` ranges) or adds an offset
to it (``absolute`` ranges), both uniform on ``[low, high]``. The draws are made
once, seeded, when the controller is built, and stored as factors and offsets,
``{key: (scale (K,), offset (K,))}``, so that they apply to whatever nominal
model the step is given: sample ``k`` is rolled out with
``value_k = nominal * scale_k + offset_k``. Sample 0 is always the nominal model
(scale 1, offset 0), whatever the ranges.

Physical validity is checked on the ranges, so it does not depend on the seed:
masses, lengths, centre-of-mass distances, link inertias, the gear ratio and
gravity (``POSITIVE_KEYS``) must stay positive at both ends of their range, the
motor inertia ``Ir`` non-negative; damping and Coulomb friction (``b1``, ``b2``,
``cf1``, ``cf2``) may take any sign (an offset range around a nominal 0 is the
usual way to model an unknown small friction). Nothing is clipped: a range that
breaks these rules is an error. The drawn sets themselves must also keep the mass
matrix positive definite at every angle (``check_mass_matrix``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from vimppi_controller.model import MODEL_KEYS, ModelParams, mass_terms

#: Parameters that may be drawn: the model's keys without the hardware torque
#: limits ``tl1``/``tl2`` (not a part of the dynamics; see ``model.make_params``).
DRAW_KEYS: tuple[str, ...] = tuple(k for k in MODEL_KEYS if k not in ("tl1", "tl2"))

#: Parameters that must stay positive under every draw.
POSITIVE_KEYS: tuple[str, ...] = ("m1", "m2", "l1", "l2", "r1", "r2", "I1", "I2", "gr", "g")

#: Parameters that must stay non-negative under every draw.
NONNEGATIVE_KEYS: tuple[str, ...] = ("Ir",)

#: Parameters whose draws need the Coulomb friction terms traced in the rollouts.
COULOMB_KEYS: tuple[str, ...] = ("cf1", "cf2")

Ranges = Mapping[str, tuple[float, float]]
Draws = dict[str, tuple[np.ndarray, np.ndarray]]


def check_ranges(relative: Ranges, absolute: Ranges) -> None:
    """Raise a ``ValueError`` saying what is valid for bad keys or ranges (model-free checks)."""
    for kind, ranges in (("relative", relative), ("absolute", absolute)):
        unknown = sorted(set(ranges) - set(DRAW_KEYS))
        if unknown:
            limits = {"tl1", "tl2"} & set(unknown)
            hint = " (tl1/tl2 are torque limits, not dynamics)" if limits else ""
            raise ValueError(
                f"{kind}: unknown model parameter(s) {unknown}{hint}; valid keys are "
                f"{', '.join(DRAW_KEYS)}"
            )
        for key, bounds in ranges.items():
            if len(bounds) != 2 or not all(np.isfinite(b) for b in bounds):
                raise ValueError(
                    f"{kind}.{key} must be two finite numbers [low, high], got {bounds}"
                )
            low, high = bounds
            if low > high:
                raise ValueError(f"{kind}.{key}: low must not exceed high, got [{low}, {high}]")
    both = sorted(set(relative) & set(absolute))
    if both:
        raise ValueError(
            f"parameter(s) {both} appear in both relative and absolute: give each parameter "
            "one kind of range (a factor or an offset)"
        )


def check_physical(nominal: ModelParams, relative: Ranges, absolute: Ranges) -> None:
    """Raise a ``ValueError`` when a range can make a parameter unphysical (module docstring).

    Also rejects a relative range on a parameter whose nominal value is 0 (every
    draw would be 0): an ``absolute`` range is what draws such a parameter.
    """
    check_ranges(relative, absolute)
    for kind, ranges in (("relative", relative), ("absolute", absolute)):
        for key, (low, high) in ranges.items():
            value = float(getattr(nominal, key))
            if kind == "relative":
                if value == 0.0 and (low, high) != (1.0, 1.0):
                    raise ValueError(
                        f"relative.{key}: the nominal {key} is 0, so every factor gives 0; "
                        f"draw it with an absolute range (absolute: {{{key}: [low, high]}})"
                    )
                ends = (value * low, value * high)
            else:
                ends = (value + low, value + high)
            lowest = min(ends)
            if key in POSITIVE_KEYS and not lowest > 0.0:
                raise ValueError(
                    f"{kind}.{key} = [{low}, {high}] can make {key} = {lowest:g} (nominal "
                    f"{value:g}), but {key} must stay positive: narrow the range"
                )
            if key in NONNEGATIVE_KEYS and lowest < 0.0:
                raise ValueError(
                    f"{kind}.{key} = [{low}, {high}] can make {key} = {lowest:g} (nominal "
                    f"{value:g}), but {key} must stay non-negative: narrow the range"
                )


def draw(relative: Ranges, absolute: Ranges, samples: int, seed: int) -> Draws:
    """Seeded factors and offsets ``{key: (scale (K,), offset (K,))}``, sample 0 nominal.

    Each key has its own stream, ``numpy.random.default_rng([seed, index])`` with
    ``index`` its place in ``DRAW_KEYS``, so a key's draws do not change when other
    keys are added. ``relative`` keys get ``scale ~ U[low, high]`` and offset 0,
    ``absolute`` keys scale 1 and ``offset ~ U[low, high]``.
    """
    check_ranges(relative, absolute)
    if samples < 1:
        raise ValueError(f"samples must be >= 1, got {samples}")
    out: Draws = {}
    for key in DRAW_KEYS:
        if key not in relative and key not in absolute:
            continue
        low, high = relative[key] if key in relative else absolute[key]
        rng = np.random.default_rng([int(seed), DRAW_KEYS.index(key)])
        values = rng.uniform(low, high, samples) if high > low else np.full(samples, float(low))
        ones, zeros = np.ones(samples), np.zeros(samples)
        if key in relative:
            values[0] = 1.0
            out[key] = (values, zeros)
        else:
            values[0] = 0.0
            out[key] = (ones, values)
    return out


def apply_draws(nominal: ModelParams, draws: Mapping[str, tuple[Any, Any]]) -> ModelParams:
    """``nominal`` with each drawn leaf replaced by ``nominal * scale + offset`` ``(K,)``.

    Works with NumPy and JAX arrays alike; leaves that are not drawn stay as they are.
    """
    return nominal._replace(
        **{key: getattr(nominal, key) * scale + offset for key, (scale, offset) in draws.items()}
    )


def check_mass_matrix(nominal: ModelParams, draws: Mapping[str, tuple[Any, Any]]) -> None:
    """Raise a ``ValueError`` if a drawn set's mass matrix is not positive definite.

    ``M00`` is linear and ``det M`` concave in ``cos q2``, so checking ``cos q2 = -1``
    and ``+1`` covers every angle.
    """
    floats = {k: (np.asarray(s, float), np.asarray(o, float)) for k, (s, o) in draws.items()}
    p = apply_draws(nominal.as_floats(), floats)
    ok = np.ones(1, bool)
    for c2 in (-1.0, 1.0):
        m00, m01, m11 = mass_terms(p, c2)
        ok = ok & (np.asarray(m00) > 0) & (np.asarray(m00 * m11 - m01 * m01) > 0)
    bad = np.flatnonzero(~ok)
    if bad.size:
        raise ValueError(
            f"{bad.size} drawn model(s) (samples {bad[:5].tolist()}) have a mass matrix that "
            "is not positive definite at some angle: narrow the ranges of the masses, lengths "
            "and inertias"
        )


__all__ = [
    "COULOMB_KEYS",
    "DRAW_KEYS",
    "NONNEGATIVE_KEYS",
    "POSITIVE_KEYS",
    "apply_draws",
    "check_mass_matrix",
    "check_physical",
    "check_ranges",
    "draw",
]
