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
"""

from __future__ import annotations

import argparse
import datetime as dt_
import json
import os
import platform
import statistics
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
from vimppi_controller.integrators import INTEGRATORS, get_component_step, get_integrator
from vimppi_controller.machine import cpu_model, load_average
from vimppi_controller.model import ModelParams

#: Benchmark rows: row name -> (registered integrator, options).
VARIANTS: dict[str, tuple[str, dict[str, Any]]] = {
    **{name: (name, {}) for name in INTEGRATORS},
    "variational_taylor": ("variational", {"guess": "taylor"}),
    "variational_newton2": ("variational", {"newton_steps": 2}),
}

#: Row descriptions for the Markdown table.
DESCRIPTIONS: dict[str, str] = {
    "euler": "explicit Euler (baseline)",
    "implicit": "velocity-implicit Euler, friction + Coriolis derivatives",
    "implicitfast": "velocity-implicit Euler, friction derivative only",
    "rk4": "classic RK4",
    "variational": "variational, Euler guess, 1 Newton correction (paper)",
    "variational_taylor": 'variational, `guess="taylor"`, 1 correction',
    "variational_newton2": "variational, Euler guess, `newton_steps=2`",
}

#: Rollout forms: components ``(q1, q2, dq1, dq2)`` of ``(K,)`` each, as the MPPI controller
#: rolls out (``get_component_step``); or the registered ``step`` on a ``(K, 4)`` array.
LAYOUTS = ("components", "array")

VELOCITY_RANGE = 5.0  # rad/s, half-width of the uniform velocity draw
TORQUE_MODES = ("constant", "per-step")
ACCURACY_FACTOR = 10.0  # "accurate where Euler is not": at least this much smaller error
COST_RATIO = 1.25  # "no extra cost": at most this ratio to Euler's time


def machine() -> dict[str, Any]:
    """CPU model (from /proc/cpuinfo), cores, load average, Python/JAX versions, device."""
    cpu = cpu_model()
    load = load_average()
    dev = jax.devices()[0]
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "load_average": load,
        "python": platform.python_version(),
        "jax": jax.__version__,
        "device": f"{dev.platform} ({dev.device_kind})",
        "platform": platform.platform(),
    }


def make_rollout(step: Callable[..., Any], dt: float) -> Callable[..., Any]:
    """Jitted rollout of an array step: ``(params, x0 (K, 4), U (H, K, 2)) -> X (H, K, 4)``."""

    def rollout(params: ModelParams, x0: Any, U: Any) -> Any:
        def body(x: Any, u: Any) -> tuple[Any, Any]:
            x_next = step(params, x, u, dt)
            return x_next, x_next

        return jax.lax.scan(body, x0, U)[1]

    return jax.jit(rollout)


def make_component_rollout(step: Callable[..., Any], dt: float) -> Callable[..., Any]:
    """Jitted rollout of a component step, the MPPI controller's form.

    ``(params, s0, V) -> xs``: ``s0`` the components ``(q1, q2, dq1, dq2)``, each
    ``(K,)``; ``V`` the torques ``(H, 2, K)``; ``xs`` the components, each ``(H, K)``.
    """

    def rollout(params: ModelParams, s0: Any, V: Any) -> Any:
        def body(s: Any, v: Any) -> tuple[Any, Any]:
            sn = tuple(step(params, s, (v[0], v[1]), dt))
            return sn, sn

        return jax.lax.scan(body, s0, V)[1]

    return jax.jit(rollout)


def build_rollout(row: str, layout: str, dt: float) -> Callable[..., Any]:
    """The jitted rollout of benchmark row ``row`` in ``layout`` (see ``LAYOUTS``)."""
    name, options = VARIANTS[row]
    if layout == "components":
        return make_component_rollout(get_component_step(name, **options), dt)
    return make_rollout(get_integrator(name, **options), dt)


def layout_inputs(layout: str, x: np.ndarray, U: np.ndarray, dtype: Any) -> tuple[Any, Any]:
    """States ``(K, 4)`` and torques ``(H, K, 2)`` as the rollout of ``layout`` takes them."""
    if layout == "components":
        return (
            tuple(jnp.asarray(x[:, i], dtype) for i in range(4)),
            jnp.asarray(np.transpose(U, (0, 2, 1)), dtype),
        )
    return jnp.asarray(x, dtype), jnp.asarray(U, dtype)


def end_states(layout: str, out: Any) -> np.ndarray:
    """End states ``(K, 4)`` (float64) of a rollout's output in ``layout``."""
    if layout == "components":
        return np.stack([np.asarray(c[-1], np.float64) for c in out], axis=1)
    return np.asarray(out[-1], np.float64)


def random_inputs(
    rng: np.random.Generator,
    n: int,
    steps: int,
    params: ModelParams,
    torque: str,
) -> tuple[np.ndarray, np.ndarray]:
    """Random states ``(n, 4)`` and torques ``(steps, n, 2)`` (float64).

    Angles uniform in [-pi, pi), velocities uniform in [-5, 5] rad/s; the torque
    on each actuated joint uniform within its limit, the passive joint at 0.
    ``torque="constant"`` holds one torque per state over all steps.
    """
    q = rng.uniform(-np.pi, np.pi, (n, 2))
    v = rng.uniform(-VELOCITY_RANGE, VELOCITY_RANGE, (n, 2))
    limit = np.asarray(params.torque_limit, dtype=np.float64) * np.asarray(
        params.actuation, dtype=np.float64
    )
    shape = (1, n, 2) if torque == "constant" else (steps, n, 2)
    u = rng.uniform(-1.0, 1.0, shape) * limit
    return np.concatenate([q, v], axis=1), np.broadcast_to(u, (steps, n, 2)).copy()


def reference_rollout(
    params: ModelParams, x0: np.ndarray, U: np.ndarray, dt: float, substeps: int
) -> np.ndarray:
    """End states ``(n, 4)`` of a float64 NumPy RK4 at ``dt / substeps``, torque held per step."""
    p = params.as_floats()
    h = dt / substeps
    s = tuple(x0[:, i].astype(np.float64) for i in range(4))

    def f(s: tuple[np.ndarray, ...], u1: np.ndarray, u2: np.ndarray) -> tuple[np.ndarray, ...]:
        return m.xdot_terms(p, *s, u1, u2, xp=np)

    for u in U:
        u1, u2 = u[:, 0].astype(np.float64), u[:, 1].astype(np.float64)
        for _ in range(substeps):
            k1 = f(s, u1, u2)
            k2 = f(tuple(a + 0.5 * h * k for a, k in zip(s, k1, strict=True)), u1, u2)
            k3 = f(tuple(a + 0.5 * h * k for a, k in zip(s, k2, strict=True)), u1, u2)
            k4 = f(tuple(a + h * k for a, k in zip(s, k3, strict=True)), u1, u2)
            s = tuple(
                a + h / 6.0 * (b + 2.0 * c + 2.0 * d + e)
                for a, b, c, d, e in zip(s, k1, k2, k3, k4, strict=True)
            )
    return np.stack(s, axis=1)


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

    integrators = {}
    for row in args.rows:
        err = errors[row]
        layouts = {}
        for lay in args.layouts:
            med = statistics.median(times[row, lay])
            layouts[lay] = {
                "ms_per_batch": 1e3 * med,
                # paired: each call over Euler's call of the same round, robust to load drifts
                "ratio_to_euler": statistics.median(
                    t / e for t, e in zip(times[row, lay], times["euler", lay], strict=True)
                ),
                "compile_s": compile_s[row, lay],
            }
        main_layout = layouts[args.layouts[0]]
        integrators[row] = {
            "integrator": VARIANTS[row][0],
            "options": VARIANTS[row][1],
            "ms_per_batch": main_layout["ms_per_batch"],
            "ratio_to_euler": main_layout["ratio_to_euler"],
            "end_state_error": float(np.mean(err)),
            "end_state_error_median": float(np.median(err)),
            "end_state_error_max": float(np.max(err)),
            "nonfinite": int(np.sum(~np.isfinite(err))),
            "compile_s": main_layout["compile_s"],
            "layouts": layouts,
        }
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


def verdict(rows: dict[str, dict[str, Any]], layout: str) -> dict[str, Any]:
    """Does the paper's claim hold: variational accurate where Euler is not, at no extra cost?

    Judged on the rows' main numbers (``ms_per_batch``, ``ratio_to_euler``: the
    ``layout`` rollout form) with the criteria ``ACCURACY_FACTOR`` and ``COST_RATIO``.
    """
    if "variational" not in rows:
        return {"text": "No variational row: the paper's claim was not checked."}
    e, v = rows["euler"], rows["variational"]
    gain = e["end_state_error"] / v["end_state_error"]
    cost = v["ratio_to_euler"]
    accurate = gain >= ACCURACY_FACTOR
    cheap = cost <= COST_RATIO
    parts = [
        f"The variational integrator's mean end-state error "
        f"({v['end_state_error']:.2e}) is {gain:.0f}x smaller than explicit Euler's "
        f"({e['end_state_error']:.2e}), so the accuracy half of the paper's claim "
        f"{'holds' if accurate else 'does not hold'} here (criterion: at least "
        f"{ACCURACY_FACTOR:.0f}x smaller).",
        f"In the {layout} rollout it costs {cost:.2f}x Euler's time per batch, so "
        f'"at no extra cost" {"holds" if cheap else "does not hold"} on this machine '
        f"(criterion: at most {COST_RATIO:.2f}x).",
    ]
    if "rk4" in rows:
        r = rows["rk4"]
        parts.append(
            f"RK4 is more accurate still ({r['end_state_error']:.2e}) at "
            f"{r['ratio_to_euler']:.2f}x Euler's time."
        )
    for lay in v["layouts"]:
        one = v["layouts"][lay]["ms_per_batch"]
        two = rows.get("variational_newton2", {}).get("layouts", {}).get(lay)
        if two is not None and one > 1.5 * two["ms_per_batch"]:
            parts.append(
                f"In the {lay} rollout one Newton correction takes much longer than two "
                f"({one:.1f} ms vs {two['ms_per_batch']:.1f} ms per batch) although it does "
                f"less arithmetic: a compiler effect (two corrections run in a loop), not the "
                f"algorithm's cost."
            )
    return {
        "accuracy_gain_vs_euler": gain,
        "cost_ratio_to_euler": cost,
        "accurate_where_euler_is_not": accurate,
        "no_extra_cost": cheap,
        "text": " ".join(parts),
    }


LAYOUT_TITLES = {
    "components": "components (MPPI form)",
    "array": "`(K, 4)` array step",
}


def markdown(r: dict[str, Any], argv: list[str]) -> str:
    """The summary for ``results/integrators.md``."""
    info, s = r["machine"], r["settings"]
    layouts = s["layouts"]
    head = " | ".join(f"ms per batch, {LAYOUT_TITLES[lay]} | ratio to euler" for lay in layouts)
    lines = []
    for row, v in r["integrators"].items():
        timing = " | ".join(
            f"{v['layouts'][lay]['ms_per_batch']:.3f} | {v['layouts'][lay]['ratio_to_euler']:.2f}"
            for lay in layouts
        )
        lines.append(
            f"| `{row}` | {DESCRIPTIONS.get(row, row)} | {timing} | "
            f"{v['end_state_error']:.2e} | {v['end_state_error_median']:.2e} | "
            f"{v['end_state_error_max']:.2e} | {v['compile_s']:.2f} |"
        )
    rule = "|---" * (6 + 2 * len(layouts)) + "|"
    nonfinite = {k: v["nonfinite"] for k, v in r["integrators"].items() if v["nonfinite"]}
    nan_note = f"\nNon-finite end states: {nonfinite}.\n" if nonfinite else ""
    command = " ".join(["python scripts/benchmark_integrators.py", *argv])
    torque = (
        "one torque per state, held constant over the horizon"
        if s["torque"] == "constant"
        else "a new torque each rollout step"
    )
    forms = {
        "components": "the component step (`get_component_step`: `(q1, q2, dq1, dq2)` as "
        "separate `(K,)` arrays, torques `(H, 2, K)`), which the MPPI controller rolls out",
        "array": "the registered `step(params, x, u, dt)` on a `(K, 4)` array, torques `(H, K, 2)`",
    }
    form_text = "; and ".join(forms[lay] for lay in layouts)
    table = "\n".join(lines)
    return f"""# Rollout integrators: speed and accuracy

Command: `{command}`

Machine: {info["cpu"]}, {info["cores"]} cores, JAX {r["jax_version"]} on {info["device"]},
Python {info["python"]}; run {r["date"]}, load average at start {info["load_average"]}
(the machine is shared with other work: absolute times vary, the ratios measured in the same
run matter more).

Settings: {s["robot"]} model (competition model, SPEC section 2), {s["dtype"]}.
Speed: a jitted `lax.scan` over {s["horizon"]} steps of {s["dt"]} s of a batch of
{s["samples"]} samples, as in an MPPI rollout, in {len(layouts)} form(s): {form_text}.
Median over {s["repeats"]} timed calls after a warm-up, all rows timed round-robin; ratio to
`euler`: the median over the rounds of the time over Euler's time in the same round and form.
Accuracy ({s["accuracy_layout"]} form): end-state error
(Euclidean norm over the 4 state components, angles not wrapped) after
{s["accuracy_horizon_s"]:g} s ({s["horizon"]} steps of {s["dt"]} s) against a float64 RK4
reference at dt {s["reference_dt"]} s, from {s["states"]} random states (angles uniform in
[-pi, pi), velocities uniform in [-5, 5] rad/s, seed {s["seed"]}) with a random torque on the
actuated joint uniform in +-{max(s["torque_limit"]):g} Nm ({torque}). Compile time of the
{s["timing_layout"]} form.

| row | integrator | {head} | mean end-state error | median error | max error \
| compile [s] |
{rule}
{table}
{nan_note}
{r["verdict"]["text"]}
"""


if __name__ == "__main__":
    sys.exit(main())
