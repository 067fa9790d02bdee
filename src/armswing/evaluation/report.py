"""The comparison report: metrics.json, tables, Figs. 4-12 and one self-contained report.html.

:func:`write_report` works on run directories alone (no simulation): it loads the AS
and NAS logs, evaluates them, and writes into ``out_dir``

* ``metrics.json``: every metric per scenario, the AS-vs-NAS relative change, reasons;
* ``tables.md`` and ``table*.csv``: Tables I-III beside the paper's values;
* ``figures/``: Figs. 4-12 as PNG and SVG;
* ``report.html``: one page (:mod:`armswing.evaluation.report_kit`) that opens with its
  answer, the headline table of both profiles (:mod:`armswing.evaluation.headline`, as
  the README and the terminal summary show it), then the paper's claims per profile
  (:mod:`armswing.evaluation.claims`), the figures (embedded as base64) with the
  filmstrips and videos of the runs when present, Tables I-III, what each extra task
  does (:mod:`armswing.evaluation.ablation`), and the interpretation notes.

Everything is first written to a temporary folder inside ``out_dir`` and then moved
into place, so an error leaves the previous outputs untouched and no half-written ones.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from armswing.evaluation import paper
from armswing.evaluation import report_kit as kit
from armswing.evaluation.ablation import ablation_table
from armswing.evaluation.claims import Claim, claims_table, disagreements, paper_claims, with_seeds
from armswing.evaluation.figures import FigureFile, write_figures
from armswing.evaluation.headline import HeadlineTable, headline_table
from armswing.evaluation.report_kit import Markup, Section
from armswing.evaluation.spread import ProfileSpread, SeedsSetup, spread_table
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
from armswing.evaluation.takeoff import takeoff_document, takeoff_table
from armswing.experiment.run_log import SCENARIOS, Run, RunLogError, load_run

METRICS_FILE = "metrics.json"
TABLES_FILE = "tables.md"
REPORT_FILE = "report.html"
FIGURES_DIR = "figures"
FILMSTRIP_FILE = "filmstrip.png"
VIDEO_FILE = "jump.mp4"
TITLE = "armswing: AS vs NAS against the paper"


# --------------------------------------------------------------------------- HTML


def target_height_text(metadata: Mapping[str, Any]) -> str:
    """A run's target height as the report states it: the config's height, or for a
    highest jump (``highest_jump``) the planned apex of the plan it tracked."""
    config = metadata.get("config") or {}
    if config.get("highest_jump"):
        plan = metadata.get("plan") or {}
        planned = plan.get("apex_m", plan.get("height_m"))
        return "the planner's highest" + (f" ({planned:.4g} m planned)" if planned else "")
    return f"{config.get('height_m', '?')} m"


def _run_description(runs: Mapping[str, Run]) -> Markup:
    items = []
    for scenario, run in runs.items():
        meta = run.metadata
        config = meta.get("config") or {}
        items.append(
            Markup(
                "<strong>{}</strong>: robot {}, mass {:.4g} kg, standing CoM height {:.4g} m, "
                "armswing {}, target height {}, distance {} m, {} samples; run directory "
                "<code>{}</code>"
            ).format(
                scenario,
                meta.get("robot", "?"),
                run.mass_kg,
                run.com_height_standing_m,
                meta.get("armswing_version", "?"),
                target_height_text(meta),
                config.get("distance_m", "?"),
                len(run.time_s),
                str(run.path) if run.path else "-",
            )
        )
    return kit.bullets(items)


def _media_html(run_dirs: Mapping[str, Path], out_dir: Path) -> Markup:
    parts = []
    for scenario, run_dir in run_dirs.items():
        strip = run_dir / FILMSTRIP_FILE
        if strip.is_file():
            parts.append(
                kit.figure_html(
                    kit.data_uri(strip, "image/png"),
                    f"Fig. 3 ({scenario}). Images of the simulated jump.",
                    alt=f"Fig. 3 {scenario} filmstrip",
                )
            )
        video = run_dir / VIDEO_FILE
        if video.is_file():
            rel = Path(os.path.relpath(video.resolve(), out_dir.resolve())).as_posix()
            parts.append(kit.video_html(rel, f"{scenario}: video of the jump"))
    if not parts:
        return kit.paragraph("No filmstrip or video was rendered for these runs.")
    return kit.join(parts)


def _figures_html(figures: Sequence[FigureFile], profile: str) -> Markup:
    return kit.join(
        kit.figure_html(
            kit.data_uri(f.png, "image/png"),
            f.caption,
            figure_id=f"fig{f.number}-{profile}",
            link=f"{FIGURES_DIR}/{profile}/{f.svg.name}",
        )
        for f in figures
    )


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


def _definitions_html(config: EvaluationConfig) -> Markup:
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
    return kit.bullets(items)


def _inconsistencies_html() -> Markup:
    return kit.bullets(
        Markup("<strong>{}.</strong> {}").format(t, x) for t, x in paper.PAPER_INCONSISTENCIES
    )


def _notes_html(notes_paths: Sequence[Path]) -> Markup:
    found = [p for p in notes_paths if p.is_file()]
    if not found:
        return kit.paragraph("No interpretation notes were given (docs/paper-notes.md not found).")
    parts = []
    for path in found:
        parts.append(kit.paragraph(Markup("From <code>{}</code>:").format(path.name), "source"))
        parts.append(kit.markdown_html(path.read_text(encoding="utf-8")))
    return kit.join(parts)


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


PROFILE_TEXT = {
    "paper": "The paper's tasks per phase as written (sec. IV): jumping CoM + pitch momentum "
    "rate to 0, flight foot trajectory + foot level, landing CoM + torso level; nothing else "
    "but the regularisation a strictly convex QP needs.",
    "armswing": "The paper's tasks plus this project's extras (posture tasks, a torso-level "
    "task in flight), each a named switch; the table 'What each extra task does' measures them.",
}


def headline_html(table: HeadlineTable) -> Markup:
    """The headline table (both profiles, every headline metric): the report's answer."""
    return kit.join(
        [
            kit.table_html(
                [kit.markdown_inline(c) for c in table.columns],
                table.rows,
                caption="Headline: AS, NAS and AS vs NAS per controller profile",
                table_id="headline",
                answer=True,
            ),
            kit.paragraph(table.note, "note") if table.note else "",
            kit.paragraph(
                "A run that did not end ok shows its status, never its numbers, and no AS vs "
                "NAS change is computed from it.",
                "note",
            ),
        ]
    )


def _verdict_html(p: ProfileResult, claims: Sequence[Claim]) -> Markup:
    issues = disagreements(claims)
    if issues:
        verdict = Markup('<div class="disagree"><p><strong>{}</strong></p>{}</div>').format(
            "Where our runs disagree with the paper:", kit.bullets(issues)
        )
    else:
        verdict = kit.paragraph("Every claim of the paper goes the same way in our runs.")
    failed = [f"{s} ({failure_label(r)})" for s, r in p.results.items() if fell(r)]
    if failed and not issues[0].startswith("No claim"):
        verdict += kit.paragraph(
            f"Failed jump(s): {', '.join(failed)}; no AS-vs-NAS change is computed from them.",
            "disagree",
        )
    return verdict


def _claims_html(p: ProfileResult) -> Markup:
    """One profile's claims: what it is, the verdict, the claims table."""
    claims = p.claims()
    return kit.join(
        [
            kit.heading(3, Markup("Controller profile <code>{}</code>").format(p.name)),
            kit.paragraph(PROFILE_TEXT.get(p.name, "")),
            _verdict_html(p, claims),
            kit.kit_table(claims_table(claims, p.name)),
        ]
    )


def _figures_section(p: ProfileResult, out_dir: Path) -> Markup:
    return kit.join(
        [
            kit.heading(3, Markup("Controller profile <code>{}</code>").format(p.name)),
            kit.heading(4, "Fig. 3: the jumps"),
            _media_html(p.run_dirs, out_dir),
            kit.heading(4, "Figs. 4-12"),
            _figures_html(p.figures, p.name),
        ]
    )


def _details_html(p: ProfileResult) -> Markup:
    """One profile's runs, Tables I-III, the seeds' table and more quantities."""
    return kit.join(
        [
            kit.heading(3, Markup("Controller profile <code>{}</code>").format(p.name)),
            _run_description(p.runs),
            *(kit.kit_table(t) for t in p.tables),
            *(
                (kit.heading(4, "Over the noise seeds"), kit.kit_table(p.spread_table))
                if p.spread_table is not None
                else ()
            ),
            kit.heading(4, "More quantities"),
            kit.kit_table(_key_table(labelled(p.results), OTHER_METRICS)),
            kit.kit_table(_per_joint_table(labelled(p.results))),
        ]
    )


def report_html(
    profiles: Sequence[ProfileResult],
    out_dir: Path,
    notes_paths: Sequence[Path],
    config: EvaluationConfig,
    ablation: Table | None = None,
    headline: HeadlineTable | None = None,
) -> str:
    """The report page as one HTML string (figures embedded as base64 PNG): the headline
    table first, then the claims per profile, the figures, the tables and the notes."""
    synthetic = any(
        bool((r.metadata.get("config") or {}).get("synthetic"))
        for p in profiles
        for r in p.runs.values()
    )
    banner = (
        Markup("<strong>{}</strong> {}").format(
            "These runs are synthetic test logs, not simulations.",
            "Their numbers say nothing about the paper.",
        )
        if synthetic
        else ""
    )
    answer = kit.join(
        [
            headline_html(headline) if headline is not None else "",
            kit.paragraph(
                "AS: with arm swing, NAS: without (the arm joints held by an equality of the "
                "QP). Profiles: " + ", ".join(p.name for p in profiles) + "."
            ),
        ]
    )
    sections = [
        Section("The paper's claims, per profile", kit.join(_claims_html(p) for p in profiles)),
        Section("Figures", kit.join(_figures_section(p, out_dir) for p in profiles)),
        Section("Tables I-III and more, per profile", kit.join(_details_html(p) for p in profiles)),
    ]
    if ablation is not None:
        sections.append(Section("What each extra task does", kit.kit_table(ablation)))
    sections += [
        Section("How the metrics are computed", _definitions_html(config)),
        Section("The paper's inconsistencies", _inconsistencies_html()),
        Section("Interpretation choices", _notes_html(notes_paths)),
    ]
    return kit.render_page(
        title=TITLE,
        heading="Swing arms for a dynamic biped jump: our runs against the paper",
        banner=banner,
        answer=answer,
        sections=sections,
        footer=Markup("all numbers in <code>{}</code>").format(METRICS_FILE),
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


def with_takeoff_json(text: str, takeoff: Mapping[str, Mapping[str, object]]) -> str:
    """metrics.json's text with each profile's ``takeoff`` entry (its AS and NAS take-off
    budgets and their difference, :func:`armswing.evaluation.takeoff.takeoff_document`)."""
    document = json.loads(text)
    for name, doc in takeoff.items():
        if name in document["profiles"]:
            document["profiles"][name]["takeoff"] = doc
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
    ablation_runs = {name: _load_pair(pair) for name, pair in (ablation or {}).items()}
    ablation_results = {
        name: {s: evaluate_run(run, cfg) for s, run in runs.items()}
        for name, runs in ablation_runs.items()
    }
    out.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".armswing-report-", dir=out))
    try:
        text = metrics_json_text(results, cfg, ablation_results)
        takeoff = {name: takeoff_document(runs) for name, runs in loaded.items()}
        text = with_takeoff_json(text, takeoff)
        if spread is not None:
            text = with_spread_json(text, spread, seeds)
        (tmp / METRICS_FILE).write_text(text, encoding="utf-8")
        sections: list[ProfileResult] = []
        all_tables_: list[Table] = []
        for name, runs in loaded.items():
            work = {s: r.values for s, r in results[name].items()}
            tables = (*all_tables(results[name], name), takeoff_table(takeoff[name], work, name))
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
            activity = {
                name: {s: run.metadata.get("result") or {} for s, run in runs.items()}
                for name, runs in {"": loaded["armswing"], **ablation_runs}.items()
            }
            ablation_tab = ablation_table(results["armswing"], ablation_results, switches, activity)
            all_tables_.append(ablation_tab)
        (tmp / TABLES_FILE).write_text(tables_markdown(all_tables_), encoding="utf-8")
        for table in all_tables_:
            (tmp / f"{table.key}.csv").write_text(table.csv(), encoding="utf-8")
        headline = headline_table(json.loads(text))
        page = report_html(sections, out, _as_paths(notes_path), cfg, ablation_tab, headline)
        (tmp / REPORT_FILE).write_text(page, encoding="utf-8")
        _publish(tmp, out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
