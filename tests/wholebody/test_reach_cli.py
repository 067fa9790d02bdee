"""``armswing robot reach --planner``: the choice is checked by name (one line, exit 2)."""

from __future__ import annotations

import pytest

from armswing.cli import main


def test_an_unknown_planner_is_refused_in_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["robot", "reach", "--planner", "bogus"])
    assert exit_info.value.code == 2
    assert capsys.readouterr().err.splitlines() == [
        "armswing robot reach: --planner: invalid choice: 'bogus' (choose from 'fslip', "
        "'wholebody'); see 'armswing robot reach --help'"
    ]
