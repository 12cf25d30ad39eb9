"""Robust VIMPPI for the acrobot: an entry of the official ``robustness_v2`` leaderboard.

Drop-in file for ``leaderboard/acrobot/robustness_v2/`` of a checkout of the official
``double_pendulum`` repository, the robustness leaderboard (v2: 722 runs of 10 s under model
errors, noise, a wrong torque response, delay and torque pulses). From that folder::

    python benchmark_controller.py con_vimppi_robust.py

Its ``name`` is this file's name minus ``con_`` (the folder ``data/<name>/``); the
benchmarker writes ``data/<name>/benchmark_results.pkl`` and ``scores.yml``; at 4096 samples
the 722 runs take hours, so ``VIMPPI_OVERRIDES=samples=1024`` (what this project's committed
robustness runs use) is the practical choice. The controller is this project's
``vimppi-robust``: ``configs/acrobot_robust.yaml``, VIMPPI for the swing-up, an LQR holding the
top, a model observer on the measured velocities, an online estimate and compensation of
the measurement delay and an online identification of the model (the project's
``results/robustness_v2/README.md``). It needs this
project in the same environment; ``VIMPPI_CONFIG`` and ``VIMPPI_OVERRIDES`` change its settings.
"""

try:
    from vimppi_controller.entry import entry_controller, make_leaderboard_config
except ImportError as err:  # pragma: no cover - depends on the user's environment
    raise ImportError(
        "con_vimppi_robust.py needs the vimppi package in this environment: "
        "run `pip install /path/to/vimppi` (the checkout of the VIMPPI project)"
    ) from err

#: Robot this entry controls.
ROBOT = "acrobot"
#: Config used unless VIMPPI_CONFIG is set: a YAML path or a name in configs/.
DEFAULT_CONFIG = "acrobot_robust"
#: Shown in the leaderboard's Username column: put your own there.
USERNAME = "vimppi"

leaderboard_config = make_leaderboard_config(
    __file__,
    simple_name="Robust VIMPPI",
    short_description="VIMPPI swing-up; LQR balance; velocity observer; delay compensation",
    username=USERNAME,
)
name = leaderboard_config["name"]

controller = entry_controller(ROBOT, DEFAULT_CONFIG)
