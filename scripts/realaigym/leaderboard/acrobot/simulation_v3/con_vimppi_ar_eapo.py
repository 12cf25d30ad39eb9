"""VIMPPI-AR-EAPO for the acrobot: a ``simulation_v3`` leaderboard entry of the official harness.

VIMPPI (``con_vimppi.py``) whose nominal torque sequence is re-seeded, at the
first call and after each detected disturbance, by rolling an AR-EAPO policy
through the rollout model for the horizon. Drop-in file for
``leaderboard/acrobot/simulation_v3/`` of a checkout of the official
``double_pendulum`` repository (with ``readmes/vimppi_ar_eapo.md`` next to
it), scored from that folder with::

    python calculate_leaderboard_score.py con_vimppi_ar_eapo.py

Its leaderboard ``name`` is this file's name minus ``con_``, the folder
``data/<name>/`` where the scorer saves and then reads the run: a copy saved as
``con_mine.py`` is scored as ``mine`` (with ``readmes/mine.md`` beside it), and a
file not named ``con_<name>.py`` stops at import with a message saying so.

It needs this project in the same environment (``pip install -e /path/to/vimppi``)
and an AR-EAPO policy for the acrobot: by default the project's own
(``ar_eapo_policy/models/acrobot``, made by ``scripts/train_ar_eapo.py``); the
official V3 policy of the checkout works too, e.g. from that folder::

    VIMPPI_POLICY=../../../data/policies/design_C.1/model_1.1/acrobot/V3_AR_EAPO/model.zip \\
        python calculate_leaderboard_score.py con_vimppi_ar_eapo.py

The warm start scales velocities by ``warm_start.vmax`` [rad/s], which the policy
files do not store. Unset (the default), it is taken from the file: the official
files are recognised by content, the V3 ones run at 30 rad/s and the older
``.../acrobot/AR_EAPO/`` ones (IROS 2024, trained at 20 rad/s) at 20; another
official-format file gets 30 with a warning, and an explicit value that differs
from a recognised file's warns too.

At import it builds the controller from the acrobot's default config
(``configs/acrobot.yaml``, Table I) with the ``ar_eapo`` warm start, sets the
upright goal and compiles the control step (policy included).

Settings, read at import (see ``scripts/realaigym/README.md``):

* ``VIMPPI_POLICY``: the policy's ``model.zip`` or its folder (else ``POLICY``);
* ``VIMPPI_CONFIG``: a YAML file or a name in the project's ``configs/`` used
  instead of ``DEFAULT_CONFIG`` (the warm start stays ``ar_eapo``);
* ``VIMPPI_OVERRIDES``: ``;``-separated ``key=value`` overrides applied last,
  e.g. ``samples=1024;warm_start.vmax=20``.
"""

try:
    from vimppi_controller.entry import entry_controller, make_leaderboard_config
except ImportError as err:  # pragma: no cover - depends on the user's environment
    raise ImportError(
        "con_vimppi_ar_eapo.py needs the vimppi package in this environment: "
        "run `pip install -e /path/to/vimppi` (the checkout of the VIMPPI project)"
    ) from err

#: Robot this entry controls.
ROBOT = "acrobot"
#: Config used unless VIMPPI_CONFIG is set: a YAML path or a name in configs/.
DEFAULT_CONFIG = "acrobot"
#: AR-EAPO policy used unless VIMPPI_POLICY is set; None: the project's own.
POLICY = None
#: Shown in the leaderboard's Username column: put your own there.
USERNAME = "vimppi"

#: What the official scorer reads; its "name" is this file's name minus "con_".
leaderboard_config = make_leaderboard_config(
    __file__,
    simple_name="VIMPPI-AR-EAPO",
    short_description="VIMPPI re-seeded by an AR-EAPO policy rollout after each disturbance",
    username=USERNAME,
)
name = leaderboard_config["name"]


controller = entry_controller(ROBOT, DEFAULT_CONFIG, variant="vimppi-ar-eapo", policy=POLICY)
