"""The paper's claims against our runs: which holds, in which direction, by how much.

:func:`paper_claims` checks the claims of the paper's abstract and sec. V (agility: HDMA
eq. 37 of AS about 10 % higher; stability: the stabilization time halved and the TLSE of
vx, vz and the pitch moment lower, Tables II-III; energy: the joint work 20 % lower, the
legs and trunk saving more than the arms spend, Fig. 12) against one AS/NAS pair of runs:
per claim, whether our change goes the paper's way (direction) and is at least as large
(magnitude). :func:`with_seeds` lets the noise seeds decide the direction where their
AS - NAS interval excludes 0; :func:`claims_table` and :func:`disagreements` say it as a
table and as plain sentences. Pure functions of the metrics.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

from armswing.evaluation import paper
from armswing.evaluation.intervals import NO_CLEAR_DIFFERENCE
from armswing.evaluation.metrics import relative_change
from armswing.evaluation.spread import ProfileSpread, claim_spread
from armswing.evaluation.summary import ScenarioMetrics, failure_label, fell
from armswing.evaluation.tables import Table


@dataclass(frozen=True)
class Claim:
    """One claim of the paper against our result.

    Attributes:
        claim: The claim, with where the paper makes it.
        paper_value: What the paper reports.
        ours: What our runs give.
        direction_agrees: Whether our change goes the paper's way (``None``: cannot tell).
        magnitude_reached: Whether it is at least as large as claimed (``None``: n/a).
        seeds: Its AS - NAS over the noise seeds (empty: no seeds were run).
        clear: Whether that interval excludes 0 (``None``: no seeds); when False the
            table says "no clear difference" instead of a direction. With seeds,
            ``direction_agrees`` is the seeds' direction (one nominal run decides nothing
            the noise can turn round).
    """

    claim: str
    paper_value: str
    ours: str
    direction_agrees: bool | None
    magnitude_reached: bool | None
    seeds: str = ""
    clear: bool | None = None


def _pct(x: float) -> str:
    return f"{100.0 * x:+.1f} %" if math.isfinite(x) else "n/a"


def _num(x: float, unit: str, digits: int = 4) -> str:
    return f"{x:.{digits}g} {unit}" if math.isfinite(x) else "n/a"


def _agree(ok: bool, *values: float) -> bool | None:
    return ok if all(math.isfinite(v) for v in values) else None


def paper_claims(as_m: ScenarioMetrics, nas_m: ScenarioMetrics) -> list[Claim]:
    """The paper's claims (abstract, sec. V) checked against our AS and NAS metrics.

    When a run failed (fell, no take-off, not at rest, off target) no claim is decided from
    it: each says which run failed, and how, instead of a percentage. The stabilization time
    compared is the paper's (vx, vz and pitch moment at rest, Table III).
    """
    failed = [f"{r.scenario} {failure_label(r)}" for r in (as_m, nas_m) if fell(r)]
    if failed:
        return [
            Claim(text, paper_value, f"n/a: {', '.join(failed)}", None, None)
            for text, paper_value in PAPER_CLAIM_TEXTS
        ]
    claims: list[Claim] = []
    hdma = relative_change(as_m.get("hdma_m_per_s"), nas_m.get("hdma_m_per_s"))
    table_hdma = relative_change(paper.PAPER_HDMA_M_PER_S["AS"], paper.PAPER_HDMA_M_PER_S["NAS"])
    claims.append(
        Claim(
            "Agility: HDMA of AS about 10 % higher than NAS (abstract, sec. V-A)",
            f"+10 % in the text; Table I gives {_pct(table_hdma)}",
            f"{_pct(hdma)} ({_num(as_m.get('hdma_m_per_s'), 'm/s', 3)} vs "
            f"{_num(nas_m.get('hdma_m_per_s'), 'm/s', 3)})",
            _agree(hdma > 0.0, hdma),
            _agree(hdma >= paper.PAPER_AGILITY_GAIN, hdma),
        )
    )
    t_as = as_m.get("stabilization_time_sagittal_s")
    t_nas = nas_m.get("stabilization_time_sagittal_s")
    ratio = t_nas / t_as if math.isfinite(t_as) and t_as > 0.0 else math.nan
    table_ratio = paper.PAPER_STABILIZATION_TIME_S["NAS"] / paper.PAPER_STABILIZATION_TIME_S["AS"]
    claims.append(
        Claim(
            "Stability: stabilization time of AS reduced by a factor of two (abstract, sec. V-B)",
            f"factor 2 in the text; Table III gives {table_ratio:.2f} (1.582 s vs 4.526 s)",
            f"factor {ratio:.2f} ({_num(t_as, 's')} vs {_num(t_nas, 's')})"
            if math.isfinite(ratio)
            else f"n/a ({_num(t_as, 's')} vs {_num(t_nas, 's')})",
            _agree(t_as < t_nas, t_as, t_nas),
            _agree(ratio >= paper.PAPER_STABILIZATION_FACTOR, ratio),
        )
    )
    for name, label in (("vx", "vx"), ("vz", "vz"), ("pitch", "pitch moment")):
        key = {
            "vx": "tlse_vx_sum_m_per_s",
            "vz": "tlse_vz_sum_m_per_s",
            "pitch": "tlse_pitch_sum_n_m_s",
        }[name]
        change = relative_change(as_m.get(key), nas_m.get(key))
        p = paper.PAPER_TLSE[name]
        claims.append(
            Claim(
                f"Stability: TLSE of {label} lower with AS (Table II)",
                f"{_pct(relative_change(p['AS'], p['NAS']))} ({p['AS']:g} vs {p['NAS']:g} "
                f"{paper.PAPER_TLSE_UNITS[name]})",
                _pct(change),
                _agree(change < 0.0, change),
                None,
            )
        )
    energy = relative_change(as_m.get("energy_total_j"), nas_m.get("energy_total_j"))
    claims.append(
        Claim(
            "Energy: total joint work of AS reduced by more than 20 % (abstract, sec. V-C)",
            "-20 % or more",
            f"{_pct(energy)} ({_num(as_m.get('energy_total_j'), 'J')} vs "
            f"{_num(nas_m.get('energy_total_j'), 'J')})",
            _agree(energy < 0.0, energy),
            _agree(energy <= -paper.PAPER_ENERGY_REDUCTION, energy),
        )
    )
    saved = nas_m.get("energy_legs_trunk_j") - as_m.get("energy_legs_trunk_j")
    spent = as_m.get("energy_arms_j") - nas_m.get("energy_arms_j")
    claims.append(
        Claim(
            "Energy: legs and trunk save more than the arms spend with AS (sec. V-C)",
            f"legs + trunk save {paper.PAPER_LEGS_SAVED_J} J, arms spend "
            f"{paper.PAPER_ARMS_SPENT_J} J",
            f"legs + trunk save {_num(saved, 'J')}, arms spend {_num(spent, 'J')}",
            _agree(saved > spent and saved > 0.0, saved, spent),
            None,
        )
    )
    return claims


PAPER_CLAIM_TEXTS: tuple[tuple[str, str], ...] = (
    ("Agility: HDMA of AS about 10 % higher than NAS (abstract, sec. V-A)", "+10 %"),
    (
        "Stability: stabilization time of AS reduced by a factor of two (abstract, sec. V-B)",
        "factor 2",
    ),
    ("Stability: TLSE of vx, vz and pitch moment lower with AS (Table II)", "lower with AS"),
    (
        "Energy: total joint work of AS reduced by more than 20 % (abstract, sec. V-C)",
        "-20 % or more",
    ),
    ("Energy: legs and trunk save more than the arms spend with AS (sec. V-C)", "50.4 J vs 12.5 J"),
)
"""The claims, for a pair whose runs cannot be compared."""


def with_seeds(claims: Sequence[Claim], spread: ProfileSpread) -> list[Claim]:
    """The claims with their AS - NAS over the noise seeds (:func:`claim_spread`): where
    its interval excludes 0, the direction is the seeds'."""
    out = []
    for c in claims:
        found = claim_spread(c.claim, spread)
        if found is None:
            out.append(c)
            continue
        agrees = found.agrees if found.clear else c.direction_agrees
        out.append(replace(c, seeds=found.text, clear=found.clear, direction_agrees=agrees))
    return out


def claims_table(claims: Sequence[Claim], profile: str = "") -> Table:
    """The claims as a table (paper, ours, direction agrees, magnitude reached, and over
    the noise seeds when they were run: "no clear difference" where its interval holds 0)."""

    def yes(x: bool | None) -> str:
        return "n/a" if x is None else ("yes" if x else "NO")

    def direction(c: Claim) -> str:
        return NO_CLEAR_DIFFERENCE if c.clear is False else yes(c.direction_agrees)

    seeded = any(c.seeds for c in claims)
    return Table(
        key=f"claims_{profile}" if profile else "claims",
        title="The paper's claims against our runs"
        + (f" [controller: {profile}]" if profile else ""),
        columns=(
            "Claim",
            "Paper",
            "Ours",
            "Direction agrees",
            "Magnitude reached",
            *(("Over the noise seeds",) if seeded else ()),
        ),
        rows=tuple(
            (
                c.claim,
                c.paper_value,
                c.ours,
                direction(c),
                yes(c.magnitude_reached),
                *((c.seeds or "n/a",) if seeded else ()),
            )
            for c in claims
        ),
    )


def disagreements(claims: Sequence[Claim]) -> list[str]:
    """Plain sentences for every claim our runs do not reproduce; where a failed run left
    no claim to test, one sentence says so for them all."""
    out = []
    untested = [c for c in claims if c.direction_agrees is None and c.ours.startswith("n/a: ")]
    if untested and len(untested) == len(claims) and len({c.ours for c in untested}) == 1:
        reason = untested[0].ours.removeprefix("n/a: ")
        return [f"No claim of the paper can be tested on these runs: {reason}."]
    for c in claims:
        if c.clear is False:
            out.append(
                f"Over the noise seeds '{c.claim}' shows no clear difference: {c.seeds} "
                f"(the nominal run gives {c.ours})."
            )
        elif c.direction_agrees is None:
            out.append(f"We cannot test '{c.claim}': ours is {c.ours}.")
        elif not c.direction_agrees:
            out.append(
                f"Our result contradicts '{c.claim}': the paper reports "
                f"{c.paper_value}, we get {c.ours}."
            )
        elif c.magnitude_reached is False:
            out.append(
                f"Our result goes the paper's way but falls short of '{c.claim}': "
                f"the paper reports {c.paper_value}, we get {c.ours}."
            )
    return out


__all__ = [
    "PAPER_CLAIM_TEXTS",
    "Claim",
    "claims_table",
    "disagreements",
    "paper_claims",
    "with_seeds",
]
