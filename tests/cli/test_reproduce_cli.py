"""``mis-theory reproduce`` (issue 11) and the preset flags of ``mis-theory lqg``.

A tiny run (2 LQG runs x 60 pulls, 2 Mountain Car runs x 20 episodes) checks the outputs, that
``ablation.md`` is regenerated from ``summary.json``, and that runs are shared exactly where an
agent does not depend on the switched factor.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from mis_theory.cli import build_parser, main
from mis_theory.cli.reproduce import ablation_markdown, ablation_rows, agent_key_options


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("reproduce") / "r"
    argv = ["reproduce", "--out", str(out), "--runs", "2", "--horizon", "60", "--mc-runs", "2",
            "--mc-horizon", "20", "--jobs", "1", "--quiet", "--json"]  # fmt: skip
    assert main(argv) == 0
    return out


def test_outputs_and_markdown_regenerated_from_summary(tiny):
    summary = json.loads((tiny / "summary.json").read_text())
    md = (tiny / "ablation.md").read_text()
    assert ablation_markdown(summary) == md
    assert "| public-code |" in md and "| theory (all switched) |" in md
    assert "414 +- 94" in md and "Mountain Car" in md
    labels = [r["label"] for r in summary["lqg"]["rows"]]
    assert labels == [label for label, _ in ablation_rows()]
    assert (tiny / "figures" / "ablation.png").is_file()
    assert (tiny / "figures" / "regret_curves.png").is_file()
    # 5 OPTIMIST + 4 UCB1 + 4 GP-UCB distinct agent configurations, and 1 extra OPTIMIST
    agents = [v["agent"] for v in summary["runs_computed"].values()]
    assert (agents.count("optimist"), agents.count("ucb1"), agents.count("gpucb")) == (6, 4, 4)


def test_rows_switch_exactly_one_factor():
    from mis_theory.experiments.lqg import PRESETS

    rows = dict(ablation_rows())
    public = PRESETS["public-code"]
    for label, opts in rows.items():
        diff = {k for k in opts if opts[k] != public[k]}
        if label.startswith("public-code, "):
            factor = label.split(", ")[1].split(" ->")[0]
            assert diff == {factor}
        elif label.startswith("theory"):
            assert opts == PRESETS["theory"]
        elif label.endswith("(extra)"):
            assert diff == {"threshold_delta"}
        else:
            assert diff == set()


def test_shared_runs_are_identical(tiny):
    """UCB1 does not depend on the bonus constant: its row entries are the same runs."""
    summary = json.loads((tiny / "summary.json").read_text())
    rows = {r["label"]: r for r in summary["lqg"]["rows"]}
    a = rows["public-code"]["agents"]["ucb1"]
    b = rows["public-code, bonus_constant -> theorem"]["agents"]["ucb1"]
    assert a == b
    c = rows["public-code, ucb1_schedule -> auer"]["agents"]["ucb1"]
    assert c["tag"] != a["tag"]
    assert agent_key_options("gpucb", PRESETS_PUBLIC()) == (
        ("gpucb_model", "public"),
        ("start_state", "per-run"),
    )


def PRESETS_PUBLIC() -> dict[str, str]:  # noqa: N802 - a constant accessor
    from mis_theory.experiments.lqg import PRESETS

    return dict(PRESETS["public-code"])


def _lqg_args(*extra: str) -> argparse.Namespace:
    return build_parser().parse_args(["lqg", "--out", "x", *extra])


def test_lqg_preset_flags_override_one_factor():
    from mis_theory.cli.lqg import factor_options
    from mis_theory.experiments.lqg import PRESETS

    assert factor_options(_lqg_args()) == PRESETS["theory"]
    assert factor_options(_lqg_args("--preset", "public-code")) == PRESETS["public-code"]
    flags = {
        "--bonus-constant": ("bonus_constant", "public"),
        "--f-norm": ("f_norm", "max-seen"),
        "--start-state": ("start_state", "per-run"),
        "--ucb1-schedule": ("ucb1_schedule", "seed"),
        "--gpucb-model": ("gpucb_model", "public"),
        "--threshold-delta": ("threshold_delta", "constant"),
    }
    for flag, (factor, value) in flags.items():
        opts = factor_options(_lqg_args(flag, value))
        assert {k for k in opts if opts[k] != PRESETS["theory"][k]} == {factor}
    with pytest.raises(SystemExit):
        build_parser().parse_args(["lqg", "--f-norm", "largest"])


def test_mountain_car_preset_flags():
    from mis_theory.cli.mountain_car import MC_PRESETS, mc_factor_options

    args = build_parser().parse_args(["mountain-car", "--out", "x", "--preset", "public-code",
                                      "--f-norm", "known"])  # fmt: skip
    assert mc_factor_options(args) == {**MC_PRESETS["public-code"], "f_norm": "known"}


def test_reproduce_needs_out(capsys):
    assert main(["reproduce"]) == 2
    assert "--out" in capsys.readouterr().err


def test_theorem_exponents_from_the_bounds():
    """The exponents of T in the Thm 4.4.1 / 4.4.3 bounds, read off mis_theory.bounds, are
    1/(1+eps) = 1/2 and max(1 - 1/kappa, 1/2) = 2/3 at kappa = 3 (log factors: < 1e-3)."""
    from mis_theory.cli.reproduce import theorem_entry

    base = {"slope": 0.6, "ci95": [0.55, 0.65], "t_range": [1000, 10000]}
    e = theorem_entry("optimist", base)
    assert e["theorem_exponent"] == pytest.approx(0.5, abs=1e-3)
    assert e["verdict"].startswith("slope above")
    e2 = theorem_entry("optimist2", {**base, "kappa": 3.0})
    assert e2["theorem_exponent"] == pytest.approx(2 / 3, abs=1e-3)
    assert e2["verdict"].startswith("consistent")
    assert theorem_entry("gpucb", base)["theorem_exponent"] is None


def test_run_rates_refuses_an_unknown_agent(tmp_path):
    import argparse

    from mis_theory.cli.reproduce import run_rates

    args = argparse.Namespace(rate_horizon=100, rate_runs=2, rate_horizon_optimist2=100,
                              rate_kappa=3.0, seed=0, jobs=1, quiet=True)  # fmt: skip
    with pytest.raises(ValueError, match="agents must be among"):
        run_rates(tmp_path, args, agents=("optimist", "hoo"))
