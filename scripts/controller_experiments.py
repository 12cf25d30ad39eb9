"""Experiments behind the controller's speed: rollout forms, transcendentals, noise, XLA settings.

    python scripts/controller_experiments.py --samples 4096 --force
    # -> results/controller_experiments.md

``benchmark_controller.py`` times the control call; this script keeps the
experiments that explain where the rollout's speed came from and what was tried
besides, on the same realistic inputs (a controller after replayed warm-up calls):

* rollout forms built from the library's own options
  (``integrators.get_component_step(integrator, trig=..., coulomb=..., **the
  config's other options)`` rolled out with ``lax.scan(..., unroll=...)``): the
  planner as configured, the library's form before the speed-up (``trig="xla"``,
  ``coulomb=True``, ``unroll=1``), each option changed alone from that form,
  sample chunks (``lax.map``, not a library option), and explicit Euler in the
  old and the current form;
* transcendental functions: XLA's ``sin``/``cos``, the library's polynomial
  ``fastmath.sincos`` and NumPy's; XLA's ``arctan`` (the library's, used only
  where the model has Coulomb friction) against ``poly_arctan``, a polynomial
  tried here only;
* noise generators the library does not use (``rbg`` keys, Box-Muller,
  antithetic samples, a pre-drawn bank) next to ``jax.random.normal`` and the
  library's ``noise.normal`` (the same numbers, fused);
* XLA/JAX environment settings (``XLA_FLAGS``, ``JAX_DEFAULT_PRNG_IMPL``), each in
  a child process of ``benchmark_controller.py`` since they must be set before JAX
  starts (``--no-env`` skips them).
"""

from __future__ import annotations

import argparse
import datetime as dt_
import json
import math
import os
import shlex
import statistics
import subprocess
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import jax
import jax.numpy as jnp
import numpy as np
from tqdm import tqdm

from vimppi_controller import fastmath, integrators, noise
from vimppi_controller.benchmarking import (
    BASELINE,
    blocking,
    cell,
    find_row,
    load_states,
    machine,
    make_controller,
    realistic_inputs,
    time_round_robin,
)
from vimppi_controller.errors import exit_on_input_error
from vimppi_controller.mppi import Planner

REPO = Path(__file__).resolve().parents[1]
#: Where the recorded swing-ups live (``../shared/reference`` next to the checkout).
REFERENCE_DIR = REPO.parent / "shared" / "reference"
#: The benchmark script beside this one (a checkout's scripts/, an install's cli/).
BENCHMARK = Path(__file__).resolve().parent / "benchmark_controller.py"
DEFAULT_OUT = "results/controller_experiments.md"

#: Child-process settings tried by the profile: name -> (description, env changes).
#: ``XLA_FLAGS`` entries are appended to any flags already set.
ENV_VARIANTS: dict[str, tuple[str, dict[str, str]]] = {
    "default": ("no change", {}),
    "eigen_single_thread": (
        "`XLA_FLAGS=--xla_cpu_multi_thread_eigen=false`",
        {"XLA_FLAGS": "--xla_cpu_multi_thread_eigen=false"},
    ),
    "host_devices_2": (
        "`XLA_FLAGS=--xla_force_host_platform_device_count=2`",
        {"XLA_FLAGS": "--xla_force_host_platform_device_count=2"},
    ),
    "fast_math": (
        "`XLA_FLAGS=--xla_cpu_enable_fast_math=true`",
        {"XLA_FLAGS": "--xla_cpu_enable_fast_math=true"},
    ),
    "legacy_emitters": (
        "`XLA_FLAGS=--xla_cpu_use_fusion_emitters=false`",
        {"XLA_FLAGS": "--xla_cpu_use_fusion_emitters=false"},
    ),
    "no_thunk_runtime": (
        "`XLA_FLAGS=--xla_cpu_use_thunk_runtime=false`",
        {"XLA_FLAGS": "--xla_cpu_use_thunk_runtime=false"},
    ),
    "prng_rbg": ("`JAX_DEFAULT_PRNG_IMPL=rbg`", {"JAX_DEFAULT_PRNG_IMPL": "rbg"}),
    "prng_unsafe_rbg": (
        "`JAX_DEFAULT_PRNG_IMPL=unsafe_rbg`",
        {"JAX_DEFAULT_PRNG_IMPL": "unsafe_rbg"},
    ),
}


def make_rollout(
    step: Callable[..., Any], dt: float, *, unroll: int | bool = 1, chunk: int | None = None
) -> Callable[..., Any]:
    """A rollout like ``Planner._rollout``: ``(model, x0 (4,), V (H, 2, K)) -> 4 x (H, K)``.

    ``unroll``: ``lax.scan``'s unroll factor; ``chunk``: roll the samples out in
    chunks of this many (``lax.map`` over chunks) to keep the intermediates in cache.
    """

    def scan_rollout(model: Any, x0: Any, V: Any) -> tuple[Any, ...]:
        K = V.shape[-1]
        s0 = tuple(jnp.full((K,), x0[i], V.dtype) for i in range(4))

        def body(s: Any, v: Any) -> tuple[Any, Any]:
            sn = tuple(c.astype(V.dtype) for c in step(model, s, (v[0], v[1]), dt))
            return sn, sn

        return jax.lax.scan(body, s0, V, unroll=unroll)[1]

    if chunk is None:
        return scan_rollout

    def chunked(model: Any, x0: Any, V: Any) -> tuple[Any, ...]:
        H, n, K = V.shape
        if K % chunk:
            raise ValueError(f"samples {K} are not a multiple of the chunk {chunk}")
        Vc = V.reshape(H, n, K // chunk, chunk).transpose(2, 0, 1, 3)
        xs = jax.lax.map(lambda v: scan_rollout(model, x0, v), Vc)  # 4 x (C, H, chunk)
        return tuple(c.transpose(1, 0, 2).reshape(H, K) for c in xs)

    return chunked


def compiled(fn: Callable[..., Any], *args: Any) -> Callable[..., Any]:
    """``jax.jit(fn)`` compiled for ``args``."""
    return jax.jit(fn).lower(*args).compile()


# -- rollout forms from the library's options ----------------------------------------

#: The library's rollout before the speed-up: XLA ``sin``/``cos``, the Coulomb
#: friction terms traced, one horizon step per ``lax.scan`` iteration.
OLD_FORM: dict[str, Any] = {"trig": "xla", "coulomb": True, "unroll": 1}


def planner_integrator(planner: Planner) -> tuple[str, dict[str, Any]]:
    """The integrator name and options (``trig``, ``coulomb`` included) the planner was built with.

    Read from ``Planner.integrator`` / ``Planner.integrator_options``, i.e. what
    the controller actually passed, ``coulomb`` included.
    """
    return planner.integrator, dict(planner.integrator_options)


def configured_form(planner: Planner) -> dict[str, Any]:
    """``trig``, ``coulomb`` and ``unroll`` of the planner's rollout (the options' defaults
    where the planner was built without them)."""
    _, options = planner_integrator(planner)
    return {
        "trig": options.get("trig", "xla"),
        "coulomb": bool(options.get("coulomb", True)),
        "unroll": planner.unroll,
    }


def form_text(trig: str, coulomb: bool, unroll: int | bool) -> str:
    """The options of a rollout form as Markdown code."""
    return f'`trig="{trig}"`, `coulomb={coulomb}`, `unroll={unroll}`'


def rollout_forms(planner: Planner, model: Any) -> dict[str, tuple[str, Callable[..., Any]]]:
    """Rollout forms to compare: name -> (description, ``f(model, x0, V) -> 4 x (H, K)``).

    ``current`` is ``Planner._rollout``; the others are ``make_rollout`` of
    ``integrators.get_component_step`` with the planner's own options except
    ``trig``, ``coulomb`` and ``unroll``: ``old`` is the library before the
    speed-up (``OLD_FORM``), ``old_poly``, ``old_no_coulomb`` (only where the
    model's cf1 = cf2 = 0, where it is exact) and ``old_unrolled`` change one
    option of it, ``chunk_N`` rolls the configured form out in sample chunks,
    ``euler_old``/``euler_current`` are explicit Euler in the old and the
    configured form (absent when the planner's integrator is Euler).
    """
    integ, options = planner_integrator(planner)
    fixed = {k: v for k, v in options.items() if k not in integrators.COMMON_OPTIONS}
    now = configured_form(planner)
    horizon, samples, dt = planner.horizon, planner.samples, planner.mppi_dt

    def form(
        name: str, trig: str, coulomb: bool, unroll: int | bool, chunk: int | None = None
    ) -> Callable[..., Any]:
        own = fixed if name == integ else {}
        step = integrators.get_component_step(name, **own, trig=trig, coulomb=coulomb)
        return make_rollout(step, dt, unroll=unroll, chunk=chunk)

    old = OLD_FORM
    forms: dict[str, tuple[str, Callable[..., Any]]] = {
        "current": (f"`Planner._rollout` as configured ({form_text(**now)})", planner._rollout),
        "old": (
            "XLA sin/cos, Coulomb term traced, scan loop (the library before the speed-up: "
            f"{form_text(**old)})",
            form(integ, **old),
        ),
        "old_poly": (
            'the old form with only polynomial sin/cos (`trig="poly"`)',
            form(integ, **{**old, "trig": "poly"}),
        ),
    }
    cf = np.asarray([model.cf1, model.cf2], dtype=float)
    if np.all(cf == 0.0):
        forms["old_no_coulomb"] = (
            "the old form with only the Coulomb term dropped (`coulomb=False`; exact: the model's "
            "cf1 = cf2 = 0)",
            form(integ, **{**old, "coulomb": False}),
        )
    forms["old_unrolled"] = (
        f"the old form with only the horizon unrolled (`unroll={horizon}`)",
        form(integ, **{**old, "unroll": horizon}),
    )
    for chunk in (512, 1024):
        if samples > chunk and samples % chunk == 0:
            forms[f"chunk_{chunk}"] = (
                f"as configured, samples in chunks of {chunk} (`lax.map`; not a library option)",
                form(integ, **now, chunk=chunk),
            )
    if integ != BASELINE:
        forms["euler_old"] = (
            f"explicit Euler, the old form ({form_text(**old)})",
            form(BASELINE, **old),
        )
        forms["euler_current"] = (
            f"explicit Euler, the library's current form ({form_text(**now)})",
            form(BASELINE, **now),
        )
    return forms


def poly_arctan(x: Any) -> Any:
    """``arctan`` by a degree-11 odd polynomial on [0, 1] and ``pi/2 - atan(1/x)`` beyond.

    An experiment of this script only: the library has no polynomial ``arctan``
    (``fastmath.POLY.arctan`` is XLA's); its rollouts drop the ``atan`` of the
    Coulomb friction instead where the model has none (``coulomb=False``).
    """
    ax = jnp.abs(x)
    big = ax > 1.0
    z = jnp.where(big, 1.0 / jnp.maximum(ax, 1e-30), ax)
    z2 = z * z
    c = (0.99997726, -0.33262347, 0.19354346, -0.11643287, 0.05265332, -0.0117212)
    p = c[5]
    for coeff in c[4::-1]:
        p = coeff + z2 * p
    p = z * p
    return jnp.sign(x) * jnp.where(big, 0.5 * math.pi - p, p)


def _subjaxprs(value: Any) -> Iterator[Any]:
    """Jaxprs nested in an equation parameter (``jaxpr``, ``body_jaxpr``, ``branches``)."""
    if hasattr(value, "eqns"):
        yield value
    elif hasattr(getattr(value, "jaxpr", None), "eqns"):
        yield value.jaxpr
    elif isinstance(value, tuple | list):
        for v in value:
            yield from _subjaxprs(v)


def count_primitives(step: Callable[..., Any], model: Any, dt: float) -> dict[str, int]:
    """Transcendental and division primitives in one traced step on scalars."""
    z = jnp.zeros((), jnp.float32)
    traced = jax.make_jaxpr(lambda s, u: step(model, s, u, dt))((z, z, z, z), (z, z))
    return jaxpr_primitives(traced)


def jaxpr_primitives(jaxpr: Any) -> dict[str, int]:
    """``sin``, ``cos``, ``atan`` and ``div`` equations in a closed jaxpr, nested ones included."""
    counts = {"sin": 0, "cos": 0, "atan": 0, "div": 0}

    def walk(jp: Any) -> None:
        for eqn in jp.eqns:
            if eqn.primitive.name in counts:
                counts[eqn.primitive.name] += 1
            for param in eqn.params.values():
                for sub in _subjaxprs(param):
                    walk(sub)

    walk(jaxpr.jaxpr)
    return counts


def _max_err(a: Any, ref: np.ndarray) -> float:
    return float(np.max(np.abs(np.asarray(a, dtype=np.float64) - ref)))


def box_muller(key: Any, shape: tuple[int, ...], dtype: Any) -> Any:
    """Standard normals of ``shape`` from uniform pairs (Box-Muller)."""
    n = math.prod(shape)
    m = (n + 1) // 2
    tiny = float(jnp.finfo(dtype).tiny)
    u = jax.random.uniform(key, (2, m), dtype, minval=tiny, maxval=1.0)
    r = jnp.sqrt(-2.0 * jnp.log(u[0]))
    th = (2.0 * math.pi) * u[1]
    return jnp.concatenate([r * jnp.cos(th), r * jnp.sin(th)])[:n].reshape(shape)


def noise_generators(shape: tuple[int, ...], dtype: Any) -> dict[str, tuple[str, Any, Any]]:
    """Noise variants: name -> (description, jitted ``f(key) -> (H, n_act, K)``, key)."""
    H, n_act, K = shape
    threefry = jax.random.key(0, impl="threefry2x32")
    rbg = jax.random.key(0, impl="rbg")
    unsafe = jax.random.key(0, impl="unsafe_rbg")
    bank = jax.random.normal(jax.random.key(1), (H, n_act, 4 * K), dtype)

    def from_bank(k: Any) -> Any:
        off = jax.random.randint(k, (), 0, 3 * K + 1)
        return jax.lax.dynamic_slice_in_dim(bank, off, K, axis=2)

    def antithetic(k: Any) -> Any:
        half = jax.random.normal(k, (H, n_act, (K + 1) // 2), dtype)
        return jnp.concatenate([half, -half], axis=2)[:, :, :K]

    def normal(k: Any) -> Any:
        return jax.random.normal(k, shape, dtype)

    def uniform(k: Any) -> Any:
        return jax.random.uniform(k, shape, dtype)

    def fused(k: Any) -> Any:
        return noise.normal(k, shape, dtype)

    def bm(k: Any) -> Any:
        return box_muller(k, shape, dtype)

    table = {
        "threefry_normal": (
            "`jax.random.normal`, threefry (the library before issue 13)",
            normal,
            threefry,
        ),
        "fused_normal": (
            "`noise.normal`: the same numbers, the hash written out (the library now)",
            fused,
            threefry,
        ),
        "threefry_uniform": ("`jax.random.uniform`, threefry (no erfinv)", uniform, threefry),
        "threefry_box_muller": ("Box-Muller from threefry uniforms", bm, threefry),
        "threefry_antithetic": ("antithetic: K/2 normals and negatives", antithetic, threefry),
        "rbg_normal": ('`jax.random.normal`, `key(..., impl="rbg")`', normal, rbg),
        "rbg_box_muller": ("Box-Muller from rbg uniforms", bm, rbg),
        "unsafe_rbg_normal": ('`jax.random.normal`, `impl="unsafe_rbg"`', normal, unsafe),
        "bank_offset": ("pre-drawn bank of 4K normals, random offset", from_bank, threefry),
    }
    return {name: (desc, jax.jit(fn), key) for name, (desc, fn, key) in table.items()}


def transcendentals(
    n: int, repeats: int, progress: bool = False
) -> tuple[dict[str, float], dict[str, float]]:
    """Time sin + cos and arctan on ``n`` float32 elements; return the medians [ms] and the
    maximum absolute errors against float64 NumPy.

    sin + cos: XLA's, the library's polynomial ``fastmath.sincos`` and NumPy's, on
    angles uniform in [-pi, pi); arctan: XLA's, this script's ``poly_arctan`` and
    NumPy's, on ``100 x N(0, 2)`` (the smoothed Coulomb friction's ``atan(100 dq)``).
    """
    rng = np.random.default_rng(0)
    ang = rng.uniform(-math.pi, math.pi, n).astype(np.float32)
    vel = (100.0 * rng.normal(0.0, 2.0, n)).astype(np.float32)
    a_j, v_j = jnp.asarray(ang), jnp.asarray(vel)
    fns = {
        "jnp_sincos": jax.jit(lambda a: (jnp.sin(a), jnp.cos(a))),
        "poly_sincos": jax.jit(fastmath.sincos),
        "jnp_arctan": jax.jit(jnp.arctan),
        "poly_arctan": jax.jit(poly_arctan),
    }
    ms = time_round_robin(
        {
            "jnp_sincos": blocking(fns["jnp_sincos"], a_j),
            "poly_sincos": blocking(fns["poly_sincos"], a_j),
            "numpy_sincos": lambda: (np.sin(ang), np.cos(ang)),
            "jnp_arctan": blocking(fns["jnp_arctan"], v_j),
            "poly_arctan": blocking(fns["poly_arctan"], v_j),
            "numpy_arctan": lambda: np.arctan(vel),
        },
        repeats,
        progress,
        "profile: transcendentals",
    )
    a64, v64 = ang.astype(np.float64), vel.astype(np.float64)
    err = {}
    for name in ("jnp_sincos", "poly_sincos"):
        s_, c_ = fns[name](a_j)
        err[name] = max(_max_err(s_, np.sin(a64)), _max_err(c_, np.cos(a64)))
    for name in ("jnp_arctan", "poly_arctan"):
        err[name] = _max_err(fns[name](v_j), np.arctan(v64))
    return ms, err


def primitive_counts(planner: Planner, model: Any) -> dict[str, dict[str, int]]:
    """Primitives of one step of every integrator in the old form (``trig="xla"``,
    ``coulomb=True``), the planner's integrator with its other options."""
    integ, options = planner_integrator(planner)
    fixed = {k: v for k, v in options.items() if k not in integrators.COMMON_OPTIONS}
    old = {"trig": OLD_FORM["trig"], "coulomb": OLD_FORM["coulomb"]}
    return {
        name: count_primitives(
            integrators.get_component_step(name, **(fixed if name == integ else {}), **old),
            model,
            planner.mppi_dt,
        )
        for name in integrators.INTEGRATORS
    }


def experiments(
    *,
    robot: str,
    samples: int,
    horizon: int,
    integrator: str,
    states: np.ndarray,
    repeats: int,
    warmup: int,
    config: str | None = None,
    overrides: Sequence[str] = (),
    progress: bool = True,
) -> dict[str, Any]:
    """Rollout forms, transcendentals and noise generators on one controller's realistic inputs."""
    ctrl = make_controller(robot, samples, horizon, integrator, config, overrides)
    replay, x, _, key = realistic_inputs(ctrl, states, warmup)
    planner: Planner = ctrl.planner
    params = ctrl.params
    dtype = ctrl.state.U.dtype
    model = params.model
    V, _ = jax.jit(planner.sample)(params, key, ctrl.state.U, ctrl.state.bank)
    xs = jax.jit(planner._rollout)(model, x, V)
    call_ms = time_round_robin({"call": replay.call}, repeats, progress, "experiments: call")
    piece_ms = {"call": call_ms["call"]}

    # -- 2. rollout forms: the library's options, one at a time ------------------------
    dt = planner.mppi_dt
    variants = {
        name: (desc, compiled(fn, model, x, V))
        for name, (desc, fn) in rollout_forms(planner, model).items()
    }
    ref = [np.asarray(c) for c in xs]
    rollout_rows: dict[str, dict[str, Any]] = {}
    for name, (desc, fn) in variants.items():
        out = [np.asarray(c) for c in fn(model, x, V)]
        same = not name.startswith("euler")
        diff = (
            max(float(np.nanmax(np.abs(a - b))) for a, b in zip(out, ref, strict=True))
            if same
            else None
        )
        rollout_rows[name] = {"description": desc, "max_abs_diff": diff}
    rollout_min: dict[str, float] = {}
    rollout_cpu: dict[str, float] = {}
    rollout_ms = time_round_robin(
        {k: blocking(fn, model, x, V) for k, (_, fn) in variants.items()},
        repeats,
        progress,
        "profile: rollouts",
        rollout_min,
        rollout_cpu,
    )
    for name, ms in rollout_ms.items():
        rollout_rows[name]["ms"] = ms
        rollout_rows[name]["min_ms"] = rollout_min[name]
        rollout_rows[name]["cpu_ms"] = rollout_cpu[name]
        rollout_rows[name]["cpu_vs_current"] = rollout_cpu[name] / max(rollout_cpu["current"], 1e-9)
        rollout_rows[name]["vs_current"] = ms / rollout_ms["current"]

    # -- 3. transcendental functions on (H * K,) angles ------------------------------------
    n = horizon * samples
    trig_ms, trig_err = transcendentals(n, repeats, progress)
    counts = primitive_counts(planner, model)
    configured = configured_form(planner)

    # -- 4. noise generation -------------------------------------------------------------
    shape = (horizon, len(planner.actuated), samples)
    gens = noise_generators(shape, dtype)
    noise_ms = time_round_robin(
        {name: blocking(fn, k) for name, (_, fn, k) in gens.items()},
        repeats,
        progress,
        "profile: noise",
    )
    noise_rows: dict[str, dict[str, Any]] = {}
    for name, (desc, fn, k) in gens.items():
        z = np.asarray(fn(k), dtype=np.float64)
        noise_rows[name] = {
            "description": desc,
            "ms": noise_ms[name],
            "vs_current": noise_ms[name] / noise_ms["threefry_normal"],
            "share_of_call": noise_ms[name] / piece_ms["call"],
            "mean": float(z.mean()),
            "std": float(z.std()),
        }

    return {
        "samples": samples,
        "horizon": horizon,
        "integrator": integrator,
        "repeats": repeats,
        "call_ms": piece_ms["call"],
        "rollouts": rollout_rows,
        "transcendentals_ms": trig_ms,
        "transcendentals_max_error": trig_err,
        "transcendental_elements": n,
        "primitives_per_step": counts,
        "primitives_configured": count_primitives(planner.step, model, dt),
        "configured": {**configured, "options": planner_integrator(planner)[1]},
        "noise": noise_rows,
    }


def child_env(changes: dict[str, str]) -> dict[str, str]:
    """This process's environment with ``changes`` (``XLA_FLAGS`` appended)."""
    env = dict(os.environ)
    for k, v in changes.items():
        if k == "XLA_FLAGS" and env.get(k):
            env[k] = f"{env[k]} {v}"
        else:
            env[k] = v
    return env


def run_child(args: argparse.Namespace, changes: dict[str, str]) -> dict[str, Any]:
    """One child run of this script (variational + euler at the profile size), parsed."""
    cmd = [
        sys.executable,
        str(BENCHMARK),
        "--robot", args.robot,
        "--samples", str(args.profile_samples),
        "--horizon", str(args.horizon),
        "--integrator", args.profile_integrator,
        "--calls", str(args.env_calls),
        "--warmup", str(args.warmup),
        "--start-time", str(args.start_time),
        "--json", "--no-write", "--no-progress", "--no-profile",
    ]  # fmt: skip
    if args.states:
        cmd += ["--states", args.states]
    if args.config:
        cmd += ["--config", args.config]
    for item in args.override:
        cmd += ["--override", item]
    proc = subprocess.run(
        cmd, env=child_env(changes), capture_output=True, text=True, timeout=900, check=False
    )
    lines = proc.stdout.strip().splitlines()
    if proc.returncode != 0 or not lines:
        err = [ln for ln in proc.stderr.strip().splitlines() if ln.strip()]
        return {"error": err[-1][:300] if err else f"exit status {proc.returncode}"}
    return json.loads(lines[-1])


def env_experiments(args: argparse.Namespace, progress: bool) -> dict[str, Any]:
    """Each of ``args.env_variants`` in ``args.env_rounds`` alternating rounds of child runs."""
    names = list(args.env_variants)
    runs: dict[str, list[dict[str, Any]]] = {n: [] for n in names}
    bar = tqdm(total=len(names) * args.env_rounds, desc="env variants", disable=not progress)
    for r in range(args.env_rounds):
        order = names if r % 2 == 0 else names[::-1]
        for name in order:
            runs[name].append(run_child(args, ENV_VARIANTS[name][1]))
            bar.update(1)
    bar.close()
    out: dict[str, Any] = {}
    integ = args.profile_integrator
    for name in names:
        errors = [r["error"] for r in runs[name] if "error" in r]
        good = [r for r in runs[name] if "rows" in r]
        entry: dict[str, Any] = {"description": ENV_VARIANTS[name][0], "runs": len(good)}
        if errors and not good:
            entry["error"] = errors[0]
            out[name] = entry
            continue

        def stat(rows: list[dict[str, Any]], integ_: str, key: str) -> float:
            return find_row(rows, args.profile_samples, integ_)[key]

        med = statistics.median
        entry.update(
            main_ms=med(stat(r["rows"], integ, "median_ms") for r in good),
            main_p10_ms=med(stat(r["rows"], integ, "p10_ms") for r in good),
            euler_ms=med(stat(r["rows"], BASELINE, "median_ms") for r in good),
            euler_p10_ms=med(stat(r["rows"], BASELINE, "p10_ms") for r in good),
            ratio_to_euler=med(stat(r["rows"], integ, "ratio_to_euler") for r in good),
            main_cpu_ms=med(stat(r["rows"], integ, "cpu_ms") for r in good),
            euler_cpu_ms=med(stat(r["rows"], BASELINE, "cpu_ms") for r in good),
            probe_ms=med(r["load_probe"]["median_ms"] for r in good),
            prng_impl=good[0]["machine"]["prng_impl"],
            xla_flags=good[0]["machine"]["xla_flags"],
        )
        out[name] = entry
    base = out.get("default", {})
    for entry in out.values():
        if "main_ms" in entry and "main_ms" in base:
            entry["speedup_median"] = base["main_ms"] / entry["main_ms"]
            entry["speedup_p10"] = base["main_p10_ms"] / entry["main_p10_ms"]
            entry["euler_speedup_p10"] = base["euler_p10_ms"] / entry["euler_p10_ms"]
            entry["speedup_cpu"] = base["main_cpu_ms"] / max(entry["main_cpu_ms"], 1e-9)
    return {
        "integrator": integ,
        "samples": args.profile_samples,
        "horizon": args.horizon,
        "rounds": args.env_rounds,
        "calls": args.env_calls,
        "variants": out,
    }


def rollout_sentences(roll: dict[str, dict[str, Any]]) -> list[str]:
    """Which rollout form is fastest (Euler rows left out), and the old form against the
    configured one, from the profile's ``rollouts`` rows (wall medians)."""
    cur = roll["current"]
    best = min((k for k in roll if not k.startswith("euler")), key=lambda k: roll[k]["ms"])
    if best == "current":
        lines = [
            f"Of the rollout forms tried, the configured one ({cur['description']}) is the "
            f"fastest: {cur['ms']:.2f} ms."
        ]
    else:
        lines = [
            f"Of the rollout forms tried, {roll[best]['description']} is the fastest: "
            f"{roll[best]['ms']:.2f} ms vs {cur['ms']:.2f} ms for the configured one "
            f"({roll[best]['vs_current']:.2f} x)."
        ]
    if "old" in roll:
        old = roll["old"]
        lines.append(
            f"The library's rollout before the speed-up takes {old['ms']:.2f} ms "
            f"({old['vs_current']:.2f} x the configured one; CPU time "
            f"{old['cpu_vs_current']:.2f} x)."
        )
    return lines


def write_markdown(path: Path, result: dict[str, Any]) -> None:
    """The experiments' summary."""
    m = result["machine"]
    prof = result["experiments"]
    L: list[str] = [
        "# VIMPPI controller: experiments behind the rollout's speed",
        "",
        f"Command: `{result['command']}`",
        "",
        f"Machine: {m['cpu']}, {m['cores']} cores, {m['platform']}; Python {m['python']}, "
        f"JAX {m['jax']} on {m['device']}, NumPy {m['numpy']}. Library: commit {m['library']}. "
        f"Run {result['date']}; load average at start {result['load_average']}. One "
        f"{prof['samples']} x {prof['horizon']} `{prof['integrator']}` call takes "
        f"{prof['call_ms']:.2f} ms (median) in this run.",
        "",
    ]
    L += rollout_sentences(prof["rollouts"])
    L += [
        "",
        "### Rollout forms: the library's options, one at a time (same inputs)",
        "",
        "Each form but the first is `make_rollout(integrators.get_component_step(integrator, "
        "trig=..., coulomb=..., **the config's other options), dt, unroll=...)`: `trig` "
        '`"xla"` (XLA\'s `sin`/`cos`) or `"poly"` (`fastmath`\'s branch-free polynomials), '
        "`coulomb=False` leaves the Coulomb friction's `atan` terms out at trace time (exact "
        "when the model's cf1 = cf2 = 0), `unroll` is `lax.scan`'s unroll factor (the horizon: "
        "no loop). *Current* is the configured `Planner._rollout`; the old form is the library "
        "before the speed-up, and each row after it named *the old form with only* changes "
        "one option of it (`coulomb=False` only where the model has no Coulomb friction). The "
        "difference is the largest over all states of the horizon (float32; `sin`/`cos` "
        "differ at rounding level, which the dynamics amplify along the horizon); Euler rows "
        "are another integrator and have none.",
        "",
        "| rollout | median [ms] | min [ms] | CPU [ms] | vs current (medians) "
        "| vs current (CPU) | max abs difference to current |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in prof["rollouts"].values():
        L.append(
            f"| {row['description']} | {row['ms']:.3f} | {row['min_ms']:.3f} | "
            f"{row['cpu_ms']:.3f} | {row['vs_current']:.2f} | {row['cpu_vs_current']:.2f} | "
            f"{cell(row['max_abs_diff'], '.1e')} |"
        )
    tr, te = prof["transcendentals_ms"], prof["transcendentals_max_error"]
    L += [
        "",
        f"### Transcendental functions ({prof['transcendental_elements']} float32 elements)",
        "",
        "Angles uniform in [-pi, pi), `arctan` arguments 100 x N(0, 2) (the smoothed Coulomb "
        "friction's `atan(100 dq)`); random order, as the samples are.",
        "",
        "| function | ms | max abs error (vs float64 NumPy) |",
        "|---|---|---|",
        f'| `jnp.sin` + `jnp.cos` (XLA; `trig="xla"`) | {tr["jnp_sincos"]:.3f} '
        f"| {te['jnp_sincos']:.1e} |",
        f"| `fastmath.sincos` (the library's branch-free polynomial sin + cos; "
        f'`trig="poly"`) | {tr["poly_sincos"]:.3f} | {te["poly_sincos"]:.1e} |',
        f"| `np.sin` + `np.cos` | {tr['numpy_sincos']:.3f} | - |",
        f"| `jnp.arctan` (XLA; the library's, traced only with `coulomb=True`) "
        f"| {tr['jnp_arctan']:.3f} | {te['jnp_arctan']:.1e} |",
        f"| `poly_arctan`: branch-free polynomial arctan (this script only, not in the library) "
        f"| {tr['poly_arctan']:.3f} | {te['poly_arctan']:.1e} |",
        f"| `np.arctan` | {tr['numpy_arctan']:.3f} | - |",
        "",
        "Primitives in one traced integrator step (per sample; before XLA's CSE, which may merge "
        'or duplicate some across fusions), in the old form (`trig="xla"`, `coulomb=True`) '
        "and, last, the profiled integrator as configured (the polynomial `sin`/`cos` are "
        "multiplications and additions, so they count no `sin`/`cos`):",
        "",
        "| integrator | sin | cos | atan | div |",
        "|---|---|---|---|---|",
    ]
    for name, c in prof["primitives_per_step"].items():
        L.append(f"| `{name}` | {c['sin']} | {c['cos']} | {c['atan']} | {c['div']} |")
    c, conf = prof["primitives_configured"], prof["configured"]
    opts = form_text(conf["trig"], conf["coulomb"], conf["unroll"])
    L.append(
        f"| `{prof['integrator']}` as configured ({opts}) "
        f"| {c['sin']} | {c['cos']} | {c['atan']} | {c['div']} |"
    )
    L += [
        "",
        f"### Noise generation ({prof['horizon']} x n_actuated x {prof['samples']} normals)",
        "",
        "| generator | ms | vs current | share of the call | mean | std |",
        "|---|---|---|---|---|---|",
    ]
    for row in prof["noise"].values():
        L.append(
            f"| {row['description']} | {row['ms']:.3f} | {row['vs_current']:.2f} | "
            f"{100 * row['share_of_call']:.0f} % | {row['mean']:+.3f} | {row['std']:.3f} |"
        )
    return L

    env = result.get("env")
    if env:
        L += _env_markdown(env)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(L) + "\n")


def _env_markdown(env: dict[str, Any]) -> list[str]:
    integ = env["integrator"]
    L = [
        "",
        f"### XLA and JAX settings (child processes, {env['samples']} x {env['horizon']})",
        "",
        f"Each setting runs this script in a child process (`--no-profile`: `{integ}` and "
        f"`euler` alternating call by call, {env['calls']} timed calls each), "
        f"{env['rounds']} times in alternating order; medians over those runs. Child processes "
        "run at different times and the load changes between them, so the wall-time speed-ups "
        "compare the p10 latency (the calls least disturbed by other work) and the median "
        "with `default` and carry the load's noise; the CPU-time speed-up is steadier but "
        "cannot show a gain from more threads (it counts all of them); the ratio to `euler` is "
        "paired within each child.",
        "",
        f"| setting | `{integ}` median [ms] | `{integ}` p10 [ms] | `{integ}` CPU [ms] "
        f"| `euler` p10 [ms] | `euler` CPU [ms] | ratio to euler | speed-up `{integ}` (p10) "
        "| speed-up (median) | speed-up (CPU) | load probe [ms] | runs |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for entry in env["variants"].values():
        if "error" in entry:
            L.append(f"| {entry['description']} | failed: `{entry['error']}` |||||||||| 0 |")
            continue
        L.append(
            f"| {entry['description']} | {entry['main_ms']:.2f} | {entry['main_p10_ms']:.2f} | "
            f"{entry['main_cpu_ms']:.2f} | {entry['euler_p10_ms']:.2f} | "
            f"{entry['euler_cpu_ms']:.2f} | {entry['ratio_to_euler']:.2f} | "
            f"{cell(entry.get('speedup_p10'))} | {cell(entry.get('speedup_median'))} | "
            f"{cell(entry.get('speedup_cpu'))} | {entry['probe_ms']:.2f} | {entry['runs']} |"
        )
    return L


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--robot", default="pendubot", help="pendubot | acrobot")
    parser.add_argument("--samples", type=int, default=4096, help="K")
    parser.add_argument("--horizon", type=int, default=20, help="H")
    parser.add_argument("--integrator", default="variational")
    parser.add_argument("--repeats", type=int, default=40, help="repeats per piece")
    parser.add_argument("--warmup", type=int, default=20, help="replayed calls before timing")
    parser.add_argument("--states", default=None, help="trajectory CSV to replay")
    parser.add_argument("--start-time", type=float, default=0.0, help="replay from this time [s]")
    parser.add_argument("--config", default=None, help="config file or name (default: robot's)")
    parser.add_argument(
        "--override", action="append", default=[], metavar="KEY=VALUE", help="config override"
    )
    parser.add_argument("--no-env", action="store_true", help="skip the child-process settings")
    parser.add_argument(
        "--env-variants", nargs="+", default=list(ENV_VARIANTS), choices=list(ENV_VARIANTS)
    )
    parser.add_argument("--env-rounds", type=int, default=3, help="child runs per setting")
    parser.add_argument("--env-calls", type=int, default=60, help="timed calls per child")
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument("--out", default=DEFAULT_OUT, help="Markdown summary")
    parser.add_argument("--force", action="store_true", help="overwrite an existing --out")
    parser.add_argument("--no-write", action="store_true", help="write no Markdown")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    args = parser.parse_args(argv)
    for name in ("samples", "horizon", "repeats", "env_rounds", "env_calls"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} must be positive, got {getattr(args, name)}")
    try:
        integrators.check_integrator(args.integrator)
    except ValueError as err:
        parser.error(str(err))
    # the child runs of the environment settings use these names
    args.profile_samples, args.profile_integrator = args.samples, args.integrator
    if not args.no_write and Path(args.out).exists() and not args.force:
        parser.error(
            f"{args.out} exists: pass --force to overwrite it, or --out PATH, or --no-write"
        )
    return args


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    with exit_on_input_error("controller_experiments.py"):
        return run(args, argv)


def run(args: argparse.Namespace, argv: Sequence[str] | None) -> int:
    """Measure, write and print what ``args`` ask for (``main`` after parsing)."""
    progress = not args.no_progress
    states, _ = load_states(args.robot, args.states, args.start_time, REFERENCE_DIR)
    result: dict[str, Any] = {
        "command": "python scripts/controller_experiments.py "
        + shlex.join(list(argv) if argv is not None else sys.argv[1:]),
        "machine": machine(REPO),
        "load_average": [round(v, 2) for v in os.getloadavg()],
        "date": dt_.datetime.now(dt_.timezone.utc).isoformat(timespec="seconds"),
        "experiments": experiments(
            robot=args.robot,
            samples=args.samples,
            horizon=args.horizon,
            integrator=args.integrator,
            states=states,
            repeats=args.repeats,
            warmup=args.warmup,
            config=args.config,
            overrides=args.override,
            progress=progress,
        ),
        "env": None if args.no_env else env_experiments(args, progress),
    }
    if not args.no_write:
        write_markdown(Path(args.out), result)
        print(f"wrote {args.out}")
    if args.json:
        print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
