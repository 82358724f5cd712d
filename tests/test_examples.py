"""The example scripts run as a user would run them."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


# The documentation build (tests/test_docs.py, the gallery) runs every example and checks the
# files it printed and its figures; running each again here repeated that work (about 80 s of
# the suite). One runs from the command line as a user would, with an output folder, and any
# example the gallery skips (a name starting with "_") runs here too.
COMMAND_LINE = ["three_link_cell.py", *sorted(p.name for p in EXAMPLES.glob("_*.py"))]


@pytest.mark.parametrize("script", COMMAND_LINE)
def test_example_runs(script: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / script), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "wrote" in proc.stdout
    assert any(tmp_path.glob("*.png"))


# The README's tour and the guides moved from it to the documentation site (docs/*.md) are
# what a user pastes first: every Python snippet of them runs, as written, here.
ROOT = EXAMPLES.parent
SNIPPET_PAGES = ["README.md", *sorted(f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md"))]
TOURS = ["README.md", "docs/user_guide.md"]  # the short tour, and the whole one
TOUR = "## A tour of the API"


def _tour(page: str) -> str:
    return (ROOT / page).read_text().split(TOUR, 1)[1].split("```python", 1)[1].split("```")[0]


def test_the_tours_and_the_guides_are_there() -> None:
    """The snippets below are collected from these pages: none may vanish unnoticed."""
    assert {"docs/user_guide.md", "docs/design.md", "docs/rigid.md"} <= set(SNIPPET_PAGES)
    for page in TOURS:
        assert "Chain" in _tour(page), page


@pytest.mark.parametrize("page", TOURS)
def test_readme_tour_runs(page: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """The README's API tour (and the user guide's whole tour), as a user would paste it,
    runs and its comments hold."""
    tour = _tour(page)
    checks = (
        "\nassert chain.sturm_count(2.0, unit='Omega') == 8"
        "\nb = frf.isolation_bands(threshold_db=-40)"
        "\nassert [x.kind for x in b] == ['bragg'], b"
        # the README's numbers are rounded (3 decimals, 1): the computed ones rounded the same
        # way (1.408913, 2.838082, 34.6799: >= 4e-4, 0.03 from a rounding boundary)
        "\nassert [round(b[0].low, 3), round(b[0].high, 3)] == [1.409, 2.838], b"
        "\nassert round(burst.f0, 1) == 34.7, burst.f0"
    )
    if "swing.gif" in tour:
        checks += "\nimport pathlib; assert pathlib.Path('swing.gif').stat().st_size > 0"
    script = "import matplotlib\nmatplotlib.use('Agg')\n" + tour + checks
    proc = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]


def _python_blocks() -> list[tuple[str, int, str]]:
    """(page, k, code) of every Python snippet of the pages but their tours."""
    out = []
    for page in SNIPPET_PAGES:
        text = (ROOT / page).read_text()
        tour = _tour(page) if TOUR in text else None
        blocks = [b.split("```")[0] for b in text.split("```python")[1:]]
        out += [(page, k, b) for k, b in enumerate(blocks) if b != tour]
    return out


@pytest.mark.parametrize(
    ("page", "k", "code"), _python_blocks(), ids=[f"{p}-{k}" for p, k, _ in _python_blocks()]
)
def test_readme_snippets_run(page: str, k: int, code: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """The other Python snippets of the README and the guides run as written, in a folder
    that has the project's examples (they read ``examples/...``; what they save stays in the
    temporary folder)."""
    script = "import matplotlib\nmatplotlib.use('Agg')\n" + code
    (tmp_path / "examples").symlink_to(EXAMPLES)
    proc = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, (page, k, proc.stderr[-3000:])
