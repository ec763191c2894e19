"""The teaching notebooks run from top to bottom (their cells check their budgets)."""

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).parents[1] / "notebooks").glob("*.ipynb"))
LONG = {"06_long_term_landscape"}  # about a minute each in their coarse versions
"""Notebooks marked slow."""


@pytest.mark.parametrize("path", [pytest.param(p, marks=[pytest.mark.slow] if p.stem in LONG else [])
                                  for p in NOTEBOOKS], ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs(path, tmp_path, monkeypatch):
    monkeypatch.setenv("LANDLAB_SPH_NOTEBOOK_STORMS", "4")  # the long-term notebook's coarse version (~1,000 yr)
    book = nbformat.read(path, as_version=4)
    NotebookClient(book, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    errors = [o for c in book.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors


def test_the_teaching_notebooks_are_there():
    names = [p.stem for p in NOTEBOOKS]
    assert len(names) >= 5
    assert "04_erosion_deposition" in names and "05_dam_break_3d" in names  # issue 18: sediment in 2D, the 3D model
    assert "06_long_term_landscape" in names  # issue 17: storms, uplift and creep over thousands of years
