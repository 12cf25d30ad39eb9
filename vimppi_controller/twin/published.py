"""The real robot's published results, beside which the twin's rows are shown.

ICRA 2025 hardware stage (the organisers' leaderboard, ``real_ai_gym_leaderboard`` at
81ea5bc, per-run ``scores_v3.csv``; SPEC section 10): three 60 s runs per entry, with the
period, latency and passive-joint torque each entry ran with (from its
``experiments/icra_2025/con_*.py``). IROS 2024: ten 10 s swing-ups per entry with torque
pulses, RealAI score v2. ``tests/test_twin_published.py`` checks these numbers against
the records in ``../shared/reference/real_hardware/``.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class RealEntry:
    """One entry's real-robot runs.

    Attributes:
        label: the row name.
        uptimes: uptime of every run [s].
        swingups: swing-ups of every run.
        period_ms: the entry's control period.
        passive_limit: the torque the entry may command on the passive joint [N m].
        note: how it ran (velocity source, filter, latency).
    """

    label: str
    uptimes: tuple[float, ...]
    swingups: tuple[int, ...]
    period_ms: float
    passive_limit: float
    note: str

    @property
    def mean(self) -> float:
        return sum(self.uptimes) / len(self.uptimes)

    @property
    def best(self) -> float:
        return max(self.uptimes)


ICRA2025_REAL: dict[str, dict[str, RealEntry]] = {
    "pendubot": {
        "acados_mpc": RealEntry(
            "acados NMPC (winner)",
            (42.96570897102356, 42.55564951896666, 43.269258975982595),
            (11, 12, 12),
            1.0,
            0.5,
            "real-time NMPC with a friction model, 1 kHz",
        ),
        "ar_eapo": RealEntry(
            "AR-EAPO (hardware policy)",
            (42.84850907325744, 40.75425434112549, 41.66636538505554),
            (12, 14, 12),
            2.0,
            0.5,
            "2-D action policy, velocity scale 25",
        ),
        "mcpilco": RealEntry(
            "MC-PILCO",
            (33.44820427894594, 30.629802942275994, 33.54518795013429),
            (12, 12, 12),
            30.3,
            0.5,
            "a 33 Hz policy in a 330 Hz loop",
        ),
    },
    "acrobot": {
        "acados_mpc": RealEntry(
            "acados NMPC (winner)",
            (44.71901106834411, 46.48826980590819, 44.62350082397461),
            (11, 10, 11),
            3.0,
            0.5,
            "real-time NMPC with a friction model, 333 Hz",
        ),
        "ar_eapo": RealEntry(
            "AR-EAPO (hardware policy)",
            (34.11097002029422, 39.27017641067508, 37.43380093574522),
            (15, 14, 14),
            2.0,
            0.5,
            "2-D action policy, velocity scale 20",
        ),
        "mcpilco": RealEntry(
            "MC-PILCO",
            (34.71500420570375, 32.08748745918273, 35.08167934417725),
            (12, 12, 12),
            30.3,
            0.5,
            "a 33 Hz policy in a 330 Hz loop",
        ),
    },
}

#: IROS 2024 real runs (10 trials of 10 s): successful swing-ups, best and mean RealAI v2.
IROS2024_REAL: dict[str, dict[str, tuple[str, int, float, float]]] = {
    "pendubot": {
        "ar_eapo": ("AR-EAPO", 10, 0.711, 0.646),
        "mcpilco": ("MC-PILCO", 10, 0.691, 0.644),
    },
    "acrobot": {
        "ar_eapo": ("AR-EAPO", 8, 0.594, 0.343),
        "mcpilco": ("MC-PILCO", 10, 0.486, 0.359),
    },
}
