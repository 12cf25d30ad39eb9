"""Calibrate the real robot's twin on the IROS 2024 records and report held-out prediction.

    python scripts/calibrate_twin.py --robot both --force
    python scripts/calibrate_twin.py --robot pendubot --quick --out /tmp/twin --config-dir /tmp/twin

Fits friction, motor inertia and the torque timing to the organisers' logs
(``../shared/reference/real_hardware/iros2024``, read in place), on experiments 01-06 of
AR-EAPO and MC-PILCO, and reports the open-loop prediction error on experiments 07-10.
Writes ``configs/twin/<robot>.yaml`` (the twin) and ``results/twin/<robot>/``
(``summary.md``, ``summary.json``, ``command.txt`` and the plots). Existing outputs are
refused unless ``--force``. The fit uses the logs only: never scores or uptimes.

The experiment is ``vimppi_controller.twin.calibration``, its report (tables, summary,
plots) ``vimppi_controller.twin.calibration_report``; this script is the command line.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import shlex
import sys
import time
from pathlib import Path

if (Path(__file__).resolve().parents[1] / "vimppi_controller").is_dir():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # a checkout: its sources

import matplotlib

matplotlib.use("Agg")

from vimppi_controller.twin import calibration as cal
from vimppi_controller.twin import records as rec
from vimppi_controller.twin.calibration_report import (
    analyses,
    jsonable,
    plot_errors,
    plot_residuals,
    plot_standstill,
    plot_torque,
    write_summary,
    yaml_source,
)

ROOT = Path(__file__).resolve().parents[1]
OUTPUTS = ("summary.md", "summary.json", "command.txt", "prediction_error.png",
           "residuals.png", "torque_response.png", "standstill_velocity.png")  # fmt: skip


def runs(text: str) -> tuple[int, ...]:
    """``1-6`` or ``1,3,5`` -> experiment numbers."""
    out: list[int] = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return tuple(out)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--robot", default="both", choices=("pendubot", "acrobot", "both"))
    p.add_argument("--fit-runs", type=runs, default=(1, 2, 3, 4, 5, 6), help="default 1-6")
    p.add_argument("--holdout-runs", type=runs, default=(7, 8, 9, 10), help="default 7-10")
    p.add_argument("--records", default=None, help="the real_hardware folder (default: shared)")
    p.add_argument("--out", default=str(ROOT / "results" / "twin"), help="report folder")
    p.add_argument("--config-dir", default=str(ROOT / "configs" / "twin"), help="twin YAMLs")
    p.add_argument("--max-nfev", type=int, default=25, help="Jacobian evaluations per fit")
    p.add_argument("--no-per-run", action="store_true", help="skip the per-run spread")
    p.add_argument("--quick", action="store_true", help="a smoke run: 1/4 windows, no variants")
    p.add_argument("--force", action="store_true", help="overwrite existing outputs")
    return p


T0 = time.time()


def log(line: str) -> None:
    """Progress on stderr, with the seconds since the start."""
    print(f"[{time.time() - T0:7.1f} s] {line}", file=sys.stderr, flush=True)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    robots = ("pendubot", "acrobot") if args.robot == "both" else (args.robot,)
    command = "python scripts/calibrate_twin.py " + " ".join(
        shlex.quote(a) for a in (argv or sys.argv[1:])
    )
    out_root, cfg_dir = Path(args.out), Path(args.config_dir)
    for robot in robots:
        taken = [
            p
            for p in [cfg_dir / f"{robot}.yaml", *(out_root / robot / f for f in OUTPUTS)]
            if p.exists()
        ]
        if taken and not args.force:
            print(
                f"outputs exist ({', '.join(map(str, taken[:3]))} ...): "
                "pass --force to replace them",
                file=sys.stderr,
            )
            return 2
    rec.records_dir(args.records)  # a clear error when the records are absent
    for robot in robots:
        settings = cal.Settings(
            robot=robot, fit_runs=args.fit_runs, holdout_runs=args.holdout_runs,
            max_nfev=4 if args.quick else args.max_nfev,
            per_run=not (args.no_per_run or args.quick),
            variants=() if args.quick else cal.Settings().variants, two_path=not args.quick,
            regimes=not args.quick,
            stride_scale=4 if args.quick else 1, records_root=args.records,
        )  # fmt: skip
        result = cal.calibrate(settings, log)
        extra = analyses(robot, result, args.records, log)
        twin = result["twin"]
        twin = dataclasses.replace(twin, source=yaml_source(robot, result, settings, command))
        out = out_root / robot
        out.mkdir(parents=True, exist_ok=True)
        twin.save(cfg_dir / f"{robot}.yaml", force=args.force)
        write_summary(robot, {**result, "twin": twin}, extra, command, out)
        (out / "summary.json").write_text(
            json.dumps(jsonable({**result, "twin": twin}, extra), indent=1)
        )
        (out / "command.txt").write_text(command + "\n")
        plot_errors(result["errors"], out / "prediction_error.png")
        plot_residuals(result["errors"], out / "residuals.png")
        if result["holdout_records"].get("ar_eapo"):
            plot_torque(result["holdout_records"]["ar_eapo"][0], twin, out / "torque_response.png")
        if extra["standstill"]:
            plot_standstill(extra["standstill"], out / "standstill_velocity.png")
        log(f"{robot}: wrote {cfg_dir / f'{robot}.yaml'} and {out}/")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
