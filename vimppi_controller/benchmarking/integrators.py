"""The rollout integrators' benchmark (``scripts/benchmark_integrators.py``): speed and
accuracy of each integrator as an MPPI rollout uses it.

The pieces, in the order the script uses them: the benchmark rows (``VARIANTS``: every
registered integrator and two variants of the variational one), their jitted rollouts in
the two forms of ``LAYOUTS`` (:func:`build_rollout`), random states and torques
(:func:`random_inputs`), the float64 NumPy RK4 reference (:func:`reference_rollout`), each
row's numbers from its timings and errors (:func:`row_results`), the paper's claim judged on
them (:func:`verdict`) and the Markdown summary (:func:`markdown`).
"""

from __future__ import annotations

import os
import platform
import statistics
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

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


def row_results(
    rows: Sequence[str],
    layouts: Sequence[str],
    times: Mapping[tuple[str, str], Sequence[float]],
    compile_s: Mapping[tuple[str, str], float],
    errors: Mapping[str, np.ndarray],
) -> dict[str, dict[str, Any]]:
    """Each benchmark row's numbers, as the JSON's ``integrators`` holds them.

    ``times[row, layout]``: the timed calls [s], round by round (``"euler"`` among the
    rows: the baseline of every ratio); ``compile_s[row, layout]``: compile and first call
    [s]; ``errors[row]``: end-state error per accuracy state ``(n,)``. The row's main
    numbers (``ms_per_batch``, ``ratio_to_euler``, ``compile_s``) are those of the first
    layout; every layout's are under ``"layouts"``.
    """
    main = layouts[0]
    integrators: dict[str, dict[str, Any]] = {}
    for row in rows:
        err = errors[row]
        per_layout: dict[str, dict[str, float]] = {}
        for lay in layouts:
            med = statistics.median(times[row, lay])
            per_layout[lay] = {
                "ms_per_batch": 1e3 * med,
                # paired: each call over Euler's call of the same round, robust to load drifts
                "ratio_to_euler": statistics.median(
                    t / e for t, e in zip(times[row, lay], times["euler", lay], strict=True)
                ),
                "compile_s": compile_s[row, lay],
            }
        main_layout = per_layout[main]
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
            "layouts": per_layout,
        }
    return integrators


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
