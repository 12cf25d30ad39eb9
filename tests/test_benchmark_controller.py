"""The controller benchmark script: JSON shape, Markdown, refusal, grid, and its helpers.

Tiny settings keep it fast; no timing assertions (speed is measured by the script).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
from pathlib import Path

import jax
import numpy as np
import pytest
from conftest import load_script, shared_file

from vimppi_controller import compile_cache
from vimppi_controller.benchmarking import controller_report as report
from vimppi_controller.benchmarking import timing as bm
from vimppi_controller.errors import UsageError

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "benchmark_controller.py"


bench = load_script(SCRIPT)

TINY = [
    "--samples", "64", "--horizon", "5", "--calls", "6", "--warmup", "2", "--rounds", "2",
    "--no-progress", "--json",
]  # fmt: skip


def _run(argv: list[str]) -> dict:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert bench.main(argv) == 0
    return json.loads(buf.getvalue().strip().splitlines()[-1])


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    out = tmp_path_factory.mktemp("bench") / "benchmark_controller.md"
    return _run([*TINY, "--out", str(out)]), out


def test_json_shape(run: tuple[dict, Path]) -> None:
    result, _ = run
    for key in ("samples", "horizon", "integrator", "median_ms", "p99_ms", "hz"):
        assert key in result
    assert (result["samples"], result["horizon"], result["integrator"]) == (64, 5, "variational")
    assert {"rows", "machine", "jax_version", "load_average", "targets", "settings"} <= set(result)
    assert result["jax_version"] == jax.__version__
    assert result["machine"]["cores"] >= 1 and result["machine"]["cpu"]
    # the thread count XLA compiled for is part of the machine (it sets how loops split)
    assert result["machine"]["xla_cpu_threads"] == compile_cache.xla_cpu_threads()
    rows = result["rows"]
    assert [(r["samples"], r["integrator"]) for r in rows] == [(64, "euler"), (64, "variational")]
    assert all(r["code"] == "current" and r["variant"] is None for r in rows)
    for r in rows:
        assert r["horizon"] == 5 and r["calls"] == 6
        assert 0 < r["min_ms"] <= r["p10_ms"] <= r["median_ms"] <= r["p99_ms"] <= r["max_ms"]
        assert r["hz"] == pytest.approx(1000.0 / r["median_ms"])
        assert math.isfinite(r["ratio_to_euler"]) and r["ratio_to_euler"] > 0
        assert r["ratio_p25"] <= r["ratio_to_euler"] <= r["ratio_p75"]
        assert r["cpu_ms"] > 0 and r["cpu_hz"] == pytest.approx(1000.0 / r["cpu_ms"])
        assert r["cpu_ratio_to_euler"] > 0
        assert len(r["round_medians_ms"]) == 2
        # t advances by 0.002 s per call: no call gap, no rejected plan
        assert r["detections"] == 0 and r["invalid_plans"] == 0
    assert rows[0]["ratio_to_euler"] == 1.0
    assert result["median_ms"] == rows[1]["median_ms"]
    # 64 x 5 is none of the target sizes
    assert all(t["met"] is None for t in result["targets"])
    assert result["profile"] is None and "env" not in result
    assert result["settings"]["baseline"] is None
    assert [r["ms"] for r in result["upstream_references"]] == [91.0, 51.5, 13.8]
    assert result["settings"]["calls"] == 6 and result["settings"]["per_round"] == 3


def test_markdown_written(run: tuple[dict, Path]) -> None:
    text = run[1].read_text()
    assert text.startswith("# VIMPPI controller: latency of `get_control_output`")
    assert "| 64 | 5 | `euler` |" in text and "| 64 | 5 | `variational` |" in text
    for phrase in (
        "load average at start", "JAX", "NumPy", "cores", "1-min load average", "## Targets",
        "CPU [ms]", "idle-machine estimate",
    ):  # fmt: skip
        assert phrase in text
    assert "not measured" in text
    assert report.upstream_sentence() in text and "x faster" not in text
    assert "## Profile" not in text


def test_refuses_to_overwrite(run: tuple[dict, Path]) -> None:
    out = run[1]
    before = out.read_text()
    with pytest.raises(SystemExit) as exc:
        bench.main([*TINY, "--out", str(out)])
    assert exc.value.code == 2
    assert out.read_text() == before


def test_all_grid_and_bad_arguments() -> None:
    args = bench.parse_args(["--all", "--no-write"])
    configs = bench.grid(args)
    assert len(configs) == 10 and args.do_profile
    assert [k for k, _ in configs] == [4096] * 5 + [1024] * 5
    assert configs[0] == (4096, "euler") and configs[5] == (1024, "euler")
    assert {n for _, n in configs} == set(bench.GRID_INTEGRATORS)
    assert not bench.parse_args(["--all", "--no-profile", "--no-write"]).do_profile
    assert args.rounds == args.calls  # default: controllers alternate call by call
    with pytest.raises(SystemExit):
        bench.parse_args(["--integrator", "leapfrog", "--no-write"])
    with pytest.raises(SystemExit):
        bench.parse_args(["--calls", "0", "--no-write"])


def _row(samples: int, integ: str, median: float, ratio: float | None) -> dict:
    return {
        "samples": samples,
        "horizon": 20,
        "integrator": integ,
        "median_ms": median,
        "hz": 1000.0 / median,
        "ratio_to_euler": ratio,
    }


def test_cpu_time_is_an_idle_estimate_only_on_one_thread() -> None:
    one = {**_row(4096, "variational", 6.0, 1.0), "cpu_ms": 6.3, "cpu_hz": 1000 / 6.3}
    two = {**_row(4096, "variational", 6.0, 1.0), "cpu_ms": 10.5, "cpu_hz": 1000 / 10.5}
    assert report.cpu_parallelism([one]) == pytest.approx(1.05)
    assert report.cpu_parallelism([two]) == pytest.approx(1.75)
    rate = ">= 600 Hz at 4096 x 20, variational rollouts"
    assert {t["target"]: t.get("idle_estimate") for t in report.targets([one])}[rate] == "158.7 Hz"
    assert {t["target"]: t.get("idle_estimate") for t in report.targets([two])}[rate] is None
    assert "more than one thread" in report.cpu_sentence(1.75)
    assert "one thread" in report.cpu_sentence(1.0) and "idle machine" in report.cpu_sentence(1.0)
    busy = report.load_sentence({"load_average": [5.0], "load_average_end": [1.0]}, {"cores": 2})
    calm = report.load_sentence({"load_average": [0.5], "load_average_end": [1.0]}, {"cores": 2})
    assert "exceeded the 2 cores" in busy and "upper bounds" in busy
    assert "stayed within the 2 cores" in calm


def test_targets() -> None:
    rows = [
        _row(4096, "euler", 5.0, 1.0),
        {**_row(4096, "variational", 1.5, 1.2), "cpu_hz": 120.0, "cpu_ratio_to_euler": 1.6},
        _row(1024, "euler", 1.0, 1.0),
        {
            **_row(1024, "variational", 2.5, 2.5),
            "speedup_vs_baseline": 2.1,
            "cpu_speedup_vs_baseline": 1.9,
        },
        {**_row(1024, "variational", 5.0, None), "code": "baseline"},
    ]
    found = report.targets(rows)
    result = {t["target"]: t["met"] for t in found}
    idle = {t["target"]: t.get("idle_met") for t in found}
    assert idle[">= 600 Hz at 4096 x 20, variational rollouts"] is False
    assert idle["variational <= 1.5 x euler at 4096 x 20"] is False
    assert idle[">= 1500 Hz at 1024 x 20, variational rollouts"] is None
    assert result[">= 600 Hz at 4096 x 20, variational rollouts"] is True  # 666.7 Hz
    assert result[">= 1500 Hz at 1024 x 20, variational rollouts"] is False  # 400 Hz
    assert result["variational <= 1.5 x euler at 4096 x 20"] is True
    assert result["variational <= 1.5 x euler at 1024 x 20"] is False
    assert result[">= 2 x the baseline at 1024 x 20, variational"] is True
    assert idle[">= 2 x the baseline at 1024 x 20, variational"] is False
    assert ">= 2 x the baseline at 4096 x 20, variational" not in result  # no baseline row
    # upstream's latency is a stored number from other machines: no target, no ratio
    assert not any("upstream" in t["target"] for t in found)


def test_upstream_latency_is_a_stored_reference_with_its_machine() -> None:
    text = report.upstream_sentence()
    assert text.startswith("Stored references, not measured in this run")
    assert "91 ms at 4096 x 20" in text and "2-core AMD EPYC" in text
    assert "2-core Intel Xeon, measured back to back with this project" in text
    assert "51.5 ms at 4096 x 20 (this project 3.19 ms)" in text
    assert "13.8 ms at 1024 x 20 (this project 1.57 ms)" in text
    assert "faster" not in text


def test_the_package_keeps_its_names_and_finds_the_worker() -> None:
    """``vimppi_controller.benchmarking`` was one module: its names still import from it."""
    from vimppi_controller.benchmarking import load_average, load_states, machine

    assert (load_average, load_states, machine) == (bm.load_average, bm.load_states, bm.machine)
    assert bm.worker_script() == SCRIPT.parent / "benchmark_worker.py"


def test_console_lines() -> None:
    rows = [_row(64, "euler", 2.0, 1.0), {**_row(64, "variational", 3.0, 1.5), "variant": "k5"}]
    rows = [{**r, "p99_ms": 2 * r["median_ms"]} for r in rows]
    lines = report.console_lines({"rows": rows, "targets": report.targets(rows)})
    assert "euler" in lines[0] and "current" in lines[0] and "ratio 1.00" in lines[0]
    assert "variant `k5`" in lines[1] and "ratio 1.50" in lines[1]
    assert lines[-1] == report.upstream_sentence()
    assert all(line.startswith("target ") for line in lines[2:-1])


def test_states(tmp_path: Path) -> None:
    path = shared_file("reference", "pendubot_ar_eapo_seed0_sim_swingup.csv.gz")
    X, source = bm.load_states("pendubot", None, 1.0, bench.REFERENCE_DIR)
    assert path.name in source and X.shape == (29500, 4)
    X, source = bm.load_states("pendubot", None, 0.0, tmp_path)  # no recording there
    assert "random" in source and X.shape[1] == 4 and np.all(np.isfinite(X))
    with pytest.raises(FileNotFoundError, match="no such file"):
        bm.load_states("pendubot", str(tmp_path / "missing.csv"), 0.0, tmp_path)
    with pytest.raises(UsageError, match="past the end"):
        bm.load_states("pendubot", None, 1e4, bench.REFERENCE_DIR)


def test_bad_input_is_one_line_and_status_2(tmp_path: Path, capsys) -> None:
    """The module raises typed errors; the script turns them into one line on stderr."""
    missing = tmp_path / "missing.csv"
    with pytest.raises(SystemExit) as exc:
        bench.main([*TINY, "--states", str(missing), "--no-write"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    expected = f"--states {missing}: no such file (give an official trajectory CSV)"
    assert err == f"benchmark_controller.py: error: {expected}"


def test_variants_parse_and_bad_ones_say_how():
    assert bm.parse_variants(["k5=noise_knots=5,noise_interpolation=cubic"]) == {
        "k5": ("noise_knots=5", "noise_interpolation=cubic")
    }
    for bad in ("k5", "k5=", "=noise_knots=5", "k5=noise_knots"):
        with pytest.raises(ValueError, match="NAME=KEY=VALUE"):
            bm.parse_variants([bad])
    with pytest.raises(SystemExit):
        bench.parse_args(["--variant", "oops", "--no-write"])


def test_baseline_and_variant_rows(tmp_path: Path) -> None:
    """A baseline checkout (here this one, copied by path) in a child process, and a variant."""
    out = tmp_path / "b.md"
    result = _run(
        [*TINY, "--baseline", str(SCRIPT.parents[1]), "--variant", "k3=noise_knots=3", "--out",
         str(out)]
    )  # fmt: skip
    rows = result["rows"]
    assert [(r["integrator"], r["code"], r["variant"]) for r in rows] == [
        ("euler", "current", None), ("euler", "current", "k3"), ("euler", "baseline", None),
        ("variational", "current", None), ("variational", "current", "k3"),
        ("variational", "baseline", None),
    ]  # fmt: skip
    for r in rows:
        assert r["calls"] == 6 and r["detections"] == 0 and r["invalid_plans"] == 0
        assert r["median_ms"] > 0 and r["compile_s"] > 0
        if r["code"] == "current":  # a variant, too, against the baseline's default
            assert r["speedup_vs_baseline"] > 0 and r["cpu_speedup_vs_baseline"] > 0
            assert r["speedup_p25"] <= r["speedup_vs_baseline"] <= r["speedup_p75"]
        else:
            assert "speedup_vs_baseline" not in r
    # the variant's ratio is to the variant's own euler row
    assert rows[4]["ratio_to_euler"] > 0
    assert result["settings"]["variants"] == {"k3": ["noise_knots=3"]}
    text = out.read_text()
    assert "| baseline |" in text and "variant `k3`" in text and "speed-up vs baseline" in text
    # the current code and its variant ran in child processes too, as the baseline did
    assert result["settings"]["isolated"] is True
    assert "each in a child process of its own from this checkout" in text


def test_in_process_keeps_the_current_code_here(tmp_path: Path, monkeypatch) -> None:
    """``--in-process``: only the baseline gets a child; without it every controller does."""
    roots: list[tuple[Path, bool]] = []
    worker = bm.Worker

    def recording(root, *args, own_cache=False, **kwargs):
        roots.append((Path(root), own_cache))
        return worker(root, *args, own_cache=own_cache, **kwargs)

    monkeypatch.setattr(bm, "Worker", recording)
    here = SCRIPT.parents[1]
    argv = [*TINY, "--no-euler", "--baseline", str(here), "--no-write"]
    result = _run([*argv, "--in-process"])
    assert result["settings"]["isolated"] is False
    assert [root for root, _ in roots] == [here]  # the baseline's child only
    roots.clear()
    result = _run(argv)
    assert result["settings"]["isolated"] is True
    # the current code from this checkout with its own compilation cache, then the baseline
    assert roots == [(bench.REPO, True), (here, False)]


def test_cpu_confines_every_controller_to_one_cpu(tmp_path: Path, monkeypatch) -> None:
    """``--cpu N``: the current code and the baseline each run in a child process that may
    use CPU ``N`` only (as ``taskset -c N``); this process keeps its CPUs."""
    children: list[bm.Worker] = []
    worker = bm.Worker

    def recording(*args, **kwargs):
        children.append(worker(*args, **kwargs))
        return children[-1]

    monkeypatch.setattr(bm, "Worker", recording)
    before = sorted(os.sched_getaffinity(0))
    cpu = before[-1]
    out = tmp_path / "c.md"
    argv = [*TINY, "--no-euler", "--cpu", str(cpu), "--baseline", str(SCRIPT.parents[1])]
    result = _run([*argv, "--out", str(out)])
    assert [c.cpus for c in children] == [[cpu], [cpu]]  # the current code's, the baseline's
    assert result["settings"]["cpu"] == cpu and result["settings"]["isolated"] is True
    assert f"on CPU {cpu} only (`--cpu`)" in out.read_text()
    assert sorted(os.sched_getaffinity(0)) == before
    with pytest.raises(SystemExit):
        bench.parse_args([*TINY, "--cpu", str(max(before) + 1), "--no-write"])
    with pytest.raises(SystemExit):
        bench.parse_args([*TINY, "--cpu", str(cpu), "--in-process", "--no-write"])


def test_baseline_must_be_a_folder_or_revision(tmp_path: Path) -> None:
    with (
        pytest.raises(UsageError, match="neither a folder nor a git revision"),
        bm.baseline_checkout("no-such-revision-xyz", bench.REPO),
    ):
        pass
    with (
        pytest.raises(UsageError, match="no vimppi_controller"),
        bm.baseline_checkout(str(tmp_path), bench.REPO),
    ):
        pass


@pytest.mark.slow
def test_profile(tmp_path: Path) -> None:
    out = tmp_path / "b.md"
    result = _run([*TINY, "--profile", "--repeats", "2", "--out", str(out)])
    prof = result["profile"]
    assert set(prof["breakdown_ms"]) == {
        "sample", "rollout", "cost", "update", "rest_of_step", "python_dispatch",
    }  # fmt: skip
    assert sum(prof["breakdown_ms"].values()) == pytest.approx(prof["pieces_ms"]["call"])
    assert "## Profile" in out.read_text()
