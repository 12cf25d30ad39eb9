"""Speed and accuracy of the rollout integrators, as an MPPI rollout uses them.

    python scripts/benchmark_integrators.py                  # writes results/integrators.md
    python scripts/benchmark_integrators.py --repeats 50 --json --force
    python scripts/benchmark_integrators.py --x64 --out /tmp/integrators_f64.md

Speed: for each registered integrator (plus two variants of the variational
one: ``guess="taylor"`` and ``newton_steps=2``), one jitted ``lax.scan`` over the
horizon on a batch of ``K`` samples, the shape of an MPPI rollout, in two forms
(``--layout``): ``components``, the component step (``get_component_step``, each of
``q1, q2, dq1, dq2`` a ``(K,)`` array, torques ``(H, 2, K)``) that the MPPI
controller rolls out; and ``array``, the registered ``step(params, x, u, dt)`` on a
``(K, 4)`` array, torques ``(H, K, 2)``. Both return the whole trajectory. After a
warm-up call (compilation), each repeat times one call with
``time.perf_counter`` and ``block_until_ready``; the rows are timed round-robin so
that load changes on a shared machine hit all of them alike. Reported: the
median per row and its ratio to ``euler`` in the same form and run (the median
over the rounds of its time over Euler's time in the same round).

Accuracy: from random states (angles uniform in [-pi, pi), velocities uniform
in [-5, 5] rad/s) and a random torque on the actuated joint uniform in
[-limit, limit] (held constant over the whole horizon by default, or a new one
each step with ``--torque per-step``), the same rollout over ``H`` steps of
``dt`` (0.4 s by default) is compared with a float64 NumPy RK4 reference at
``--reference-dt`` (0.0005 s) and the same piecewise-constant torque. The error
is the Euclidean norm over the 4 state components of the end state (angles not
wrapped), averaged over the states.

Computations run in float32 (JAX's default, as the controller runs) unless
``--x64``. ``--json`` prints one JSON object on the last line. The Markdown
summary goes to ``--out`` (default ``results/integrators.md``); an existing file
is kept unless ``--force``.

The rows, rollouts, reference, verdict and summary are
``vimppi_controller.benchmarking.integrators``; this script is the command line and the
timing loop.
"""

from __future__ import annotations

import argparse
import datetime as dt_
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

if (Path(__file__).resolve().parents[1] / "vimppi_controller").is_dir():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # a checkout: its sources

import jax
import jax.numpy as jnp
import numpy as np
from tqdm import tqdm

from vimppi_controller import model as m
from vimppi_controller.benchmarking.integrators import (
    LAYOUTS,
    TORQUE_MODES,
    VARIANTS,
    VELOCITY_RANGE,
    build_rollout,
    end_states,
    layout_inputs,
    machine,
    markdown,
    random_inputs,
    reference_rollout,
    row_results,
    verdict,
)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n")[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--samples", type=int, default=4096, help="rollout batch size K")
    parser.add_argument("--horizon", type=int, default=20, help="rollout steps H")
    parser.add_argument("--dt", type=float, default=0.02, help="rollout step [s]")
    parser.add_argument("--repeats", type=int, default=30, help="timed calls per integrator")
    parser.add_argument("--robot", default="pendubot", help="pendubot | acrobot")
    parser.add_argument("--states", type=int, default=200, help="random states for accuracy")
    parser.add_argument("--reference-dt", type=float, default=0.0005, help="RK4 reference step [s]")
    parser.add_argument(
        "--torque",
        choices=TORQUE_MODES,
        default="constant",
        help="accuracy torque: one per state held over the horizon, or a new one each step",
    )
    parser.add_argument(
        "--layout",
        choices=(*LAYOUTS, "both"),
        default="both",
        help="rollout form to time: components (as the MPPI controller), the (K, 4) array "
        "step, or both; accuracy uses the first timed one",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the random states")
    parser.add_argument(
        "--only", nargs="+", metavar="ROW", help=f"subset of rows ({', '.join(VARIANTS)})"
    )
    parser.add_argument("--x64", action="store_true", help="run in float64 instead of float32")
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument("--out", default="results/integrators.md", help="Markdown summary")
    parser.add_argument("--force", action="store_true", help="overwrite an existing --out")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    args = parser.parse_args(argv)
    for name in ("samples", "horizon", "repeats", "states"):
        if getattr(args, name) < 1:
            parser.error(f"--{name} must be >= 1")
    if args.dt <= 0 or args.reference_dt <= 0:
        parser.error("--dt and --reference-dt must be positive")
    ratio = args.dt / args.reference_dt
    if abs(ratio - round(ratio)) > 1e-9 * ratio:
        parser.error(f"--dt ({args.dt}) must be a whole multiple of --reference-dt")
    args.substeps = round(ratio)
    rows = args.only or list(VARIANTS)
    bad = [r for r in rows if r not in VARIANTS]
    if bad:
        parser.error(f"unknown row(s) {bad}: choose from {', '.join(VARIANTS)}")
    if "euler" not in rows:
        rows = ["euler", *rows]  # the baseline of every ratio
    args.rows = rows
    args.layouts = list(LAYOUTS) if args.layout == "both" else [args.layout]
    try:
        m.check_robot(args.robot)
    except ValueError as err:
        parser.error(str(err))
    out = Path(args.out)
    if out.exists() and not args.force:
        parser.error(f"{out} exists: pass --force to overwrite it, or choose another --out")
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    if args.x64:
        jax.config.update("jax_enable_x64", True)  # scripts may opt in
    dtype = jnp.float64 if args.x64 else jnp.float32
    info = machine()
    started = dt_.datetime.now(dt_.timezone.utc).replace(microsecond=0)
    print(f"machine: {info['cpu']}, {info['cores']} cores, load {info['load_average']}, "
          f"JAX {info['jax']} on {info['device']}")  # fmt: skip
    print(f"settings: {args.samples} samples x {args.horizon} steps of {args.dt} s, "
          f"{jnp.dtype(dtype).name}, {args.repeats} repeats; accuracy from {args.states} "
          f"states vs RK4 at {args.reference_dt} s, torque {args.torque}")  # fmt: skip

    params64 = m.make_params(args.robot)
    params = jax.tree.map(lambda v: jnp.asarray(v, dtype), params64)
    rng = np.random.default_rng(args.seed)
    x_time, u_time = random_inputs(rng, args.samples, args.horizon, params64, "per-step")
    x_acc, u_acc = random_inputs(rng, args.states, args.horizon, params64, args.torque)
    timing_inputs = {lay: layout_inputs(lay, x_time, u_time, dtype) for lay in args.layouts}
    acc_layout = args.layouts[0]
    acc_inputs = layout_inputs(acc_layout, x_acc, u_acc, dtype)
    reference = reference_rollout(params64, x_acc, u_acc, args.dt, args.substeps)

    rollouts: dict[tuple[str, str], Callable[..., Any]] = {}
    compile_s: dict[tuple[str, str], float] = {}
    errors: dict[str, np.ndarray] = {}
    for row in tqdm(args.rows, desc="compile + accuracy", disable=args.no_progress):
        for lay in args.layouts:
            fn = build_rollout(row, lay, args.dt)
            t0 = time.perf_counter()
            jax.block_until_ready(fn(params, *timing_inputs[lay]))  # compile + first run
            compile_s[row, lay] = time.perf_counter() - t0
            jax.block_until_ready(fn(params, *timing_inputs[lay]))  # warm-up
            rollouts[row, lay] = fn
        end = end_states(acc_layout, rollouts[row, acc_layout](params, *acc_inputs))
        errors[row] = np.linalg.norm(end - reference, axis=1)

    # round-robin, one layout's rows after another, so that each round's calls are close in time
    order = [(row, lay) for lay in args.layouts for row in args.rows]
    times: dict[tuple[str, str], list[float]] = {key: [] for key in order}
    for _ in tqdm(range(args.repeats), desc="timing", disable=args.no_progress):
        for key in order:
            fn, inputs = rollouts[key], timing_inputs[key[1]]
            t0 = time.perf_counter()
            jax.block_until_ready(fn(params, *inputs))
            times[key].append(time.perf_counter() - t0)

    integrators = row_results(args.rows, args.layouts, times, compile_s, errors)
    result = {
        "integrators": integrators,
        "machine": info,
        "jax_version": jax.__version__,
        "date": started.isoformat(),
        "settings": {
            "robot": args.robot,
            "samples": args.samples,
            "horizon": args.horizon,
            "dt": args.dt,
            "dtype": jnp.dtype(dtype).name,
            "layouts": args.layouts,
            "timing_layout": args.layouts[0],
            "accuracy_layout": acc_layout,
            "repeats": args.repeats,
            "states": args.states,
            "accuracy_horizon_s": args.horizon * args.dt,
            "reference": f"float64 NumPy RK4 at dt {args.reference_dt}",
            "reference_dt": args.reference_dt,
            "angle_range": [-np.pi, np.pi],
            "velocity_range": [-VELOCITY_RANGE, VELOCITY_RANGE],
            "torque": args.torque,
            "torque_limit": [float(v) for v in np.asarray(params64.torque_limit)],
            "seed": args.seed,
        },
    }
    result["verdict"] = verdict(integrators, args.layouts[0])
    for row, r in integrators.items():
        timing = "  ".join(
            f"{lay} {v['ms_per_batch']:8.3f} ms x{v['ratio_to_euler']:6.2f}"
            for lay, v in r["layouts"].items()
        )
        print(f"  {row:20s} {timing}  error {r['end_state_error']:.3e}")
    print(result["verdict"]["text"])

    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(markdown(result, argv if argv is not None else sys.argv[1:]))
    print(f"wrote {out}")
    if args.json:
        print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
