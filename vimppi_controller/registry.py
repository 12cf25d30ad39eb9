"""Controllers by name, for the scripts (simulate, leaderboard, benchmarks).

Entries are imported lazily, so ``--controller zero`` does not import JAX models
or PyTorch. Every factory has the signature::

    factory(robot, *, config=None, overrides=(), policy=None, seed=None) -> controller

``config`` is a YAML path (``None``: the robot's default), ``overrides`` a
sequence of ``"key=value"`` strings, ``policy`` an AR-EAPO policy path, and the
returned controller is ready to use (goal set, ``init()`` not yet called).

The core's controllers are listed here; a package built on the core adds its own
as entry points of the group ``vimppi.controllers`` (``plugins``): ``ar-eapo`` is
``ar_eapo_policy.controller:make_ar_eapo_controller``, declared in ``setup.py``.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

from vimppi_controller import plugins

#: The core's controllers: name -> "module:function".
CORE_CONTROLLERS: dict[str, str] = {
    "zero": "vimppi_controller.abstract_controller:make_zero_controller",
    "vimppi": "vimppi_controller.controller:make_vimppi",
    "emppi": "vimppi_controller.controller:make_emppi",
    "imppi": "vimppi_controller.controller:make_imppi",
    "ifmppi": "vimppi_controller.controller:make_ifmppi",
    "rk4mppi": "vimppi_controller.controller:make_rk4mppi",
    "vimppi-ar-eapo": "vimppi_controller.controller:make_vimppi_ar_eapo",
    "imppi-ar-eapo": "vimppi_controller.controller:make_imppi_ar_eapo",
    "vimppi-robust": "vimppi_controller.controller:make_vimppi_robust",
    "vimppi-efficient": "vimppi_controller.controller:make_vimppi_efficient",
}


class _Controllers(Mapping[str, str]):
    """The core's controllers and the entry points', read on first use: name -> target."""

    def _all(self) -> dict[str, str]:
        found = {n: p.value for n, p in plugins.entry_points(plugins.CONTROLLERS_GROUP).items()}
        clash = sorted(set(found) & set(CORE_CONTROLLERS))
        if clash:
            raise ValueError(
                f"entry points of {plugins.CONTROLLERS_GROUP} reuse core controller names "
                f"{clash}: rename them"
            )
        return {**CORE_CONTROLLERS, **found}

    def __getitem__(self, name: str) -> str:
        return self._all()[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._all())

    def __len__(self) -> int:
        return len(self._all())


#: Every registered controller: name -> "module:function".
CONTROLLERS: Mapping[str, str] = _Controllers()


def check_controller(name: str) -> str:
    """Return ``name`` if registered, else raise an error listing the valid names."""
    if name not in CONTROLLERS:
        raise ValueError(
            f"unknown controller {name!r}: choose one of {', '.join(sorted(CONTROLLERS))} "
            f"({plugins.STALE_METADATA_HINT})"
        )
    return name


def make_controller(
    name: str,
    robot: str,
    *,
    config: str | None = None,
    overrides: Sequence[str] = (),
    policy: str | None = None,
    seed: int | None = None,
) -> Any:
    """Build the controller registered as ``name`` for ``robot``."""
    module_name, func_name = CONTROLLERS[check_controller(name)].split(":")
    factory = getattr(importlib.import_module(module_name), func_name)
    return factory(robot, config=config, overrides=overrides, policy=policy, seed=seed)
