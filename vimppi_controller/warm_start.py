"""Warm-start generators, by name: ``zero``, ``keep`` and those packages add (``ar_eapo``).

A generator re-seeds the nominal control sequence at the first call and after
each detected disturbance. ``make_generator(name, step, mppi_dt)`` returns a pure
function ``generate(warm_params, model, x, U) -> U_new`` (``U``: ``(H, 2)``
[Nm]) evaluated inside the jitted control step; ``warm_params`` is a pytree the
generator needs (``load_warm_params``: the AR-EAPO actor's weights), ``()`` for
the others.

Each generator is a ``WarmStart`` in one registry. This module registers ``zero``
and ``keep``; a package built on the core registers its own with
``register_warm_start`` and declares it as an entry point of the group
``vimppi.warm_starts`` (``plugins``), so that a config naming it is found without
the core importing that package: ``ar_eapo`` is ``ar_eapo_policy.warm_start``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import jax.numpy as jnp

from vimppi_controller import plugins
from vimppi_controller.model import ModelParams

Generator = Callable[[Any, ModelParams, Any, Any], Any]
GeneratorFactory = Callable[[Callable[..., Any], float], Generator]
#: ``load_params(robot, policy, vmax, dtype) -> pytree`` (``load_warm_params``).
ParamsLoader = Callable[[str, "str | None", "float | None", Any], Any]


def no_params(robot: str, policy: str | None, vmax: float | None, dtype: Any) -> Any:
    """The parameters of a generator that needs none: ``()``."""
    return ()


@dataclasses.dataclass(frozen=True)
class WarmStart:
    """A warm-start generator under its name.

    Attributes:
        name: the ``warm_start.name`` that selects it in a config.
        make: ``make(step, mppi_dt) -> generate``, with ``step(model, x, u, dt)``
            the rollout integrator and ``mppi_dt`` its step [s].
        load_params: the pytree ``generate`` receives as ``warm_params``, built once
            when the controller is (``load_warm_params``).
    """

    name: str
    make: GeneratorFactory
    load_params: ParamsLoader = no_params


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


_REGISTRY: dict[str, WarmStart] = {}


def register_warm_start(warm: WarmStart) -> WarmStart:
    """Add ``warm`` to the registry under ``warm.name`` (again: no change) and return it.

    Raises:
        ValueError: another generator is registered under that name.
    """
    known = _REGISTRY.get(warm.name)
    if known is not None and known != warm:
        raise ValueError(
            f"warm start {warm.name!r} is registered twice ({known.make.__module__} and "
            f"{warm.make.__module__}): give one of them another name"
        )
    _REGISTRY[warm.name] = warm
    return warm


register_warm_start(WarmStart("zero", zero_start))
register_warm_start(WarmStart("keep", keep_start))


def warm_start_names() -> list[str]:
    """Every name a config may give: the registered ones and the entry points', sorted."""
    return sorted({*_REGISTRY, *plugins.entry_points(plugins.WARM_STARTS_GROUP)})


def check_warm_start(name: str) -> str:
    """Return ``name`` if a generator of that name exists, without importing its package.

    Raises:
        ValueError: the name is unknown; the message lists the valid ones.
    """
    if name in _REGISTRY or name in plugins.entry_points(plugins.WARM_STARTS_GROUP):
        return name
    raise ValueError(
        f"unknown warm start {name!r}: choose one of {', '.join(warm_start_names())} "
        f"({plugins.STALE_METADATA_HINT})"
    )


def get_warm_start(name: str) -> WarmStart:
    """The generator registered as ``name``, loading its entry point on first use."""
    if name not in _REGISTRY:
        point = plugins.entry_points(plugins.WARM_STARTS_GROUP).get(check_warm_start(name))
        assert point is not None  # check_warm_start found it
        warm = point.load()
        if not isinstance(warm, WarmStart) or warm.name != name:
            raise TypeError(
                f"entry point {name} = {point.value} of {plugins.WARM_STARTS_GROUP} must be a "
                f"vimppi_controller.warm_start.WarmStart named {name!r}, got {warm!r}"
            )
        register_warm_start(warm)
    return _REGISTRY[name]


def make_generator(name: str, step: Callable[..., Any], mppi_dt: float) -> Generator:
    """Build the generator registered as ``name`` for a rollout ``step``."""
    return get_warm_start(name).make(step, mppi_dt)


def load_warm_params(
    name: str, robot: str, policy: str | None, vmax: float | None, dtype: Any
) -> Any:
    """The pytree the generator ``name`` needs (``()`` for ``zero`` and ``keep``).

    For ``ar_eapo`` (``ar_eapo_policy.warm_start``): the AR-EAPO actor's weights.
    ``policy``: a ``model.zip`` or its folder, ``None`` for the project's own policy
    of the robot; ``vmax`` [rad/s], ``None`` for the policy's own value, resolved as
    the ``ar-eapo`` controller does; ``dtype``: the controller's JAX dtype.
    """
    return get_warm_start(name).load_params(robot, policy, vmax, dtype)
