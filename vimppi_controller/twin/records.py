"""The organisers' real-robot records: IROS 2024 trajectories and ICRA 2025 scores.

The records live outside the project (``../shared/reference/real_hardware/``, see its
README); this module reads them in place and never copies them. What a row of an IROS
2024 ``trajectory.csv.gz`` means follows from the loop that wrote it
(``hardware_control_loop_tmotors.run_experiment`` of the upstream ``double_pendulum``
package):

* row 0 holds the motors' replies to a zero command sent before the loop (and, before
  the loop starts, a 1 s sleep); ``vel_meas`` of row 0 is the motor's own velocity
  estimate, the only one in the records;
* row ``k >= 1`` holds the replies of loop ``k`` and ``time[k]``, the end of loop ``k``
  (the sum of the measured loop durations); ``vel_meas`` is the backward difference
  ``(pos[k] - pos[k-1]) / (time[k] - time[k-1])``;
* ``tau_con[k]`` is the command that loop ``k + 1`` computed from row ``k``'s state
  (upstream writes ``controller.u_hist[1:]``); loop ``k + 1`` starts at ``time[k]``, clips
  it to +-6 N m, adds the perturbation entry ``int(time[k] / dt)`` and sends it, and
  ``tau_meas[k + 1]`` is the motor's reply to it.

So the command of row ``k`` and the angles of row ``k + 1`` belong to the same loop; a
row-to-row comparison of ``tau_con`` and ``tau_meas`` reads one loop of "delay" that is
only this alignment.
"""

from __future__ import annotations

import csv
import dataclasses
import gzip
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

#: ``../shared/reference/real_hardware`` beside the checkout.
RECORDS_DIR: Path = Path(__file__).resolve().parents[3] / "shared" / "reference" / "real_hardware"

#: Column order of an IROS 2024 ``trajectory.csv`` (README of the records).
COLUMNS: tuple[str, ...] = (
    "time",
    "pos_meas1",
    "pos_meas2",
    "vel_meas1",
    "vel_meas2",
    "pos_filt1",
    "pos_filt2",
    "vel_filt1",
    "vel_filt2",
    "tau_con1",
    "tau_con2",
    "tau_fric1",
    "tau_fric2",
    "tau_meas1",
    "tau_meas2",
    "tau_pert1",
    "tau_pert2",
)
ROBOTS: tuple[str, ...] = ("pendubot", "acrobot")
#: IROS 2024 controllers with trajectory records, and their loop periods [s]
#: (AR-EAPO 500 Hz; MC-PILCO 33 Hz: the smallest row step is 30.3032 ms).
IROS_CONTROLLERS: dict[str, float] = {"ar_eapo": 0.002, "mcpilco": 1.0 / 33.0}
ICRA_CONTROLLERS: tuple[str, ...] = ("acados_mpc", "ar_eapo", "mcpilco")
#: The loop's safety clip of the command, before the perturbation is added [N m].
TORQUE_CLIP = 6.0
#: The run length of an IROS 2024 trial [s] (the perturbation array has int(T/dt) entries).
IROS_T_FINAL = 10.0


class RecordsMissingError(FileNotFoundError):
    """The shared records are not where they were looked for."""


@dataclasses.dataclass(frozen=True)
class Record:
    """One IROS 2024 run as logged.

    Attributes:
        robot, controller, experiment: ``pendubot`` / ``ar_eapo`` / ``3`` ...
        dt: the loop's nominal period [s].
        time: ``(N,)`` end of loop ``k`` [s] (row 0: 0).
        pos, vel: ``(N, 2)`` reported angles [rad] and logged velocities [rad/s].
        tau_con, tau_meas, tau_pert: ``(N, 2)`` commanded, motor-reported and
            perturbation torques [N m] (columns as logged).
        tau_fric: ``(N, 2)`` friction compensation (zero in every IROS 2024 run).
        path: the file read.
    """

    robot: str
    controller: str
    experiment: int
    dt: float
    time: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    tau_con: np.ndarray
    tau_fric: np.ndarray
    tau_meas: np.ndarray
    tau_pert: np.ndarray
    path: Path

    @property
    def name(self) -> str:
        return f"{self.robot}/{self.controller}/experiment{self.experiment:02d}"

    @property
    def rows(self) -> int:
        return int(self.time.shape[0])

    def perturbation_index(self) -> np.ndarray:
        """``(N,)`` the perturbation entry loop ``k + 1`` adds to row ``k``'s command.

        The loop adds entry ``int(t / dt)`` at the loop's start ``t = time[k]``; the
        column holds entry ``j`` at row ``j`` (the array of ``int(10 / dt)`` entries cut to
        the rows logged), so late loops shift the entry against the row.
        """
        idx = np.floor(self.time / self.dt + 1e-9).astype(int)
        return np.clip(idx, 0, self.rows - 1)

    def command(self) -> np.ndarray:
        """``(N, 2)`` the torque sent with row ``k``'s command: clipped, plus the pulse."""
        return (
            np.clip(self.tau_con, -TORQUE_CLIP, TORQUE_CLIP)
            + self.tau_pert[self.perturbation_index()]
        )

    def loop_periods(self) -> np.ndarray:
        """``(N - 1,)`` durations of loops 1 ... N-1 [s]."""
        return np.diff(self.time)


def records_dir(root: str | Path | None = None) -> Path:
    """The records folder (``root`` or ``RECORDS_DIR``); an error that says where to look."""
    path = Path(root) if root is not None else RECORDS_DIR
    if not (path / "iros2024").is_dir():
        raise RecordsMissingError(
            f"no real-robot records at {path}: expected iros2024/ and icra2025/ there "
            "(the shared reference folder ../shared/reference/real_hardware); pass --records"
        )
    return path


def _check(robot: str, controller: str, known: Iterable[str]) -> None:
    if robot not in ROBOTS:
        raise ValueError(f"unknown robot {robot!r}: choose one of {', '.join(ROBOTS)}")
    if controller not in known:
        raise ValueError(f"unknown controller {controller!r}: choose one of {', '.join(known)}")


def trajectory_path(
    robot: str, controller: str, experiment: int, root: str | Path | None = None
) -> Path:
    """Path of one IROS 2024 ``trajectory.csv.gz``."""
    _check(robot, controller, IROS_CONTROLLERS)
    path = (
        records_dir(root)
        / "iros2024"
        / robot
        / controller
        / f"experiment{int(experiment):02d}"
        / "trajectory.csv.gz"
    )
    if not path.is_file():
        raise RecordsMissingError(f"{path} does not exist (IROS 2024 has experiments 1-10)")
    return path


def read_trajectory(path: str | Path) -> dict[str, np.ndarray]:
    """All columns of a ``trajectory.csv[.gz]`` as float64 arrays, checked against ``COLUMNS``."""
    path = Path(path)
    opener = gzip.open if path.suffix == ".gz" else open
    with opener(path, "rt", newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        data = np.array([[float(v) for v in row] for row in reader], dtype=np.float64)
    if tuple(header) != COLUMNS:
        raise ValueError(f"{path}: unexpected header {header}; expected {', '.join(COLUMNS)}")
    if data.ndim != 2 or data.shape[1] != len(COLUMNS):
        raise ValueError(f"{path}: expected {len(COLUMNS)} columns, got shape {data.shape}")
    return {name: data[:, i] for i, name in enumerate(COLUMNS)}


def load_record(
    robot: str, controller: str, experiment: int, root: str | Path | None = None
) -> Record:
    """One IROS 2024 run (``robot``, ``ar_eapo`` | ``mcpilco``, experiment 1-10)."""
    path = trajectory_path(robot, controller, experiment, root)
    cols = read_trajectory(path)

    def pair(name: str) -> np.ndarray:
        return np.stack([cols[f"{name}1"], cols[f"{name}2"]], axis=1)

    return Record(
        robot=robot,
        controller=controller,
        experiment=int(experiment),
        dt=IROS_CONTROLLERS[controller],
        time=cols["time"],
        pos=pair("pos_meas"),
        vel=pair("vel_meas"),
        tau_con=pair("tau_con"),
        tau_fric=pair("tau_fric"),
        tau_meas=pair("tau_meas"),
        tau_pert=pair("tau_pert"),
        path=path,
    )


def load_records(
    robot: str,
    controllers: Sequence[str] = tuple(IROS_CONTROLLERS),
    experiments: Iterable[int] = range(1, 11),
    root: str | Path | None = None,
) -> list[Record]:
    """Several runs of one robot, controller-major."""
    exps = list(experiments)
    return [load_record(robot, c, e, root) for c in controllers for e in exps]


@dataclasses.dataclass(frozen=True)
class IcraScore:
    """One ICRA 2025 real-system run (``scores_v3.csv``): 60 s, uptime above 0.45 m."""

    robot: str
    controller: str
    experiment: int
    swingups: int
    uptime: float
    score: float


def load_icra2025_scores(
    robot: str, controller: str, root: str | Path | None = None
) -> list[IcraScore]:
    """The three ICRA 2025 runs of a controller (checks for the lead, never fit targets)."""
    _check(robot, controller, ICRA_CONTROLLERS)
    folder = records_dir(root) / "icra2025" / robot / controller
    out = []
    for path in sorted(folder.glob("experiment*/scores_v3.csv")):
        with path.open(newline="") as f:
            rows = list(csv.DictReader(f))
        if len(rows) != 1:
            raise ValueError(f"{path}: expected one row of scores, got {len(rows)}")
        row = rows[0]
        out.append(
            IcraScore(
                robot=robot,
                controller=controller,
                experiment=int(path.parent.name.removeprefix("experiment")),
                swingups=round(float(row["#swingups"])),
                uptime=float(row["Uptime [s]"]),
                score=float(row["RealAI Score"]),
            )
        )
    if not out:
        raise RecordsMissingError(f"no ICRA 2025 scores under {folder}")
    return out


def on_grid(values: np.ndarray, quantum: float, tol: float = 1e-6) -> float:
    """Fraction of ``values`` on the driver grid ``quantum (k + 1/2)`` (within ``tol`` counts)."""
    c = np.asarray(values, dtype=float) / quantum - 0.5
    return float(np.mean(np.abs(c - np.rint(c)) < tol))


def grid_report(records: Sequence[Record]) -> dict[str, float]:
    """How the logged values sit on the AK80-6 driver grids (README of the records).

    Angles on ``25/65535`` rad, torques on ``24/4095`` N m, row 0's motor velocity on
    ``45/4095`` rad/s (and on every third code of it), and the smallest angle step.
    """
    from vimppi_controller.twin.model import POSITION_QUANTUM, VELOCITY_QUANTUM

    pos = np.concatenate([r.pos.ravel() for r in records])
    tau = np.concatenate([r.tau_meas.ravel() for r in records])
    v0 = np.array([r.vel[0] for r in records])
    steps = np.concatenate([np.abs(np.diff(r.pos, axis=0)).ravel() for r in records])
    codes = v0[:, 0] / VELOCITY_QUANTUM - 0.5  # motor 1 (motor 2 always reads code -1)
    return {
        "runs": len(records),
        "angle_on_grid": on_grid(pos, POSITION_QUANTUM),
        "smallest_angle_step_counts": float(steps[steps > 0].min() / POSITION_QUANTUM),
        "torque_on_grid": on_grid(tau, TORQUE_QUANTUM),
        "velocity_row0_on_grid": on_grid(v0, VELOCITY_QUANTUM),
        "velocity_row0_motor1_codes_multiple_of_3": float(np.mean(np.rint(codes) % 3 == 0)),
        "velocity_row0_motor1_std": float(np.std(v0[:, 0])),
        "velocity_row0_motor1_max_abs": float(np.abs(v0[:, 0]).max()),
        "velocity_row0_motor2_values": sorted({float(round(v, 6)) for v in v0[:, 1]}),
    }


#: The driver's torque grid: 12 bits over +-12 N m (every logged ``tau_meas``).
TORQUE_QUANTUM = 24.0 / 4095.0
