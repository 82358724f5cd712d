"""The paper walkthrough notebook runs, cell by cell, in a real Jupyter kernel (nbclient)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import nbformat
import pytest

NOTEBOOK = Path(__file__).resolve().parents[1] / "examples" / "paper_walkthrough.ipynb"


def test_notebook_is_stored_without_outputs() -> None:
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code
    assert all(c.outputs == [] and c.execution_count is None for c in code)


def test_notebook_runs_without_errors(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from nbclient import NotebookClient

    nb = nbformat.read(NOTEBOOK, as_version=4)
    # the last cell says which interpreter and which pendula the kernel ran
    nb.cells.append(
        nbformat.v4.new_code_cell(
            "import sys, pendula; print(sys.executable); print(pendula.__file__)"
        )
    )
    src = str(Path(__file__).resolve().parents[1] / "src")
    # the kernel is a subprocess: it imports this checkout's pendula
    env_path = os.environ.get("PYTHONPATH", "")
    monkeypatch.setenv("PYTHONPATH", src + (os.pathsep + env_path if env_path else ""))
    client = NotebookClient(
        nb,
        kernel_name="python3",
        timeout=300,
        allow_errors=False,
        resources={"metadata": {"path": str(tmp_path)}},
    )
    client.execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs
              if o.output_type == "error"]  # fmt: skip
    assert errors == []
    executable, where = nb.cells[-1].outputs[0].text.split()
    assert Path(executable).resolve() == Path(sys.executable).resolve()
    assert Path(where).resolve().is_relative_to(Path(src).resolve())
    # every code cell ran, and the views and figures were produced
    kinds = {k for c in nb.cells if c.cell_type == "code" for o in c.outputs
             for k in o.get("data", {})}  # fmt: skip
    assert {"text/html", "image/png"} <= kinds
    assert all(c.execution_count for c in nb.cells if c.cell_type == "code")
