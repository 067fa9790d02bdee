"""The margin check's fast subset: the NAS jumps of the minibiped, iCub and Purple under
two seeds of sensor noise (1e-4 rad on the joint positions) land, and land alike.

Noise finds a knife-edge on any machine: a jump whose landing flips on the last bit of its
arithmetic (another OpenBLAS kernel) also flips under noise this small, so these tests
hold the margin that the full check (``make margins``, benchmarks/margins.py, which adds
the OpenBLAS core types and the series) measures. The tolerance on the spread between the
two seeds is the margin check's goal, :data:`~armswing.experiment.margins.SPREAD_GOAL_M`.
"""

from __future__ import annotations

from typing import Any

import pytest

from armswing.experiment.margins import (
    NOMINAL_TARGETS,
    SPREAD_GOAL_M,
    MarginRun,
    margin_runs,
    run_margin,
    spreads,
)

SEEDS = (0, 1)


@pytest.fixture(scope="module", params=sorted(NOMINAL_TARGETS))
def noisy_rows(request: pytest.FixtureRequest) -> list[dict[str, Any]]:
    robot = request.param
    runs = [
        r
        for r in margin_runs(SEEDS, (), (robot,), ("NAS",), series=False)
        if r.noise_seed is not None
    ]
    assert [r.noise_seed for r in runs] == list(SEEDS)
    return [run_margin(r) for r in runs]


def test_every_noisy_jump_lands(noisy_rows: list[dict[str, Any]]) -> None:
    for row in noisy_rows:
        assert row["landed"], row


def test_noisy_jumps_spread_less_than_the_goal(noisy_rows: list[dict[str, Any]]) -> None:
    (entry,) = spreads(noisy_rows).values()
    assert entry["height_spread_m"] < SPREAD_GOAL_M, entry
    assert entry["distance_spread_m"] < SPREAD_GOAL_M, entry


def test_spreads_are_max_minus_min_over_the_landed_runs() -> None:
    rows = [
        {
            "jump": "r NAS",
            "variant": "a",
            "landed": True,
            "end": "rest",
            "height_m": 0.10,
            "distance_m": 0.05,
        },
        {
            "jump": "r NAS",
            "variant": "b",
            "landed": True,
            "end": "rest",
            "height_m": 0.103,
            "distance_m": 0.049,
        },
        {
            "jump": "r NAS",
            "variant": "c",
            "landed": False,
            "end": "fell",
            "height_m": 0.5,
            "distance_m": 0.5,
        },
        {
            "jump": "r AS",
            "variant": "a",
            "landed": True,
            "end": "rest",
            "height_m": 0.2,
            "distance_m": 0.1,
        },
    ]
    out = spreads(rows)
    nas = out["r NAS"]
    assert (nas["runs"], nas["landed"], nas["not_landed"]) == (3, 2, ["c: fell"])
    assert nas["height_spread_m"] == pytest.approx(0.003)
    assert nas["distance_spread_m"] == pytest.approx(0.001)
    assert not nas["all_landed"] and nas["spread_ok"]
    assert out["r AS"]["height_spread_m"] == 0.0 and out["r AS"]["all_landed"]


def test_a_core_type_run_is_refused_in_a_process_without_it(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv("OPENBLAS_CORETYPE", raising=False)
    run = MarginRun("minibiped", "NAS", 0.08, 0.05, core_type="Haswell")
    with pytest.raises(RuntimeError, match="needs a process started with it"):
        run_margin(run)
