"""VIMPPI-AR-EAPO for the acrobot: an entry of the official ``simulation_v2`` leaderboard.

Drop-in file for ``leaderboard/acrobot/simulation_v2/`` of a checkout of the official
``double_pendulum`` repository, the performance leaderboard (v2: a 10 s swing-up scored by
time, energy, torque cost, smoothness and velocity cost). From that folder::

    python calculate_leaderboard_score.py con_vimppi_ar_eapo.py

Its ``name`` is this file's name minus ``con_`` (the folder ``data/<name>/``); the scorer
writes ``data/<name>/sim_swingup.csv`` and its scores. The same controller as the
``simulation_v3`` entry of this name (see its docstring and
``scripts/realaigym/README.md``): it needs this project in the same environment, builds the
acrobot's default config at import, sets the upright goal and compiles; ``VIMPPI_CONFIG``
and ``VIMPPI_OVERRIDES`` change its settings. The warm-start policy: ``VIMPPI_POLICY`` (a
``model.zip`` or its folder), by default the project's own for the robot; the official V3
policy of the checkout works too
(``VIMPPI_POLICY=../../../data/policies/design_C.1/model_1.1/acrobot/V3_AR_EAPO``, with
``VIMPPI_OVERRIDES=warm_start.vmax=30``).
"""

try:
    from vimppi_controller.entry import entry_controller, make_leaderboard_config
except ImportError as err:  # pragma: no cover - depends on the user's environment
    raise ImportError(
        "con_vimppi_ar_eapo.py needs the vimppi package in this environment: "
        "run `pip install /path/to/vimppi` (the checkout of the VIMPPI project)"
    ) from err

#: Robot this entry controls.
ROBOT = "acrobot"
#: Config used unless VIMPPI_CONFIG is set: a YAML path or a name in configs/.
DEFAULT_CONFIG = "acrobot"
#: AR-EAPO policy used unless VIMPPI_POLICY is set; None: the project's own.
POLICY = None
#: Shown in the leaderboard's Username column: put your own there.
USERNAME = "vimppi"

leaderboard_config = make_leaderboard_config(
    __file__,
    simple_name="VIMPPI-AR-EAPO",
    short_description="VIMPPI re-seeded by an AR-EAPO policy rollout after each disturbance",
    username=USERNAME,
)
name = leaderboard_config["name"]

controller = entry_controller(ROBOT, DEFAULT_CONFIG, variant="vimppi-ar-eapo", policy=POLICY)
