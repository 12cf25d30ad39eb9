"""Cost of the AR-EAPO actors: one NumPy call, one jitted JAX call, a batch of states.

    python scripts/benchmark_ar_eapo_policy.py --policy ../shared/models/ar_eapo/pendubot \
        --robot pendubot [--batch 4096] [--repeats 7] [--out results/ar_eapo_policy_cost.json]

Prints medians over ``--repeats`` timing rounds; the baseline is the same network
in torch float32 on one state (what the upstream controller's ``predict`` runs,
without its SB3 overhead), so the ratios compare like with like in one run.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np


def _median_us(fn, number: int, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return float(np.median(times) * 1e6)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", required=True, help="policy folder or model.zip")
    parser.add_argument("--robot", default="pendubot", choices=("pendubot", "acrobot"))
    parser.add_argument("--vmax", type=float, default=30.0, help="velocity scale [rad/s]")
    parser.add_argument("--batch", type=int, default=4096, help="states per batched JAX call")
    parser.add_argument("--repeats", type=int, default=7, help="timing rounds (median)")
    parser.add_argument("--float64", action="store_true", help="JAX in float64 (default float32)")
    parser.add_argument("--out", type=Path, help="write the numbers as JSON here")
    parser.add_argument("--force", action="store_true", help="overwrite --out")
    args = parser.parse_args(argv)
    if args.out is not None and args.out.exists() and not args.force:
        parser.error(f"{args.out} exists: pass --force to overwrite it, or choose another --out")

    import jax

    if args.float64:
        jax.config.update("jax_enable_x64", True)
    import jax.numpy as jnp
    import torch

    from ar_eapo_policy.policy import ArEapoPolicy, jax_actor_action
    from vimppi_controller.errors import exit_on_input_error

    with exit_on_input_error(parser.prog):  # a missing or unreadable policy: one line
        policy = ArEapoPolicy.from_path(args.policy, args.robot, vmax=args.vmax)
    rng = np.random.default_rng(0)
    x = np.array([3.0, 0.1, 1.0, -2.0])
    xs = rng.uniform(-10.0, 10.0, (args.batch, 4))

    # baseline: torch float32, one state (the upstream arithmetic)
    layers = [
        (
            torch.from_numpy(np.ascontiguousarray(w.T, dtype=np.float32)),
            torch.from_numpy(b.astype(np.float32)),
        )
        for w, b in zip(policy.loaded.actor.weights, policy.loaded.actor.biases, strict=True)
    ]
    obs = policy.observation(x)[None]

    def torch_call() -> float:
        with torch.no_grad():
            h = torch.as_tensor(obs).float()
            for i, (w, b) in enumerate(layers):
                h = torch.nn.functional.linear(h, w, b)
                h = torch.relu(h) if i < len(layers) - 1 else torch.tanh(h)
            return float(h[0, 0])

    numpy_us = _median_us(lambda: policy(x), 2000, args.repeats)
    torch_us = _median_us(torch_call, 2000, args.repeats)

    dtype = jnp.float64 if args.float64 else jnp.float32
    params = policy.jax_params(dtype)
    act = jax.jit(jax_actor_action)
    x1 = jnp.asarray(x, dtype)
    xb = jnp.asarray(xs, dtype)
    act(params, x1).block_until_ready()
    act(params, xb).block_until_ready()
    jax_single_us = _median_us(lambda: act(params, x1).block_until_ready(), 2000, args.repeats)
    jax_batch_us = _median_us(lambda: act(params, xb).block_until_ready(), 20, args.repeats)
    numpy_batch_us = _median_us(lambda: policy(xs), 20, args.repeats)

    result = {
        "policy": str(policy.path),
        "robot": args.robot,
        "jax_dtype": str(np.dtype(dtype)),
        "batch": args.batch,
        "numpy_single_us": numpy_us,
        "torch_f32_single_us": torch_us,
        "jax_jit_single_us": jax_single_us,
        "jax_jit_batch_ms": jax_batch_us / 1e3,
        "numpy_batch_ms": numpy_batch_us / 1e3,
        "jax_batch_us_per_state": jax_batch_us / args.batch,
    }
    print(f"NumPy policy, one state:        {numpy_us:8.1f} us (median)")
    ratio = numpy_us / torch_us
    print(f"torch f32 net, one state:       {torch_us:8.1f} us  (NumPy / torch {ratio:.2f})")
    print(f"JAX jitted, one state:          {jax_single_us:8.1f} us")
    print(f"JAX jitted, {args.batch} states:      {jax_batch_us / 1e3:8.2f} ms "
          f"({jax_batch_us / args.batch:.2f} us/state)")  # fmt: skip
    print(f"NumPy batched, {args.batch} states:   {numpy_batch_us / 1e3:8.2f} ms")
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
