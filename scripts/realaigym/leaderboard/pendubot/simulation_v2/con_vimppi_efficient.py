"""Efficient VIMPPI for the pendubot: an entry of the official ``simulation_v2`` leaderboard.

Drop-in file for ``leaderboard/pendubot/simulation_v2/`` of a checkout of the official
``double_pendulum`` repository, the performance leaderboard (v2: a 10 s swing-up scored by
time, energy, torque cost, smoothness and velocity cost). From that folder::

    python calculate_leaderboard_score.py con_vimppi_efficient.py

Its ``name`` is this file's name minus ``con_`` (the folder ``data/<name>/``); the scorer
writes ``data/<name>/sim_swingup.csv`` and its scores. The controller is this project's
``vimppi-efficient``: ``configs/pendubot_efficient.yaml``, Table I tuned for this leaderboard's
RealAI score by the project's ``scripts/tune.py`` (``results/tuning/pendubot_performance/``).
It needs this project in the same environment; ``VIMPPI_CONFIG`` and ``VIMPPI_OVERRIDES``
change its settings.
"""

try:
    from vimppi_controller.entry import entry_controller, make_leaderboard_config
except ImportError as err:  # pragma: no cover - depends on the user's environment
    raise ImportError(
        "con_vimppi_efficient.py needs the vimppi package in this environment: "
        "run `pip install /path/to/vimppi` (the checkout of the VIMPPI project)"
    ) from err

#: Robot this entry controls.
ROBOT = "pendubot"
#: Config used unless VIMPPI_CONFIG is set: a YAML path or a name in configs/.
DEFAULT_CONFIG = "pendubot_efficient"
#: Shown in the leaderboard's Username column: put your own there.
USERNAME = "vimppi"

leaderboard_config = make_leaderboard_config(
    __file__,
    simple_name="Efficient VIMPPI",
    short_description="VIMPPI tuned for the RealAI score: a gentle swing-up and LQR balance",
    username=USERNAME,
)
name = leaderboard_config["name"]

controller = entry_controller(ROBOT, DEFAULT_CONFIG)
