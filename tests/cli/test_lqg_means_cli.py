"""Tests of ``mis-theory lqg-means`` (exact LQG arm means on the command line)."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from mis_theory.cli import lqg_means, main
from mis_theory.tasks import LQG


def _json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> dict:
    assert main(["lqg-means", *argv, "--json"]) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1  # exactly one JSON object
    return json.loads(out)


def test_json_schema_and_values(capsys: pytest.CaptureFixture[str]) -> None:
    data = _json(capsys, ["--mu", "-0.9,-0.6,0.0", "--sigma", "0.15"])
    arms = data["arms"]
    assert [set(a) for a in arms] == [{"mu", "sigma", "raw_return", "payoff"}] * 3
    assert [a["mu"] for a in arms] == [-0.9, -0.6, 0.0]
    # independent of the CLI plumbing: the library, and the Monte Carlo-validated J
    ref = LQG.seed_1d().arm_means([-0.9, -0.6, 0.0], 0.15)
    np.testing.assert_allclose([a["raw_return"] for a in arms], ref.raw_return, rtol=1e-12)
    np.testing.assert_allclose([a["payoff"] for a in arms], ref.payoff, rtol=1e-12)
    assert all(a["raw_return"] < 0 and 0 < a["payoff"] < 1 for a in arms)
    assert data["best"]["index"] == 1 and data["best"]["mu"] == -0.6
    assert data["error_bound_payoff"] < 1e-6


def test_grid_and_per_arm_sigmas(capsys: pytest.CaptureFixture[str]) -> None:
    data = _json(capsys, ["--grid", "-1,1,5", "--sigma", "0.1,0.1,0.2,0.2,0.0"])
    assert [a["mu"] for a in data["arms"]] == [-1.0, -0.5, 0.0, 0.5, 1.0]
    assert [a["sigma"] for a in data["arms"]] == [0.1, 0.1, 0.2, 0.2, 0.0]
    # sigma = 0 is the deterministic gain: the exact J(1.0)
    j1 = LQG.seed_1d().expected_return(1.0)
    assert data["arms"][-1]["raw_return"] == pytest.approx(j1, abs=1e-6)


def test_equals_form_and_text_output(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["lqg-means", "--mu=-0.6", "--sigma", "0.15"]) == 0
    text = capsys.readouterr().out
    assert "best arm: index 0" in text and "-0.60000" in text


@pytest.mark.parametrize(
    ("argv", "field"),
    [
        (["--mu", "a,b"], "--mu"),
        (["--mu", "0.1", "--sigma", "-0.2"], "--sigma"),
        (["--mu", "0.1,0.2", "--sigma", "0.1,0.2,0.3"], "--sigma"),
        (["--grid", "-1,1"], "--grid"),
        (["--grid", "-1,1,2.5"], "--grid"),
        (["--mu", "0.1", "--noise-std", "0"], "--noise-std"),
        (["--mu", "0.1,nan"], "--mu"),
    ],
)
def test_errors_exit_2_naming_the_field(
    capsys: pytest.CaptureFixture[str], argv: list[str], field: str
) -> None:
    assert main(["lqg-means", *argv]) == 2
    assert field in capsys.readouterr().err


def test_register_contract() -> None:
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers()
    lqg_means.register(sub)
    args = parser.parse_args(["lqg-means", "--mu", "-0.9,-0.6", "--sigma", "0.15"])
    assert args.func is lqg_means.run
    assert args.mu == "-0.9,-0.6"
