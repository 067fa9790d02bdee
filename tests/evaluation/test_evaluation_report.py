"""The report files from synthetic AS/NAS runs, `armswing compare`, and headless Chromium."""

from __future__ import annotations

import json
import math
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from armswing import cli
from armswing.evaluation import evaluate_run, load_run, write_report
from armswing.evaluation import report as report_module
from armswing.evaluation.claims import disagreements, paper_claims
from armswing.evaluation.figures import FIGURES
from armswing.evaluation.summary import relative_changes
from armswing.evaluation.synthetic import paper_like_synthetic_jumps, write_synthetic_run
from armswing.experiment.config import JumpConfig
from armswing.experiment.run_log import RunLogError
from browser_check import BrowserError, check_page

NOTES = """# Paper notes

- **Table I** contradicts the text: AS 0.29 < NAS 0.32 m/s while the text says `+10 %`.
- Second choice, with <script>alert(1)</script> escaped.
"""

FILES = (
    "metrics.json",
    "tables.md",
    "table1_hdma_armswing.csv",
    "table1a_agility_inputs_armswing.csv",
    "table2_tlse_armswing.csv",
    "table3_stabilization_time_armswing.csv",
    "report.html",
)


def _tiny_png(path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.image import imsave

    imsave(path, np.linspace(0, 1, 12).reshape(3, 4))


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("runs")
    dirs = {}
    for scenario, jump in paper_like_synthetic_jumps().items():
        dirs[scenario] = root / scenario
        write_synthetic_run(dirs[scenario], jump)
    _tiny_png(dirs["AS"] / "filmstrip.png")
    return dirs


@pytest.fixture(scope="module")
def report_dir(runs: dict[str, Path], tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("report")
    notes = out.parent / "paper-notes.md"
    notes.write_text(NOTES, encoding="utf-8")
    write_report(runs, out, notes)
    return out


def test_every_report_file_is_written(report_dir: Path) -> None:
    for name in FILES:
        assert (report_dir / name).is_file(), name
    for _, stem, _, _ in FIGURES:
        for ext in ("png", "svg"):
            path = report_dir / "figures" / "armswing" / f"{stem}.{ext}"
            assert path.stat().st_size > 1000, path
    assert [n for n, *_ in FIGURES] == list(range(4, 13))
    assert not list(report_dir.glob(".armswing-report-*"))  # no temporary left


def test_png_figures_are_3_5_in_wide_at_300_dpi(report_dir: Path) -> None:
    from matplotlib.image import imread

    image = imread(report_dir / "figures" / "armswing" / "fig04_vx_jumping.png")
    assert image.shape[1] == round(3.5 * 300)


def test_metrics_json_holds_both_scenarios_and_the_relative_change(
    report_dir: Path, runs: dict[str, Path]
) -> None:
    doc = json.loads((report_dir / "metrics.json").read_text())["profiles"]["armswing"]
    results = {s: evaluate_run(load_run(runs[s])) for s in ("AS", "NAS")}
    for s in ("AS", "NAS"):
        for key in (
            "hdma_m_per_s",
            "stabilization_time_s",
            "energy_total_j",
            "energy_arms_j",
            "energy_legs_trunk_j",
            "tlse_vx_sum_m_per_s",
            "tlse_pitch_integral_n_m_s2",
        ):
            assert doc[s][key] == pytest.approx(results[s].get(key), rel=1e-9), key
    a, b = doc["AS"]["energy_total_j"], doc["NAS"]["energy_total_j"]
    assert doc["change"]["energy_total_j"] == pytest.approx((a - b) / b)
    assert doc["NAS"]["energy_arms_j"] == 0.0
    # per-joint metrics are nested, NAS has no arm work, so that relative change is null
    rel = relative_changes(results["AS"], results["NAS"])
    arm = "left_shoulder_pitch"
    assert math.isnan(rel["energy_per_joint_j"][arm])  # type: ignore[index]
    assert doc["change"]["energy_per_joint_j"][arm] is None
    top = json.loads((report_dir / "metrics.json").read_text())
    assert top["evaluation_config"]["dwell_s"] == 0.3
    assert doc["failed"] == []


def test_metrics_json_and_tables_are_identical_across_two_runs(
    runs: dict[str, Path], report_dir: Path, tmp_path: Path
) -> None:
    write_report(runs, tmp_path, None)
    for name in FILES[:-1]:
        assert (tmp_path / name).read_bytes() == (report_dir / name).read_bytes(), name
    text = (tmp_path / "metrics.json").read_text()
    assert text == json.dumps(json.loads(text), indent=2, sort_keys=True) + "\n"


def test_tables_show_ours_beside_the_paper(report_dir: Path) -> None:
    md = (report_dir / "tables.md").read_text()
    assert "| AS | " in md and "| 0.29 |" in md and "| 0.32 |" in md
    assert "| 1.582 |" in md and "| 4.526 |" in md
    assert "| 449.3 | 505.3 |" in md and "| 300 | 797 |" in md
    csv = (report_dir / "table1_hdma_armswing.csv").read_text().splitlines()
    assert csv[0] == 'Scenario,"HDMA, ours [m/s]","HDMA, paper [m/s]"'
    assert csv[1].startswith("AS,") and csv[1].endswith(",0.29")


def test_report_lists_claims_inconsistencies_and_notes(report_dir: Path) -> None:
    page = (report_dir / "report.html").read_text()
    assert "synthetic test logs, not simulations" in page
    for claim in (
        "Agility: HDMA of AS about 10 % higher",
        "factor of two",
        "reduced by more than 20 %",
        "legs and trunk save more than the arms spend",
    ):
        assert claim in page
    assert "Table I contradicts the text on agility" in page
    assert "<strong>Table I</strong> contradicts the text" in page  # the notes file
    assert "&lt;script&gt;" in page and "<script>" not in page
    assert page.count("data:image/png;base64,") == len(FIGURES) + 1  # + the AS filmstrip
    assert 'href="figures/armswing/fig12_energy.svg"' in page


def test_claims_state_disagreements_plainly(runs: dict[str, Path]) -> None:
    results = {s: evaluate_run(load_run(runs[s])) for s in ("AS", "NAS")}
    claims = {c.claim: c for c in paper_claims(results["AS"], results["NAS"])}
    hdma = claims["Agility: HDMA of AS about 10 % higher than NAS (abstract, sec. V-A)"]
    change = results["AS"].get("hdma_m_per_s") / results["NAS"].get("hdma_m_per_s") - 1.0
    assert hdma.direction_agrees is (change > 0)
    assert hdma.magnitude_reached is (change >= 0.10)
    # swap the scenarios: every direction flips, and the report says it contradicts
    flipped = paper_claims(results["NAS"], results["AS"])
    assert all(c.direction_agrees is False for c in flipped)
    text = disagreements(flipped)
    assert text[0].startswith("Our result contradicts 'Agility: HDMA of AS")


def test_a_failure_while_writing_leaves_the_previous_report(
    runs: dict[str, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    write_report(runs, tmp_path, None)
    before = (tmp_path / "report.html").read_bytes()

    def broken(*args: object, **kwargs: object) -> None:
        raise RuntimeError("disk full")

    monkeypatch.setattr(report_module, "write_figures", broken)
    with pytest.raises(RuntimeError, match="disk full"):
        write_report(runs, tmp_path, None)
    assert (tmp_path / "report.html").read_bytes() == before
    assert not list(tmp_path.glob(".armswing-report-*"))


def test_write_report_needs_both_scenarios_of_the_right_kind(
    runs: dict[str, Path], tmp_path: Path
) -> None:
    with pytest.raises(RunLogError, match=r"no run directory for \['NAS'\]; give both AS and NAS"):
        write_report({"AS": runs["AS"]}, tmp_path, None)
    with pytest.raises(RunLogError, match=r"run.json says scenario 'NAS', given as 'AS'"):
        write_report({"AS": runs["NAS"], "NAS": runs["NAS"]}, tmp_path, None)
    assert not (tmp_path / "report.html").exists()


def test_armswing_compare_calls_the_jump_run_and_writes_the_report(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    calls = []
    jumps = paper_like_synthetic_jumps()

    def run_config_to_dir(config: JumpConfig, out_dir: Path, video: bool) -> tuple[Path, bool]:
        calls.append((config.controller, config.scenario, out_dir, config.height_m, video))
        write_synthetic_run(out_dir, jumps[config.scenario])
        return out_dir, False

    fake = types.ModuleType("armswing.experiment.runner")
    fake.run_config_to_dir = run_config_to_dir  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "armswing.experiment.runner", fake)
    out = tmp_path / "cmp"
    notes = tmp_path / "notes.md"
    notes.write_text(NOTES, encoding="utf-8")
    code = cli.main(
        [
            "compare",
            "--out",
            str(out),
            "--height",
            "0.2",
            "--no-video",
            "--no-ablation",
            "--seeds",
            "0",
            "--notes",
            str(notes),
        ]
    )
    assert code == 0
    assert calls == [
        (profile, s, out / profile / s, 0.2, False)
        for profile in ("paper", "armswing")
        for s in ("AS", "NAS")
    ]
    for name in FILES:
        assert (out / name.replace("_armswing.csv", "_paper.csv")).is_file()
        assert (out / name).is_file()
    printed = capsys.readouterr().out
    assert "HDMA [m/s]" in printed and f"report: {out / 'report.html'}" in printed


def test_armswing_compare_refuses_missing_notes_and_a_foreign_directory(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "absent.md"
    assert cli.main(["compare", "--out", str(tmp_path / "a"), "--notes", str(missing)]) == 2
    assert f"--notes: no such file '{missing}'" in capsys.readouterr().err
    foreign = tmp_path / "b"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("mine")
    assert cli.main(["compare", "--out", str(foreign)]) == 2
    err = capsys.readouterr().err
    assert "holds 1 entry that armswing compare did not write (thesis.tex)" in err
    assert (foreign / "thesis.tex").read_text() == "mine"


def test_armswing_compare_refuses_an_unknown_ablation_switch(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert cli.main(["compare", "--out", str(tmp_path / "c"), "--ablation", "arms_on"]) == 2
    err = capsys.readouterr().err
    assert "--ablation: unknown switch 'arms_on'; expected 'all', 'none' or names from " in err


def test_the_default_notes_ship_inside_the_package() -> None:
    from armswing.cli.compare import DEFAULT_NOTES

    (notes,) = DEFAULT_NOTES
    assert "site-packages" in str(notes) or "src/armswing" in str(notes)
    assert notes.read_text(encoding="utf-8").startswith("# Paper notes")


def test_armswing_compare_rejects_a_bad_height(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    fake = types.ModuleType("armswing.experiment.runner")
    fake.run_config_to_dir = lambda *a: None  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "armswing.experiment.runner", fake)
    assert cli.main(["compare", "--out", str(tmp_path), "--height", "-1"]) == 2
    assert "armswing: error: --height must be positive, got -1.0" in capsys.readouterr().err


def test_report_opens_in_headless_chromium_with_every_image_loaded(report_dir: Path) -> None:
    """Fails (does not skip) when Chromium is missing: apt-get install -y chromium."""
    shot = report_dir / "report_screenshot.png"
    result = check_page(report_dir / "report.html", shot)
    assert len(result.images) == len(FIGURES) + 1
    assert result.broken_images == ()
    assert result.console_errors == ()
    assert result.title == "armswing: AS vs NAS against the paper"
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 10000


def test_the_chromium_check_sees_a_broken_image_and_a_console_error(tmp_path: Path) -> None:
    page = tmp_path / "bad.html"
    page.write_text(
        "<!DOCTYPE html><html><head><title>bad</title></head><body>"
        '<img src="missing.png"><img src="data:image/png;base64,AAAA">'
        "<script>console.error('boom'); undefinedFunction();</script></body></html>"
    )
    result = check_page(page, tmp_path / "bad.png")
    assert len(result.broken_images) == 2
    joined = "\n".join(result.console_errors)
    assert "console.error: boom" in joined
    assert "undefinedFunction" in joined


def test_a_missing_chromium_is_an_error_naming_the_apt_command(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("ARMSWING_CHROMIUM", str(tmp_path / "no-such-browser"))
    with pytest.raises(BrowserError, match="is not an executable"):
        check_page(tmp_path / "x.html", tmp_path / "x.png")
    monkeypatch.delenv("ARMSWING_CHROMIUM")
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(BrowserError, match=r"apt-get update && apt-get install -y chromium"):
        check_page(tmp_path / "x.html", tmp_path / "x.png")


@pytest.mark.parametrize("status", ["fell", "not_at_rest"])
def test_a_failed_run_is_flagged_and_no_change_is_computed_from_it(
    runs: dict[str, Path], tmp_path: Path, status: str
) -> None:
    """A NAS run that failed (its run.json says so) is named in ``failed`` and its status in
    the tables and claims; no AS - NAS change is computed from it."""
    import shutil

    failed = tmp_path / "NAS"
    shutil.copytree(runs["NAS"], failed)
    meta = json.loads((failed / "run.json").read_text())
    fell = status == "fell"
    meta["result"].update(
        status=status,
        fell=fell,
        end="fell" if fell else "timeout",
        took_off=True,
        fall={"time_s": 2.0, "phase": "landing", "reason": "torso tilt"} if fell else None,
    )
    (failed / "run.json").write_text(json.dumps(meta))
    out = tmp_path / "report"
    write_report({"AS": runs["AS"], "NAS": failed}, out, None)
    pair = json.loads((out / "metrics.json").read_text())["profiles"]["armswing"]
    assert pair["failed"] == ["NAS"] and pair["change"] == {}
    assert pair["status"] == {"AS": "ok", "NAS": status}
    label = status.replace("_", " ")
    for table in ("table1_hdma", "table2_tlse", "table3_stabilization_time"):
        assert f"NAS ({label})" in (out / f"{table}_armswing.csv").read_text(), table
    import csv

    with (out / "claims_armswing.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert rows and all(row["Ours"] == f"n/a: NAS {label}" for row in rows), rows


def _seed_rows(runs: dict[str, Path], keys: list[str]) -> list[dict]:
    """Three noise seeds per scenario: the synthetic run's metrics scaled by 1 + 0.01 k."""
    base = {s: evaluate_run(load_run(runs[s])) for s in ("AS", "NAS")}
    return [
        {
            "seed": k,
            "scenario": s,
            "status": "ok",
            **{m: base[s].get(m) * (1 + 0.01 * k) for m in keys},
        }
        for k in range(3)
        for s in ("AS", "NAS")
    ]


@pytest.fixture(scope="module")
def two_profiles(runs: dict[str, Path], tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Both profiles, with noise seeds; the paper profile's NAS run fell."""
    import shutil

    from armswing.evaluation.headline import HEADLINE_ROWS
    from armswing.evaluation.spread import SeedsSetup, profile_spread

    root = tmp_path_factory.mktemp("two_profiles")
    fallen = root / "NAS_fell"
    shutil.copytree(runs["NAS"], fallen)
    meta = json.loads((fallen / "run.json").read_text())
    meta["result"].update(status="fell", fell=True, end="fell", fall={"time_s": 2.0})
    (fallen / "run.json").write_text(json.dumps(meta))
    keys = [row.key for row in HEADLINE_ROWS]
    spread = {p: profile_spread(_seed_rows(runs, keys), keys) for p in ("paper", "armswing")}
    out = root / "report"
    write_report(
        {"paper": {"AS": runs["AS"], "NAS": fallen}, "armswing": runs},
        out,
        None,
        spread=spread,
        seeds=SeedsSetup(3, {"joint_position_rad": 1e-4}),
    )
    return out


def test_the_compare_report_opens_with_the_headline_table_in_chromium(
    two_profiles: Path, tmp_path: Path
) -> None:
    """The first table Chromium shows is the README's headline table of this metrics.json:
    both profiles, every headline metric, the seeds' intervals, and the fallen run's
    status where its numbers would be."""
    from armswing.evaluation.headline import HEADLINE_ROWS, headline_table

    metrics = json.loads((two_profiles / "metrics.json").read_text())
    expected = headline_table(metrics)
    result = check_page(two_profiles / "report.html", tmp_path / "shot.png")
    assert result.console_errors == () and result.broken_images == ()
    (caption,), header, *rows = result.first_table
    assert caption.startswith("Headline")
    assert header == tuple(c.replace("`", "") for c in expected.columns)
    for profile in ("paper", "armswing"):
        for column in ("AS", "NAS", "AS vs NAS"):
            assert f"{profile} {column}" in header
    assert [r[0] for r in rows] == [row.label for row in HEADLINE_ROWS]
    assert tuple(rows) == expected.rows
    armswing = metrics["profiles"]["armswing"]
    hdma = armswing["AS"]["hdma_m_per_s"]
    low = armswing["spread"]["AS"]["hdma_m_per_s"]["low"]
    high = armswing["spread"]["AS"]["hdma_m_per_s"]["high"]
    cell = rows[0][header.index("armswing AS")]
    assert cell == f"{hdma:.3f} [{low:.3f}, {high:.3f}]"
    assert low == pytest.approx(hdma) and high == pytest.approx(1.02 * hdma)
    fallen = [r[header.index("paper NAS")] for r in rows]
    assert fallen == ["fell"] * len(HEADLINE_ROWS)
    assert {r[header.index("paper AS vs NAS")] for r in rows} == {"n/a: NAS fell"}


def test_the_compare_report_puts_the_claims_after_the_headline_and_the_figures_last(
    two_profiles: Path,
) -> None:
    page = (two_profiles / "report.html").read_text()
    order = [
        page.index('id="headline"'),
        page.index('id="claims_paper"'),
        page.index('id="claims_armswing"'),
        page.index('id="fig4-paper"'),
        page.index('id="table1_hdma_paper"'),
    ]
    assert order == sorted(order)
    assert page.index("<table") == order[0] - len("<table ")
    assert "n/a: NAS fell" in page[order[1] : order[2]]  # the paper profile's claims


def test_a_failed_pair_is_one_sentence_not_one_per_claim(runs: dict[str, Path]) -> None:
    """Without seeds, no claim can be tested on a pair with a fallen run: the report says
    so once (the issue's five "We cannot test" bullets at the top of the page)."""
    from dataclasses import replace

    results = {s: evaluate_run(load_run(runs[s])) for s in ("AS", "NAS")}
    fallen = replace(results["NAS"], status="fell")
    claims = paper_claims(results["AS"], fallen)
    assert len(claims) == 5 and all(c.ours == "n/a: NAS fell" for c in claims)
    assert disagreements(claims) == ["No claim of the paper can be tested on these runs: NAS fell."]
    # one claim decided by other means (the seeds): the others are named one by one
    mixed = [replace(claims[0], direction_agrees=True, ours="+3 %"), *claims[1:]]
    assert [d.startswith("We cannot test") for d in disagreements(mixed)] == [True] * 4


def test_the_compare_summary_prints_the_headline_table_and_no_metric_of_a_fallen_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """The terminal summary is headline.md (every headline metric of both profiles); the
    `paper` NAS run fell, and none of its numbers is printed."""
    from dataclasses import replace

    from armswing.evaluation.headline import HEADLINE_ROWS

    jumps = paper_like_synthetic_jumps()
    fallen_jump = replace(jumps["NAS"], leg_torque_nm=31.0, takeoff_vx_m_per_s=0.21)

    def run_config_to_dir(config: JumpConfig, out_dir: Path, video: bool) -> tuple[Path, bool]:
        falls = config.controller == "paper" and config.scenario == "NAS"
        write_synthetic_run(out_dir, fallen_jump if falls else jumps[config.scenario])
        if falls:
            meta = json.loads((out_dir / "run.json").read_text())
            meta["result"].update(status="fell", fell=True, end="fell", fall={"time_s": 1.9})
            (out_dir / "run.json").write_text(json.dumps(meta))
        return out_dir, False

    fake = types.ModuleType("armswing.experiment.runner")
    fake.run_config_to_dir = run_config_to_dir  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "armswing.experiment.runner", fake)
    out = tmp_path / "cmp"
    args = ["compare", "--out", str(out), "--no-video", "--no-ablation", "--seeds", "0"]
    assert cli.main(args) == 0
    printed = capsys.readouterr().out
    table = (out / "headline.md").read_text()
    assert table in printed
    lines = [line for line in printed.splitlines() if line.startswith("|")]
    assert len(lines) == 2 + len(HEADLINE_ROWS)
    header = [c.strip() for c in lines[0].strip("|").split("|")]
    for profile in ("paper", "armswing"):
        assert f"`{profile}` AS" in header and f"`{profile}` AS vs NAS" in header
    column = header.index("`paper` NAS")
    for line, row in zip(lines[2:], HEADLINE_ROWS, strict=True):
        cells = [c.strip() for c in line.strip("|").split("|")]
        assert cells[0] == row.label and cells[column] == "fell"
    fallen = evaluate_run(load_run(out / "paper" / "NAS"))
    for key, decimals in (("hdma_m_per_s", 3), ("energy_total_j", 1), ("energy_legs_trunk_j", 1)):
        assert f"{fallen.get(key):.{decimals}f}" not in printed, key
