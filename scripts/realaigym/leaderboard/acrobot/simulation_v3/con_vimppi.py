"""VIMPPI for the acrobot: a ``simulation_v3`` leaderboard entry of the official harness.

Drop-in file for ``leaderboard/acrobot/simulation_v3/`` of a checkout of the
official ``double_pendulum`` repository (with ``readmes/vimppi.md`` next to
it), scored from that folder with::

    python calculate_leaderboard_score.py con_vimppi.py

Its leaderboard ``name`` is this file's name minus ``con_``, the folder
``data/<name>/`` where the scorer saves and then reads the run: a copy saved as
``con_mine.py`` is scored as ``mine`` (with ``readmes/mine.md`` beside it), and a
file not named ``con_<name>.py`` stops at import with a message saying so.

It needs this project in the same environment (``pip install -e /path/to/vimppi``)
and nothing from the official folder. At import it builds the controller from
the acrobot's default config (``configs/acrobot.yaml``: the paper's Table I),
sets the upright goal and compiles the control step, for the argument types the
harness passes, so the first call of the run is as fast as any other.

Settings, read at import (see ``scripts/realaigym/README.md``):

* ``VIMPPI_CONFIG``: a YAML file or a name in the project's ``configs/``
  (``acrobot_hardware``, ...) used instead of ``DEFAULT_CONFIG``;
* ``VIMPPI_OVERRIDES``: ``;``-separated ``key=value`` overrides applied last,
  e.g. ``samples=1024;seed=3`` (keys as in the YAML files, see
  ``vimppi_controller/config.py``).
"""

try:
    from vimppi_controller.entry import entry_controller, make_leaderboard_config
except ImportError as err:  # pragma: no cover - depends on the user's environment
    raise ImportError(
        "con_vimppi.py needs the vimppi package in this environment: "
        "run `pip install -e /path/to/vimppi` (the checkout of the VIMPPI project)"
    ) from err

#: Robot this entry controls.
ROBOT = "acrobot"
#: Config used unless VIMPPI_CONFIG is set: a YAML path or a name in configs/.
DEFAULT_CONFIG = "acrobot"
#: Shown in the leaderboard's Username column: put your own there.
USERNAME = "vimppi"

#: What the official scorer reads; its "name" is this file's name minus "con_".
leaderboard_config = make_leaderboard_config(
    __file__,
    simple_name="VIMPPI",
    short_description="MPPI with variational-integrator rollouts planning the torque directly",
    username=USERNAME,
)
name = leaderboard_config["name"]


controller = entry_controller(ROBOT, DEFAULT_CONFIG)
