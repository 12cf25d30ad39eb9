"""Calibration of the twin on the IROS 2024 records: replay, fit and prediction error.

The experiment, in the order the code runs it:

1. **Windows.** A window starts at a logged row ``r`` of a run and covers the next ``L``
   rows. Its start state is the value and slope, at motor 1's sample time of row ``r``, of a
   least-squares cubic through the angles of rows ``r - n ... r + n`` (about 12 ms either
   side; each motor at its own sample time).
2. **Replay.** From that state the twin is integrated open loop with the logged commands
   (``tau_con`` clipped at 6 N m plus the perturbation entry the loop added), through the
   twin's actuation (each command starts to act ``transport_delay`` after its send, then the
   first-order lag) with :func:`~vimppi_controller.twin.model.lagged_rk4_step_array`, the same
   step the hardware loop uses. The torque state at the start comes from the whole command
   history of the run. The predicted angles are read at each later row's sample times.
3. **Fit.** ``scipy.optimize.least_squares`` on the angle residuals of all windows of the
   fitting runs (a soft-L1 loss, so the few windows where the motion diverges do not
   dominate), each window's start velocity a free correction to the cubic's (the cubic's
   slope is biased where the torque jumps inside its span). :func:`calibrate` fits the
   timing on the 2 ms runs and then the plant on all runs.
4. **Report.** On held-out runs: the open-loop error of angle and velocity at fixed horizons.

**Timing inside a loop** (as the hardware loop ``twin.loop`` runs it): loop ``k`` starts at
``time[k-1]``; after the controller's ``c`` seconds the command goes to motor 1 (reply
``comm_time`` later) and then to motor 2; a reply reports the angle ``measurement_delay``
before it arrives, and motor ``i``'s torque starts to move ``transport_delay`` after its
send. The replay takes ``c = 0``: the records fix only the differences between these times.
Motor 1's angle of row ``k`` is sampled at ``time[k-1] + comm - md``, motor 2's one
``comm`` later, and the command of row ``k`` starts to act on motor 1 at
``time[k] + transport_delay`` (motor 2 ``comm`` later). The joint motion therefore
determines only the *effective delay* ``E = transport_delay + measurement_delay -
comm_time``: the time from a reply's angle sample to the onset of the torque sent in the
same exchange. The loop's total latency from an angle sample to the torque computed from it
is one loop period plus ``E``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from vimppi_controller import model as m
from vimppi_controller.twin.model import (
    Actuation,
    Timing,
    TwinModel,
    lagged_rk4_step_array,
    quantise_array,
)
from vimppi_controller.twin.records import Record

#: Largest integration step of the replay [s] (long command holds are subdivided).
H_MAX = 1.0e-3
#: Rows either side of a window's start in the local cubic fit, per loop period.
POLY_HALF_WIDTH_S = 0.012
#: Event kinds of the replay.
_SAMPLE1, _SAMPLE2, _ONSET1, _ONSET2, _NOOP = range(5)


# ---------------------------------------------------------------------------
# Timing of a twin in the replay
# ---------------------------------------------------------------------------


def effective_delay(twin: TwinModel) -> float:
    """``E = transport_delay + measurement_delay - comm_time`` [s] (module docstring)."""
    return twin.actuation.transport_delay + twin.sensing.measurement_delay - twin.timing.comm_time


def sample_offsets(twin: TwinModel) -> tuple[float, float]:
    """When motor 1 and motor 2 sample their angle, after the loop's start [s] (``c = 0``)."""
    a = twin.timing.comm_time - twin.sensing.measurement_delay
    return a, a + twin.timing.comm_time


def onset_offsets(twin: TwinModel) -> tuple[float, float]:
    """When motor 1's and motor 2's torque start to move, after the loop's start [s]."""
    td = twin.actuation.transport_delay
    return td, td + twin.timing.comm_time


def sample_times(record: Record, twin: TwinModel) -> np.ndarray:
    """``(N, 2)`` when each row's angles were sampled [s] (row 0: 1 s before the loop)."""
    start = np.concatenate([[record.time[0] - 1.0], record.time[:-1]])
    a1, a2 = sample_offsets(twin)
    return np.stack([start + a1, start + a2], axis=1)


def onset_times(record: Record, twin: TwinModel) -> np.ndarray:
    """``(N, 2)`` when row ``m``'s command starts to act on each motor [s]."""
    o1, o2 = onset_offsets(twin)
    return np.stack([record.time + o1, record.time + o2], axis=1)


def applied_target(record: Record, twin: TwinModel) -> np.ndarray:
    """``(N, 2)`` the torque each row's command moves the joint toward [N m]."""
    return record.command() * np.asarray(twin.actuation.torque_scale)


def torque_history(onsets: np.ndarray, target: np.ndarray, lag: float) -> np.ndarray:
    """Applied torque at each onset, from rest: ``(N, 2)`` for onsets and targets ``(N, 2)``.

    Between the onsets of commands ``m`` and ``m + 1`` the torque follows
    ``target[m] + (tau(onset[m]) - target[m]) exp(-(t - onset[m]) / lag)``.
    """
    n = onsets.shape[0]
    tau = np.zeros_like(target)
    if n < 2:
        return tau
    decay = np.exp(-np.diff(onsets, axis=0) / lag) if lag > 0.0 else np.zeros((n - 1, 2))
    prev = np.zeros(2)
    for j in range(n - 1):
        prev = target[j] + (prev - target[j]) * decay[j]
        tau[j + 1] = prev
    return tau


def torque_at(
    t: np.ndarray, onsets: np.ndarray, target: np.ndarray, tau_on: np.ndarray, lag: float
) -> tuple[np.ndarray, np.ndarray]:
    """Applied torque and current target at times ``t (..., 2)`` (one column per motor)."""
    tau = np.zeros(t.shape)
    tgt = np.zeros(t.shape)
    for i in range(2):
        j = np.searchsorted(onsets[:, i], t[..., i], side="right") - 1
        jj = np.clip(j, 0, None)
        if lag > 0.0:
            age = np.maximum(t[..., i] - onsets[jj, i], 0.0)
            val = target[jj, i] + (tau_on[jj, i] - target[jj, i]) * np.exp(-age / lag)
        else:
            val = target[jj, i]
        tau[..., i] = np.where(j < 0, 0.0, val)
        tgt[..., i] = np.where(j < 0, 0.0, target[jj, i])
    return tau, tgt


# ---------------------------------------------------------------------------
# Windows
# ---------------------------------------------------------------------------


def local_cubic(
    t: np.ndarray, q: np.ndarray, t0: np.ndarray, degree: int = 3
) -> tuple[np.ndarray, np.ndarray]:
    """Value and slope at ``t0 (W,)`` of least-squares polynomials through ``q (W, n)``.

    ``t (W, n)`` are the sample times. Returns ``(q(t0), dq/dt(t0))``, each ``(W,)``.
    """
    span = np.maximum(np.max(np.abs(t - t0[:, None]), axis=1), 1e-9)
    s = (t - t0[:, None]) / span[:, None]
    A = np.stack([s**j for j in range(degree + 1)], axis=-1)  # (W, n, d+1)
    AtA = np.einsum("wni,wnj->wij", A, A)
    Atq = np.einsum("wni,wn->wi", A, q)
    coef = np.linalg.solve(AtA, Atq[..., None])[..., 0]
    return coef[:, 0], coef[:, 1] / span


@dataclasses.dataclass(frozen=True)
class WindowSet:
    """``W`` windows of ``L`` rows, from runs that share a loop period.

    The arrays hold data only; the times that depend on the twin's timing are
    recomputed in :func:`replay` from ``loop_start`` and ``row``.

    Attributes:
        records: the runs the windows come from.
        run: ``(W,)`` index into ``records``.
        row: ``(W,)`` start row ``r``.
        length: ``L``.
        back: commands before the start row carried as events (``K0``).
        q_meas: ``(W, L, 2)`` logged angles of rows ``r+1 ... r+L`` [rad].
        x0: ``(W, 4)`` start state at motor 1's sample time of row ``r``.
        v_meas: ``(W, L, 2)`` the local-cubic velocity of rows ``r+1 ... r+L`` [rad/s]
            (NaN where the fit would need rows past the run).
        poly_rows: the ``n`` of the cubic fits.
    """

    records: tuple[Record, ...]
    run: np.ndarray
    row: np.ndarray
    length: int
    back: int
    q_meas: np.ndarray
    x0: np.ndarray
    v_meas: np.ndarray
    poly_rows: int

    @property
    def count(self) -> int:
        return int(self.run.shape[0])


def poly_rows_for(record: Record) -> int:
    """Half-width of the local cubic in rows: about 12 ms, at least 3 rows."""
    return max(3, round(POLY_HALF_WIDTH_S / record.dt))


def make_windows(
    records: Sequence[Record],
    length: int,
    stride: int,
    twin: TwinModel,
    *,
    back: int = 4,
    with_velocity: bool = True,
) -> WindowSet:
    """Windows of ``length`` rows every ``stride`` rows of each run (same ``dt`` for all).

    The start state and the reference velocities use ``twin``'s sample times (they move
    only with ``comm_time`` and ``measurement_delay``, which the fit does not change).
    """
    if not records:
        raise ValueError("make_windows needs at least one record")
    dts = {r.dt for r in records}
    if len(dts) != 1:
        raise ValueError(f"windows of one set need one loop period, got {sorted(dts)}")
    n = poly_rows_for(records[0])
    runs, rows, qm, x0s, vms = [], [], [], [], []
    for ri, rec in enumerate(records):
        first = max(n + 1, back)
        last = rec.rows - length - 1
        starts = np.arange(first, last + 1, stride)
        if starts.size == 0:
            continue
        st = sample_times(rec, twin)
        t0 = st[starts, 0]
        offs = np.arange(-n, n + 1)
        x0 = np.zeros((starts.size, 4))
        for i in range(2):
            near = starts[:, None] + offs
            q, v = local_cubic(st[near, i], rec.pos[near, i], t0)
            x0[:, i] = q
            x0[:, 2 + i] = v
        idx = starts[:, None] + np.arange(1, length + 1)
        qm.append(rec.pos[idx])
        vm = np.full((starts.size, length, 2), np.nan)
        if with_velocity:
            ok = idx + n < rec.rows
            for i in range(2):
                sel = np.where(ok)
                rr = idx[sel]
                near = rr[:, None] + offs
                _, v = local_cubic(st[near, i], rec.pos[near, i], st[rr, i])
                vm[sel[0], sel[1], i] = v
        vms.append(vm)
        runs.append(np.full(starts.size, ri))
        rows.append(starts)
        x0s.append(x0)
    if not runs:
        raise ValueError(f"no window of {length} rows fits in these records")
    return WindowSet(
        records=tuple(records),
        run=np.concatenate(runs),
        row=np.concatenate(rows),
        length=length,
        back=back,
        q_meas=np.concatenate(qm),
        x0=np.concatenate(x0s),
        v_meas=np.concatenate(vms),
        poly_rows=n,
    )


def subset(ws: WindowSet, mask: np.ndarray) -> WindowSet:
    """The windows where ``mask`` holds."""
    return dataclasses.replace(
        ws,
        run=ws.run[mask],
        row=ws.row[mask],
        q_meas=ws.q_meas[mask],
        x0=ws.x0[mask],
        v_meas=ws.v_meas[mask],
    )


# ---------------------------------------------------------------------------
# Replay
# ---------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class FastPath:
    """A second torque path, for testing what the twin's one-lag actuation leaves out.

    ``fraction`` of every command change reaches the joint with time constant ``lag``; the
    rest with the twin's ``actuation.lag`` (both after ``transport_delay``). The motors'
    reported torque has this shape (about half within one 2 ms loop, the rest over about
    10 ms). ``TwinModel`` has no such field: the hardware loop runs one lag.
    """

    fraction: float = 0.0
    lag: float = 0.0


def _stage_torques(
    tau: np.ndarray, tgt: np.ndarray, lag: float, h: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A first-order path's torque at the RK4 stage times ``0, h/2, h``."""
    if lag <= 0.0:
        return tgt, tgt, tgt
    e_half = np.exp(-0.5 * h / lag)[..., None]
    return tau, tgt + (tau - tgt) * e_half, tgt + (tau - tgt) * e_half * e_half


def _rk4_stage_step(
    p: m.ModelParams, x: np.ndarray, u0: np.ndarray, uh: np.ndarray, u1: np.ndarray, h: np.ndarray
) -> np.ndarray:
    """RK4 with given stage torques (the arithmetic of ``lagged_rk4_step_array``)."""
    f = m.xdot_terms
    q1, q2, v1, v2 = x[:, 0], x[:, 1], x[:, 2], x[:, 3]
    hh = 0.5 * h
    a = f(p, q1, q2, v1, v2, u0[:, 0], u0[:, 1], np)
    b = f(p, q1 + hh * a[0], q2 + hh * a[1], v1 + hh * a[2], v2 + hh * a[3], uh[:, 0], uh[:, 1], np)
    c = f(p, q1 + hh * b[0], q2 + hh * b[1], v1 + hh * b[2], v2 + hh * b[3], uh[:, 0], uh[:, 1], np)
    d = f(p, q1 + h * c[0], q2 + h * c[1], v1 + h * c[2], v2 + h * c[3], u1[:, 0], u1[:, 1], np)
    return np.stack(
        [x[:, i] + h * ((a[i] + 2.0 * (b[i] + c[i]) + d[i]) / 6.0) for i in range(4)], axis=1
    )


@dataclasses.dataclass(frozen=True)
class Replay:
    """Open-loop prediction of a window set: ``q``, ``v`` ``(W, L, 2)`` at the sample times."""

    q: np.ndarray
    v: np.ndarray


def replay(
    twin: TwinModel,
    ws: WindowSet,
    *,
    h_max: float = H_MAX,
    velocity_offset: np.ndarray | None = None,
    fast: FastPath | None = None,
) -> Replay:
    """Integrate every window of ``ws`` open loop through ``twin`` (module docstring).

    Args:
        twin: plant, actuation and timing.
        ws: the windows.
        h_max: largest integration step [s].
        velocity_offset: optional ``(W, 2)`` added to the start velocities.
        fast: an optional second torque path (:class:`FastPath`; not the loop's physics).
    """
    W, L, K0 = ws.count, ws.length, ws.back
    p = twin.plant_params().as_floats()
    lag = twin.actuation.lag
    # per run: targets, onsets and the torque at each onset (from rest)
    hist = []
    for rec in ws.records:
        on = onset_times(rec, twin)
        tg = applied_target(rec, twin)
        hist.append((on, tg, torque_history(on, tg, lag), sample_times(rec, twin)))
    two = fast is not None and fast.fraction > 0.0
    if two:
        tauf0 = np.empty((W, 2))
        hist_f = [torque_history(on, tg, fast.lag) for on, tg, _, _ in hist]
    t0 = np.empty(W)
    tau0 = np.empty((W, 2))
    tgt0 = np.empty((W, 2))
    s_t = np.empty((W, L, 2))
    o_t = np.empty((W, L + K0, 2))
    o_v = np.empty((W, L + K0, 2))
    for ri, (on, tg, ton, st) in enumerate(hist):
        sel = np.where(ws.run == ri)[0]
        if sel.size == 0:
            continue
        r = ws.row[sel]
        t0[sel] = st[r, 0]
        a, b = torque_at(np.stack([t0[sel], t0[sel]], axis=1), on, tg, ton, lag)
        tau0[sel], tgt0[sel] = a, b
        if two:
            tauf0[sel] = torque_at(
                np.stack([t0[sel], t0[sel]], axis=1), on, tg, hist_f[ri], fast.lag
            )[0]
        s_t[sel] = st[r[:, None] + np.arange(1, L + 1)]
        cm = r[:, None] + np.arange(-K0, L)
        o_t[sel] = on[cm]
        o_v[sel] = tg[cm]
    t_end = s_t.reshape(W, -1).max(axis=1)
    # events: samples, then onsets (those at or before t0 are in the start torque)
    ev_t = np.concatenate([s_t[:, :, 0], s_t[:, :, 1], o_t[:, :, 0], o_t[:, :, 1]], axis=1)
    ev_k = np.concatenate(
        [
            np.full((W, L), _SAMPLE1),
            np.full((W, L), _SAMPLE2),
            np.full((W, L + K0), _ONSET1),
            np.full((W, L + K0), _ONSET2),
        ],
        axis=1,
    )
    slot = np.concatenate(
        [np.tile(np.arange(L), (W, 2)), np.zeros((W, 2 * (L + K0)), dtype=int)], axis=1
    )
    ev_v = np.concatenate([np.zeros((W, 2 * L)), o_v[:, :, 0], o_v[:, :, 1]], axis=1)
    is_onset = ev_k >= _ONSET1
    dead = is_onset & ((ev_t <= t0[:, None]) | (ev_t > t_end[:, None]))
    ev_k = np.where(dead, _NOOP, ev_k)
    ev_t = np.clip(ev_t, t0[:, None], t_end[:, None])
    order = np.argsort(ev_t, axis=1, kind="stable")
    ev_t = np.take_along_axis(ev_t, order, 1)
    ev_k = np.take_along_axis(ev_k, order, 1)
    ev_v = np.take_along_axis(ev_v, order, 1)
    slot = np.take_along_axis(slot, order, 1)
    h_all = np.diff(np.concatenate([t0[:, None], ev_t], axis=1), axis=1)
    x = ws.x0.copy()
    if velocity_offset is not None:
        x[:, 2:] += velocity_offset
    tau = tau0.copy()
    tgt = tgt0.copy()
    if two:
        tauf = tauf0.copy()
        alpha = fast.fraction
    q_out = np.full((W, L, 2), np.nan)
    v_out = np.full((W, L, 2), np.nan)
    wi = np.arange(W)
    for k in range(ev_t.shape[1]):
        h = h_all[:, k]
        hmax = float(h.max())
        if hmax > 0.0:
            n_sub = max(1, math.ceil(hmax / h_max - 1e-9))
            hs = h / n_sub
            for _ in range(n_sub):
                if two:
                    s0, sh, s1 = _stage_torques(tau, tgt, lag, hs)
                    f0, fh, f1 = _stage_torques(tauf, tgt, fast.lag, hs)
                    x = _rk4_stage_step(
                        p,
                        x,
                        (1.0 - alpha) * s0 + alpha * f0,
                        (1.0 - alpha) * sh + alpha * fh,
                        (1.0 - alpha) * s1 + alpha * f1,
                        hs,
                    )
                    tau, tauf = s1 * np.ones_like(tau), f1 * np.ones_like(tau)
                else:
                    x, tau = lagged_rk4_step_array(p, x, tau, tgt, lag, hs)
        kind = ev_k[:, k]
        for motor, s_kind, o_kind in ((0, _SAMPLE1, _ONSET1), (1, _SAMPLE2, _ONSET2)):
            on = kind == o_kind
            if on.any():
                tgt[on, motor] = ev_v[on, k]
            sm = kind == s_kind
            if sm.any():
                q_out[wi[sm], slot[sm, k], motor] = x[sm, motor]
                v_out[wi[sm], slot[sm, k], motor] = x[sm, 2 + motor]
    return Replay(q=q_out, v=v_out)


# ---------------------------------------------------------------------------
# The fit
# ---------------------------------------------------------------------------

#: Fit parameters: name -> (lower, upper, scale). ``delay`` is ``E`` (module docstring),
#: ``scale.*`` multiply the base parameters of the rigid body, ``torque_scale*`` the torque.
PARAMETERS: dict[str, tuple[float, float, float]] = {
    "plant.cf1": (0.0, 1.0, 0.05),
    "plant.cf2": (0.0, 1.0, 0.05),
    "plant.b1": (0.0, 0.5, 0.01),
    "plant.b2": (0.0, 0.5, 0.01),
    "plant.Ir": (0.0, 1.0e-3, 5.0e-5),
    "delay": (-1.0e-3, 0.02, 1.0e-3),
    "actuation.lag": (0.0, 0.05, 2.0e-3),
    "torque_scale1": (0.5, 1.5, 0.05),
    "torque_scale2": (0.5, 1.5, 0.05),
    "scale.A": (0.5, 1.5, 0.05),
    "scale.I2": (0.5, 1.5, 0.05),
    "scale.mr1": (0.5, 1.5, 0.05),
    "scale.mr2": (0.5, 1.5, 0.05),
    "fast.fraction": (0.0, 1.0, 0.1),
    "fast.lag": (0.0, 0.01, 1.0e-3),
}
#: The base fit: friction and motor inertia, the effective delay and the lag.
BASE_FIT: tuple[str, ...] = (
    "plant.cf1",
    "plant.cf2",
    "plant.b1",
    "plant.b2",
    "plant.Ir",
    "delay",
    "actuation.lag",
)
#: Extensions tested on held-out runs.
VARIANTS: dict[str, tuple[str, ...]] = {
    "base": BASE_FIT,
    "torque_scale": (*BASE_FIT, "torque_scale1", "torque_scale2"),
    "rigid_body": (*BASE_FIT, "scale.A", "scale.I2", "scale.mr1", "scale.mr2"),
    "two_path": (*BASE_FIT, "fast.fraction", "fast.lag"),
}
#: Start values of the parameters a twin does not hold.
_DEFAULTS = {"fast.fraction": 0.5, "fast.lag": 0.5e-3}


def scaled_plant(plant: Mapping[str, float], scales: Mapping[str, float]) -> dict[str, float]:
    """The plant with its base parameters scaled, ``l1`` and ``m2`` kept.

    ``A = I1 + m2 l1^2``, ``I2``, ``mr1 = m1 r1 + m2 l1`` (gravity of link 1) and
    ``mr2 = m2 r2`` (gravity of link 2 and the coupling ``m2 l1 r2``) are the combinations
    the motion determines; each scale multiplies one of them and the result is written back
    as ``I1``, ``I2``, ``r1`` and ``r2``.
    """
    p = dict(plant)
    m1, m2, l1 = p["m1"], p["m2"], p["l1"]
    A = (p["I1"] + m2 * l1**2) * scales.get("scale.A", 1.0)
    I2 = p["I2"] * scales.get("scale.I2", 1.0)
    mr1 = (m1 * p["r1"] + m2 * l1) * scales.get("scale.mr1", 1.0)
    mr2 = m2 * p["r2"] * scales.get("scale.mr2", 1.0)
    p["I1"] = A - m2 * l1**2
    p["I2"] = I2
    p["r1"] = (mr1 - m2 * l1) / m1
    p["r2"] = mr2 / m2
    return p


def apply_values(
    base: TwinModel, values: Mapping[str, float], name: str | None = None
) -> TwinModel:
    """``base`` with fit parameters set; ``delay`` moves ``transport_delay`` only."""
    prefixes = ("plant.", "actuation.", "sensing.")
    direct = {k: v for k, v in values.items() if k.startswith(prefixes)}
    twin = base.replace(direct, name=name)
    scales = {k: v for k, v in values.items() if k.startswith("scale.")}
    if scales:
        twin = dataclasses.replace(twin, plant=scaled_plant(twin.plant, scales))
    ts = list(twin.actuation.torque_scale)
    if "torque_scale1" in values:
        ts[0] = float(values["torque_scale1"])
    if "torque_scale2" in values:
        ts[1] = float(values["torque_scale2"])
    td = twin.actuation.transport_delay
    if "delay" in values:
        td = float(values["delay"]) - twin.sensing.measurement_delay + twin.timing.comm_time
    return dataclasses.replace(
        twin,
        actuation=Actuation(
            transport_delay=max(0.0, td), lag=twin.actuation.lag, torque_scale=tuple(ts)
        ),
    )


def fast_path(values: Mapping[str, float]) -> FastPath | None:
    """The :class:`FastPath` of fit values that name one, else ``None``."""
    if "fast.fraction" not in values:
        return None
    return FastPath(float(values["fast.fraction"]), float(values.get("fast.lag", 0.0)))


def current_values(twin: TwinModel, names: Sequence[str]) -> np.ndarray:
    """The fit parameters' values in ``twin`` (scales read as 1)."""
    out = []
    for name in names:
        if name == "delay":
            out.append(effective_delay(twin))
        elif name.startswith("scale."):
            out.append(1.0)
        elif name in _DEFAULTS:
            out.append(_DEFAULTS[name])
        elif name.startswith("torque_scale"):
            out.append(twin.actuation.torque_scale[int(name[-1]) - 1])
        else:
            out.append(twin.value(name))
    return np.asarray(out, dtype=float)


@dataclasses.dataclass(frozen=True)
class FitResult:
    """What :func:`fit` found."""

    twin: TwinModel
    fast: FastPath | None
    names: tuple[str, ...]
    values: np.ndarray
    stderr: np.ndarray
    cost: float
    rms: float
    nfev: int
    message: str

    def as_dict(self) -> dict[str, float]:
        return {n: float(v) for n, v in zip(self.names, self.values, strict=True)}


def residuals(
    twin: TwinModel,
    sets: Sequence[WindowSet],
    h_max: float = H_MAX,
    velocity_offsets: Sequence[np.ndarray] | None = None,
    fast: FastPath | None = None,
) -> np.ndarray:
    """Angle residuals (prediction minus log) of every window row, flattened [rad].

    The order is set by set, window by window, row by row, joint by joint; a window that
    diverged to NaN counts 1 rad per entry.
    """
    out = []
    for si, ws in enumerate(sets):
        off = None if velocity_offsets is None else velocity_offsets[si]
        rp = replay(twin, ws, h_max=h_max, velocity_offset=off, fast=fast)
        out.append((rp.q - ws.q_meas).ravel())
    res = np.concatenate(out)
    return np.where(np.isfinite(res), res, 1.0)


def fit(
    base: TwinModel,
    sets: Sequence[WindowSet],
    names: Sequence[str] = BASE_FIT,
    *,
    start: Mapping[str, float] | None = None,
    loss_scale: float = 0.01,
    free_velocity: bool = True,
    velocity_sigma: float = 1.0,
    max_nfev: int = 40,
    progress: Callable[[str], None] | None = None,
) -> FitResult:
    """Least-squares fit of ``names`` to the windows' angles (``scipy.optimize.least_squares``).

    Args:
        base: the twin whose other values stay fixed.
        sets: window sets (one per loop period).
        names: keys of :data:`PARAMETERS`.
        start: start values (default: ``base``'s).
        loss_scale: the soft-L1 loss's scale [rad]: residuals beyond it count linearly.
        free_velocity: fit each window's start velocity too (a correction to the local
            cubic's, with a prior of ``velocity_sigma`` [rad/s] weighted like
            ``loss_scale``). The cubic's slope is biased where the torque jumps inside its
            span, and that bias would otherwise be read as a delay.
        max_nfev: budget of Jacobian evaluations.
        progress: called with a line per evaluation.
    """
    from scipy.optimize import least_squares
    from scipy.sparse import lil_matrix

    names = tuple(names)
    unknown = [n for n in names if n not in PARAMETERS]
    if unknown:
        raise ValueError(f"unknown fit parameter(s) {unknown}: choose from {', '.join(PARAMETERS)}")
    lo = np.array([PARAMETERS[n][0] for n in names])
    hi = np.array([PARAMETERS[n][1] for n in names])
    if "delay" in names:  # transport_delay >= 0
        i = names.index("delay")
        lo[i] = max(lo[i], base.sensing.measurement_delay - base.timing.comm_time)
    xs = np.array([PARAMETERS[n][2] for n in names])
    x0 = current_values(base, names)
    if start:
        x0 = np.array([start.get(n, v) for n, v in zip(names, x0, strict=True)])
    x0 = np.clip(x0, lo + 1e-12, hi - 1e-12)
    P = len(names)
    counts = [ws.count for ws in sets]
    n_vel = 2 * sum(counts) if free_velocity else 0
    count = [0]

    def split(z: np.ndarray) -> tuple[np.ndarray, list[np.ndarray] | None]:
        if not free_velocity:
            return z, None
        offs, at = [], P
        for c in counts:
            offs.append(z[at : at + 2 * c].reshape(c, 2))
            at += 2 * c
        return z[:P], offs

    def fun(z: np.ndarray) -> np.ndarray:
        theta, offs = split(z)
        values = dict(zip(names, theta, strict=True))
        r = residuals(
            apply_values(base, values), sets, velocity_offsets=offs, fast=fast_path(values)
        )
        count[0] += 1
        if progress is not None and count[0] % max(1, P + 2) == 1:
            vals = ", ".join(f"{n}={v:.4g}" for n, v in zip(names, theta, strict=True))
            progress(f"  eval {count[0]:4d}: rms {np.sqrt(np.mean(r * r)):.3e} rad | {vals}")
        if free_velocity:
            r = np.concatenate([r, z[P:] * (loss_scale / velocity_sigma)])
        return r

    jac_sparsity = None
    z0 = x0
    lo_z, hi_z, xs_z = lo, hi, xs
    if free_velocity:
        n_res = sum(2 * ws.count * ws.length for ws in sets)
        S = lil_matrix((n_res + n_vel, P + n_vel), dtype=int)
        S[:n_res, :P] = 1
        row = col = 0
        for ws in sets:
            per = 2 * ws.length
            for _ in range(ws.count):
                S[row : row + per, P + col : P + col + 2] = 1
                row += per
                col += 2
        for j in range(n_vel):
            S[n_res + j, P + j] = 1
        jac_sparsity = S.tocsr()
        z0 = np.concatenate([x0, np.zeros(n_vel)])
        lo_z = np.concatenate([lo, np.full(n_vel, -np.inf)])
        hi_z = np.concatenate([hi, np.full(n_vel, np.inf)])
        xs_z = np.concatenate([xs, np.full(n_vel, 0.05)])
    sol = least_squares(
        fun,
        z0,
        bounds=(lo_z, hi_z),
        x_scale=xs_z,
        loss="soft_l1",
        f_scale=loss_scale,
        diff_step=1e-3,
        jac_sparsity=jac_sparsity,
        max_nfev=max_nfev,
        tr_solver="lsmr" if free_velocity else "exact",
    )
    theta = sol.x[:P]
    stderr = _stderr(sol, P)
    values = dict(zip(names, theta, strict=True))
    twin = apply_values(base, values)
    fun_angles = sol.fun[: sol.fun.size - n_vel]
    return FitResult(
        twin=twin,
        fast=fast_path(values),
        names=names,
        values=theta,
        stderr=stderr,
        cost=float(sol.cost),
        rms=float(np.sqrt(np.mean(fun_angles**2))),
        nfev=int(sol.nfev),
        message=str(sol.message),
    )


def _stderr(sol: Any, n_global: int) -> np.ndarray:
    """Gauss-Newton standard errors of the first ``n_global`` parameters.

    The per-window velocities are eliminated by the Schur complement. White, independent
    residuals are assumed, which overlapping windows are not: read these as a lower bound
    (the spread of per-run fits is the honest uncertainty).
    """
    from scipy.sparse import csc_matrix
    from scipy.sparse.linalg import spsolve

    J = sol.jac
    dof = max(1, J.shape[0] - J.shape[1])
    s2 = 2.0 * sol.cost / dof
    if hasattr(J, "toarray"):
        J = csc_matrix(J)
        Jt = J[:, :n_global].toarray()
        Jv = J[:, n_global:]
        A = Jt.T @ Jt
        if Jv.shape[1]:
            B = np.asarray(Jv.T @ Jt)
            D = csc_matrix(Jv.T @ Jv)
            A = A - B.T @ np.asarray(spsolve(D, B)).reshape(B.shape)
    else:
        J = np.asarray(J)
        A = J.T @ J
        if J.shape[1] > n_global:
            Jt, Jv = J[:, :n_global], J[:, n_global:]
            B = Jv.T @ Jt
            A = Jt.T @ Jt - B.T @ np.linalg.solve(Jv.T @ Jv, B)
    try:
        cov = np.linalg.pinv(A) * s2
    except np.linalg.LinAlgError:
        return np.full(n_global, np.nan)
    return np.sqrt(np.clip(np.diag(cov), 0.0, None))


# ---------------------------------------------------------------------------
# The prediction-error report
# ---------------------------------------------------------------------------


def horizon_rows(ws: WindowSet, horizons: Sequence[float]) -> list[int]:
    """For each horizon [s], the window row (0-based, into ``L``) closest to it."""
    dt = ws.records[0].dt
    out = []
    for h in horizons:
        k = max(1, round(h / dt)) - 1
        if k >= ws.length:
            raise ValueError(f"horizon {h} s needs {k + 1} rows, the windows have {ws.length}")
        out.append(k)
    return out


#: Windows whose start speed ``|dq1| + |dq2|`` is below this are "slow" (balancing,
#: standstill) in the report; the others "moving" [rad/s].
SLOW_SPEED = 1.0


@dataclasses.dataclass(frozen=True)
class PredictionError:
    """Open-loop errors of one twin on one window set at a few horizons.

    ``q_err`` and ``v_err`` are ``(W, len(horizons), 2)``: absolute angle error [rad] and
    velocity error against the local-cubic velocity [rad/s], per joint; ``curve`` is the
    median angle error of every window row, ``(L, 2)``; ``moving`` marks the windows whose
    start speed is at least :data:`SLOW_SPEED`.
    """

    name: str
    horizons: tuple[float, ...]
    actual: tuple[float, ...]
    q_err: np.ndarray
    v_err: np.ndarray
    curve: np.ndarray
    moving: np.ndarray
    row_dt: float

    def summary(self) -> dict[str, Any]:
        """Quartiles (25, 50, 75 %) per stratum, horizon and joint, JSON-ready."""
        out: dict[str, Any] = {"name": self.name}
        strata = {"all": np.ones_like(self.moving), "slow": ~self.moving, "moving": self.moving}
        for label, mask in strata.items():
            block: dict[str, Any] = {"windows": int(mask.sum())}
            for hi, h in enumerate(self.horizons):
                row: dict[str, Any] = {"actual_s": self.actual[hi]}
                for name, arr in (("q", self.q_err), ("v", self.v_err)):
                    for j in range(2):
                        a = arr[mask, hi, j]
                        a = a[np.isfinite(a)]
                        row[f"{name}{j + 1}"] = (
                            [float(v) for v in np.percentile(a, [25, 50, 75])] if a.size else []
                        )
                block[f"{h:g}"] = row
            out[label] = block
        return out

    def score(self, horizon_index: int, mask: np.ndarray | None = None) -> float:
        """Median over windows of ``|e_q1| + |e_q2|`` at one horizon [rad]."""
        e = self.q_err[:, horizon_index].sum(axis=1)
        if mask is not None:
            e = e[mask]
        return float(np.nanmedian(e))


def prediction_error(
    twin: TwinModel,
    ws: WindowSet,
    horizons: Sequence[float],
    name: str | None = None,
    fast: FastPath | None = None,
) -> PredictionError:
    """Open-loop angle and velocity errors of ``twin`` on ``ws`` at ``horizons`` [s]."""
    rows = horizon_rows(ws, horizons)
    rp = replay(twin, ws, fast=fast)
    dt = ws.records[0].dt
    err = np.abs(rp.q - ws.q_meas)
    return PredictionError(
        name=name or twin.name,
        horizons=tuple(float(h) for h in horizons),
        actual=tuple(float((k + 1) * dt) for k in rows),
        q_err=err[:, rows],
        v_err=np.abs(rp.v[:, rows] - ws.v_meas[:, rows]),
        curve=np.nanmedian(err, axis=0),
        moving=np.abs(ws.x0[:, 2]) + np.abs(ws.x0[:, 3]) >= SLOW_SPEED,
        row_dt=dt,
    )


# ---------------------------------------------------------------------------
# The torque the motors report, and the velocity the loop computes
# ---------------------------------------------------------------------------


def reported_torque(
    record: Record,
    delay: float,
    lag: float,
    scale: float | Sequence[float] = 1.0,
    fast: FastPath | None = None,
) -> np.ndarray:
    """``(N, 2)`` a delayed first-order response of the command at the rows' sample times.

    ``delay`` is counted from the reply's angle sample to the onset (like ``E``), so the
    reply to a command sees it only if ``delay < 0``; ``fast`` mixes in a second path.
    Row 0 is 0.
    """
    twin = TwinModel(
        actuation=Actuation(transport_delay=max(0.0, delay), lag=lag),
        timing=Timing(comm_time=max(0.0, -delay)),
    )
    on = onset_times(record, twin)
    tg = record.command() * np.asarray(scale, dtype=float)
    ton = torque_history(on, tg, lag)
    st = sample_times(record, twin)
    tau, _ = torque_at(st, on, tg, ton, lag)
    if fast is not None and fast.fraction > 0.0:
        tf, _ = torque_at(st, on, tg, torque_history(on, tg, fast.lag), fast.lag)
        tau = (1.0 - fast.fraction) * tau + fast.fraction * tf
    tau[0] = 0.0
    return tau


def fit_reported_torque(
    records: Sequence[Record], motor: int, two_path: bool = False
) -> dict[str, float]:
    """Delay, lag and gain of a first-order model of ``tau_meas`` (one motor, rows >= 1).

    ``two_path``: a fraction of each change arrives with a short lag of its own (``fast``
    of :class:`FastPath`), the rest with ``lag``.
    """
    from scipy.optimize import least_squares

    def fun(th: np.ndarray) -> np.ndarray:
        out = []
        fast = FastPath(th[3], th[4]) if two_path else None
        for rec in records:
            s = [1.0, 1.0]
            s[motor] = th[2]
            pred = reported_torque(rec, th[0], th[1], s, fast)[1:, motor]
            out.append(pred - rec.tau_meas[1:, motor])
        return np.concatenate(out)

    x0 = [1.0e-3, 3.0e-3, 1.0]
    lo = [-2.0e-3, 1.0e-5, 0.5]
    hi = [0.02, 0.05, 1.5]
    xs = [1e-3, 1e-3, 0.05]
    if two_path:
        x0 += [0.5, 0.5e-3]
        lo += [0.0, 0.0]
        hi += [1.0, 0.01]
        xs += [0.1, 1e-3]
    sol = least_squares(fun, x0, bounds=(lo, hi), x_scale=xs, diff_step=1e-3)
    out = {"delay": float(sol.x[0]), "lag": float(sol.x[1]), "gain": float(sol.x[2])}
    if two_path:
        out.update(fast_fraction=float(sol.x[3]), fast_lag=float(sol.x[4]))
    out["rms"] = float(np.sqrt(np.mean(sol.fun**2)))
    return out


def reported_torque_fir(records: Sequence[Record], motor: int, taps: int) -> np.ndarray:
    """Least-squares impulse response of ``tau_meas[k]`` on the commands of rows ``k-1, k-2 ...``.

    Returns ``(taps,)``: entry ``j`` is the weight of the command ``j + 1`` rows back (entry 0:
    the reply to its own command).
    """
    A, b = [], []
    for rec in records:
        u = rec.command()[:, motor]
        y = rec.tau_meas[:, motor]
        k = np.arange(taps + 1, rec.rows)
        A.append(np.stack([u[k - 1 - j] for j in range(taps)] + [np.ones(k.size)], axis=1))
        b.append(y[k])
    coef, *_ = np.linalg.lstsq(np.concatenate(A), np.concatenate(b), rcond=None)
    return coef[:taps]


def backward_difference_counts(q: np.ndarray, quantum: float) -> np.ndarray:
    """Steps of quantised angles ``q (..., n)`` along the last axis, in counts (integers)."""
    return np.rint(np.diff(q, axis=-1) / quantum).astype(int)


def step_histogram(counts: np.ndarray, span: int = 3) -> dict[str, float]:
    """Fractions of the steps ``-span ... span`` (beyond: ``'>'``) and of reversals.

    A reversal is a nonzero step followed, after any zero steps, by one of the other sign
    within the same row of ``counts`` ``(..., n)``.
    """
    c = counts.reshape(-1, counts.shape[-1])
    flat = c.ravel()
    out = {str(k): float(np.mean(flat == k)) for k in range(-span, span + 1)}
    out[">"] = float(np.mean(np.abs(flat) > span))
    rev = 0
    nz_total = 0
    for row in c:
        nz = row[row != 0]
        nz_total += max(0, nz.size - 1)
        rev += int(np.sum(np.sign(nz[1:]) != np.sign(nz[:-1])))
    out["reversals_per_nonzero_step"] = float(rev / nz_total) if nz_total else float("nan")
    return out


def simulated_counts(twin: TwinModel, ws: WindowSet) -> np.ndarray:
    """The twin's backward-difference steps in counts, ``(W, 2, L-1)``, as the loop logs them."""
    rp = replay(twin, ws)
    qq = quantise_array(rp.q, twin.sensing.position_quantum)
    return backward_difference_counts(np.moveaxis(qq, 1, 2), twin.sensing.position_quantum)


def logged_counts(ws: WindowSet, quantum: float) -> np.ndarray:
    """The records' steps in counts over the same windows, ``(W, 2, L-1)``."""
    return backward_difference_counts(np.moveaxis(ws.q_meas, 1, 2), quantum)


def standstill_report(
    twin: TwinModel,
    records: Sequence[Record],
    speed: float = 0.3,
    length: int = 10,
    noise: Sequence[float] = (0.2, 0.35, 0.5),
    seed: int = 0,
) -> dict[int, dict[str, Any]]:
    """The loop's backward-difference velocity near standstill: records against the twin.

    Windows of ``length`` rows every 5 rows whose start velocity of joint ``j`` is below
    ``speed`` [rad/s]; the twin replays each window open loop from the same state and its
    angles are quantised as the driver does. Per joint and source: the step histogram
    (counts per loop), reversals, the velocity's standard deviation and the angle's scatter
    about a per-window quadratic [counts] (quantisation of a smooth motion alone gives at most
    ``1/sqrt(12) = 0.29``). ``noise``: the twin again with white Gaussian angle noise of
    that many counts added before the quantiser (``twin+noise<sigma>``), a candidate for
    what the records show and the twin lacks.
    """
    q = twin.sensing.position_quantum
    ws = make_windows(records, length, 5, twin, with_velocity=False)
    rp = replay(twin, ws)
    sim_q = quantise_array(rp.q, q)
    period = float(np.median(np.concatenate([r.loop_periods() for r in records])))
    s = np.arange(length) - 0.5 * (length - 1)
    A = np.stack([np.ones(length), s, s * s], axis=1)
    proj = A @ np.linalg.pinv(A)
    out: dict[int, dict[str, Any]] = {}
    for j in range(2):
        still = np.abs(ws.x0[:, 2 + j]) < speed
        block: dict[str, Any] = {"windows": int(still.sum())}
        rng = np.random.default_rng(seed)
        sources = [("records", ws.q_meas), ("twin", sim_q)]
        for sigma in noise:
            noisy = quantise_array(rp.q + sigma * q * rng.standard_normal(rp.q.shape), q)
            sources.append((f"twin+noise{sigma:g}", noisy))
        for key, qq in sources:
            angles = qq[still, :, j] / q
            counts = np.rint(np.diff(angles, axis=1)).astype(int)
            h = step_histogram(counts)
            h["velocity_std_rad_s"] = float(np.std(counts * q / period))
            resid = angles - angles @ proj.T
            h["angle_scatter_counts"] = float(np.sqrt(np.mean(resid**2)))
            c = counts - counts.mean(axis=1, keepdims=True)
            den = np.sum(c * c)
            h["step_lag1_autocorrelation"] = (
                float(np.sum(c[:, 1:] * c[:, :-1]) / den) if den > 0 else float("nan")
            )
            block[key] = h
        out[j] = block
    return out


def static_friction(
    records: Sequence[Record], twin: TwinModel, still_s: float = 0.05
) -> dict[str, Any]:
    """The torque friction holds while a joint does not move: ``|B u + G(q)|`` at rest.

    A row counts as at rest when both angles are unchanged (to the count) over the last
    ``max(4, still_s / dt)`` rows; the applied torque is the mean command over that span
    (the lag has settled) and ``G`` the twin's gravity. At rest ``C dq = 0``, so friction
    balances this torque: its quartiles and maximum are a lower bound on the static friction
    (the plant's ``cf atan(100 dq)`` is zero at rest and at most ``0.67 cf`` below the
    encoder's resolution over that span).
    """
    p = twin.plant_params().as_floats()
    held = []
    for r in records:
        k = max(4, round(still_s / r.dt))
        u = r.command() * np.asarray(twin.actuation.torque_scale)
        still = np.ones(r.rows, dtype=bool)
        still[:k] = False
        for o in range(1, k + 1):
            still[o:] &= np.all(r.pos[o:] == r.pos[:-o], axis=1)
        idx = np.where(still)[0]
        idx = idx[idx >= k + 2]
        if idx.size == 0:
            continue
        g1, g2 = m.gravity_terms(p, r.pos[idx, 0], r.pos[idx, 1], np)
        ua = np.mean([u[idx - j] for j in range(2, k + 2)], axis=0)
        held.append(np.stack([ua[:, 0] + g1, ua[:, 1] + g2], axis=1))
    if not held:
        return {"rows": 0}
    h = np.abs(np.concatenate(held))
    return {
        "rows": int(h.shape[0]),
        "quartiles": [[float(v) for v in np.percentile(h[:, j], [25, 50, 75])] for j in range(2)],
        "p95": [float(v) for v in np.percentile(h, 95, axis=0)],
        "max": [float(v) for v in h.max(axis=0)],
    }


def loop_period_stats(records: Sequence[Record], late_factor: float = 1.1) -> dict[str, Any]:
    """Loop durations of runs with one nominal period: median, the late ones and their size."""
    dt = records[0].dt
    periods = np.concatenate([r.loop_periods() for r in records])
    first = np.concatenate([r.loop_periods()[:5] for r in records])
    late = periods > late_factor * dt
    excess = periods[late] - dt
    return {
        "dt": dt,
        "loops": int(periods.size),
        "median_s": float(np.median(periods)),
        "p99_s": float(np.percentile(periods, 99)),
        "max_s": float(periods.max()),
        "late_fraction": float(late.mean()),
        "late_fraction_after_first_5": float(
            np.mean(np.concatenate([r.loop_periods()[5:] for r in records]) > late_factor * dt)
        ),
        "late_excess_quartiles_s": [float(v) for v in np.percentile(excess, [25, 50, 75])]
        if excess.size
        else [],
        "first_5_late_fraction": float(np.mean(first > late_factor * dt)),
        "mean_excess_s": float(periods.mean() - dt),
    }


def plant_from_model(values: Mapping[str, float]) -> dict[str, float]:
    """The plant keys of an official ``model_parameters.yml`` (``tl1``/``tl2`` dropped)."""
    return {k: float(v) for k, v in values.items() if k in m.MODEL_KEYS and k not in ("tl1", "tl2")}


def synthetic_record(
    twin: TwinModel,
    time: np.ndarray,
    command: np.ndarray,
    *,
    x0: Sequence[float] = (0.0, 0.0, 0.0, 0.0),
    controller: str = "synthetic",
    dt: float | None = None,
) -> Record:
    """A log as the loop would write it for ``twin`` driven open loop by ``command``.

    The run starts at rest in ``x0`` with zero torque; the first ``4`` rows' commands must be
    zero (they are the replay's look-back). Angles are integrated with the replay's physics,
    read at the rows' sample times and quantised to ``twin.sensing.position_quantum``;
    ``vel`` holds the loop's backward differences, ``tau_pert`` and ``tau_meas`` are zero.

    Args:
        twin: the truth.
        time: ``(N,)`` row times as the loop logs them (``time[0] = 0``).
        command: ``(N, 2)`` commands, within +-6 N m.
        x0: the state at row ``4``'s sample time.
        controller, dt: labels (``dt`` defaults to the median row step).
    """
    from pathlib import Path

    time = np.asarray(time, dtype=float)
    command = np.asarray(command, dtype=float)
    n = time.shape[0]
    back = 4
    if np.any(command[:back] != 0.0):
        raise ValueError("the first 4 commands of a synthetic log must be zero")
    period = float(np.median(np.diff(time))) if dt is None else float(dt)
    zeros = np.zeros((n, 2))
    blank = Record(
        robot="pendubot",
        controller=controller,
        experiment=0,
        dt=period,
        time=time,
        pos=zeros,
        vel=zeros,
        tau_con=command,
        tau_fric=zeros,
        tau_meas=zeros,
        tau_pert=zeros,
        path=Path("<synthetic>"),
    )
    length = n - back - 1
    ws = WindowSet(
        records=(blank,),
        run=np.zeros(1, dtype=int),
        row=np.array([back]),
        length=length,
        back=back,
        q_meas=np.zeros((1, length, 2)),
        x0=np.asarray(x0, dtype=float)[None, :],
        v_meas=np.full((1, length, 2), np.nan),
        poly_rows=0,
    )
    rp = replay(twin, ws)
    pos = np.empty((n, 2))
    pos[: back + 1] = np.asarray(x0[:2])
    pos[back + 1 :] = rp.q[0]
    pos = quantise_array(pos, twin.sensing.position_quantum)
    vel = np.zeros((n, 2))
    vel[1:] = np.diff(pos, axis=0) / np.diff(time)[:, None]
    return dataclasses.replace(blank, pos=pos, vel=vel)


# ---------------------------------------------------------------------------
# The experiment: records -> fit -> held-out report
# ---------------------------------------------------------------------------

#: One motor's command and reply on the CAN bus, assumed [s]: the upstream motor driver's
#: README measured about 1500 send-reply exchanges per second with an ESD CAN-USB/2 (800
#: with a PCAN-USB). The records do not fix it (module docstring); they bound it: in
#: 99.8 % of the 2 ms loops both exchanges and the controller fit in 2 ms.
ASSUMED_COMM_TIME = 0.67e-3
#: Horizons of the report [s].
HORIZONS: tuple[float, ...] = (0.02, 0.1, 0.25)
#: Rows of the fitting and report windows, per controller: (fit L, fit stride, report L,
#: report stride). AR-EAPO: 50 ms windows every 20 ms, 250 ms every 50 ms; MC-PILCO
#: (30.3 ms rows): 4 rows every row, 9 rows every row.
WINDOWS: dict[str, tuple[int, int, int, int]] = {
    "ar_eapo": (25, 10, 125, 25),
    "mcpilco": (4, 1, 9, 1),
}
#: Variants of the plant stage tested on the held-out runs, and the one of the timing stage.
PLANT_FIT: tuple[str, ...] = ("plant.cf1", "plant.cf2", "plant.b1", "plant.b2", "plant.Ir")
TIMING_FIT: tuple[str, ...] = ("delay", "actuation.lag")
PLANT_VARIANTS: dict[str, tuple[str, ...]] = {
    "torque_scale": ("torque_scale1", "torque_scale2"),
    "rigid_body": ("scale.A", "scale.I2", "scale.mr1", "scale.mr2"),
}
#: A plant variant is adopted when it lowers the held-out score (median ``|e1| + |e2|`` at
#: 100 ms) by this fraction on average over the strata (controller x slow/moving) and
#: raises none by more than it.
ADOPT_GAIN = 0.05


@dataclasses.dataclass(frozen=True)
class Settings:
    """What :func:`calibrate` does (defaults: the committed twins)."""

    robot: str = "pendubot"
    controllers: tuple[str, ...] = ("ar_eapo", "mcpilco")
    fit_runs: tuple[int, ...] = (1, 2, 3, 4, 5, 6)
    holdout_runs: tuple[int, ...] = (7, 8, 9, 10)
    comm_time: float = ASSUMED_COMM_TIME
    max_nfev: int = 25
    per_run: bool = True
    variants: tuple[str, ...] = ("torque_scale", "rigid_body")
    two_path: bool = True
    regimes: bool = True
    stride_scale: int = 1
    records_root: str | None = None


def base_twin(settings: Settings) -> TwinModel:
    """model_1.0 with the assumed bus timing (``measurement_delay = comm_time / 2``: the
    reply's half of the exchange) and the ICRA 2025 velocity source."""
    comm = settings.comm_time
    return TwinModel(
        name=f"{settings.robot} twin",
        actuation=Actuation(transport_delay=comm / 2 + 1.0e-3, lag=2.0e-3),
        sensing=dataclasses.replace(
            TwinModel().sensing, measurement_delay=comm / 2, velocity="motor_estimate"
        ),
        timing=Timing(comm_time=comm),
    )


def _windows(records: Sequence[Record], twin: TwinModel, report: bool, scale: int) -> WindowSet:
    lf, sf, lr, sr = WINDOWS[records[0].controller]
    if report:
        return make_windows(records, lr, sr * scale, twin)
    return make_windows(records, lf, sf * scale, twin, with_velocity=False)


def calibrate(
    settings: Settings, progress: Callable[[str], None] = lambda line: None
) -> dict[str, Any]:
    """The whole experiment for one robot; returns the twin, the tables and the arrays.

    1. Timing: ``E`` and the lag from the 2 ms runs (AR-EAPO) alone, with the plant's
       friction and motor inertia, each window's start velocity free. The 30 ms rows
       of MC-PILCO cannot separate a delay from a lag (``tests/test_twin_calibration.py``).
    2. Plant: friction and motor inertia on the fitting runs of both controllers, the
       timing fixed; the variants (torque scale, rigid-body scales) the same way.
    3. Report on the held-out runs; adopt a variant only where it predicts better there.
    4. Per-run fits (the timing on each AR-EAPO run, the plant on every run) give the
       spread written as the twin's uncertainty.
    """
    from vimppi_controller.twin.records import load_records

    s = settings
    base = base_twin(s)
    fit_recs = {c: load_records(s.robot, [c], s.fit_runs, s.records_root) for c in s.controllers}
    ho_recs = {c: load_records(s.robot, [c], s.holdout_runs, s.records_root) for c in s.controllers}
    fit_sets = {c: _windows(r, base, False, s.stride_scale) for c, r in fit_recs.items()}
    ho_sets = {c: _windows(r, base, True, s.stride_scale) for c, r in ho_recs.items()}
    progress(
        f"{s.robot}: fitting windows "
        + ", ".join(f"{c} {w.count}" for c, w in fit_sets.items())
        + "; held-out windows "
        + ", ".join(f"{c} {w.count}" for c, w in ho_sets.items())
    )
    timing_set = [fit_sets["ar_eapo"]] if "ar_eapo" in fit_sets else list(fit_sets.values())
    fits: dict[str, FitResult] = {}

    def run_fit(label: str, start: TwinModel, sets: list[WindowSet], names: Sequence[str]):
        progress(f"{s.robot}: fit {label} ({', '.join(names)})")
        res = fit(start, sets, names, max_nfev=s.max_nfev, progress=progress)
        progress(f"{s.robot}: {label}: rms {res.rms:.3e} rad, {res.nfev} evaluations")
        fits[label] = res
        return res

    timing = run_fit("timing", base, timing_set, (*PLANT_FIT, *TIMING_FIT))
    tv = {n: float(v) for n, v in timing.as_dict().items() if n in TIMING_FIT}
    timed = apply_values(base, tv)
    plant = run_fit("plant", timed, list(fit_sets.values()), PLANT_FIT)
    chosen, chosen_name = plant, "plant"
    for v in s.variants:
        run_fit(f"plant+{v}", plant.twin, list(fit_sets.values()), (*PLANT_FIT, *PLANT_VARIANTS[v]))
    if s.two_path:
        run_fit("timing two-path", base, timing_set, VARIANTS["two_path"])
    if s.regimes:
        for label, want in (("slow", False), ("moving", True)):
            sets = [
                subset(w, (np.abs(w.x0[:, 2]) + np.abs(w.x0[:, 3]) >= SLOW_SPEED) == want)
                for w in fit_sets.values()
            ]
            run_fit(f"plant|{label} windows", timed, sets, PLANT_FIT)

    # -- the held-out report --------------------------------------------------------
    from vimppi_controller.model import load_model_parameters
    from vimppi_controller.twin.model import model_twin

    models: dict[str, tuple[TwinModel, FastPath | None]] = {}
    ref = reference_dir()
    for key in ("1.0", "2.0", "3.0"):
        path = ref / f"design_C.1_model_{key}_model_parameters.yml"
        if path.is_file():
            pl = plant_from_model(load_model_parameters(path))
            models[f"model_{key}"] = (model_twin(pl, f"model_{key}", like=timed), None)
            if key == "3.0":
                com = dict(pl)
                com["I1"] = pl["I1"] + pl["m1"] * pl["r1"] ** 2
                com["I2"] = pl["I2"] + pl["m2"] * pl["r2"] ** 2
                models["model_3.0, I as CoM inertia"] = (
                    model_twin(com, "model_3.0 CoM", like=timed),
                    None,
                )
    ideal = dataclasses.replace(
        base,
        actuation=Actuation(transport_delay=base.timing.comm_time - base.sensing.measurement_delay),
    )
    models["model_1.0, no delay or lag"] = (
        dataclasses.replace(ideal, name="model_1.0 ideal"),
        None,
    )
    for label, res in fits.items():
        if label.startswith("plant"):
            models[f"fit: {label}"] = (res.twin, None)
    # the timing stage's plant: friction and motor inertia as the 2 ms runs alone see them
    models["fit: timing stage (AR-EAPO runs only)"] = (timing.twin, None)
    if "timing two-path" in fits:
        tp = fits["timing two-path"]
        tp_twin = apply_values(
            plant.twin, {n: v for n, v in tp.as_dict().items() if n in TIMING_FIT}
        )
        models["fit: plant, two-path timing"] = (tp_twin, tp.fast)
    errors: dict[str, dict[str, PredictionError]] = {}
    for c, ws in ho_sets.items():
        hz = (
            HORIZONS
            if c == "ar_eapo"
            else tuple((k + 1) * ws.records[0].dt for k in horizon_rows(ws, HORIZONS))
        )
        errors[c] = {
            name: prediction_error(tw, ws, hz, name=name, fast=fp)
            for name, (tw, fp) in models.items()
        }
        progress(f"{s.robot}: held-out errors on {c} done")

    def stratum_scores(name: str) -> list[float]:
        out = []
        for c in errors:
            pe = errors[c][name]
            out += [pe.score(1, ~pe.moving), pe.score(1, pe.moving)]
        return out

    ref_scores = np.array(stratum_scores("fit: plant"))
    adoption: dict[str, dict[str, Any]] = {}
    best = math.log(1 - ADOPT_GAIN)
    for v in s.variants:
        ratio = np.array(stratum_scores(f"fit: plant+{v}")) / ref_scores
        gain = float(np.mean(np.log(ratio)))
        ok = bool(gain < math.log(1 - ADOPT_GAIN) and ratio.max() < 1 + ADOPT_GAIN)
        adoption[v] = {"ratios": [float(r) for r in ratio], "mean_log_ratio": gain, "adopted": ok}
        if ok and gain < best:
            chosen, chosen_name, best = fits[f"plant+{v}"], f"plant+{v}", gain

    # -- per-run spread -------------------------------------------------------------
    per_run: dict[str, list[dict[str, float]]] = {"timing": [], "plant": []}
    if s.per_run:
        for rec in fit_recs.get("ar_eapo", []):
            ws = _windows([rec], base, False, s.stride_scale)
            r = fit(timing.twin, [ws], (*PLANT_FIT, *TIMING_FIT), max_nfev=s.max_nfev)
            per_run["timing"].append({"run": rec.name, **r.as_dict()})
            progress(f"{s.robot}: per-run timing {rec.name}: " + _fmt(r.as_dict()))
        names = chosen.names
        for recs in fit_recs.values():
            for rec in recs:
                ws = _windows([rec], base, False, s.stride_scale)
                r = fit(chosen.twin, [ws], names, max_nfev=s.max_nfev)
                per_run["plant"].append({"run": rec.name, **r.as_dict()})
                progress(f"{s.robot}: per-run plant {rec.name}: " + _fmt(r.as_dict()))
    sigma: dict[str, float] = {}
    for key, group in (("timing", TIMING_FIT), ("plant", chosen.names)):
        rows = per_run[key]
        if len(rows) >= 2:
            for n in group:
                if n in rows[0]:
                    sigma[n] = float(np.std([r[n] for r in rows], ddof=1))
    uncertainty = {}
    for n, v in sigma.items():
        if n == "delay":
            uncertainty["actuation.transport_delay"] = v
        elif n.startswith(("plant.", "actuation.")):
            uncertainty[n] = v
    twin = dataclasses.replace(
        chosen.twin, name=f"{s.robot} twin (IROS 2024 records)", uncertainty=uncertainty
    )
    return {
        "settings": dataclasses.asdict(s),
        "twin": twin,
        "chosen": chosen_name,
        "fits": fits,
        "adoption": adoption,
        "per_run": per_run,
        "sigma": sigma,
        "errors": errors,
        "holdout_sets": ho_sets,
        "fit_records": fit_recs,
        "holdout_records": ho_recs,
    }


def _fmt(values: Mapping[str, float]) -> str:
    return ", ".join(f"{k}={v:.4g}" for k, v in values.items())


def reference_dir() -> Any:
    """``../shared/reference`` beside the checkout (the official model files)."""
    from vimppi_controller.twin.records import RECORDS_DIR

    return RECORDS_DIR.parent
