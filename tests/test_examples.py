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


def test_readme_tour_runs(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """The README's API tour, as a user would paste it, runs and its comments hold."""
    readme = (EXAMPLES.parent / "README.md").read_text()
    tour = readme.split("## A tour of the API", 1)[1].split("```python", 1)[1].split("```")[0]
    checks = (
        "\nassert chain.sturm_count(2.0, unit='Omega') == 8"
        "\nb = frf.isolation_bands(threshold_db=-40)"
        "\nassert [x.kind for x in b] == ['bragg'], b"
        "\nassert abs(b[0].low - 1.409) < 1e-3 and abs(b[0].high - 2.838) < 1e-3, b"
        "\nassert abs(burst.f0 - 34.7) < 0.05, burst.f0"
        "\nimport pathlib; assert pathlib.Path('swing.gif').stat().st_size > 0"
    )
    script = "import matplotlib\nmatplotlib.use('Agg')\n" + tour + checks
    proc = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]


def _python_blocks() -> list[str]:
    readme = (EXAMPLES.parent / "README.md").read_text()
    return [b.split("```")[0] for b in readme.split("```python")[1:]]


@pytest.mark.parametrize("k", range(1, len(_python_blocks())))
def test_readme_snippets_run(k: int, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """The README's other Python snippets run as written, in a folder that has the project's
    examples (they read ``examples/...``; what they save stays in the temporary folder)."""
    script = "import matplotlib\nmatplotlib.use('Agg')\n" + _python_blocks()[k]
    (tmp_path / "examples").symlink_to(EXAMPLES)
    proc = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
