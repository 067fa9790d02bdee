"""The comparison report: metrics.json, tables, Figs. 4-12 and one self-contained report.html.

:func:`write_report` works on run directories alone (no simulation): it loads the AS
and NAS logs, evaluates them, and writes into ``out_dir``

* ``metrics.json``: every metric per scenario, the AS-vs-NAS relative change, reasons;
* ``tables.md`` and ``table*.csv``: Tables I-III beside the paper's values;
* ``figures/``: Figs. 4-12 as PNG and SVG;
* ``report.html``: one page with the claims of the paper against ours, the tables, the
  figures (embedded as base64), the filmstrips and videos of the runs when present, and
  the interpretation notes.

Everything is first written to a temporary folder inside ``out_dir`` and then moved
into place, so an error leaves the previous outputs untouched and no half-written ones.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import re
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path

from armswing import __version__
from armswing.evaluation import paper
from armswing.evaluation.figures import FigureFile, write_figures
from armswing.evaluation.intervals import NO_CLEAR_DIFFERENCE
from armswing.evaluation.metrics import relative_change
from armswing.evaluation.spread import ProfileSpread, SeedsSetup, claim_spread, spread_table
from armswing.evaluation.summary import (
    EvaluationConfig,
    ScenarioMetrics,
    evaluate_run,
    failure_label,
    fell,
    metrics_json_text,
)
from armswing.evaluation.summary import _clean as clean_json
from armswing.evaluation.tables import Table, all_tables, labelled, tables_markdown
from armswing.experiment.run_log import SCENARIOS, Run, RunLogError, load_run

METRICS_FILE = "metrics.json"
TABLES_FILE = "tables.md"
REPORT_FILE = "report.html"
FIGURES_DIR = "figures"
FILMSTRIP_FILE = "filmstrip.png"
VIDEO_FILE = "jump.mp4"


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
    """Plain sentences for every claim our runs do not reproduce."""
    out = []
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


# --------------------------------------------------------------------------- notes


def _inline_markdown(text: str) -> str:
    out = html.escape(text, quote=False)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    out = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", out)
    out = re.sub(r"(?<![*\w])\*([^*\s][^*]*)\*(?!\w)", r"<em>\1</em>", out)
    return out


def markdown_to_html(text: str) -> str:
    """A small Markdown subset (headings, lists, paragraphs, code blocks, inline code,
    bold, italics) as HTML, enough for the project's notes; everything else is escaped."""
    blocks: list[str] = []
    paragraph: list[str] = []
    items: list[str] = []
    code: list[str] | None = None

    def flush() -> None:
        if paragraph:
            blocks.append("<p>" + _inline_markdown(" ".join(paragraph)) + "</p>")
            paragraph.clear()
        if items:
            blocks.append(
                "<ul>" + "".join(f"<li>{_inline_markdown(i)}</li>" for i in items) + "</ul>"
            )
            items.clear()

    for raw in text.splitlines():
        line = raw.rstrip()
        if code is not None:
            if line.startswith("```"):
                blocks.append("<pre><code>" + html.escape("\n".join(code)) + "</code></pre>")
                code = None
            else:
                code.append(raw)
            continue
        stripped = line.strip()
        if stripped.startswith("```"):
            flush()
            code = []
        elif not stripped:
            flush()
        elif heading := re.match(r"^(#{1,6})\s+(.*)$", stripped):
            flush()
            level = min(len(heading.group(1)) + 2, 6)  # below the report's own headings
            blocks.append(f"<h{level}>{_inline_markdown(heading.group(2))}</h{level}>")
        elif item := re.match(r"^[-*+]\s+(.*)$", stripped):
            if paragraph:
                flush()
            items.append(item.group(1))
        elif items and raw.startswith((" ", "\t")):
            items[-1] += " " + stripped
        else:
            if items:
                flush()
            paragraph.append(stripped)
    if code is not None:
        blocks.append("<pre><code>" + html.escape("\n".join(code)) + "</code></pre>")
    flush()
    return "\n".join(blocks)


# --------------------------------------------------------------------------- HTML

_CSS = """
body { font-family: Georgia, 'DejaVu Serif', serif; max-width: 60rem; margin: 2rem auto;
       padding: 0 1rem; color: #222; line-height: 1.45; }
h1 { font-size: 1.6rem; } h2 { font-size: 1.25rem; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.8rem 0; font-size: 0.88rem; }
caption { text-align: left; font-weight: bold; padding-bottom: 0.3rem; }
th, td { border: 1px solid #bbb; padding: 0.25rem 0.5rem; vertical-align: top; }
th { background: #f2f2f2; }
ul.notes { font-size: 0.8rem; color: #555; }
figure { display: inline-block; width: 28rem; margin: 0.5rem; vertical-align: top; }
figure img { width: 100%; } figcaption { font-size: 0.85rem; }
.banner { background: #fff3cd; border: 1px solid #e0c36b; padding: 0.6rem; }
.disagree { background: #fdecea; border: 1px solid #e6a19a; padding: 0.6rem; }
td.no { color: #b00020; font-weight: bold; } code { font-size: 0.85em; }
video { width: 28rem; }
"""


def _data_uri(path: Path, mime: str) -> str:
    return f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _claims_html(table: Table) -> str:
    text = table.html()
    return text.replace("<td>NO</td>", '<td class="no">NO</td>')


def _run_description(runs: Mapping[str, Run]) -> str:
    rows = []
    for scenario, run in runs.items():
        meta = run.metadata
        config = meta.get("config") or {}
        rows.append(
            f"<li><strong>{html.escape(scenario)}</strong>: robot "
            f"{html.escape(str(meta.get('robot', '?')))}, mass {run.mass_kg:.4g} kg, standing "
            f"CoM height {run.com_height_standing_m:.4g} m, armswing "
            f"{html.escape(str(meta.get('armswing_version', '?')))}, target height "
            f"{html.escape(str(config.get('height_m', '?')))} m, distance "
            f"{html.escape(str(config.get('distance_m', '?')))} m, "
            f"{len(run.time_s)} samples; run directory <code>"
            f"{html.escape(str(run.path) if run.path else '-')}</code></li>"
        )
    return "<ul>" + "".join(rows) + "</ul>"


def _media_html(run_dirs: Mapping[str, Path], out_dir: Path) -> str:
    parts = []
    for scenario, run_dir in run_dirs.items():
        strip = run_dir / FILMSTRIP_FILE
        if strip.is_file():
            parts.append(
                f'<figure><img alt="Fig. 3 {scenario} filmstrip" '
                f'src="{_data_uri(strip, "image/png")}"><figcaption>Fig. 3 '
                f"({html.escape(scenario)}). Images of the simulated jump.</figcaption></figure>"
            )
        video = run_dir / VIDEO_FILE
        if video.is_file():
            rel = Path(os.path.relpath(video.resolve(), out_dir.resolve())).as_posix()
            parts.append(
                f'<figure><video controls preload="metadata" src="{html.escape(rel)}"></video>'
                f"<figcaption>{html.escape(scenario)}: video of the jump "
                f"(<code>{html.escape(rel)}</code>).</figcaption></figure>"
            )
    if not parts:
        return "<p>No filmstrip or video was rendered for these runs.</p>"
    return "\n".join(parts)


def _figures_html(figures: Sequence[FigureFile], profile: str) -> str:
    parts = []
    for f in figures:
        svg = f"{FIGURES_DIR}/{profile}/{f.svg.name}"
        parts.append(
            f'<figure id="fig{f.number}-{profile}"><img alt="{html.escape(f.caption)}" '
            f'src="{_data_uri(f.png, "image/png")}"><figcaption>{html.escape(f.caption)} '
            f'<a href="{svg}">SVG</a></figcaption></figure>'
        )
    return "\n".join(parts)


def _key_table(results: Mapping[str, ScenarioMetrics], keys: Sequence[tuple[str, str]]) -> Table:
    scenarios = tuple(results)
    return Table(
        key="other_metrics",
        title="Other quantities (not in the paper)",
        columns=("Quantity", *scenarios),
        rows=tuple((label, *(float(results[s].get(k)) for s in scenarios)) for k, label in keys),
    )


def _per_joint_table(results: Mapping[str, ScenarioMetrics]) -> Table:
    scenarios = tuple(results)
    joints: list[str] = []
    for r in results.values():
        for j in r.values.get("energy_per_joint_j", {}):  # type: ignore[union-attr]
            if j not in joints:
                joints.append(j)

    def per(s: str, key: str, j: str) -> float:
        value = results[s].values.get(key, {})
        return float(value.get(j, math.nan)) if isinstance(value, dict) else math.nan

    return Table(
        key="per_joint",
        title="Per joint: absolute work and peak applied torque",
        columns=(
            "Joint",
            *(f"{s} work [J]" for s in scenarios),
            *(f"{s} peak torque [N m]" for s in scenarios),
        ),
        rows=tuple(
            (
                j,
                *(per(s, "energy_per_joint_j", j) for s in scenarios),
                *(per(s, "peak_torque_per_joint_nm", j) for s in scenarios),
            )
            for j in joints
        ),
    )


OTHER_METRICS: tuple[tuple[str, str], ...] = (
    ("reached_height_m", "reached height: CoM apex above standing [m]"),
    ("distance_m", "distance: CoM x from start to rest [m]"),
    ("takeoff_vx_error_m_per_s", "take-off vx minus plan [m/s]"),
    ("takeoff_vz_error_m_per_s", "take-off vz minus plan [m/s]"),
    ("energy_legs_trunk_j", "energy, legs + trunk [J]"),
    ("energy_arms_j", "energy, arms [J]"),
    ("energy_total_j", "energy, total [J]"),
    ("energy_legs_trunk_jumping_j", "energy, legs + trunk, push-off only [J]"),
    ("peak_lower_limb_power_w", "peak lower-limb power in push-off [W]"),
    ("peak_torque_nm", "peak applied joint torque [N m]"),
    ("peak_grf_total_z_n", "peak vertical GRF, both feet [N]"),
    ("peak_grf_total_z_per_weight", "peak vertical GRF / body weight [-]"),
    ("peak_friction_ratio", "peak |F_xy| / F_z of a loaded foot [-]"),
    ("foot_slip_stance_m", "foot slip before take-off [m]"),
    ("foot_slip_landing_m", "foot slip after touch-down [m]"),
    ("settling_time_past_plan_s", "rest after the planned landing ends [s]"),
    ("energy_positive_total_j", "positive joint work over the jump [J]"),
    ("energy_before_jump_j", "joint work standing and crouching, not in the total [J]"),
    ("time_at_joint_limits_s", "time with a joint at a position limit [s]"),
    ("min_knee_angle_landing_rad", "smallest knee angle after touch-down [rad]"),
    ("peak_grf_landing_per_weight", "peak vertical GRF after touch-down / body weight [-]"),
    ("qp_failure_ticks", "QP failures [ticks]"),
    ("fallback_ticks", "fallback commands [ticks]"),
    ("qp_release_ticks", "feet released at take-off [ticks]"),
)


def _definitions_html(config: EvaluationConfig) -> str:
    cfg = asdict(config)
    items = [
        "HDMA (eq. 37) = sqrt(h² + d²) / (t_stance + t_flight): h is the CoM apex above "
        "the standing CoM height, d the CoM x from the first sample to rest (to the end of "
        "the log if never at rest), t_stance from the onset of the push-off ('jumping') to "
        "take-off, t_flight from take-off to touch-down.",
        "Vertical jumping agility (Haldane et al. 2016) = h / (t_stance + t_apogee), "
        "t_apogee from take-off to the CoM apex.",
        "Stabilization time: after touch-down, each of vx, vz and the pitch centroidal "
        "momentum must enter its rest band and stay there for the dwell time; the latest "
        "entry, minus touch-down.",
        "TLSE: |s| summed over the samples from touch-down to rest (the paper's units), and "
        "its time integral (independent of the sampling rate).",
        "Energy: absolute joint work ∫|τ q̇| dt of the applied torques over the jump (push-off, "
        "flight and landing to rest; standing, crouch and the time after rest apart), split "
        "into arms (the robot's arm joints) and legs + trunk (all other joints).",
        "Settling past the plan: rest time minus the end of the planned landing phase "
        "(touch-down + the plan's landing duration).",
        "Parameters: " + ", ".join(f"{k} = {v}" for k, v in sorted(cfg.items())) + ".",
    ]
    return "<ul>" + "".join(f"<li>{html.escape(i)}</li>" for i in items) + "</ul>"


def _inconsistencies_html() -> str:
    return (
        "<ul>"
        + "".join(
            f"<li><strong>{html.escape(t)}.</strong> {html.escape(x)}</li>"
            for t, x in paper.PAPER_INCONSISTENCIES
        )
        + "</ul>"
    )


def _notes_html(notes_paths: Sequence[Path]) -> str:
    found = [p for p in notes_paths if p.is_file()]
    if not found:
        return "<p>No interpretation notes were given (docs/paper-notes.md not found).</p>"
    parts = []
    for path in found:
        parts.append(f'<p class="source">From <code>{html.escape(path.name)}</code>:</p>')
        parts.append(markdown_to_html(path.read_text(encoding="utf-8")))
    return "\n".join(parts)


@dataclass(frozen=True)
class ProfileResult:
    """One controller profile's AS and NAS runs, evaluated, with their tables and figures."""

    name: str
    runs: Mapping[str, Run]
    results: Mapping[str, ScenarioMetrics]
    run_dirs: Mapping[str, Path]
    tables: tuple[Table, ...]
    figures: tuple[FigureFile, ...]
    spread: ProfileSpread | None = None
    spread_table: Table | None = None

    def claims(self) -> list[Claim]:
        """The paper's claims against these runs, with the seeds' verdict when there are seeds."""
        claims = paper_claims(self.results["AS"], self.results["NAS"])
        return with_seeds(claims, self.spread) if self.spread is not None else claims


def _profile_html(p: ProfileResult, out_dir: Path) -> str:
    """The section of one profile: claims, Tables I-III, Fig. 3, Figs. 4-12, more quantities."""
    claims = p.claims()
    issues = disagreements(claims)
    if issues:
        verdict = (
            '<div class="disagree"><p><strong>Where our runs disagree with the paper:'
            "</strong></p><ul>"
            + "".join(f"<li>{html.escape(x)}</li>" for x in issues)
            + "</ul></div>"
        )
    else:
        verdict = "<p>Every claim of the paper goes the same way in our runs.</p>"
    failed = [f"{s} ({failure_label(r)})" for s, r in p.results.items() if fell(r)]
    if failed:
        verdict += (
            f'<p class="disagree">Failed jump(s): {html.escape(", ".join(failed))}; no '
            "AS-vs-NAS change is computed from them.</p>"
        )
    return "\n".join(
        [
            f'<h2 id="profile-{html.escape(p.name)}">Controller profile '
            f"<code>{html.escape(p.name)}</code></h2>",
            f"<p>{html.escape(PROFILE_TEXT.get(p.name, ''))}</p>",
            _run_description(p.runs),
            "<h3>Summary</h3>",
            verdict,
            _claims_html(claims_table(claims, p.name)),
            "<h3>Tables I-III</h3>",
            *(t.html() for t in p.tables),
            *(
                ("<h3>Over the noise seeds</h3>", p.spread_table.html())
                if p.spread_table is not None
                else ()
            ),
            "<h3>Fig. 3: the jumps</h3>",
            _media_html(p.run_dirs, out_dir),
            "<h3>Figs. 4-12</h3>",
            _figures_html(p.figures, p.name),
            "<h3>More quantities</h3>",
            _key_table(labelled(p.results), OTHER_METRICS).html(),
            _per_joint_table(labelled(p.results)).html(),
        ]
    )


PROFILE_TEXT = {
    "paper": "The paper's tasks per phase as written (sec. IV): jumping CoM + pitch momentum "
    "rate to 0, flight foot trajectory + foot level, landing CoM + torso level; nothing else "
    "but the regularisation a strictly convex QP needs.",
    "armswing": "The paper's tasks plus this project's extras (posture tasks, a torso-level "
    "task in flight), each a named switch; the table 'What each extra task does' measures them.",
}

ABLATION_KEYS: tuple[tuple[str, str, str], ...] = (
    ("hdma_m_per_s", "HDMA, AS vs NAS", "relative"),
    ("stabilization_time_s", "stabilization time, AS - NAS [s]", "difference"),
    ("peak_grf_landing_per_weight", "peak landing force, AS - NAS [body weights]", "difference"),
    ("energy_total_j", "joint work, AS vs NAS", "relative"),
)
"""The key metrics of the per-extra-task table: a relative change, or a difference (for
times that can be near zero, where a ratio says little)."""


def ablation_table(
    base: Mapping[str, ScenarioMetrics],
    ablation: Mapping[str, Mapping[str, ScenarioMetrics]],
    switches: Mapping[str, bool],
) -> Table:
    """What each extra task of the ``armswing`` profile does to the AS-vs-NAS difference.

    One row per switch: the ``armswing`` profile with that one switch flipped, its AS-vs-NAS
    change of each key metric beside the profile's own (``base``); a failed run is named.
    """

    def change(results: Mapping[str, ScenarioMetrics], key: str, kind: str) -> str:
        failed = [s for s, r in results.items() if fell(r)]
        if failed:
            return f"{', '.join(failed)} failed"
        a, b = results["AS"].get(key), results["NAS"].get(key)
        if kind == "difference":
            return f"{a - b:+.3f}" if math.isfinite(a - b) else "n/a"
        return _pct(relative_change(a, b))

    rows: list[tuple[str, ...]] = [
        ("armswing profile as is", "-", *(change(base, k, c) for k, _, c in ABLATION_KEYS))
    ]
    for name, results in ablation.items():
        was = "on" if switches.get(name, False) else "off"
        now = "off" if was == "on" else "on"
        rows.append(
            (name, f"{was} -> {now}", *(change(results, k, c) for k, _, c in ABLATION_KEYS))
        )
    return Table(
        key="ablation",
        title="What each extra task does: AS vs NAS with one switch of the armswing profile flipped",
        columns=("Switch", "Flipped", *(label for _, label, _ in ABLATION_KEYS)),
        rows=tuple(rows),
        notes=(
            "Each row: the armswing profile with only that switch flipped, AS and NAS run again.",
        ),
    )


def report_html(
    profiles: Sequence[ProfileResult],
    out_dir: Path,
    notes_paths: Sequence[Path],
    config: EvaluationConfig,
    ablation: Table | None = None,
) -> str:
    """The report page as one HTML string (figures embedded as base64 PNG)."""
    synthetic = any(
        bool((r.metadata.get("config") or {}).get("synthetic"))
        for p in profiles
        for r in p.runs.values()
    )
    banner = (
        '<p class="banner"><strong>These runs are synthetic test logs, not simulations.'
        "</strong> Their numbers say nothing about the paper.</p>"
        if synthetic
        else ""
    )
    body = [
        "<h1>Swing arms for a dynamic biped jump: our runs against the paper</h1>",
        banner,
        "<p>AS: with arm swing, NAS: without (the arm joints held by an equality of the QP). "
        "Each controller profile has its own section: "
        + ", ".join(
            f'<a href="#profile-{html.escape(p.name)}">{html.escape(p.name)}</a>' for p in profiles
        )
        + ".</p>",
        *(_profile_html(p, out_dir) for p in profiles),
    ]
    if ablation is not None:
        body += ["<h2>What each extra task does</h2>", ablation.html()]
    body += [
        "<h2>How the metrics are computed</h2>",
        _definitions_html(config),
        "<h2>The paper's inconsistencies</h2>",
        _inconsistencies_html(),
        "<h2>Interpretation choices</h2>",
        _notes_html(notes_paths),
        f"<p><small>armswing {html.escape(__version__)}; all numbers in "
        f"<code>{METRICS_FILE}</code>.</small></p>",
    ]
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        "<title>armswing: AS vs NAS against the paper</title>"
        f"<style>{_CSS}</style></head><body>\n"
        + "\n".join(b for b in body if b)
        + "\n</body></html>\n"
    )


def _publish(tmp: Path, out_dir: Path) -> None:
    """Move every entry of ``tmp`` into ``out_dir``, replacing what was there."""
    for entry in sorted(tmp.iterdir()):
        target = out_dir / entry.name
        if entry.is_dir():
            old = None
            if target.exists():
                old = tmp / f".old-{entry.name}"
                target.rename(old)
            entry.rename(target)
            if old is not None:
                shutil.rmtree(old)
        else:
            os.replace(entry, target)


def _as_paths(notes_path: Path | Sequence[Path] | None) -> list[Path]:
    if notes_path is None:
        return []
    if isinstance(notes_path, str | Path):
        return [Path(notes_path)]
    return [Path(p) for p in notes_path]


def _as_profiles(
    run_dirs: Mapping[str, Path] | Mapping[str, Mapping[str, Path]],
) -> dict[str, dict[str, Path]]:
    """``{profile: {scenario: dir}}`` from that or from one pair ``{scenario: dir}``."""
    if all(isinstance(v, str | Path) for v in run_dirs.values()):
        pair = {s: Path(d) for s, d in run_dirs.items()}  # type: ignore[arg-type]
        missing = [s for s in SCENARIOS if s not in pair]
        if missing:
            raise RunLogError(f"write_report: no run directory for {missing}; give both AS and NAS")
        meta = load_run(pair["AS"]).metadata
        name = str((meta.get("controller") or {}).get("profile", "armswing"))
        return {name: pair}
    out: dict[str, dict[str, Path]] = {}
    for name, given in run_dirs.items():
        assert isinstance(given, Mapping)
        missing = [s for s in SCENARIOS if s not in given]
        if missing:
            raise RunLogError(
                f"write_report: profile {name!r} has no run directory for {missing}; "
                "give both AS and NAS"
            )
        out[str(name)] = {s: Path(given[s]) for s in SCENARIOS}
    return out


def _load_pair(pair: Mapping[str, Path]) -> dict[str, Run]:
    runs = {s: load_run(pair[s]) for s in SCENARIOS}
    for s, run in runs.items():
        if run.scenario != s:
            raise RunLogError(f"{pair[s]}: run.json says scenario {run.scenario!r}, given as {s!r}")
    return runs


def with_spread_json(
    text: str, spread: Mapping[str, ProfileSpread], seeds: SeedsSetup | None
) -> str:
    """metrics.json's text with ``seeds`` (how they were run) at the top and each profile's
    ``spread`` entry beside its nominal values, written the same way (sorted, 10 digits)."""
    document = json.loads(text)
    if seeds is not None:
        document["seeds"] = seeds.to_dict()
    for name, profile_spread in spread.items():
        if name in document["profiles"]:
            document["profiles"][name]["spread"] = profile_spread.to_dict()
    return json.dumps(clean_json(document), indent=2, sort_keys=True) + "\n"


def write_report(
    run_dirs: Mapping[str, Path] | Mapping[str, Mapping[str, Path]],
    out_dir: Path,
    notes_path: Path | Sequence[Path] | None = None,
    config: EvaluationConfig | None = None,
    ablation: Mapping[str, Mapping[str, Path]] | None = None,
    spread: Mapping[str, ProfileSpread] | None = None,
    seeds: SeedsSetup | None = None,
) -> None:
    """Evaluate the AS and NAS runs of each profile and write every output file into ``out_dir``.

    Args:
        run_dirs: ``{profile: {"AS": dir, "NAS": dir}}`` (or one pair ``{"AS": dir, "NAS":
            dir}``, named by its run.json's controller profile): run directories
            (``log.parquet``, ``run.json``, optionally ``filmstrip.png`` and ``jump.mp4``).
        out_dir: Where ``metrics.json``, ``tables.md``, the CSVs, ``figures/<profile>/`` and
            ``report.html`` go (created if needed).
        notes_path: Markdown file(s) of interpretation choices to include
            (e.g. ``docs/paper-notes.md``); missing files are skipped.
        config: Thresholds and dwell time; defaults of :class:`EvaluationConfig`.
        ablation: ``{switch: {"AS": dir, "NAS": dir}}``: the ``armswing`` profile with one
            extra-task switch flipped (the table "What each extra task does").
        spread: ``{profile: ProfileSpread}``: the metrics over noise seeds
            (:mod:`armswing.evaluation.spread`), written beside the nominal values (the
            ``spread`` entry of each profile in metrics.json, a seeds table, and the claims'
            verdict); ``seeds`` says how they were run.

    Raises:
        RunLogError: A scenario is missing, or a run directory is malformed.
    """
    cfg = config or EvaluationConfig()
    out = Path(out_dir)
    profiles_dirs = _as_profiles(run_dirs)
    loaded = {name: _load_pair(pair) for name, pair in profiles_dirs.items()}
    results = {
        name: {s: evaluate_run(run, cfg) for s, run in runs.items()}
        for name, runs in loaded.items()
    }
    ablation_results = {
        name: {s: evaluate_run(run, cfg) for s, run in _load_pair(pair).items()}
        for name, pair in (ablation or {}).items()
    }
    out.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".armswing-report-", dir=out))
    try:
        text = metrics_json_text(results, cfg, ablation_results)
        if spread is not None:
            text = with_spread_json(text, spread, seeds)
        (tmp / METRICS_FILE).write_text(text, encoding="utf-8")
        sections: list[ProfileResult] = []
        all_tables_: list[Table] = []
        for name, runs in loaded.items():
            tables = all_tables(results[name], name)
            own = (spread or {}).get(name)
            seeds_table = (
                spread_table(own, seeds, name) if own is not None and seeds is not None else None
            )
            figures = write_figures(runs, results[name], tmp / FIGURES_DIR / name, cfg)
            section = ProfileResult(
                name,
                runs,
                results[name],
                profiles_dirs[name],
                tables,
                tuple(figures),
                own,
                seeds_table,
            )
            all_tables_.append(claims_table(section.claims(), name))
            all_tables_.extend(tables)
            if seeds_table is not None:
                all_tables_.append(seeds_table)
            sections.append(section)
        ablation_tab = None
        if ablation_results and "armswing" in results:
            switches = loaded["armswing"]["AS"].metadata.get("controller", {}).get("switches", {})
            ablation_tab = ablation_table(results["armswing"], ablation_results, switches)
            all_tables_.append(ablation_tab)
        (tmp / TABLES_FILE).write_text(tables_markdown(all_tables_), encoding="utf-8")
        for table in all_tables_:
            (tmp / f"{table.key}.csv").write_text(table.csv(), encoding="utf-8")
        page = report_html(sections, out, _as_paths(notes_path), cfg, ablation_tab)
        (tmp / REPORT_FILE).write_text(page, encoding="utf-8")
        _publish(tmp, out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
