"""Cost of one AR-EAPO warm-start generation (the policy rolled through the rollout model).

    python scripts/benchmark_warm_start.py --robot pendubot [--policy PATH] [--repeats 200] [--json]

Times the jitted generator alone (H steps of the actor and the rollout integrator from one
state, as VIMPPI calls it at the first call and after each detected disturbance) and, for
scale, one full control step of the same controller. Medians over ``--repeats`` calls, the
machine and settings printed. Writes nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

if (Path(__file__).resolve().parents[1] / "vimppi_controller").is_dir():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # a checkout: its sources

import jax
import numpy as np

from vimppi_controller import registry
from vimppi_controller.errors import exit_on_input_error


def _median_ms(fn, repeats: int) -> float:
    jax.block_until_ready(fn())
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        jax.block_until_ready(fn())
        times.append(time.perf_counter() - start)
    return 1e3 * float(np.median(times))


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--robot", default="pendubot", help="pendubot | acrobot")
    ap.add_argument("--policy", default=None, help="AR-EAPO policy (default: the project's own)")
    ap.add_argument("--samples", type=int, default=4096)
    ap.add_argument("--horizon", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=200)
    ap.add_argument("--json", action="store_true", help="print one JSON object last")
    args = ap.parse_args(argv)
    overrides = [f"samples={args.samples}", f"horizon={args.horizon}"]
    with exit_on_input_error(ap.prog):
        c = registry.make_controller(
            "vimppi-ar-eapo", args.robot, policy=args.policy, overrides=overrides
        )
    c.init()
    x = np.array([0.3, -0.2, 1.0, 0.5])
    warm = jax.jit(c.planner.warm)
    gen_ms = _median_ms(lambda: warm(c.params.warm, c.params.model, x, c.state.U), args.repeats)
    t = [0.0]

    def step():
        t[0] += 0.002
        return c.planner.plan(c.params, c.state, x, t[0])[0]

    step_ms = _median_ms(step, max(20, args.repeats // 10))
    out = {
        "robot": args.robot,
        "policy": str(c.config.warm_start.policy or "project's own"),
        "horizon": args.horizon,
        "samples": args.samples,
        "warm_start_ms": gen_ms,
        "control_step_ms": step_ms,
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores",
        "load_average": os.getloadavg()[0],
        "jax_version": jax.__version__,
    }
    print(
        f"{args.robot}: AR-EAPO warm start over {args.horizon} steps: {gen_ms:.3f} ms "
        f"(median of {args.repeats}); one control step at {args.samples} samples: "
        f"{step_ms:.2f} ms; load average {out['load_average']:.1f}"
    )
    if args.json:
        print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
