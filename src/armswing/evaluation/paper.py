"""The paper's own numbers (sec. V, Tables I-III, Fig. 12 and the abstract), to compare with.

These are what the paper reports, copied once here; nothing in armswing is tuned to
them. Where the paper contradicts itself, :data:`PAPER_INCONSISTENCIES` says how.
"""

from __future__ import annotations

#: Table I: HDMA (eq. 37) [m/s].
PAPER_HDMA_M_PER_S: dict[str, float] = {"AS": 0.29, "NAS": 0.32}
#: Table II: TLSE per quantity; the paper's units: m/s for vx and vz, N m s for the
#: pitch moment.
PAPER_TLSE: dict[str, dict[str, float]] = {
    "vx": {"AS": 113.0, "NAS": 145.0},
    "vz": {"AS": 449.3, "NAS": 505.3},
    "pitch": {"AS": 300.0, "NAS": 797.0},
}
PAPER_TLSE_UNITS: dict[str, str] = {"vx": "m/s", "vz": "m/s", "pitch": "N·m·s"}
#: Table III: stabilization time [s].
PAPER_STABILIZATION_TIME_S: dict[str, float] = {"AS": 1.582, "NAS": 4.526}
#: Sec. V-A and abstract: AS agility "approximate 10 % higher" / "more than 10 %".
PAPER_AGILITY_GAIN = 0.10
#: Abstract and sec. V-B: stabilization time "reduced by a factor of two".
PAPER_STABILIZATION_FACTOR = 2.0
#: Abstract and sec. V-C: total energy "reduced by more than 20 %".
PAPER_ENERGY_REDUCTION = 0.20
#: Sec. V-C: energy saved by legs and trunk with AS, and spent by the arms [J].
PAPER_LEGS_SAVED_J = 50.4
PAPER_ARMS_SPENT_J = 12.5
#: Sec. V: the jump of both scenarios.
PAPER_JUMP_HEIGHT_M = 0.15
PAPER_JUMP_DISTANCE_M = 0.1

#: The paper's own inconsistencies that bear on the evaluation (title, explanation).
PAPER_INCONSISTENCIES: tuple[tuple[str, str], ...] = (
    (
        "Table I contradicts the text on agility",
        "Table I lists HDMA 0.29 m/s for AS and 0.32 m/s for NAS, i.e. AS is 9.4 % lower, "
        "while sec. V-A says the HDMA of AS is about 10 % higher and the abstract says "
        "agility is increased by more than 10 %. We report our number and compare its "
        "direction with the text's claim (AS higher); the table's values are shown as "
        "printed.",
    ),
    (
        "Table III is more than 'a factor of two'",
        "Table III gives 1.582 s (AS) and 4.526 s (NAS), a ratio of 2.86, while the text "
        "says the stabilization time is reduced by a factor of two. We test 'at least "
        "halved'.",
    ),
    (
        "Table II units do not fit a time integral",
        "The TLSE of a velocity is given in m/s and that of the pitch moment in N·m·s, the "
        "units of the signals themselves: a sum over samples, whose value depends on the "
        "sampling rate (not given). We report that sum at our 1 kHz and also the time "
        "integral (m, N·m·s²), which does not depend on the rate.",
    ),
    (
        "Only differences of energy are printed",
        "Sec. V-C gives the legs and trunk saving 50.4 J and the arms spending 12.5 J with "
        "AS (a net 37.9 J), and a total reduction of more than 20 %, which puts the NAS "
        "total below 189.5 J; Fig. 12's absolute values are not printed and the joint work "
        "is not defined (absolute or net). We use absolute work and compare the directions "
        "and the ratio, not the joules.",
    ),
    (
        "'Pitch moment' is an angular momentum",
        "Fig. 10 and Table II call it the pitch moment, with the unit N·m·s of an angular "
        "momentum; sec. IV defines h_r, the pitch component of the centroidal angular "
        "momentum. We use h_r.",
    ),
)
