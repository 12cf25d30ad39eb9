"""Calibration of the twin on the IROS 2024 records: replay, fit and prediction error.

The experiment, in the order the code runs it:

1. **Windows.** A window starts at a logged row ``r`` of a run and covers the next ``L``
   rows. Its start state is the logged angle and a local cubic fit of the angles of rows
   ``r - n ... r + n`` (each motor at its own sample time), evaluated at the start.
2. **Replay.** From that state the twin is integrated open loop with the logged commands
   (``tau_con`` clipped at 6 N m plus the perturbation entry the loop added), through the
   twin's actuation (each command starts to act ``transport_delay`` after its send, then the
   first-order lag) with :func:`~vimppi_controller.twin.model.lagged_rk4_step_array`, the same
   step the hardware loop uses. The torque state at the start comes from the whole command
   history of the run. The predicted angles are read at each later row's sample times.
3. **Fit.** ``scipy.optimize.least_squares`` on the angle residuals of all windows of the
   fitting runs (a soft-L1 loss, so the few windows where the motion diverges do not
   dominate).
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
            val = target[jj, i] + (tau_on[jj, i] - target[jj, i]) * np.exp(
                -(t[..., i] - onsets[jj, i]) / lag
            )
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
) -> Replay:
    """Integrate every window of ``ws`` open loop through ``twin`` (module docstring).

    Args:
        twin: plant, actuation and timing.
        ws: the windows.
        h_max: largest integration step [s].
        velocity_offset: optional ``(W, 2)`` added to the start velocities.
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
}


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


def current_values(twin: TwinModel, names: Sequence[str]) -> np.ndarray:
    """The fit parameters' values in ``twin`` (scales read as 1)."""
    out = []
    for name in names:
        if name == "delay":
            out.append(effective_delay(twin))
        elif name.startswith("scale."):
            out.append(1.0)
        elif name.startswith("torque_scale"):
            out.append(twin.actuation.torque_scale[int(name[-1]) - 1])
        else:
            out.append(twin.value(name))
    return np.asarray(out, dtype=float)


@dataclasses.dataclass(frozen=True)
class FitResult:
    """What :func:`fit` found."""

    twin: TwinModel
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
) -> np.ndarray:
    """Angle residuals (prediction minus log) of every window row, flattened [rad].

    The order is set by set, window by window, row by row, joint by joint; a window that
    diverged to NaN counts 1 rad per entry.
    """
    out = []
    for si, ws in enumerate(sets):
        off = None if velocity_offsets is None else velocity_offsets[si]
        rp = replay(twin, ws, h_max=h_max, velocity_offset=off)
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
        twin = apply_values(base, dict(zip(names, theta, strict=True)))
        r = residuals(twin, sets, velocity_offsets=offs)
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
    twin = apply_values(base, dict(zip(names, theta, strict=True)))
    fun_angles = sol.fun[: sol.fun.size - n_vel]
    return FitResult(
        twin=twin,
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


@dataclasses.dataclass(frozen=True)
class PredictionError:
    """Open-loop errors of one twin on one window set at a few horizons.

    ``q_err`` and ``v_err`` are ``(W, len(horizons), 2)``: absolute angle error [rad] and
    velocity error against the local-cubic velocity [rad/s], per joint.
    """

    name: str
    horizons: tuple[float, ...]
    actual: tuple[float, ...]
    q_err: np.ndarray
    v_err: np.ndarray

    def summary(self) -> dict[str, Any]:
        """Median and quartiles per horizon and joint, JSON-ready."""
        out: dict[str, Any] = {"name": self.name, "windows": int(self.q_err.shape[0])}
        for hi, h in enumerate(self.horizons):
            row: dict[str, Any] = {"actual_s": self.actual[hi]}
            for label, arr in (("q", self.q_err), ("v", self.v_err)):
                for j in range(2):
                    a = arr[:, hi, j]
                    a = a[np.isfinite(a)]
                    row[f"{label}{j + 1}"] = [float(v) for v in np.percentile(a, [25, 50, 75])]
            out[f"{h:g}"] = row
        return out


def prediction_error(
    twin: TwinModel, ws: WindowSet, horizons: Sequence[float], name: str | None = None
) -> PredictionError:
    """Open-loop angle and velocity errors of ``twin`` on ``ws`` at ``horizons`` [s]."""
    rows = horizon_rows(ws, horizons)
    rp = replay(twin, ws)
    dt = ws.records[0].dt
    q_err = np.abs(rp.q[:, rows] - ws.q_meas[:, rows])
    v_err = np.abs(rp.v[:, rows] - ws.v_meas[:, rows])
    return PredictionError(
        name=name or twin.name,
        horizons=tuple(float(h) for h in horizons),
        actual=tuple(float((k + 1) * dt) for k in rows),
        q_err=q_err,
        v_err=v_err,
    )


# ---------------------------------------------------------------------------
# The torque the motors report, and the velocity the loop computes
# ---------------------------------------------------------------------------


def reported_torque(
    record: Record, delay: float, lag: float, scale: float | Sequence[float] = 1.0
) -> np.ndarray:
    """``(N, 2)`` a delayed first-order response of the command at the rows' sample times.

    ``delay`` is counted from the reply's angle sample to the onset (like ``E``), so the
    reply to a command sees it only if ``delay < 0``. Row 0 is 0.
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
    tau[0] = 0.0
    return tau


def fit_reported_torque(records: Sequence[Record], motor: int) -> dict[str, float]:
    """Delay, lag and gain of a first-order model of ``tau_meas`` (one motor, all rows >= 1)."""
    from scipy.optimize import least_squares

    def fun(th: np.ndarray) -> np.ndarray:
        out = []
        for rec in records:
            s = [1.0, 1.0]
            s[motor] = th[2]
            pred = reported_torque(rec, th[0], th[1], s)[1:, motor]
            out.append(pred - rec.tau_meas[1:, motor])
        return np.concatenate(out)

    sol = least_squares(
        fun,
        [1.0e-3, 3.0e-3, 1.0],
        bounds=([-2.0e-3, 1.0e-5, 0.5], [0.02, 0.05, 1.5]),
        x_scale=[1e-3, 1e-3, 0.05],
        diff_step=1e-3,
    )
    return {
        "delay": float(sol.x[0]),
        "lag": float(sol.x[1]),
        "gain": float(sol.x[2]),
        "rms": float(np.sqrt(np.mean(sol.fun**2))),
    }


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
