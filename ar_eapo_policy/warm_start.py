"""The AR-EAPO warm start (``warm_start.name: ar_eapo``): the policy's own rollout as the plan.

After each detected disturbance the VIMPPI controller re-seeds its nominal sequence
with the AR-EAPO actor rolled through the rollout model for ``H`` steps, inside the
jitted control step. This module registers that generator in the core's registry
(``vimppi_controller.warm_start``); ``setup.py`` declares it as the entry point
``ar_eapo`` of the group ``vimppi.warm_starts``, through which the core finds it by
name without importing this package (``vimppi_controller.plugins``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp

from ar_eapo_policy.controller import make_ar_eapo_controller
from ar_eapo_policy.policy import jax_actor_action
from vimppi_controller.model import ModelParams
from vimppi_controller.warm_start import Generator, WarmStart, register_warm_start


def ar_eapo_start(step: Callable[..., Any], mppi_dt: float) -> Generator:
    """Roll the AR-EAPO actor through the rollout model for ``H`` steps from ``x``.

    The actor's torques, clipped to the model's limits, become the nominal
    sequence ``(H, 2)`` [Nm]. ``warm_params`` is an
    ``ar_eapo_policy.policy.JaxActorParams`` (``load_ar_eapo_params``).
    """

    def generate(warm_params: Any, model: ModelParams, x: Any, U: Any) -> Any:
        lim = model.torque_limit

        def body(xc: Any, _: Any) -> tuple[Any, Any]:
            u = jnp.clip(jax_actor_action(warm_params, xc), -lim, lim) * model.actuation
            u = u.astype(U.dtype)
            return step(model, xc, u, mppi_dt).astype(xc.dtype), u

        _, us = jax.lax.scan(body, x, None, length=U.shape[0])
        return us

    return generate


def load_ar_eapo_params(robot: str, policy: str | None, vmax: float | None, dtype: Any) -> Any:
    """The AR-EAPO actor's weights as a pytree of ``dtype`` arrays.

    ``policy``: a ``model.zip`` or its folder, ``None`` for the project's own policy
    of the robot; ``vmax`` [rad/s], ``None`` for the policy's own value, resolved as
    the ``ar-eapo`` controller does (the trainer's ``max_velocity``; for a recognised
    official file the value upstream runs it with, 30 for V3 and 20 for the older
    IROS 2024 ``AR_EAPO`` policies; else 30, with a warning for an unrecognised
    official file). The file is loaded without decoding its pickles
    (``ar_eapo_policy.loader``).
    """
    overrides = [f"vmax={vmax}"] if vmax is not None else []
    controller = make_ar_eapo_controller(robot, policy=policy, overrides=overrides)
    return controller.policy.jax_params(dtype=dtype)


#: The registered generator (the entry point ``ar_eapo`` of ``vimppi.warm_starts``).
AR_EAPO = register_warm_start(WarmStart("ar_eapo", ar_eapo_start, load_ar_eapo_params))
