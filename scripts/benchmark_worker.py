"""One controller in a child process, timed call by call for ``benchmark_controller.py``.

    PYTHONPATH=/path/to/other/checkout python scripts/benchmark_worker.py \
        --robot pendubot --samples 4096 --horizon 20 --integrator variational

The benchmark starts this script to time another version of the library (a
baseline checkout, ``--baseline``) in the same run, call by call interleaved
with its own controllers. The script imports ``vimppi_controller`` from
wherever ``sys.path`` finds it first (the parent puts the baseline's root on
``PYTHONPATH``) and uses only the API every version since commit 8a2b697 has:
``build_vimppi(robot, "vimppi", config=..., overrides=...)``, ``init()``,
``get_control_output(x, t)``, ``compile_s``, ``n_detections``, ``n_invalid``.

Protocol, one JSON object per line: after ``init()`` the worker prints
``{"ready": true, "compile_s": ..., "library": <package path>, "cpus": [...]}``
(the CPUs it may run on); then for each
request ``{"x": [4 floats], "t": float}`` on stdin it times one
``get_control_output(x, t)`` and prints ``{"wall": s, "cpu": s}`` (``cpu``:
process CPU time, all threads); ``{"stats": true}`` answers the detection and
rejected-plan counts; end of input ends it.

``--cpu N`` confines the process to CPU ``N`` before it imports anything that
starts threads (so XLA sizes its pool to that one CPU), as ``taskset -c N``
would.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Sequence


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", default="pendubot")
    parser.add_argument("--samples", type=int, required=True)
    parser.add_argument("--horizon", type=int, required=True)
    parser.add_argument("--integrator", required=True)
    parser.add_argument("--config", default=None)
    parser.add_argument("--override", action="append", default=[], help="key=value")
    parser.add_argument("--cpu", type=int, default=None, help="run on this CPU only")
    args = parser.parse_args(argv)
    if args.cpu is not None:
        os.sched_setaffinity(0, {args.cpu})  # one thread so far: the whole process moves

    import numpy as np

    import vimppi_controller
    from vimppi_controller.controller import build_vimppi

    extra = [
        f"samples={args.samples}", f"horizon={args.horizon}", f"integrator={args.integrator}",
        *args.override,
    ]  # fmt: skip
    controller = build_vimppi(args.robot, "vimppi", config=args.config, overrides=extra)
    controller.init()
    out = sys.stdout
    ready = {"ready": True, "compile_s": controller.compile_s}
    ready["library"] = str(vimppi_controller.__file__)
    ready["cpus"] = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    print(json.dumps(ready), file=out, flush=True)
    for line in sys.stdin:
        request = json.loads(line)
        if request.get("stats"):
            counts = {"detections": controller.n_detections, "invalid": controller.n_invalid}
            print(json.dumps(counts), file=out, flush=True)
            continue
        x = np.asarray(request["x"], dtype=float)
        c0 = time.process_time()
        start = time.perf_counter()
        controller.get_control_output(x, float(request["t"]))
        wall = time.perf_counter() - start
        cpu = time.process_time() - c0
        print(json.dumps({"wall": wall, "cpu": cpu}), file=out, flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
