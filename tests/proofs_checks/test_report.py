"""Tests of the report (table, JSON schema, Markdown) and of ``mis-theory verify``."""

from __future__ import annotations

import json

import pytest

from mis_theory.cli import main
from proofs_checks import registry
from proofs_checks.registry import CheckResult, claim
from proofs_checks.report import (
    JSON_CLAIM_KEYS,
    JSON_SUMMARY_KEYS,
    format_summary,
    format_table,
    to_json,
    to_markdown,
)
from proofs_checks.runner import run_claims


@pytest.fixture
def synthetic(monkeypatch):
    """A registry with one claim per verdict (holds, erratum, fails, inconclusive)."""
    monkeypatch.setattr(registry, "_REGISTRY", {})
    monkeypatch.setattr(registry, "_IMPORT_ERRORS", {})
    monkeypatch.setattr(registry, "_LOADED", True)

    @claim("syn-holds", seed_ref="Eq. (1.1)", statement="a holds", formula="x = x")
    def _h(budget):
        return CheckResult("symbolic", "holds", "sympy proved x - x = 0", proved=True)

    @claim("syn-erratum", seed_ref="Table 9.9", statement="printed 12", expected="erratum")
    def _e(budget):
        return CheckResult(
            "numeric",
            "erratum",
            "recomputed 21 != printed 12",
            details={"printed": 12, "recomputed": 21, "ratio": float("inf")},
            seed_says="12",
            correct="21",
        )

    @claim("syn-fails", seed_ref="Lemma 9.9", statement="broken")
    def _f(budget):
        return CheckResult("numeric", "fails", "max gap 0.3 > 0")

    @claim("syn-raises", seed_ref="Lemma 9.8", statement="raises")
    def _r(budget):
        raise RuntimeError("kaput")

    @claim("syn-unsure", seed_ref="Thm 9.9", statement="low power")
    def _u(budget):
        return CheckResult("statistical", "inconclusive", "z = 1.2, underpowered")

    return registry


def test_json_schema_and_summary(synthetic):
    rep = run_claims(budget="quick", n_jobs=1, progress=False)
    doc = json.loads(to_json(rep))  # strict JSON (allow_nan=False inside)
    assert set(JSON_CLAIM_KEYS) <= set(doc["claims"][0])
    assert set(JSON_SUMMARY_KEYS) <= set(doc["summary"])
    by_id = {c["id"]: c for c in doc["claims"]}
    assert by_id["syn-holds"]["verdict"] == "holds"
    assert by_id["syn-holds"]["checks"][0]["proved"] is True
    assert by_id["syn-erratum"]["seed_says"] == "12" and by_id["syn-erratum"]["correct"] == "21"
    assert by_id["syn-erratum"]["checks"][0]["details"]["ratio"] == "inf"
    assert by_id["syn-raises"]["verdict"] == "fails"
    assert "RuntimeError: kaput" in by_id["syn-raises"]["evidence"]
    s = doc["summary"]
    assert s["counts"] == {"holds": 1, "erratum": 1, "fails": 2, "inconclusive": 1}
    assert s["fails"] == ["syn-fails", "syn-raises"]
    assert [e["id"] for e in s["errata"]] == ["syn-erratum"]
    assert s["exit_status"] == 1 and rep.exit_status == 1
    assert {u["id"] for u in s["unexpected"]} == {"syn-fails", "syn-raises", "syn-unsure"}


def test_table_summary_markdown(synthetic):
    rep = run_claims(budget="quick", n_jobs=1, progress=False)
    table = format_table(rep, width=160)
    for cid in ("syn-holds", "syn-erratum", "syn-fails", "syn-unsure"):
        assert cid in table
    assert "ERRATUM" in table and "FAILS" in table
    summ = format_summary(rep)
    assert "erratum: 1" in summ and "syn-erratum" in summ and "exit status 1" in summ
    md = to_markdown(rep)
    errata_pos = md.index("## Errata of the seed (1)")
    assert errata_pos < md.index("## All claims")
    assert "**Seed says:** 12" in md and "**Correct:** 21" in md
    assert "| `syn-holds` |" in md and "(proved)" in md


def test_exit_status_zero_without_fails(synthetic):
    rep = run_claims(
        budget="quick", only=["syn-holds", "syn-erratum", "syn-unsure"], n_jobs=1, progress=False
    )
    assert rep.exit_status == 0


def test_cli_verify_writes_reports(tmp_path, capsys):
    js, md = tmp_path / "v.json", tmp_path / "v.md"
    rc = main(
        [
            "verify",
            "--budget",
            "quick",
            "--only",
            "thm-4.4.1-schedule-sum",
            "--only",
            "table-5.3-*",
            "--json",
            str(js),
            "--markdown",
            str(md),
            "--jobs",
            "1",
            "--no-progress",
        ]
    )
    assert rc == 0
    doc = json.loads(js.read_text())
    assert [c["id"] for c in doc["claims"]] == ["thm-4.4.1-schedule-sum", "table-5.3-grid-sizes"]
    assert doc["summary"]["counts"]["erratum"] == 1
    assert doc["summary"]["budget"] == "quick"
    assert "table-5.3-grid-sizes" in md.read_text()
    out = capsys.readouterr().out
    assert "thm-4.4.1-schedule-sum" in out and "exit status 0" in out


def test_cli_verify_exit_codes(synthetic, tmp_path, capsys):
    assert main(["verify", "--budget", "quick", "--no-progress", "--jobs", "1"]) == 1
    assert main(["verify", "--only", "syn-holds", "--no-progress", "--quiet"]) == 0
    assert main(["verify", "--only", "no-such-claim", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "--only" in err and "matches no claim id" in err
    assert main(["verify", "--jobs", "0"]) == 2
    assert main(["verify", "--budget", "enormous"]) == 2  # argparse choices


def test_cli_verify_list(synthetic, capsys):
    assert main(["verify", "--list", "--only", "syn-*"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [line.split("\t")[0] for line in out] == [
        "syn-holds",
        "syn-erratum",
        "syn-fails",
        "syn-raises",
        "syn-unsure",
    ]


def test_cli_verify_json_to_stdout(capsys):
    rc = main(
        [
            "verify",
            "--only",
            "table-5.3-grid-sizes",
            "--json",
            "-",
            "--no-progress",
            "--budget",
            "quick",
        ]
    )
    assert rc == 0
    cap = capsys.readouterr()
    doc = json.loads(cap.out)  # exactly one JSON object on stdout
    assert doc["claims"][0]["id"] == "table-5.3-grid-sizes"
    assert doc["claims"][0]["verdict"] == "erratum"
    assert "table-5.3-grid-sizes" in cap.err and "exit status 0" in cap.err
