"""Warm-start generators, by name: ``zero``, ``keep``, ``ar_eapo``.

A generator re-seeds the nominal control sequence at the first call and after
each detected disturbance. ``make_generator(name, step, mppi_dt)`` returns a pure
function ``generate(warm_params, model, x, U) -> U_new`` (``U``: ``(H, 2)``
[Nm]) evaluated inside the jitted control step; ``warm_params`` is a pytree the
generator needs (the AR-EAPO actor's weights), ``()`` for the others.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp

from vimppi_controller.model import ModelParams

Generator = Callable[[Any, ModelParams, Any, Any], Any]
GeneratorFactory = Callable[[Callable[..., Any], float], Generator]


def zero_start(step: Callable[..., Any], mppi_dt: float) -> Generator:
    """All-zero torques (the upstream simulation-stage default)."""

    def generate(warm_params: Any, model: ModelParams, x: Any, U: Any) -> Any:
        return jnp.zeros_like(U)

    return generate


def keep_start(step: Callable[..., Any], mppi_dt: float) -> Generator:
    """Keep the (time-shifted) current plan."""

    def generate(warm_params: Any, model: ModelParams, x: Any, U: Any) -> Any:
        return U

    return generate


def ar_eapo_start(step: Callable[..., Any], mppi_dt: float) -> Generator:
    """Roll the AR-EAPO actor through the rollout model for ``H`` steps from ``x``.

    The actor's torques, clipped to the model's limits, become the nominal
    sequence. ``warm_params`` is an ``ar_eapo_policy.policy.JaxActorParams``.
    """
    from ar_eapo_policy.policy import jax_actor_action

    def generate(warm_params: Any, model: ModelParams, x: Any, U: Any) -> Any:
        lim = model.torque_limit

        def body(xc: Any, _: Any) -> tuple[Any, Any]:
            u = jnp.clip(jax_actor_action(warm_params, xc), -lim, lim) * model.actuation
            u = u.astype(U.dtype)
            return step(model, xc, u, mppi_dt).astype(xc.dtype), u

        _, us = jax.lax.scan(body, x, None, length=U.shape[0])
        return us

    return generate


WARM_STARTS: dict[str, GeneratorFactory] = {
    "zero": zero_start,
    "keep": keep_start,
    "ar_eapo": ar_eapo_start,
}


def make_generator(name: str, step: Callable[..., Any], mppi_dt: float) -> Generator:
    """Build the generator registered as ``name`` for a rollout ``step``."""
    if name not in WARM_STARTS:
        raise ValueError(
            f"unknown warm start {name!r}: choose one of {', '.join(sorted(WARM_STARTS))}"
        )
    return WARM_STARTS[name](step, mppi_dt)


def load_warm_params(
    name: str, robot: str, policy: str | None, vmax: float | None, dtype: Any
) -> Any:
    """The pytree ``name`` needs: the AR-EAPO actor for ``ar_eapo``, else ``()``.

    ``policy``: a ``model.zip`` or its folder, ``None`` for the project's own
    policy of the robot; ``vmax`` [rad/s], ``None`` for the policy's own value,
    resolved as the ``ar-eapo`` controller does (the trainer's ``max_velocity``;
    for a recognised official file the value upstream runs it with, 30 for V3 and
    20 for the older IROS 2024 ``AR_EAPO`` policies; else 30, with a warning for
    an unrecognised official file). The file is loaded without decoding its
    pickles (``ar_eapo_policy.loader``).
    """
    if name != "ar_eapo":
        return ()
    from ar_eapo_policy.controller import make_ar_eapo_controller

    overrides = [f"vmax={vmax}"] if vmax is not None else []
    controller = make_ar_eapo_controller(robot, policy=policy, overrides=overrides)
    return controller.policy.jax_params(dtype=dtype)
