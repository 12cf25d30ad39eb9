"""What a drop-in ``con_*.py`` entry of the official harness needs, in one call.

The entry files in ``scripts/realaigym/`` are copied into a checkout of the
official ``double_pendulum`` repository; they stay a few lines long by building
their controller here. Settings come from environment variables read at import
of the entry (never written by this module):

* ``VIMPPI_CONFIG``: a YAML file or a name in ``configs/`` instead of the entry's default;
* ``VIMPPI_OVERRIDES``: ``;``-separated ``key=value`` overrides (``;`` because
  list values contain commas), e.g. ``samples=1024;seed=3``;
* ``VIMPPI_POLICY``: the AR-EAPO warm-start policy (``model.zip`` or its folder).

``make_leaderboard_config(__file__, ...)`` derives the entry's ``name`` from its file
name, as the official scorer does: ``calculate_leaderboard_score.py con_<name>.py``
saves the run under ``data/<name>/`` (the file name minus ``con_``) and reads it
back through ``leaderboard_config["csv_path"]``, so a ``name`` that differs from
the file name makes it simulate the whole run and then fail.
"""

from __future__ import annotations

import os
import re
import warnings
from collections.abc import Mapping
from pathlib import Path

from vimppi_controller.config import ConfigError
from vimppi_controller.controller import VIMPPIController, build_vimppi

ENV_CONFIG = "VIMPPI_CONFIG"
ENV_OVERRIDES = "VIMPPI_OVERRIDES"
ENV_POLICY = "VIMPPI_POLICY"
#: File-name prefix of a leaderboard entry; the official scorer cuts it off.
ENTRY_PREFIX = "con_"
#: Characters a leaderboard name may use (it names a folder and a CSV cell).
NAME_PATTERN = re.compile(r"[A-Za-z0-9_-]+")
#: Longest ``short_description`` the leaderboard takes.
MAX_DESCRIPTION = 100


def entry_name(entry_file: str | os.PathLike[str]) -> str:
    """The leaderboard name of an entry file: ``con_<name>.py`` -> ``<name>``.

    Raises:
        ValueError: the file is not named ``con_<name>.py`` with ``<name>`` made of
            letters, digits, ``_`` and ``-``.
    """
    path = Path(entry_file)
    stem = path.stem
    name = stem[len(ENTRY_PREFIX) :]
    if path.suffix != ".py" or not stem.startswith(ENTRY_PREFIX) or not name:
        raise ValueError(
            f"entry file {path.name!r} is not named con_<name>.py: the official scorer "
            f"saves the run under data/<file name minus 'con_'>/ and the entry's "
            f"leaderboard name must match it; rename the file, e.g. to con_{stem}.py"
        )
    if not NAME_PATTERN.fullmatch(name):
        raise ValueError(
            f"entry file {path.name!r}: the leaderboard name {name!r} (the file name minus "
            "'con_') names a folder and a CSV cell; use only letters, digits, '_' and '-'"
        )
    return name


def make_leaderboard_config(
    entry_file: str | os.PathLike[str],
    *,
    simple_name: str,
    short_description: str,
    username: str,
) -> dict[str, str]:
    """The ``leaderboard_config`` dict of the entry file ``entry_file`` (its ``__file__``).

    ``name`` is :func:`entry_name` of the file, ``csv_path`` is
    ``<name>/sim_swingup.csv`` (the file the official scorer writes and reads under
    ``data/``) and ``readme_path`` is ``readmes/<name>.md``. The scorer does not read
    the README (the leaderboard's web page links it); when that file is missing next
    to the entry a ``UserWarning`` says which one to copy.

    Raises:
        ValueError: a file name that is not ``con_<name>.py`` (see :func:`entry_name`),
            or a ``short_description`` longer than 100 characters or with a comma.
    """
    name = entry_name(entry_file)
    if len(short_description) > MAX_DESCRIPTION or "," in short_description:
        raise ValueError(
            f"short_description must have at most {MAX_DESCRIPTION} characters and no "
            f"comma (the leaderboard is a CSV file), got {short_description!r}"
        )
    readme = f"readmes/{name}.md"
    folder = Path(entry_file).resolve().parent
    if not (folder / readme).is_file():
        warnings.warn(
            f"{folder / readme} does not exist: the leaderboard links the entry's README "
            f"there (the scorer itself does not need it); copy the entry's readme, e.g. "
            f"readmes/vimppi.md, to {readme}",
            stacklevel=2,
        )
    return {
        "csv_path": f"{name}/sim_swingup.csv",
        "name": name,
        "simple_name": simple_name,
        "short_description": short_description,
        "readme_path": readme,
        "username": username,
    }


def env_overrides(environ: Mapping[str, str] | None = None) -> list[str]:
    """``VIMPPI_OVERRIDES`` split at ``;`` into ``key=value`` strings."""
    env = os.environ if environ is None else environ
    return [item.strip() for item in env.get(ENV_OVERRIDES, "").split(";") if item.strip()]


def entry_controller(
    robot: str,
    default_config: str,
    *,
    variant: str = "vimppi",
    policy: str | None = None,
    environ: Mapping[str, str] | None = None,
) -> VIMPPIController:
    """A ready controller for an entry file: config, overrides, upright goal, compiled.

    Args:
        robot: ``pendubot`` | ``acrobot``.
        default_config: config name or path used unless ``VIMPPI_CONFIG`` is set.
        variant: controller variant (``vimppi``, ``vimppi-ar-eapo``, ...).
        policy: AR-EAPO policy used unless ``VIMPPI_POLICY`` is set (``None``:
            the project's own policy for the robot).
        environ: the environment to read (default ``os.environ``).
    """
    env = os.environ if environ is None else environ
    try:
        controller = build_vimppi(
            robot,
            variant,
            config=env.get(ENV_CONFIG) or default_config,
            overrides=env_overrides(env),
            policy=env.get(ENV_POLICY) or policy,
        )
    except ConfigError as err:
        raise ConfigError(f"{err} (settings from {ENV_CONFIG} / {ENV_OVERRIDES})") from None
    controller.init()  # compiles for the harness's argument types: the first call is fast
    return controller
