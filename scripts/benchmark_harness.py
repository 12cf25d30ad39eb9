"""Per-step cost of our evaluation harness with the zero controller.

    python scripts/benchmark_harness.py            # 5 runs, writes results/harness.md
    python scripts/benchmark_harness.py --runs 9 --json --force

Each run is a full simulation-stage episode (60 s, 30000 RK4 steps, the
perturbation wrapper with 15 resets, seed 0..runs-1) of the zero controller
through ``run_episode``; the median wall time over the runs gives the per-step
cost. The same run also times the bare simulator (no controller, no wrapper)
as an in-run baseline for the wrapper's overhead. The official harness is not
installable here: its cost, 506 us per step (15.2 s per 60 s run), was
measured on this machine (SPEC section 7) and is quoted, not re-measured.
``--json`` prints one JSON object on the last line. The summary goes to
``results/harness.md`` (``--out``); an existing file is kept unless ``--force``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

if (Path(__file__).resolve().parents[1] / "vimppi_controller").is_dir():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # a checkout: its sources

import numpy as np

from vimppi_controller.abstract_controller import ZeroController
from vimppi_controller.harness.episode import run_episode
from vimppi_controller.harness.simulator import DT, Simulator
from vimppi_controller.machine import cpu_model, load_average
from vimppi_controller.model import check_robot

#: The official harness with a zero controller on the project machine [us/step].
OFFICIAL_US_PER_STEP = 506.0
TARGET_SPEEDUP = 10.0


def machine() -> dict[str, object]:
    """CPU model, core count, Python and NumPy versions, load average."""
    cpu = cpu_model()
    load = load_average()
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "platform": platform.platform(),
        "load_average": load,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=5, help="episodes to time (default 5)")
    parser.add_argument("--robot", default="pendubot", help="scoring model (default pendubot)")
    parser.add_argument("--t-final", type=float, default=60.0, help="episode length [s]")
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument("--out", default="results/harness.md", help="markdown summary path")
    parser.add_argument("--force", action="store_true", help="overwrite an existing --out")
    args = parser.parse_args(argv)
    if args.runs < 1:
        parser.error("--runs must be >= 1")
    if not args.t_final > 0:
        parser.error(f"--t-final must be positive, got {args.t_final}")
    try:
        check_robot(args.robot)
    except ValueError as err:
        parser.error(str(err))

    info = machine()
    print(f"machine: {info['cpu']}, {info['cores']} cores, Python {info['python']}, "
          f"NumPy {info['numpy']}, load {info['load_average']}")  # fmt: skip
    print(f"settings: zero controller, {args.t_final:g} s perturbed runs (15 resets of 0.2 s), "
          f"dt {DT}, RK4, {args.runs} runs")  # fmt: skip

    episode_s, bare_s, steps = [], [], 0
    sim = Simulator()
    for seed in range(args.runs):
        res = run_episode(ZeroController(), args.robot, seed=seed, t_final=args.t_final)
        steps = len(res.U)
        episode_s.append(res.wall_s)
        t0 = time.perf_counter()
        sim.simulate(None, t_final=args.t_final)
        bare_s.append(time.perf_counter() - t0)
        print(f"  run {seed}: episode {res.wall_s:.3f} s, bare simulator {bare_s[-1]:.3f} s")

    med = statistics.median(episode_s)
    med_bare = statistics.median(bare_s)
    us = 1e6 * med / steps
    us_bare = 1e6 * med_bare / steps
    speedup = OFFICIAL_US_PER_STEP / us
    result = {
        "machine": info,
        "runs": args.runs,
        "t_final": args.t_final,
        "steps_per_run": steps,
        "episode_wall_s_median": med,
        "episode_wall_s_all": episode_s,
        "us_per_step": us,
        "bare_simulator_us_per_step": us_bare,
        "wrapper_and_controller_us_per_step": us - us_bare,
        "official_us_per_step": OFFICIAL_US_PER_STEP,
        "speedup_vs_official": speedup,
        "target_speedup": TARGET_SPEEDUP,
        "meets_target": speedup >= TARGET_SPEEDUP,
    }
    print(f"harness: {us:.1f} us/step (median {med:.3f} s per {args.t_final:g} s run); "
          f"bare simulator {us_bare:.1f} us/step")  # fmt: skip
    verdict = "met" if result["meets_target"] else "NOT met"
    print(f"official harness: {OFFICIAL_US_PER_STEP:.0f} us/step (quoted) -> {speedup:.1f}x "
          f"faster (target {TARGET_SPEEDUP:.0f}x: {verdict})")  # fmt: skip

    out = Path(args.out)
    if out.exists() and not args.force:
        print(f"{out} exists: not overwritten (pass --force to replace it)", file=sys.stderr)
    else:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(markdown(result))
        print(f"wrote {out}")
    if args.json:
        print(json.dumps(result))
    return 0


def markdown(r: dict) -> str:
    """The summary table for ``results/harness.md``."""
    info = r["machine"]
    runs = ", ".join(f"{v:.3f}" for v in r["episode_wall_s_all"])
    bare_s = r["bare_simulator_us_per_step"] * r["steps_per_run"] * 1e-6
    rows = [
        ("ours, zero controller in the perturbation wrapper",
         f"{r['us_per_step']:.1f}", f"{r['episode_wall_s_median']:.3f}"),
        ("ours, bare simulator (no controller, in-run baseline)",
         f"{r['bare_simulator_us_per_step']:.1f}", f"{bare_s:.3f}"),
        ("official `double_pendulum` harness (quoted, SPEC section 7)",
         f"{r['official_us_per_step']:.0f}", "15.2"),
    ]  # fmt: skip
    table = "\n".join(f"| {a} | {b} | {c} |" for a, b, c in rows)
    return f"""# Harness speed

Command: `python scripts/benchmark_harness.py --runs {r["runs"]}`

Machine: {info["cpu"]}, {info["cores"]} cores, Python {info["python"]}, NumPy {info["numpy"]}
(load average at start {info["load_average"]}; the machine is shared, so timings vary).

Setting: zero controller, {r["t_final"]:g} s simulation-stage episodes through `run_episode`
(perturbation wrapper, 15 resets of 0.2 s, RK4 at dt 0.002 s, {r["steps_per_run"]} steps),
median over {r["runs"]} runs (seeds 0..{r["runs"] - 1}).

| harness | us per step | s per {r["t_final"]:g} s run |
|---|---|---|
{table}

Speed-up over the official harness: **{r["speedup_vs_official"]:.1f}x** (target
{r["target_speedup"]:.0f}x: {"met" if r["meets_target"] else "not met"}). Wrapper and zero
controller cost {r["wrapper_and_controller_us_per_step"]:.1f} us per step on top of the bare RK4
loop. Episode wall times [s]: {runs}.
"""


if __name__ == "__main__":
    sys.exit(main())
