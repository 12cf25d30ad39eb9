"""The numbers to compare with: the VIMPPI paper's Tables II/III and reference runs.

Source: the VIMPPI paper (simulation stage of the "AI Olympics with RealAIGym"
ICRA 2025 competition; NVIDIA RTX 4070 Ti Super, 20 randomised perturbation
runs per controller, mean +- std), Table II (pendubot) and Table III
(acrobot), as gathered in the project's ``SPEC.md`` section 7. The reference
rows were measured on the project's 2-core CPU machine with the upstream
``double_pendulum`` code (same section).
"""

from __future__ import annotations

from typing import NamedTuple


class PaperResult(NamedTuple):
    """One row of a paper table: mean and standard deviation over the runs."""

    swingups_mean: float
    swingups_std: float
    uptime_mean: float
    uptime_std: float
    runs: int = 20


#: Citation printed under every table that shows these numbers.
PAPER_SOURCE = (
    "VIMPPI paper, Tables II (pendubot) and III (acrobot): 20 runs per controller, "
    "mean +- std, on an NVIDIA RTX 4070 Ti Super"
)

#: robot -> row name here -> the paper's row. The paper's AR-EAPO is the older policy
#: (``shared/models/ar_eapo_iros2024/``, vmax 20: SPEC section 7 reproduces the rows with
#: it), whose row here is ``ar-eapo-iros2024``; the official V3 policy (plain ``ar-eapo``)
#: has no paper row.
PAPER_RESULTS: dict[str, dict[str, PaperResult]] = {
    "pendubot": {
        "vimppi-ar-eapo": PaperResult(16.05, 0.22, 48.03, 0.9),
        "vimppi": PaperResult(15.95, 0.22, 47.63, 1.12),
        "ar-eapo-iros2024": PaperResult(17.3, 1.31, 39.54, 2.46),
        "emppi": PaperResult(15.25, 3.74, 36.35, 11.33),
        "imppi": PaperResult(30.65, 6.11, 21.61, 9.38),
        "ifmppi": PaperResult(13.5, 7.92, 9.21, 6.86),
    },
    "acrobot": {
        "vimppi": PaperResult(19.9, 1.76, 38.6, 2.51),
        "vimppi-ar-eapo": PaperResult(21.0, 2.76, 37.69, 2.3),
        "emppi": PaperResult(24.0, 2.35, 27.24, 3.35),
        "ifmppi": PaperResult(29.3, 2.63, 21.96, 3.25),
        "ar-eapo-iros2024": PaperResult(18.65, 2.46, 21.4, 2.12),
        "imppi": PaperResult(34.1, 4.92, 17.68, 7.05),
    },
}

#: The paper's spelling of our controller names.
PAPER_NAMES: dict[str, str] = {
    "vimppi": "VIMPPI",
    "vimppi-ar-eapo": "VIMPPI-AR-EAPO",
    "ar-eapo-iros2024": "AR-EAPO",
    "emppi": "EMPPI",
    "imppi": "IMPPI",
    "ifmppi": "IFMPPI",
}


#: Rows of other teams' controllers in the paper's comparison that this project does not
#: run, and why (listed under every simulation-stage table).
PAPER_NOT_RUN: dict[str, str] = {
    "evolsac": "another team's SAC policy: neither its weights nor its training code are here",
    "History SAC": "another team's policy with a history input: no weights here",
    "mcpilco": "another team's model-based policy search: its policies are not here",
    "TVLQR": "an official baseline, a time-varying LQR along a precomputed swing-up: not "
    "implemented here",
}


class ReferenceResult(NamedTuple):
    """A measured reference: uptime mean +- std [s], mean swing-ups, how it was made."""

    label: str
    uptime_mean: float
    uptime_std: float | None
    swingups_mean: float
    runs: int
    how: str


#: robot -> reference runs made with the upstream code on the project machine.
REFERENCE_RESULTS: dict[str, list[ReferenceResult]] = {
    "pendubot": [
        ReferenceResult(
            "official V3 AR-EAPO policy alone", 45.93, 1.10, 16.0, 5,
            "upstream harness and policy, seeds 0-4, this 2-core CPU machine",
        ),
        ReferenceResult(
            "upstream VIMPPI (paper code and config)", 48.282, None, 16.0, 1,
            "upstream harness, seed 0, 4096 samples, 43-44 min wall on this CPU",
        ),
    ],
    "acrobot": [
        ReferenceResult(
            "official V3 AR-EAPO policy alone", 39.03, 1.11, 19.2, 5,
            "upstream harness and policy, seeds 0-4, this 2-core CPU machine",
        ),
        ReferenceResult(
            "upstream VIMPPI (paper code and config)", 36.850, None, 16.0, 1,
            "upstream harness, seed 0, 4096 samples, 43-44 min wall on this CPU",
        ),
    ],
}  # fmt: skip
