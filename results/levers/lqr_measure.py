"""Measurements of the LQR-stabiliser lever (issue 12): balance spread, simulation_v2, robustness.

Usage (from the repository root, niced: the project machine is shared)::

    nice -n 10 python results/levers/lqr_measure.py --label base --out runs/lqr_lever/base.json
    nice -n 10 python results/levers/lqr_measure.py --label lqr \
        --config 'configs/{robot}_lqr.yaml' --out runs/lqr_lever/lqr.json

Per robot, at 1024 samples: the simulation_v2 run (10 s swing-up, nominal plant) with its
RealAI v2 score and ``balance_spread`` over seconds 5-10, then a subset of the robustness_v2
deterministic runs: every 5th value of ``time_delay``, ``torque_step_response`` and the
``Ir`` list of the model criterion (index 0 of ``time_delay`` is the nominal run).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from vimppi_controller.controller import build_vimppi
from vimppi_controller.harness import robustness
from vimppi_controller.harness.performance import run_performance
from vimppi_controller.harness.scoring import balance_spread

INDICES = (0, 5, 10, 15, 20)


def subset(robot: str) -> list[robustness.RobustnessRun]:
    runs = robustness.protocol_runs(robot, ["time_delay", "torque_step_response", "model"])
    keep = []
    for r in runs:
        if r.index not in INDICES:
            continue
        if r.criterion == "model" and r.parameter != "Ir":
            continue
        keep.append(r)
    return keep


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--label", required=True)
    ap.add_argument("--config", default=None, help="config file, {robot} replaced")
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    ap.add_argument("--robots", default="pendubot,acrobot")
    ap.add_argument("--samples", type=int, default=1024)
    ap.add_argument("--no-robustness", action="store_true")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    out: dict = {"label": args.label, "config": args.config, "robots": {}}
    for robot in args.robots.split(","):
        cfg = args.config.replace("{robot}", robot) if args.config else None
        ctrl = build_vimppi(
            robot, "vimppi", config=cfg, overrides=[f"samples={args.samples}", *args.overrides]
        )
        t0 = time.perf_counter()
        res, scores = run_performance(ctrl, robot)
        spread = balance_spread(res.T, res.X, res.U, 5.0)
        lat = np.asarray(res.call_latencies_s)
        entry = {
            "v2": scores,
            "spread": spread,
            "x_final": [float(v) for v in res.X[-1]],
            "final_ok": robustness.final_state_success(res.X[-1]),
            "stats": ctrl.stats(),
            "latency_ms_median": float(np.median(lat) * 1e3),
            "latency_ms_mean": float(np.mean(lat) * 1e3),
            "latency_ms_median_5_10s": float(np.median(lat[len(lat) // 2 :]) * 1e3),
            "wall_s": time.perf_counter() - t0,
            "robustness": [],
        }
        print(
            robot,
            args.label,
            json.dumps({k: entry[k] for k in ("spread", "final_ok")}),
            "v2",
            round(scores["realai_score"], 4),
            flush=True,
        )
        if not args.no_robustness:
            for run in subset(robot):
                r = robustness.run_robustness(ctrl, robot, run)
                entry["robustness"].append(
                    {
                        "key": run.key,
                        "value": run.value,
                        "success": r.success,
                        "x_final_wrapped": robustness.wrap_angles_top(r.x_final).tolist(),
                        "stabilizer_fraction": ctrl.stats().get("stabilizer_fraction"),
                    }
                )
                print(robot, args.label, run.key, round(run.value, 5), r.success, flush=True)
        out["robots"][robot] = entry
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
