"""Score a trajectory file with the official RealAIGym definitions; prints one JSON object.

    python scripts/score.py TRAJECTORY.csv --robot pendubot
    python scripts/score.py ../shared/reference/pendubot_ar_eapo_seed0_sim_swingup.csv.gz

Works on our ``sim_swingup.csv`` files and on official ones (plain or gzip).
Keys: ``uptime_s``, ``n_swingups``, ``realai_score`` (uptime / t_final), and the
extras ``swingup_time_s`` (official, has_to_stay), ``first_up_time_s``,
``max_torque_nm``, ``integrated_torque_nms``, ``torque_smoothness_nm``,
``energy_j``, ``torque_cost``, ``velocity_cost``, plus ``n_samples``, ``t_final``,
``robot`` and ``path``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

if (Path(__file__).resolve().parents[1] / "vimppi_controller").is_dir():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # a checkout: its sources

import numpy as np

from vimppi_controller import model as m
from vimppi_controller.errors import exit_on_input_error
from vimppi_controller.harness.scoring import score_trajectory
from vimppi_controller.harness.trajectory import read_csv, to_jsonable


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("trajectory", help="trajectory CSV (official format; .gz accepted)")
    parser.add_argument("--robot", default="pendubot", help="pendubot | acrobot (default pendubot)")
    parser.add_argument(
        "--t-final",
        type=float,
        default=None,
        help="run length [s] normalising the RealAI score (default: inferred from the file, "
        "60 for an official 30000-row file)",
    )
    parser.add_argument(
        "--plot", default=None, metavar="PNG", help="also write the time-series figure there"
    )
    args = parser.parse_args(argv)
    try:
        m.check_robot(args.robot)
    except ValueError as e:
        parser.error(str(e))
    with exit_on_input_error(parser.prog):
        data = read_csv(args.trajectory)  # refuses non-finite values and non-increasing time
    try:
        scores = score_trajectory(data.T, data.X, data.U, args.robot, t_final=args.t_final)
    except ValueError as e:  # its errors are about the trajectory's shape (e.g. one row)
        parser.error(str(e))
    record = {**scores, "robot": args.robot, "path": str(args.trajectory)}
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        from vimppi_controller.harness.plots import plot_timeseries

        U = data.U if data.U is not None else np.zeros((len(data.T), 2))
        title = (
            f"{Path(args.trajectory).name} ({args.robot}): uptime {scores['uptime_s']:.3f} s, "
            f"{scores['n_swingups']} swing-ups"
        )
        plot_timeseries(data.T, data.X, U, m.make_params(args.robot), (), title, args.plot)
    print(json.dumps(to_jsonable(record)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
