"""Run one simulation-stage episode of a registered controller and save it.

    python scripts/simulate.py --robot pendubot --controller zero --seed 0 --t-final 60 --out run
    python scripts/simulate.py --robot acrobot --controller vimppi --samples 1024 --out runs/vi
    python scripts/simulate.py --robot pendubot --controller ar-eapo --no-perturbation --gif --out r

The controller comes from ``vimppi_controller.registry.make_controller`` and runs
inside the perturbation wrapper (15 resets of 0.2 s, the schedule of
``np.random.seed(seed)``) on the RK4 plant (dt 0.002 s, limits [6, 6] Nm).
Writes into ``--out``: ``sim_swingup.csv`` (official format), ``scores.json``
(``uptime_s``, ``n_swingups``, ``realai_score``, the extras, robot, controller,
seed, t_final, wall time, controller latencies, disturbance intervals),
``timeseries.png``, with ``--gif`` ``sim_video.gif``, and whatever
``controller.save(out)`` writes (e.g. the resolved config). An existing run in
``--out`` is refused unless ``--force``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

if (Path(__file__).resolve().parents[1] / "vimppi_controller").is_dir():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # a checkout: its sources

import matplotlib

matplotlib.use("Agg")

from vimppi_controller import model as m
from vimppi_controller import registry
from vimppi_controller.errors import exit_on_input_error
from vimppi_controller.harness.episode import existing_run_files, run_episode, save_run
from vimppi_controller.twin import cli as twin_cli


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--robot", default="pendubot", help="pendubot | acrobot")
    parser.add_argument(
        "--controller",
        default="zero",
        help=f"registered controller: {', '.join(sorted(registry.CONTROLLERS))}",
    )
    parser.add_argument("--seed", type=int, default=0, help="perturbation (and controller) seed")
    parser.add_argument(
        "--t-final",
        type=float,
        default=None,
        help="run length [s] (default 60; the hardware protocols' own: 60 / 10)",
    )
    parser.add_argument("--out", required=True, help="output directory of the run")
    parser.add_argument("--force", action="store_true", help="overwrite an existing run in --out")
    parser.add_argument("--config", default=None, help="controller YAML config")
    parser.add_argument("--policy", default=None, help="AR-EAPO policy (model.zip or folder)")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="config override, repeatable (e.g. --set lambda=25.0)",
    )
    parser.add_argument("--samples", type=int, default=None, help="override: samples=N")
    parser.add_argument("--horizon", type=int, default=None, help="override: horizon=N")
    parser.add_argument("--integrator", default=None, help="override: integrator=NAME")
    parser.add_argument(
        "--no-perturbation", action="store_true", help="plain simulation from rest, no resets"
    )
    parser.add_argument("--gif", action="store_true", help="also write sim_video.gif (slow)")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    parser.add_argument(
        "--protocol",
        default="simulation_v3",
        choices=["simulation_v3", *twin_cli.HARDWARE_PROTOCOLS],
        help="simulation_v3 (default), or a hardware stage on the calibrated twin of the real "
        "robot (icra2025_hardware: 60 s, 10 resets of 1 s; iros2024_hardware: 10 s, pulses)",
    )
    twin_cli.add_twin_arguments(parser)
    return parser


def overrides_from(args: argparse.Namespace) -> list[str]:
    """``--set`` items plus the convenience flags, as ``key=value`` strings."""
    out = list(args.set)
    for item in out:
        if "=" not in item:
            raise ValueError(f"--set expects KEY=VALUE, got {item!r}")
    if args.samples is not None:
        out.append(f"samples={args.samples}")
    if args.horizon is not None:
        out.append(f"horizon={args.horizon}")
    if args.integrator is not None:
        out.append(f"integrator={args.integrator}")
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the command line ``argv``; bad input exits with status 2 and one line."""
    parser = build_parser()
    args = parser.parse_args(argv)
    with exit_on_input_error(parser.prog):
        return _run(parser, args)


def _run(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    try:
        m.check_robot(args.robot)
        registry.check_controller(args.controller)
        overrides = overrides_from(args)
    except ValueError as e:
        parser.error(str(e))
    protocols = twin_cli.hardware_protocols(args, [args.robot])
    protocol = None if protocols is None else protocols[args.robot]
    if protocol is not None and args.no_perturbation:
        parser.error("--no-perturbation applies to --protocol simulation_v3 only")
    t_final = (
        args.t_final
        if args.t_final is not None
        else (protocol.t_final if protocol is not None else 60.0)
    )
    if not t_final > 0:
        parser.error(f"--t-final must be positive, got {t_final}")
    out = Path(args.out)
    present = existing_run_files(out)
    if present and not args.force:
        parser.error(
            f"{out} already holds a run ({', '.join(p.name for p in present)}): "
            "pass --force to overwrite it, or choose another --out"
        )

    controller = registry.make_controller(
        args.controller,
        args.robot,
        config=args.config,
        overrides=overrides,
        policy=args.policy,
        seed=args.seed,
    )
    result = run_episode(
        controller,
        args.robot,
        seed=args.seed,
        t_final=t_final,
        perturbed=not args.no_perturbation,
        progress=not args.no_progress,
        **({} if protocol is None else {"protocol": protocol}),
    )
    extra = {
        "controller": args.controller,
        "config": args.config,
        "policy": args.policy,
        "overrides": overrides,
    }
    written = save_run(result, out, extra=extra, gif=args.gif, force=args.force)
    controller.save(out)
    s = result.scores
    summary = {
        "uptime_s": round(s["uptime_s"], 3),
        "n_swingups": s["n_swingups"],
        "realai_score": round(s["realai_score"], 4),
        "wall_s": round(result.wall_s, 2),
        "out": str(out),
        "files": sorted(p.name for p in written.values()),
    }
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
