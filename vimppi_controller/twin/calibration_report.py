"""The twin calibration's report (``scripts/calibrate_twin.py``): what the records show
beyond the fit, the twin's ``source`` record, the Markdown summary, its JSON and the plots.

:func:`vimppi_controller.twin.calibration.calibrate` runs the experiment and returns its
``result`` (the twin, the fits, the held-out prediction errors, the records); this module
turns that result into ``results/twin/<robot>/``: :func:`analyses` adds the loop periods,
grids, reported torque, friction at rest and standstill velocity of the records;
:func:`yaml_source` is what ``configs/twin/<robot>.yaml`` says about its making;
:func:`write_summary`, :func:`jsonable` and the ``plot_*`` functions write the report.
The plots import ``matplotlib.pyplot`` when called: choose the backend first
(``matplotlib.use("Agg")``), as the script does.
"""

from __future__ import annotations

import datetime as _dt
from collections.abc import Callable
from pathlib import Path

import numpy as np

from vimppi_controller.twin import calibration as cal
from vimppi_controller.twin import records as rec
from vimppi_controller.twin.model import TwinModel


def _quiet(line: str) -> None:
    """The default progress callback: says nothing."""


# -- tables ---------------------------------------------------------------------------


def quartiles(q: list[float], scale: float, fmt: str = "{:.2f}") -> str:
    """``median [q1-q3]`` of three quartiles ``q`` times ``scale``; ``-`` when empty."""
    if not q:
        return "-"
    a, b, c = (fmt.format(v * scale) for v in q)
    return f"{b} [{a}-{c}]"


def error_table(errors: dict[str, cal.PredictionError], stratum: str, kind: str) -> list[str]:
    """Markdown rows of the held-out error per model at each horizon and joint, in
    ``stratum`` (``all``, ``slow``, ``moving``): angles (``kind="q"``, mrad) or velocities
    (``"v"``, rad/s)."""
    first = next(iter(errors.values()))
    hs = [f"{h:g}" for h in first.horizons]
    unit, scale = ("mrad", 1e3) if kind == "q" else ("rad/s", 1.0)
    head = " | ".join(f"{1e3 * a:.0f} ms joint {j}" for a in first.actual for j in (1, 2))
    lines = [f"| model ({unit}; median [quartiles]) | {head} |", "|---" * (1 + 2 * len(hs)) + "|"]
    for name, pe in errors.items():
        sm = pe.summary()[stratum]
        cells = [quartiles(sm[h][f"{kind}{j}"], scale) for h in hs for j in (1, 2)]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines.append(f"\n{first.summary()[stratum]['windows']} windows.\n")
    return lines


def strata_table(errors: dict[str, dict[str, cal.PredictionError]]) -> list[str]:
    """Markdown rows of median ``|e1| + |e2|`` at the middle horizon [mrad], per model and
    controller, slow and moving windows apart."""
    ctrls = list(errors)
    head = " | ".join(f"{c} {s}" for c in ctrls for s in ("slow", "moving"))
    lines = [f"| model | {head} |", "|---" * (1 + 2 * len(ctrls)) + "|"]
    for name in errors[ctrls[0]]:
        cells = []
        for c in ctrls:
            pe = errors[c][name]
            cells += [f"{1e3 * pe.score(1, ~pe.moving):.2f}", f"{1e3 * pe.score(1, pe.moving):.2f}"]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines


# -- plots ----------------------------------------------------------------------------


def plot_errors(errors: dict[str, dict[str, cal.PredictionError]], path: Path) -> None:
    """``prediction_error.png``: median angle error against the horizon, per controller
    and joint, every model."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(errors), figsize=(6 * len(errors), 7), squeeze=False)
    for ci, (c, errs) in enumerate(errors.items()):
        for j in range(2):
            ax = axes[j, ci]
            for name, pe in errs.items():
                t = np.arange(1, pe.curve.shape[0] + 1) * pe.row_dt
                ax.plot(1e3 * t, 1e3 * pe.curve[:, j], label=name, lw=2 if "fit" in name else 1)
            ax.set_yscale("log")
            ax.set(xlabel="horizon [ms]", ylabel=f"median |angle error| joint {j + 1} [mrad]")
            ax.set_title(f"held-out {c}, all windows")
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_residuals(errors: dict[str, dict[str, cal.PredictionError]], path: Path) -> None:
    """``residuals.png``: histograms of the windows' ``|e1| + |e2|`` at the first three
    horizons, ``model_1.0`` against the fitted plant."""
    import matplotlib.pyplot as plt

    names = [n for n in next(iter(errors.values())) if n in ("model_1.0", "fit: plant")]
    fig, axes = plt.subplots(len(errors), 3, figsize=(14, 3.5 * len(errors)), squeeze=False)
    for ci, (c, errs) in enumerate(errors.items()):
        for hi in range(3):
            ax = axes[ci, hi]
            for name in names:
                e = 1e3 * errs[name].q_err[:, hi].sum(axis=1)
                e = e[np.isfinite(e)]
                bins = np.logspace(-2, 3, 60)
                ax.hist(e, bins=bins, histtype="step", label=name)
            ax.set_xscale("log")
            ax.set(xlabel="|e1| + |e2| [mrad]", ylabel="windows")
            ax.set_title(f"{c}, {1e3 * errs[names[0]].actual[hi]:.0f} ms")
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_torque(record: rec.Record, twin: TwinModel, path: Path) -> None:
    """``torque_response.png``: around the record's largest command step, the command,
    the reported torque and the twin's applied torque (motor 1)."""
    import matplotlib.pyplot as plt

    u = record.command()
    k = int(np.argmax(np.abs(np.diff(u[:, 0])))) + 1
    sl = slice(max(1, k - 10), min(record.rows, k + 30))
    st = cal.sample_times(record, twin)
    on = cal.onset_times(record, twin)
    tg = cal.applied_target(record, twin)
    tt = np.linspace(st[sl.start, 0], st[sl.stop - 1, 0], 800)
    tau, _ = cal.torque_at(
        np.stack([tt, tt], 1),
        on,
        tg,
        cal.torque_history(on, tg, twin.actuation.lag),
        twin.actuation.lag,
    )
    fig, ax = plt.subplots(figsize=(9, 4))
    t0 = st[k, 0]
    ax.step(1e3 * (on[sl, 0] - t0), u[sl, 0], where="post", label="command (at the twin's onset)")
    ax.plot(
        1e3 * (st[sl, 0] - t0), record.tau_meas[sl, 0], "o", ms=3, label="tau_meas (at the reply)"
    )
    ax.plot(1e3 * (tt - t0), tau[:, 0], label="twin's applied torque")
    ax.set(
        xlabel="time [ms]",
        ylabel="motor 1 torque [N m]",
        title=f"{record.name}, largest command step",
    )
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_standstill(hist: dict, path: Path) -> None:
    """``standstill_velocity.png``: the angle steps per loop near standstill
    (:func:`~vimppi_controller.twin.calibration.standstill_report`'s histograms)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    ks = [str(k) for k in range(-3, 4)]
    for j, ax in enumerate(axes):
        items = [(k, v) for k, v in hist[j].items() if k != "windows"]
        width = 0.8 / len(items)
        for i, (label, h) in enumerate(items):
            off = (i - 0.5 * (len(items) - 1)) * width
            ax.bar(np.arange(7) + off, [h[k] for k in ks], width=width, label=label)
        ax.set_xticks(range(7), ks)
        ax.set(xlabel="angle step per loop [counts of 3.8e-4 rad]", ylabel="fraction", yscale="log")
        ax.set_title(f"joint {j + 1}, near standstill (held-out AR-EAPO)")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# -- the report -----------------------------------------------------------------------


def analyses(
    robot: str, result: dict, records_root: str | None, log: Callable[[str], None] = _quiet
) -> dict:
    """What the records show beyond the fit: loop timing, grids, reported torque, friction
    at rest, standstill; ``log`` gets a line per fitted reported torque."""
    twin = result["twin"]
    allr = {
        c: rec.load_records(robot, [c], range(1, 11), records_root) for c in rec.IROS_CONTROLLERS
    }
    out: dict = {"loops": {c: cal.loop_period_stats(r) for c, r in allr.items()}}
    out["grids"] = rec.grid_report([r for rs in allr.values() for r in rs])
    out["static_friction"] = {c: cal.static_friction(r, twin) for c, r in allr.items()}
    out["tau_meas"] = {}
    for c, rs in result["fit_records"].items():
        taps = 8 if c == "ar_eapo" else 3
        out["tau_meas"][c] = {
            f"motor{i + 1}": {
                "fir_taps": [float(v) for v in cal.reported_torque_fir(rs, i, taps)],
                "first_order": cal.fit_reported_torque(rs, i),
            }
            for i in range(2)
        }
        log(f"{robot}: reported torque of {c} fitted")
    ho = result["holdout_records"].get("ar_eapo")
    hist = cal.standstill_report(twin, ho) if ho else {}
    out["standstill"] = hist
    out["cf"] = f"{twin.plant['cf1']:.3f} / {twin.plant['cf2']:.3f}"
    return out


def yaml_source(robot: str, result: dict, settings: cal.Settings, command: str) -> dict:
    """The twin YAML's ``source``: records, runs, command, date, the fit chosen and what
    the timing values rest on."""
    fits = result["fits"]
    return {
        "records": "../shared/reference/real_hardware/iros2024/"
        f"{robot}/{{{','.join(settings.controllers)}}}/experimentNN/trajectory.csv.gz",
        "fit_runs": list(settings.fit_runs),
        "holdout_runs": list(settings.holdout_runs),
        "command": command,
        "date": _dt.date.today().isoformat(),
        "fit": result["chosen"],
        "timing_from": "AR-EAPO runs (2 ms rows); MC-PILCO's 30 ms rows cannot separate "
        "delay and lag",
        "effective_delay_s": float(cal.effective_delay(result["twin"])),
        "timing_note": "the logs fix only E = transport_delay + measurement_delay - comm_time; "
        "comm_time is assumed (motor driver README, ESD CAN-USB/2) and measurement_delay = "
        "comm_time / 2",
        "two_path_timing": fits["timing two-path"].as_dict() if "timing two-path" in fits else None,
        "sigma": "standard deviation of per-run fits (timing: AR-EAPO runs; plant: all runs)",
        "velocity": "motor_estimate (the ICRA 2025 loop); the IROS 2024 loop used "
        "backward_difference",
        "report": f"results/twin/{robot}/summary.md",
    }


def param_rows(result: dict) -> list[str]:
    """Markdown rows of the fitted values with their per-run spread, Gauss-Newton standard
    error and ``model_1.0``'s value."""
    twin = result["twin"]
    chosen = result["fits"][result["chosen"]]
    timing = result["fits"]["timing"]
    ge = dict(zip(chosen.names, chosen.stderr, strict=True))
    ge.update(
        {n: s for n, s in zip(timing.names, timing.stderr, strict=True) if n in cal.TIMING_FIT}
    )
    sig = result["sigma"]
    lines = [
        "| parameter | fit | per-run sd | Gauss-Newton se | model_1.0 |",
        "|---|---|---|---|---|",
    ]
    m1 = cal.base_twin(cal.Settings())
    for n in (*chosen.names, *cal.TIMING_FIT):
        v = cal.current_values(twin, [n])[0]
        ref = cal.current_values(m1, [n])[0] if n != "delay" else float("nan")
        sd, se = sig.get(n, float("nan")), ge.get(n, float("nan"))
        lines.append(f"| {n} | {v:.4g} | {sd:.2g} | {se:.2g} | {ref:.4g} |")
    return lines


def twin_cf(extra: dict) -> str:
    """The twin's Coulomb friction ``cf1 / cf2`` as :func:`analyses` recorded it."""
    return extra.get("cf", "")


def write_summary(robot: str, result: dict, extra: dict, command: str, out: Path) -> None:
    """``out/summary.md``: the fitted values, the held-out prediction tables, the reported
    torque, standstill, friction at rest, grids, loop periods and what the records cannot
    decide."""
    twin = result["twin"]
    fits = result["fits"]
    L = [f"# The {robot} twin, calibrated on the IROS 2024 records", ""]
    L += ["```bash", command, "```", ""]
    L += [
        f"Fit on experiments {result['settings']['fit_runs']}, held out "
        f"{result['settings']['holdout_runs']} (AR-EAPO and MC-PILCO). Written "
        f"{_dt.date.today().isoformat()}. The twin: `configs/twin/{robot}.yaml`.",
        "",
    ]
    L += ["## Fitted values", "", f"Chosen: `{result['chosen']}`. {twin.describe()}", ""]
    L += param_rows(result)
    L += [
        "",
        "`delay` is E = transport_delay + measurement_delay - comm_time, the time from a "
        "reply's angle sample to the onset of the torque sent in the same exchange (the loop's "
        "latency from a sample to the torque computed from it is one period plus E).",
        "",
    ]
    for label, res in fits.items():
        L.append(
            f"- `{label}`: "
            + ", ".join(f"{n}={v:.4g}" for n, v in res.as_dict().items())
            + f" (rms {res.rms:.2e} rad)"
        )
    L += [
        "",
        "Variants (held-out score ratio against `fit: plant`, per controller x slow/moving; "
        f"adopted at a mean gain of {100 * cal.ADOPT_GAIN:.0f} %):",
        "",
    ]
    for v, a in result["adoption"].items():
        L.append(f"- {v}: ratios {[round(r, 3) for r in a['ratios']]}, adopted: {a['adopted']}")
    L += [
        "",
        "## Held-out open-loop prediction",
        "",
        "Start: the logged angle and a local cubic fit of the angles within about 12 ms "
        "(AR-EAPO) or 3 rows (MC-PILCO, 91 ms) either side, at motor 1's sample time; then "
        "the logged commands open loop. Velocity errors against the local cubic's velocity "
        "at the horizon row. model_N rows: that plant with the fitted timing.",
        "",
    ]
    for c, errs in result["errors"].items():
        L += [f"### {c}, angles, all windows", "", *error_table(errs, "all", "q")]
        L += [f"### {c}, velocities, all windows", "", *error_table(errs, "all", "v")]
    L += [
        "### By regime: median |e1| + |e2| at the middle horizon [mrad]",
        "",
        f"slow: start speed |dq1| + |dq2| < {cal.SLOW_SPEED} rad/s (balancing, standstill).",
        "",
    ]
    L += [*strata_table(result["errors"]), ""]
    L += [
        "## Torque the motors report (tau_meas)",
        "",
        "FIR: weight of the command 1, 2, ... rows back (1: the reply to its own command).",
        "",
    ]
    for c, d in extra["tau_meas"].items():
        for mname, v in d.items():
            fo = v["first_order"]
            L.append(
                f"- {c} {mname}: FIR {[round(t, 3) for t in v['fir_taps']]}; first order: "
                f"delay {1e3 * fo['delay']:.2f} ms, lag {1e3 * fo['lag']:.2f} ms, gain "
                f"{fo['gain']:.3f}, rms {fo['rms']:.3f} N m"
            )
    L += ["", "## Velocity near standstill (held-out AR-EAPO, |dq_j| < 0.3 rad/s)", ""]
    for j, h in extra["standstill"].items():
        for key in (k for k in h if k != "windows"):
            d = h[key]
            L.append(
                f"- joint {j + 1} {key} ({h['windows']} windows): steps -1/0/+1 "
                f"{d['-1']:.3f}/{d['0']:.3f}/{d['1']:.3f}, |step| > 1 "
                f"{1 - d['-1'] - d['0'] - d['1']:.3f}, reversals per nonzero step "
                f"{d['reversals_per_nonzero_step']:.2f}, step lag-1 autocorrelation "
                f"{d['step_lag1_autocorrelation']:.2f}, velocity sd "
                f"{d['velocity_std_rad_s']:.3f} rad/s, angle scatter about a 20 ms quadratic "
                f"{d['angle_scatter_counts']:.2f} counts"
            )
    L += [
        "",
        "`twin+noise<s>`: the twin with white Gaussian angle noise of s counts added before "
        "the quantiser, a candidate for the dither the records show (the IROS 2024 loop's "
        "velocity is the backward difference of these angles).",
    ]
    L += ["", "## Friction at rest (all 10 runs)", ""]
    for c, sf in extra["static_friction"].items():
        if sf["rows"]:
            L.append(
                f"- {c}: {sf['rows']} rows at rest; held torque |u + G| median "
                f"{sf['quartiles'][0][1]:.3f} / {sf['quartiles'][1][1]:.3f} N m, 95 % "
                f"{sf['p95'][0]:.3f} / {sf['p95'][1]:.3f}, max {sf['max'][0]:.3f} / "
                f"{sf['max'][1]:.3f} (joint 1 / joint 2); the twin's Coulomb friction is "
                f"{twin_cf(extra)} and zero at rest"
            )
    g = extra["grids"]
    L += [
        "",
        "## Grids and the motors' own velocity (all 20 runs)",
        "",
        f"- angles on the 25/65535 rad grid: {g['angle_on_grid']:.3f}; smallest step "
        f"{g['smallest_angle_step_counts']:.3f} counts; torques on 24/4095 N m: "
        f"{g['torque_on_grid']:.3f}",
        f"- row 0 motor velocity on 45/4095 rad/s: {g['velocity_row0_on_grid']:.3f}; motor 1's "
        f"codes on every third step: {g['velocity_row0_motor1_codes_multiple_of_3']:.3f}; motor 1 "
        f"at standstill sd {g['velocity_row0_motor1_std']:.3f} rad/s (max "
        f"{g['velocity_row0_motor1_max_abs']:.3f}); "
        f"motor 2 reads {g['velocity_row0_motor2_values']}",
        "",
        "## Loop periods (all 10 runs)",
        "",
    ]
    for c, st in extra["loops"].items():
        L.append(
            f"- {c}: median {1e3 * st['median_s']:.4f} ms, late (> 1.1 dt) "
            f"{100 * st['late_fraction']:.2f} % "
            f"({100 * st['late_fraction_after_first_5']:.2f} % after the first 5 loops, "
            f"{100 * st['first_5_late_fraction']:.0f} % of the first 5), late excess quartiles "
            f"{[round(1e3 * v, 2) for v in st['late_excess_quartiles_s']]} ms, "
            f"max {1e3 * st['max_s']:.2f} ms"
        )
    L += [
        "",
        "## What the records cannot decide",
        "",
        "- `comm_time`, `measurement_delay` and `transport_delay` apart: the motion fixes "
        "only E (above); `comm_time` is the assumed value in the YAML, `measurement_delay` "
        "half of it. The controller's own computing time is not logged either.",
        "- One first-order actuation for all regimes: `tau_meas` (the driver's current "
        "estimate) lags the command by a first-order 8-10 ms (about 40 % within one 2 ms "
        "loop); the joint motion (the `timing` fit) says the torque follows faster; "
        "which part of `tau_meas`'s lag is the driver's own filter is not in the logs, nor "
        "whether the response has the two-speed shape (`timing two-path`).",
        "- Friction below about 1 rad/s: the Coulomb model `cf atan(100 dq)` cannot fit "
        "the slow (balancing) and the moving windows with one set of values (the "
        "`plant|slow windows` and `plant|moving windows` rows).",
        "- The motors' velocity estimate (ICRA 2025): the records hold one reading per run, "
        "at standstill before the loop; its behaviour in motion, its filter and its delay "
        "are not recorded.",
        "- Masses and lengths apart: only the base parameters (`scale.*`) are identifiable.",
        "- Whether the ICRA 2025 robot (a year later) had the same friction.",
        "",
        "Plots: `prediction_error.png`, `residuals.png`, `torque_response.png`, "
        "`standstill_velocity.png`.",
        "",
    ]
    (out / "summary.md").write_text("\n".join(L), encoding="utf-8")


def jsonable(result: dict, extra: dict) -> dict:
    """``summary.json``'s content: the result and the analyses as plain JSON values."""
    return {
        "settings": result["settings"],
        "chosen": result["chosen"],
        "twin": result["twin"].to_dict(),
        "fits": {
            k: {
                "values": v.as_dict(),
                "stderr": dict(zip(v.names, map(float, v.stderr), strict=True)),
                "rms": v.rms,
                "nfev": v.nfev,
                "message": v.message,
            }
            for k, v in result["fits"].items()
        },
        "adoption": result["adoption"],
        "per_run": result["per_run"],
        "sigma": result["sigma"],
        "errors": {
            c: {n: pe.summary() for n, pe in e.items()} for c, e in result["errors"].items()
        },
        **extra,
    }
