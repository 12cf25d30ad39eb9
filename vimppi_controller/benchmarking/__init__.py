"""The benchmarks' library code; the scripts under ``scripts/benchmark_*.py`` are their
command lines.

* ``benchmarking.timing``: the controller benchmarks' timing machinery (the machine, the
  replayed states, calls interleaved with a baseline checkout's, the load probe, the
  profile of one call), shared by ``benchmark_controller.py`` and ``benchmark_deadline.py``;
* ``benchmarking.controller_report``: what ``benchmark_controller.py`` reports from those
  timings (targets, stored upstream references, the Markdown summary);
* ``benchmarking.integrators``: the rollout integrators' speed and accuracy
  (``benchmark_integrators.py``): rollouts, the float64 reference, the verdict, the summary.

The timing machinery's names are re-exported here (``from vimppi_controller.benchmarking
import load_states`` keeps working, as before the package was split).
"""

from vimppi_controller.benchmarking.timing import (
    BASELINE,
    CALL_DT,
    Replay,
    Worker,
    baseline_checkout,
    blocking,
    cell,
    describe_baseline,
    find_row,
    library_version,
    load_average,
    load_probe,
    load_states,
    machine,
    make_controller,
    measure,
    parse_variants,
    profile,
    realistic_inputs,
    reference_states,
    summarize,
    synthetic_states,
    time_round_robin,
    worker_script,
)

__all__ = [
    "BASELINE",
    "CALL_DT",
    "Replay",
    "Worker",
    "baseline_checkout",
    "blocking",
    "cell",
    "describe_baseline",
    "find_row",
    "library_version",
    "load_average",
    "load_probe",
    "load_states",
    "machine",
    "make_controller",
    "measure",
    "parse_variants",
    "profile",
    "realistic_inputs",
    "reference_states",
    "summarize",
    "synthetic_states",
    "time_round_robin",
    "worker_script",
]
