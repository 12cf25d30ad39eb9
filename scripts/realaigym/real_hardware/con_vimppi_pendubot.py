"""VIMPPI for the pendubot: an entry for the real-hardware stage (ICRA 2025).

In the layout of the organizers' ``experiments/icra_2025/con_<name>_<robot>.py`` entries:
``leaderboard_score_run.py con_vimppi_pendubot.py`` imports this file and reads

* ``controller``: ready (goal set, ``init()`` done, the control step compiled at import:
  the first call comes right after the start), wrapped in the safety guard
  (``vimppi_controller.safety.SafetyGuard``);
* ``dt``: the loop period [s], the config's ``controller_dt`` (0.006);
* ``robot``: ``"pendubot"`` (the score script saves the run under ``data/<design>/pendubot/``);
* ``leaderboard_config``: ``name`` is the file name minus ``con_`` and ``_pendubot``
  (``vimppi``), ``csv_path`` the ``trajectory.csv`` the hardware loop writes.

The reset wrapper calls ``controller.get_control_output_(x, t)`` with the previous step's
motor replies and the loop's clock; the controller shifts its plan by that time, so the
loop's jitter is absorbed. The guard answers a non-finite or stale state, a plan that
fails and a run of calls slower than ``dt`` with a safe torque, counts each, and never
lets a torque beyond ``torque_limit`` out: the rules' 6 N m on the active joint and the
0.5 N m the passive joint may use for friction compensation. Its settings are the
``safety:`` section of ``safety.yaml`` beside this file; its counts go to
``data/safety/con_vimppi_pendubot-<date>-<time>.json`` at exit (``VIMPPI_SAFETY_STATS``
names another file) and into ``safety_stats.json`` of a run folder the controller is
saved to. What an operator checks before a run: ``README.md`` beside this file.

Needs this project in the environment (``pip install -e /path/to/vimppi``). Settings,
read at import: ``VIMPPI_CONFIG`` (a YAML file or a name in the project's ``configs/``
used instead of ``CONFIG`` for one run) and ``VIMPPI_OVERRIDES`` (``;``-separated
``key=value`` overrides applied last, e.g. ``samples=2048``).
"""

from pathlib import Path

try:
    from vimppi_controller.entry import entry_controller, entry_name
    from vimppi_controller.safety import (
        SafetyGuard,
        entry_stats_path,
        load_safety_settings,
        rules_torque_limit,
    )
except ImportError as err:  # pragma: no cover - depends on the user's environment
    raise ImportError(
        "con_vimppi_pendubot.py needs the vimppi package in this environment: "
        "run `pip install -e /path/to/vimppi` (the checkout of the VIMPPI project)"
    ) from err

robot = "pendubot"
#: The configuration this entry runs: a name in the project's configs/ or a YAML path.
CONFIG = "pendubot_twin"
#: The safety guard's settings (its `safety:` section), beside this file.
SAFETY_FILE = Path(__file__).with_name("safety.yaml")
#: Shown in the leaderboard's Username column: put your own there.
USERNAME = "vimppi"

name = entry_name(__file__).removesuffix(f"_{robot}")
leaderboard_config = {
    "csv_path": "trajectory.csv",
    "name": name,
    "simple_name": "VIMPPI",
    "short_description": "MPPI with variational-integrator rollouts planning the torque directly",
    "readme_path": f"readmes/{name}.md",
    "username": USERNAME,
}

#: The rules' torque limits [N m]: 6.0 on joint 1, 0.5 on the passive joint 2.
torque_limit = list(rules_torque_limit(robot))
safety_settings = load_safety_settings(SAFETY_FILE)  # before compiling: a bad file fails at once
#: The planner, compiled (``init()``) for the loop's argument types.
planner = entry_controller(robot, CONFIG)
#: Loop period [s].
dt = planner.config.controller_dt
#: Run length [s].
t_final = 60.0
controller = SafetyGuard(
    planner, torque_limit, dt, safety_settings, stats_path=entry_stats_path(__file__)
)
