"""The integrator benchmark script (JSON shape, accuracy ordering, refusal to overwrite)
and its library, ``vimppi_controller.benchmarking.integrators``.

Tiny settings keep it fast; no timing assertions (speed is measured by the script).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
from pathlib import Path

import pytest
from conftest import load_script

from vimppi_controller.benchmarking import integrators as bi

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "benchmark_integrators.py"


bench = load_script(SCRIPT)

# samples == states, so each rollout compiles once for timing and accuracy alike
TINY = ["--samples", "64", "--states", "64", "--repeats", "3", "--no-progress", "--json"]


def _main_json(argv: list[str]) -> dict:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert bench.main(argv) == 0
    return json.loads(buf.getvalue().strip().splitlines()[-1])


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    out = tmp_path_factory.mktemp("bench") / "integrators.md"
    return _main_json([*TINY, "--layout", "components", "--out", str(out)]), out


def test_json_shape(run: tuple[dict, Path]) -> None:
    result, _ = run
    assert {"integrators", "machine", "jax_version", "settings"} <= set(result)
    rows = result["integrators"]
    assert list(rows) == list(bench.VARIANTS)
    for name, row in rows.items():
        for key in ("ms_per_batch", "ratio_to_euler", "end_state_error"):
            assert math.isfinite(row[key]) and row[key] > 0, (name, key)
        assert row["nonfinite"] == 0
    assert rows["euler"]["ratio_to_euler"] == 1.0
    assert list(rows["euler"]["layouts"]) == ["components"]
    s = result["settings"]
    assert (s["samples"], s["horizon"], s["dt"], s["states"]) == (64, 20, 0.02, 64)
    assert s["accuracy_horizon_s"] == pytest.approx(0.4)
    assert s["velocity_range"] == [-5.0, 5.0]


def test_accuracy_ordering(run: tuple[dict, Path]) -> None:
    rows = run[0]["integrators"]
    err = {k: v["end_state_error"] for k, v in rows.items()}
    assert err["rk4"] < err["variational"] < err["euler"]
    assert err["variational"] < err["implicitfast"]
    assert "verdict" in run[0] and run[0]["verdict"]["text"]


def test_markdown_written(run: tuple[dict, Path]) -> None:
    text = run[1].read_text()
    assert text.startswith("# Rollout integrators")
    for row in bench.VARIANTS:
        assert f"| `{row}` |" in text
    assert "load average at start" in text and "JAX" in text


def test_refuses_to_overwrite(run: tuple[dict, Path]) -> None:
    out = run[1]
    before = out.read_text()
    with pytest.raises(SystemExit) as exc:
        bench.main([*TINY, "--out", str(out)])
    assert exc.value.code == 2
    assert out.read_text() == before


def test_both_layouts(tmp_path: Path) -> None:
    """The array form gives the same rows, timed separately; euler is added as baseline."""
    argv = [*TINY, "--only", "variational", "--layout", "both", "--out", str(tmp_path / "b.md")]
    result = _main_json(argv)
    rows = result["integrators"]
    assert list(rows) == ["euler", "variational"]
    for row in rows.values():
        assert list(row["layouts"]) == ["components", "array"]
        for timing in row["layouts"].values():
            assert timing["ms_per_batch"] > 0
    assert result["settings"]["accuracy_layout"] == "components"
    assert "`(K, 4)` array step" in (tmp_path / "b.md").read_text()


def test_reference_matches_fine_rk4() -> None:
    """The NumPy reference equals the project's JAX RK4 run at the reference step."""
    import jax.numpy as jnp
    import numpy as np

    from vimppi_controller import model as m
    from vimppi_controller.integrators import get_integrator

    p = m.make_params("pendubot")
    x, u = bi.random_inputs(np.random.default_rng(1), 8, 2, p, "per-step")
    ref = bi.reference_rollout(p, x, u, 0.02, 4)
    fine = bi.make_rollout(get_integrator("rk4"), 0.005)
    end = np.asarray(fine(p, jnp.asarray(x), jnp.asarray(np.repeat(u, 4, axis=0)))[-1])
    np.testing.assert_allclose(end, ref, rtol=1e-10, atol=1e-10)


def test_bad_arguments() -> None:
    with pytest.raises(SystemExit):
        bench.main(["--dt", "0.02", "--reference-dt", "0.003", "--out", "/nonexistent/x.md"])
    with pytest.raises(SystemExit):
        bench.main(["--only", "nope", "--out", "/nonexistent/x.md"])


def test_row_results_pair_each_call_with_eulers_of_the_same_round() -> None:
    import numpy as np

    times = {
        ("euler", "components"): [1.0e-3, 2.0e-3, 1.0e-3],
        ("rk4", "components"): [3.0e-3, 4.0e-3, 2.0e-3],
        ("euler", "array"): [1.0e-3, 1.0e-3, 1.0e-3],
        ("rk4", "array"): [5.0e-3, 5.0e-3, 5.0e-3],
    }
    compile_s = {key: 0.5 for key in times}
    errors = {"euler": np.array([1.0, 3.0]), "rk4": np.array([0.1, np.nan])}
    rows = bi.row_results(["euler", "rk4"], ["components", "array"], times, compile_s, errors)
    euler, rk4 = rows["euler"], rows["rk4"]
    assert euler["ratio_to_euler"] == 1.0 and euler["end_state_error"] == 2.0
    assert rk4["ms_per_batch"] == pytest.approx(3.0)  # the first layout's median
    assert rk4["ratio_to_euler"] == pytest.approx(2.0)  # median of 3, 2, 2: paired, not 3 / 1
    assert rk4["layouts"]["array"]["ratio_to_euler"] == pytest.approx(5.0)
    assert (rk4["integrator"], rk4["options"], rk4["nonfinite"]) == ("rk4", {}, 1)
    assert bi.verdict(rows, "components")["text"].startswith("No variational row")
