"""``mis-theory mountain-car``: the HOO default that the CLI records (the rest of the command is
exercised by tests/fuzz/test_cli_fuzz.py and the reproduce tests)."""

from __future__ import annotations

import json
import math

from mis_theory.cli import main


def test_hoo_nu1_default_is_the_valid_value_and_is_recorded(tmp_path, capsys):
    # d = 2 (mean box of the seed's linear policy): nu1 = 2^(1/2); 1 would break HOO's
    # cell-diameter condition (mis_theory.agents.hoo, claim def-3.1.2-tree-of-coverings)
    status = main(["mountain-car", "--agents", "hoo", "--runs", "1", "--horizon", "2",
                   "--no-figures", "--quiet", "--out", str(tmp_path)])  # fmt: skip
    assert status == 0
    control = json.loads((tmp_path / "control.json").read_text())
    assert math.isclose(control["config"]["params"]["hoo_nu1"], math.sqrt(2.0), rel_tol=0, abs_tol=1e-15)


def test_hoo_nu1_given_is_kept(tmp_path, capsys):
    status = main(["mountain-car", "--agents", "hoo", "--runs", "1", "--horizon", "2",
                   "--hoo-nu1", "1", "--no-figures", "--quiet", "--out", str(tmp_path)])  # fmt: skip
    assert status == 0
    assert json.loads((tmp_path / "control.json").read_text())["config"]["params"]["hoo_nu1"] == 1.0
