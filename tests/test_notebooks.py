"""The verification notebooks run top to bottom in a fresh kernel (marker ``notebooks``).

Deselect locally with ``-m 'not notebooks'``; CI runs them. Each notebook ends its
important cells with assertions, so a wrong picture fails the test.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mis_theory.notebooks import execute_notebook, list_notebooks

NOTEBOOK_DIR = Path(__file__).resolve().parent.parent / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))


def test_notebooks_exist():
    names = [p.name for p in NOTEBOOKS]
    for expected in (
        "01_renyi_gaussians.ipynb",
        "02_mis_estimators.ipynb",
        "03_concentration.ipynb",
        "04_regret_constants.ipynb",
        "05_lqg_regret.ipynb",
    ):
        assert expected in names
    assert [p.name for p in list_notebooks(NOTEBOOK_DIR)] == names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_committed_without_outputs(path):
    nb = json.loads(path.read_text())
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            assert cell.get("outputs", []) == [], f"{path.name}: strip outputs before committing"
            assert cell.get("execution_count") is None, f"{path.name}: strip execution counts"


@pytest.mark.notebooks
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path, tmp_path):
    nb = execute_notebook(path, timeout=300)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, "notebook has no code cells"
    errors = [o for c in code for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors


@pytest.mark.notebooks
def test_figures_are_rendered_inline(monkeypatch):
    """plt.show() in a notebook must produce image outputs even if the caller set MPLBACKEND=Agg."""
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = execute_notebook(NOTEBOOK_DIR / "01_renyi_gaussians.ipynb", timeout=300)
    images = [
        o
        for c in nb.cells
        if c.cell_type == "code"
        for o in c.get("outputs", [])
        if "image/png" in o.get("data", {})
    ]
    assert len(images) >= 4


def test_parameters_override_goes_after_the_tagged_cell(tmp_path):
    import nbformat

    nb = nbformat.v4.new_notebook(
        cells=[
            nbformat.v4.new_code_cell("RUNS = 4", metadata={"tags": ["parameters"]}),
            nbformat.v4.new_code_cell("assert RUNS == 30, RUNS"),
        ]
    )
    path = tmp_path / "p.ipynb"
    nbformat.write(nb, str(path))
    out = execute_notebook(path, timeout=120, parameters={"RUNS": 30})
    assert [c.source for c in out.cells][:2] == ["RUNS = 4", "RUNS = 30"]


def test_cli_rejects_bad_param(tmp_path):
    from mis_theory.cli import main

    assert main(["notebooks", "--out", str(tmp_path), "--param", "RUNS"]) == 2
