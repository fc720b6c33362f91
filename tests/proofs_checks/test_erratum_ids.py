"""Every erratum id cited in the library's docstrings is a registered claim.

The library points at the claims that document its departures from the seed with ids in
backticks, e.g. ``eq-5.4-gaussian-renyi``.  This test scans every ``.py`` file under
``mis_theory/`` for such ids (prefixes eq-, sec-, lemma-, thm-, tab-, table-, fig-, asm-,
alg-, cor-, remark-) and asserts that each one exists in
:func:`proofs_checks.registry.all_claims`, printing the missing ones with their files.
"""

from __future__ import annotations

import re
from pathlib import Path

from proofs_checks.registry import all_claims

ROOT = Path(__file__).resolve().parents[2]
PREFIXES = ("eq", "sec", "lemma", "thm", "tab", "table", "fig", "asm", "alg", "cor", "remark")
ID_RE = re.compile(r"`((?:" + "|".join(PREFIXES) + r")-[A-Za-z0-9][A-Za-z0-9.:_-]*)`")
#: Any backticked token right after the word "erratum" is an id too, whatever its prefix.
AFTER_ERRATUM_RE = re.compile(r"erratum\s*\(?\s*``?([A-Za-z0-9][A-Za-z0-9.:_-]*)`")


def cited_ids(root: Path = ROOT / "mis_theory") -> dict[str, list[str]]:
    """``{id: [files citing it]}`` for every backticked erratum id under ``root``."""
    out: dict[str, list[str]] = {}
    for path in sorted(root.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        for m in list(ID_RE.finditer(text)) + list(AFTER_ERRATUM_RE.finditer(text)):
            cid = m.group(1).rstrip(".:-_")
            rel = str(path.relative_to(ROOT))
            files = out.setdefault(cid, [])
            if rel not in files:
                files.append(rel)
    return out


def test_pattern_finds_ids():
    """The scanner sees single- and double-backticked ids and ignores other backticked text."""
    text = "see ``eq-5.4-gaussian-renyi`` and `sec-5.3-action-cost`, not `sector-1` or `eq`"
    assert [m.group(1) for m in ID_RE.finditer(text)] == [
        "eq-5.4-gaussian-renyi",
        "sec-5.3-action-cost",
    ]


def test_pattern_after_erratum_catches_any_prefix():
    text = "(erratum ``grid-voxel-side``: ...) and erratum `eq-4.9-bonus-arm`"
    assert [m.group(1) for m in AFTER_ERRATUM_RE.finditer(text)] == [
        "grid-voxel-side",
        "eq-4.9-bonus-arm",
    ]


def test_library_scan_is_not_empty():
    """Guard against a silent scanner: the library cites at least a few known ids."""
    cited = cited_ids()
    assert "eq-5.4-gaussian-renyi" in cited, sorted(cited)
    assert len(cited) >= 10, sorted(cited)


def test_every_cited_erratum_id_is_registered():
    registered = {c.id for c in all_claims()}
    cited = cited_ids()
    missing = {cid: files for cid, files in sorted(cited.items()) if cid not in registered}
    if missing:
        print("erratum ids cited in mis_theory/ but not registered in proofs_checks:")
        for cid, files in missing.items():
            print(f"  {cid}: {', '.join(files)}")
    assert not missing, f"unregistered erratum ids cited by the library: {missing}"
