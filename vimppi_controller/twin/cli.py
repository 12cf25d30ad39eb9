"""The hardware protocols' command-line options, shared by the leaderboard and simulate scripts."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

from vimppi_controller.errors import UsageError
from vimppi_controller.twin.protocols import PROTOCOLS, HardwareProtocol, parse_twin_overrides

#: ``--protocol`` values that run on the twin.
HARDWARE_PROTOCOLS = PROTOCOLS


def add_twin_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--twin``, ``--twin-plant``, ``--twin-set``, ``--twin-draws``, ``--period``,
    ``--latency``."""
    group = parser.add_argument_group(
        "hardware protocols on the twin (--protocol icra2025_hardware | iros2024_hardware)"
    )
    group.add_argument(
        "--twin",
        default=None,
        help="the twin: a YAML file or a shipped name ({robot} is replaced); default the "
        "robot's calibrated twin, configs/twin/<robot>.yaml",
    )
    group.add_argument(
        "--twin-plant",
        default=None,
        metavar="MODEL_PARAMETERS_YML",
        help="replace the twin's rigid-body model by an official model_parameters.yml "
        "(e.g. model_3.0), keeping its actuation and sensing",
    )
    group.add_argument(
        "--twin-set",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="set a twin value (plant.cf1=0, actuation.lag=0, sensing.velocity=exact, "
        "timing.comm_time=0 ...); repeatable",
    )
    group.add_argument(
        "--twin-draws",
        action="store_true",
        help="each run on a draw from the twin's fitted uncertainty, seeded by the run's seed",
    )
    group.add_argument(
        "--period",
        type=float,
        default=None,
        help="the controllers' period [s]; default each controller's own (an entry's dt, "
        "VIMPPI's controller_dt, 2 ms for AR-EAPO)",
    )
    group.add_argument(
        "--latency",
        default="measured",
        help="computation time charged per call: 'measured' (default: the wall time of "
        "each call on this machine) or seconds",
    )


def hardware_protocols(args: argparse.Namespace, robots: Sequence[str]) -> dict[str, Any] | None:
    """robot -> the protocol the options describe, or ``None`` for a simulation protocol."""
    from vimppi_controller.twin.protocols import protocol_for

    given = args.twin or args.twin_plant or args.twin_set or args.twin_draws or args.period
    if args.protocol not in HARDWARE_PROTOCOLS:
        if given or args.latency != "measured":
            raise UsageError(
                "--twin, --twin-plant, --twin-set, --twin-draws, --period and --latency apply "
                f"to --protocol {' | '.join(HARDWARE_PROTOCOLS)} only"
            )
        return None
    latency = parse_latency(args.latency)
    if args.period is not None and not args.period > 0:
        raise UsageError(f"--period must be a positive number of seconds, got {args.period}")
    overrides = parse_twin_overrides(args.twin_set)
    out: dict[str, HardwareProtocol] = {}
    for robot in robots:
        out[robot] = protocol_for(
            args.protocol,
            robot,
            twin=args.twin,
            plant=args.twin_plant,
            overrides=overrides,
            period=args.period,
            latency=latency,
            draw_per_seed=args.twin_draws,
        )
    return out


def parse_latency(text: str) -> float | None:
    """``measured`` -> ``None``; a number of seconds -> that number."""
    if str(text).strip().lower() == "measured":
        return None
    try:
        value = float(text)
    except ValueError:
        raise UsageError(f"--latency must be 'measured' or seconds, got {text!r}") from None
    if not value >= 0:
        raise UsageError(f"--latency must be >= 0 seconds, got {text!r}")
    return value
