"""The twin's calibration: replay physics and timing, recovery of known values, the report."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, load_script, shared_file

from vimppi_controller import model as m
from vimppi_controller.twin import calibration as cal
from vimppi_controller.twin import calibration_report as report
from vimppi_controller.twin.model import (
    Actuation,
    Sensing,
    Timing,
    TwinModel,
    lagged_rk4_step,
    lagged_rk4_step_array,
    load_twin,
    quantise,
    quantise_array,
)

COMM = cal.ASSUMED_COMM_TIME
TRUTH = {"cf1": 0.10, "cf2": 0.07, "b1": 0.01, "b2": 0.004, "Ir": 1.0e-4}


def twin_with(delay: float, lag: float, plant: dict | None = None) -> TwinModel:
    """A twin with effective delay ``delay`` (the fit's ``E``) and the assumed bus."""
    return TwinModel(
        plant={**TwinModel().plant, **(plant or {})},
        actuation=Actuation(transport_delay=delay + COMM / 2, lag=lag),
        sensing=Sensing(measurement_delay=COMM / 2),
        timing=Timing(comm_time=COMM),
    )


def synthetic(dt: float, n: int, hold: tuple[int, int], seed: int = 1, truth=None):
    """A log of ``truth`` driven by random held commands, angles quantised."""
    rng = np.random.default_rng(seed)
    late = (rng.random(n - 1) < 0.003) * rng.uniform(0.5e-3, 3e-3, n - 1)
    times = np.concatenate([[0.0], np.cumsum(dt + 1e-6 + late)])
    u = np.zeros((n, 2))
    k = 5
    while k < n:
        span = int(rng.integers(*hold))
        u[k : k + span] = [rng.uniform(-2.5, 2.5), rng.uniform(-0.4, 0.4)]
        k += span
    u[5:] += 0.3 * rng.standard_normal((n - 5, 2)) * [1.0, 0.2]
    truth = truth or twin_with(1.5e-3, 4.0e-3, TRUTH)
    return cal.synthetic_record(truth, times, u, controller="synthetic", dt=dt), truth


def test_array_step_is_the_scalar_step_bit_for_bit():
    twin = twin_with(1e-3, 4e-3, TRUTH)
    fp, p = twin.float_params(), twin.plant_params().as_floats()
    rng = np.random.default_rng(0)
    x, tau, tg = rng.normal(size=(6, 4)), rng.normal(size=(6, 2)), rng.normal(size=(6, 2))
    h = rng.uniform(0.0, 2e-3, 6)
    for lag in (0.0, 4e-3):
        xa, ua = lagged_rk4_step_array(p, x, tau, tg, lag, h)
        for i in range(6):
            xs, us = lagged_rk4_step(fp, x[i], tau[i], tg[i], lag, h[i])
            assert tuple(xa[i]) == xs and tuple(ua[i]) == us
    v = rng.normal(size=200)
    assert list(quantise_array(v, 0.1)) == [quantise(a, 0.1) for a in v]


def test_replay_timing_from_rest():
    """A step from rest, no gravity or friction: ``q1 = a (t - onset)^2 / 2`` at each sample.

    The command of row ``m`` acts from ``time[m] + E`` after motor 1's angle of row ``m + 1``
    was sampled at ``time[m] + comm - md`` (the module docstring's timing).
    """
    plant = {"g": 1e-12, "cf1": 0.0, "cf2": 0.0, "b1": 0.0, "b2": 0.0, "Ir": 0.0}
    delay = 1.3e-3
    twin = twin_with(delay, 0.0, plant)
    n, dt = 40, 0.002
    time = np.arange(n) * dt
    u = np.zeros((n, 2))
    u[6:, 0] = 1e-3  # tiny: the mass matrix stays at q = 0
    rec = cal.synthetic_record(twin, time, u)
    p = twin.plant_params().as_floats()
    m00, m01, m11 = m.mass_terms(p, 1.0)
    a1 = m11 / (m00 * m11 - m01 * m01) * 1e-3
    st = cal.sample_times(rec, twin)
    onset = time[6] + twin.actuation.transport_delay
    assert onset - st[7, 0] == pytest.approx(delay)
    exact = 0.5 * a1 * np.clip(st[5:, 0] - onset, 0.0, None) ** 2
    # the log quantises: compare the replay itself, from rest at row 4
    L = n - 6
    ws = cal.WindowSet(
        records=(rec,),
        run=np.array([0]),
        row=np.array([4]),
        length=L,
        back=4,
        q_meas=np.zeros((1, L, 2)),
        x0=np.zeros((1, 4)),
        v_meas=np.full((1, L, 2), np.nan),
        poly_rows=0,
    )
    q = cal.replay(twin, ws).q[0, :, 0]
    np.testing.assert_allclose(q, exact[: q.size], rtol=1e-6, atol=1e-15)


def test_replay_matches_a_scalar_event_loop():
    """The vectorised replay against one window stepped event by event in plain Python."""
    rec, twin = synthetic(0.002, 300, (3, 12))
    ws = cal.make_windows([rec], 30, 50, twin, with_velocity=False)
    got = cal.replay(twin, ws).q
    fp = twin.float_params()
    lag = twin.actuation.lag
    st, on = cal.sample_times(rec, twin), cal.onset_times(rec, twin)
    tg = cal.applied_target(rec, twin)
    hist = cal.torque_history(on, tg, lag)
    for w in range(ws.count):
        r = int(ws.row[w])
        t0 = st[r, 0]
        tau, tgt = cal.torque_at(np.array([[t0, t0]]), on, tg, hist, lag)
        tau, tgt = list(tau[0]), list(tgt[0])
        events = [(st[k, i], "s", i, k) for k in range(r + 1, r + 31) for i in (0, 1)]
        events += [(on[k, i], "o", i, k) for k in range(r - 4, r + 30) for i in (0, 1)]
        t_end = max(e[0] for e in events if e[1] == "s")
        events = sorted(e for e in events if t0 < e[0] <= t_end or e[1] == "s")
        x, t = tuple(ws.x0[w]), t0
        for te, kind, i, k in events:
            h = te - t
            steps = max(1, math.ceil(h / cal.H_MAX - 1e-9)) if h > 0 else 0
            for _ in range(steps):
                x, tau = lagged_rk4_step(fp, x, tau, tgt, lag, h / steps)
            t = te
            if kind == "o":
                tgt[i] = tg[k, i]
            else:
                assert got[w, k - r - 1, i] == pytest.approx(x[i], abs=2e-6)


def test_fit_recovers_known_friction_delay_and_lag():
    """A 2 ms synthetic log (late loops included, angles quantised) through the replay."""
    rec, _ = synthetic(0.002, 2500, (5, 30))
    start = twin_with(0.0, 1e-3)  # model_1.0's friction and motor inertia
    ws = cal.make_windows([rec], 25, 20, start, with_velocity=False)
    res = cal.fit(start, [ws], cal.BASE_FIT, max_nfev=30)
    got = res.as_dict()
    assert got["plant.cf1"] == pytest.approx(TRUTH["cf1"], abs=0.01)
    assert got["plant.cf2"] == pytest.approx(TRUTH["cf2"], abs=0.01)
    assert got["plant.b1"] == pytest.approx(TRUTH["b1"], abs=0.003)
    assert got["plant.b2"] == pytest.approx(TRUTH["b2"], abs=0.002)
    assert got["plant.Ir"] == pytest.approx(TRUTH["Ir"], rel=0.05)
    assert got["delay"] == pytest.approx(1.5e-3, abs=0.3e-3)
    assert got["actuation.lag"] == pytest.approx(4.0e-3, abs=0.5e-3)
    # the twin carries them: the transport delay is E + comm - md
    assert res.twin.actuation.transport_delay == pytest.approx(got["delay"] + COMM / 2)


def test_only_short_rows_tell_a_delay_from_a_lag():
    """With the same total (E + lag = 5.5 ms), a pure lag and a pure delay fit 30 ms rows
    equally well, 2 ms rows not: why the timing is fitted on the AR-EAPO runs only."""
    ratios = {}
    for dt, n, L, hold in ((0.002, 1500, 25, (5, 30)), (1.0 / 33.0, 330, 4, (1, 3))):
        rec, truth = synthetic(dt, n, hold)
        ws = cal.make_windows([rec], L, max(1, L // 2), truth, with_velocity=False)

        def rms(twin, ws=ws):
            return float(np.sqrt(np.mean(cal.residuals(twin, [ws]) ** 2)))

        r0 = rms(truth)
        ratios[dt] = [rms(twin_with(d, lag, TRUTH)) / r0 for d, lag in ((0, 5.5e-3), (5.5e-3, 0))]
    assert max(ratios[0.002]) > 1.5
    assert max(abs(r - 1.0) for r in ratios[1.0 / 33.0]) < 0.02


def test_reported_torque_fit_recovers_delay_and_lag():
    rec, _ = synthetic(0.002, 1500, (5, 30))
    tm = quantise_array(cal.reported_torque(rec, 0.8e-3, 3.0e-3, (0.97, 1.0)), 24.0 / 4095.0)
    rec = dataclasses.replace(rec, tau_meas=tm)
    got = cal.fit_reported_torque([rec], 0)
    assert got["delay"] == pytest.approx(0.8e-3, abs=0.1e-3)
    assert got["lag"] == pytest.approx(3.0e-3, abs=0.2e-3)
    assert got["gain"] == pytest.approx(0.97, abs=0.01)


def test_synthetic_velocities_are_a_lattice_not_white():
    rec, _ = synthetic(0.002, 600, (5, 30))
    steps = rec.vel[1:] * np.diff(rec.time)[:, None] / POSITION_Q
    np.testing.assert_allclose(steps, np.rint(steps), atol=1e-6)
    h = cal.step_histogram(np.rint(steps.T).astype(int))
    assert sum(
        v for k, v in h.items() if k not in ("reversals_per_nonzero_step",)
    ) == pytest.approx(1)


POSITION_Q = TwinModel().sensing.position_quantum


def test_step_histogram_counts_reversals():
    h = cal.step_histogram(np.array([[1, 0, -1, 0, 1, 2, 0]]))
    assert h["reversals_per_nonzero_step"] == pytest.approx(2 / 3)
    assert h["0"] == pytest.approx(3 / 7) and h["2"] == pytest.approx(1 / 7)


def test_prediction_error_report_shape():
    rec, truth = synthetic(0.002, 800, (5, 30))
    ws = cal.make_windows([rec], 125, 40, truth)
    pe = cal.prediction_error(truth, ws, cal.HORIZONS, name="truth")
    assert pe.q_err.shape == (ws.count, 3, 2) and pe.v_err.shape == (ws.count, 3, 2)
    assert pe.actual == pytest.approx((0.02, 0.1, 0.25))
    assert pe.curve.shape == (125, 2) and pe.moving.shape == (ws.count,)
    s = pe.summary()
    assert set(s) == {"name", "all", "slow", "moving"}
    assert s["all"]["windows"] == ws.count
    q25, q50, q75 = s["all"]["0.1"]["q1"]
    assert q25 <= q50 <= q75
    # the truth predicts its own log to the quantisation, a wrong twin does not
    assert pe.score(0) < 2 * POSITION_Q
    wrong = cal.prediction_error(twin_with(0.0, 0.0), ws, cal.HORIZONS)
    assert wrong.score(2) > 3 * pe.score(2)


def test_loop_period_stats():
    rng = np.random.default_rng(2)
    n = 3000
    late = (rng.random(n - 1) < 0.003) * rng.uniform(0.5e-3, 3e-3, n - 1)
    time = np.concatenate([[0.0], np.cumsum(0.002 + 1e-6 + late)])
    z = np.zeros((n, 2))
    rec = cal.Record("pendubot", "x", 1, 0.002, time, z, z, z, z, z, z, Path("<t>"))
    st = cal.loop_period_stats([rec])
    assert st["median_s"] == pytest.approx(0.002, abs=2e-6)
    assert 0.0005 < st["late_fraction"] < 0.01


def test_committed_twins_load():
    folder = ROOT / "configs" / "twin"
    for robot in ("pendubot", "acrobot"):
        twin = load_twin(folder / f"{robot}.yaml")
        assert load_twin(robot) == twin
        for key in ("records", "fit_runs", "holdout_runs", "command", "date"):
            assert key in twin.source, key
        assert set(twin.source["fit_runs"]).isdisjoint(twin.source["holdout_runs"])
        assert twin.uncertainty, "per-run spread missing"
        for key in twin.uncertainty:
            twin.value(key)
        assert 0.0 <= twin.plant["cf1"] < 0.5 and 0.0 <= twin.plant["cf2"] < 0.5
        assert twin.draw(0).plant_params() is not None


def test_script_refuses_to_overwrite(tmp_path: Path):
    script = load_script("scripts/calibrate_twin.py", "calibrate_twin_script")
    (tmp_path / "pendubot.yaml").write_text("name: x\n")
    rc = script.main(["--robot", "pendubot", "--out", str(tmp_path), "--config-dir", str(tmp_path)])
    assert rc == 2


def test_calibration_runs_on_the_records(tmp_path: Path):
    """A smoke run on the real records (a quarter of the windows, few evaluations)."""
    shared_file("reference", "real_hardware", "iros2024")
    settings = cal.Settings(
        robot="pendubot",
        fit_runs=(1,),
        holdout_runs=(7,),
        max_nfev=2,
        per_run=False,
        variants=(),
        two_path=False,
        regimes=False,
        stride_scale=8,
    )
    res = cal.calibrate(settings)
    assert set(res["errors"]) == {"ar_eapo", "mcpilco"}
    assert "model_1.0" in res["errors"]["ar_eapo"] and "fit: plant" in res["errors"]["ar_eapo"]
    assert res["twin"].actuation.transport_delay >= 0.0
    # the report of scripts/calibrate_twin.py, from the same result
    extra = report.analyses("pendubot", res, None)
    assert set(extra["loops"]) == set(extra["static_friction"]) == {"ar_eapo", "mcpilco"}
    source = report.yaml_source("pendubot", res, settings, "python scripts/calibrate_twin.py")
    assert source["fit_runs"] == [1] and source["fit"] == res["chosen"]
    report.write_summary("pendubot", res, extra, "python scripts/calibrate_twin.py", tmp_path)
    text = (tmp_path / "summary.md").read_text()
    for heading in ("## Fitted values", "## Held-out open-loop prediction", "## Loop periods"):
        assert heading in text
    assert json.loads(json.dumps(report.jsonable(res, extra)))["chosen"] == res["chosen"]


def test_report_quartiles_and_the_scripts_run_lists():
    assert report.quartiles([0.001, 0.002, 0.004], 1e3) == "2.00 [1.00-4.00]"
    assert report.quartiles([], 1e3) == "-"
    script = load_script("scripts/calibrate_twin.py", "calibrate_twin_script")
    assert script.runs("1-3,7") == (1, 2, 3, 7)
