"""One evaluation run, end to end: ``run_episode`` and the ``sim_swingup`` writer.

``run_episode`` wraps a controller in the perturbation wrapper (simulation-stage
settings), simulates it on the plant, and scores the trajectory as the official
scorer would score the saved file. ``save_run`` writes the run into a directory
the way the official leaderboard expects it: ``sim_swingup.csv``,
``scores.json`` and ``timeseries.png`` (plus ``sim_video.gif`` on request).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vimppi_controller import model as m
from vimppi_controller.harness.perturbation import (
    N_DISTURBANCES,
    RESET_LENGTH,
    PerturbationWrapper,
)
from vimppi_controller.harness.scoring import score_trajectory, uptime
from vimppi_controller.harness.simulator import T_FINAL, X0, Simulator
from vimppi_controller.harness.stage import SIMULATION_V3, StageProtocol
from vimppi_controller.harness.trajectory import write_csv, write_scores_json

#: Files of a saved run.
CSV_NAME = "sim_swingup.csv"
#: The hardware loop's own record (``twin`` protocols), in the official hardware layout.
HARDWARE_CSV_NAME = "trajectory.csv"
SCORES_NAME = "scores.json"
PLOT_NAME = "timeseries.png"
GIF_NAME = "sim_video.gif"


@dataclass
class EpisodeResult:
    """Everything one run produced.

    Attributes:
        robot: ``pendubot`` | ``acrobot``.
        seed: perturbation seed (``None`` without perturbation).
        t_final: run length [s].
        perturbed: whether the perturbation wrapper was used.
        T: ``(N,)`` time [s]; X: ``(N, 4)`` states; U: ``(N - 1, 2)`` applied torques [Nm].
        disturbance_intervals: ``(start, end)`` of every reset [s].
        scores: ``score_trajectory`` of the file-equivalent trajectory
            (``N - 1`` rows) plus ``uptime_in_memory_s`` over all ``N`` states.
        wall_s: wall time of the simulation loop [s].
        latencies_s: wall time of every call into the controller [s]
            (``get_control_output_`` calls made by the wrapper, or the
            simulator's ``get_control_output`` calls without perturbation);
            on a hardware protocol the computation time each call was charged.
        metadata: more keys for the summary (a hardware protocol's event counts).
        hardware_record: a hardware protocol's loop record (``twin.loop.LoopResult``),
            written as the official ``trajectory.csv`` by ``save_run``.
    """

    robot: str
    seed: int | None
    t_final: float
    perturbed: bool
    T: np.ndarray
    X: np.ndarray
    U: np.ndarray
    disturbance_intervals: list[tuple[float, float | None]]
    scores: dict[str, Any]
    wall_s: float
    latencies_s: np.ndarray
    metadata: dict[str, Any] = field(default_factory=dict)
    hardware_record: Any = None

    @property
    def us_per_step(self) -> float:
        """Mean wall time per simulation step [us]."""
        return 1e6 * self.wall_s / max(1, len(self.U))

    def summary(self) -> dict[str, Any]:
        """JSON-ready record: run settings, scores, timings and the intervals."""
        lat = self.latencies_s
        out: dict[str, Any] = {
            "robot": self.robot,
            "seed": self.seed,
            "t_final": self.t_final,
            "perturbed": self.perturbed,
            **self.metadata,
            **self.scores,
            "wall_s": self.wall_s,
            "us_per_step": self.us_per_step,
            "controller_calls": len(lat),
            "controller_latency_median_ms": 1e3 * float(np.median(lat)) if len(lat) else None,
            "controller_latency_p99_ms": (
                1e3 * float(np.percentile(lat, 99)) if len(lat) else None
            ),
            "controller_latency_max_ms": 1e3 * float(np.max(lat)) if len(lat) else None,
            "disturbance_intervals": [list(iv) for iv in self.disturbance_intervals],
        }
        return out


def run_episode(
    controller: Any,
    robot: str,
    seed: int | None = 0,
    t_final: float = T_FINAL,
    perturbed: bool = True,
    n_disturbances: int = N_DISTURBANCES,
    reset_length: float = RESET_LENGTH,
    *,
    call_init: bool = True,
    progress: bool = False,
    params: m.ModelParams | None = None,
    pos_limit: float | None = None,
    vel_limit: float | None = None,
    protocol: StageProtocol = SIMULATION_V3,
) -> EpisodeResult:
    """Run one simulation-stage episode.

    Args:
        controller: an ``AbstractController`` (goal set).
        robot: ``pendubot`` | ``acrobot``: sets the scoring model (the plant
            itself always has both motors with [6, 6] Nm limits; the
            controller must keep the passive joint at 0 Nm).
        seed: perturbation seed (the schedule of ``np.random.seed(seed)``).
        t_final: run length [s]; the reset times are spread over it.
        perturbed: ``False`` simulates from rest without resets (``seed`` unused).
        n_disturbances, reset_length: wrapper settings (15 and 0.2 s).
        call_init: call ``controller.init()`` first (the registry's factories
            return controllers not yet initialised).
        progress: tqdm bar over simulated time.
        params: plant model; default the protocol's (``model.plant_params()``
            in the simulation stage).
        pos_limit, vel_limit: forced-reset limits (off in the simulation stage).
        protocol: plant, step, control rate and imperfections
            (``harness.stage``; default the simulation stage itself), or a
            hardware-stage protocol on the twin (``twin.protocols``), which runs its
            own loop (``params``, ``pos_limit``, ``vel_limit`` and the wrapper
            settings are then the protocol's).
    """
    m.check_robot(robot)
    if getattr(protocol, "hardware", False):
        # a hardware-stage protocol on the twin (``twin.protocols``): its own loop
        if call_init:
            controller.init()
        return protocol.episode(controller, robot, seed, t_final=t_final, progress=progress)
    plant = protocol.plant_params() if params is None else params
    if call_init:
        controller.init()
    if perturbed:
        if seed is None:
            raise ValueError("a perturbed run needs an integer seed")
        runner: Any = PerturbationWrapper(
            controller,
            seed,
            n_disturbances=n_disturbances,
            t_max=t_final,
            reset_length=reset_length,
            params=plant,
            pos_limit=pos_limit,
            vel_limit=vel_limit,
        )
    else:
        runner = controller
    sim = Simulator(plant, protocol.dt)
    wall0 = time.perf_counter()
    res = sim.simulate(
        runner,
        t_final=t_final,
        x0=X0,
        progress=progress,
        conditions=None if protocol.official else protocol.conditions(seed),
        control_every=protocol.control_every,
    )
    wall_total = time.perf_counter() - wall0
    score_params = m.make_params(robot)
    scores = score_trajectory(res.T, res.X, res.U, score_params, t_final=float(t_final))
    scores["uptime_in_memory_s"] = uptime(res.T, res.X, score_params)
    if perturbed:
        intervals = runner.disturbance_intervals
        latencies = np.asarray(runner.inner_latencies)
    else:
        intervals = []
        latencies = res.call_latencies_s
    return EpisodeResult(
        robot=robot,
        seed=seed if perturbed else None,
        t_final=float(t_final),
        perturbed=perturbed,
        T=res.T,
        X=res.X,
        U=res.U,
        disturbance_intervals=intervals,
        scores=scores,
        wall_s=wall_total,
        latencies_s=latencies,
    )


def existing_run_files(out_dir: str | Path) -> list[Path]:
    """Files of a saved run already present in ``out_dir``."""
    out = Path(out_dir)
    names = (CSV_NAME, HARDWARE_CSV_NAME, SCORES_NAME, PLOT_NAME, GIF_NAME)
    return [out / n for n in names if (out / n).exists()]


def save_run(
    result: EpisodeResult,
    out_dir: str | Path,
    *,
    extra: dict[str, Any] | None = None,
    plot: bool = True,
    gif: bool = False,
    title: str | None = None,
    force: bool = False,
) -> dict[str, Path]:
    """Write ``sim_swingup.csv``, ``scores.json``, ``timeseries.png`` (and the GIF).

    Args:
        result: the run.
        out_dir: directory (created if needed).
        extra: more keys for ``scores.json`` (controller name, config, ...).
        plot, gif: write the time-series PNG / the animation.
        title: figure title; default robot, seed and scores.
        force: overwrite an existing run in ``out_dir``; without it an
            existing run raises ``FileExistsError``.

    Returns:
        name -> path of every file written.
    """
    out = Path(out_dir)
    present = existing_run_files(out)
    if present and not force:
        raise FileExistsError(
            f"{out} already holds a run ({', '.join(p.name for p in present)}): "
            "pass force=True (--force) to overwrite it, or choose another directory"
        )
    out.mkdir(parents=True, exist_ok=True)
    written = {"csv": write_csv(out / CSV_NAME, result.T, result.X, result.U)}
    if result.hardware_record is not None:
        written["trajectory"] = result.hardware_record.write_trajectory(out / HARDWARE_CSV_NAME)
    record = result.summary()
    if extra:
        record = {**extra, **record}
    written["scores"] = write_scores_json(out / SCORES_NAME, record)
    params = m.make_params(result.robot)
    if title is None:
        name = record.get("controller", "")
        seed = f"seed {result.seed}" if result.perturbed else "no perturbation"
        title = (
            f"{result.robot} {name} {seed}: uptime {result.scores['uptime_s']:.3f} s, "
            f"{result.scores['n_swingups']} swing-ups"
        )
    if plot or gif:
        from vimppi_controller.harness import plots

        if plot:
            written["plot"] = out / PLOT_NAME
            plots.plot_timeseries(
                result.T, result.X, result.U, params, result.disturbance_intervals, title,
                written["plot"],
            )  # fmt: skip
        if gif:
            written["gif"] = plots.animate_gif(
                result.T, result.X, out / GIF_NAME, params, result.disturbance_intervals,
                progress=True,
            )  # fmt: skip
    return written
