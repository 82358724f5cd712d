"""The documentation site builds with warnings as errors, its gallery runs every example, and
its generated references cover every command and every public name.

One build (in a temporary copy of ``docs/``, so that nothing is written into the checkout),
checked by the tests below; the same command as the README's:
``sphinx-build -W --keep-going -b html docs docs/_build/html``.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import types
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GENERATED = ("_build", "auto_examples", "generated", "sg_execution_times.rst")


def _examples() -> list[str]:
    return sorted(p.stem for p in (ROOT / "examples").glob("*.py") if not p.name.startswith("_"))


@pytest.mark.parametrize("name", _examples())
def test_example_docstring_starts_with_a_title(name: str) -> None:
    """sphinx-gallery takes each example's title from its docstring: the first line, then a
    line of ``=`` as long as it (without one the build warns, and fails under -W)."""
    import ast

    doc = ast.get_docstring(ast.parse((ROOT / "examples" / f"{name}.py").read_text()))
    assert doc, f"examples/{name}.py has no docstring"
    lines = doc.splitlines()
    assert len(lines) > 2 and lines[0].strip(), f"examples/{name}.py: no title line"
    assert set(lines[1]) == {"="} and len(lines[1]) >= len(lines[0]), (
        f"examples/{name}.py: underline the title with '=' (sphinx-gallery needs it)"
    )


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Build the site once; returns the folder of the copied sources (HTML in ``html/``)."""
    base = tmp_path_factory.mktemp("docs")
    src = base / "docs"
    shutil.copytree(ROOT / "docs", src, ignore=shutil.ignore_patterns(*GENERATED))
    # conf.py finds the examples and the package beside the docs folder
    (base / "examples").symlink_to(ROOT / "examples")
    (base / "src").symlink_to(ROOT / "src")
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=str(ROOT / "src"))
    cmd = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html", "-q"]
    proc = subprocess.run(
        [*cmd, str(src), str(base / "html")],
        capture_output=True,
        text=True,
        env=env,
        cwd=base,
        timeout=900,
    )
    assert proc.returncode == 0, (proc.stdout[-3000:], proc.stderr[-6000:])
    return base


def test_build_has_no_warnings(site: Path) -> None:
    for page in ("index", "getting_started", "physics", "cli", "performance", "api/index"):
        assert (site / "html" / f"{page}.html").is_file(), page


@pytest.mark.parametrize("name", _examples())
def test_gallery_ran_every_example(site: Path, name: str) -> None:
    """One page per example, with the output its run printed (every example prints the
    files it wrote) and its figures."""
    rst = (site / "docs" / "auto_examples" / f"{name}.rst").read_text()
    assert "sphx-glr-script-out" in rst  # the captured output of the run
    page = (site / "html" / "auto_examples" / f"{name}.html").read_text()
    assert "wrote" in page and "Traceback" not in page
    assert re.search(rf'src="\.\./_images/sphx_glr_{name}_\d+\.png"', page), name
    assert (site / "html" / "auto_examples" / "index.html").read_text().count(f"{name}.html")


def test_cli_reference_lists_every_command(site: Path) -> None:
    import typer.main

    from pendula.cli.app import _register, app

    _register()
    commands = typer.main.get_command(app).commands  # type: ignore[attr-defined]
    assert len(commands) >= 10
    page = (site / "html" / "cli.html").read_text()
    for name, cmd in commands.items():
        assert f'id="cli-{name}"' in page, name
        assert f"Usage: pendula {name} [OPTIONS]" in page, name
        for param in cmd.params:  # every option of its --help, generated from the command
            for opt in getattr(param, "opts", []):
                if opt.startswith("--"):
                    assert opt in page, (name, opt)
        for sub, subcmd in getattr(cmd, "commands", {}).items():  # a group's subcommands
            assert f'id="cli-{name}-{sub}"' in page, (name, sub)
            assert f"Usage: pendula {name} {sub} [OPTIONS]" in page, (name, sub)
            for param in subcmd.params:
                for opt in getattr(param, "opts", []):
                    if opt.startswith("--"):
                        assert opt in page, (name, sub, opt)


def test_api_reference_has_every_public_name(site: Path) -> None:
    import pendula

    api = site / "html" / "api" / "generated"
    for name in pendula.__all__:
        if name.startswith("__"):
            continue
        value = getattr(pendula, name)
        if isinstance(value, types.ModuleType):
            assert (api / f"{value.__name__}.html").is_file(), name
        else:
            assert (api / f"pendula.{name}.html").is_file(), name
    for layer in ("core", "model", "spectrum", "lattice", "frequency", "time", "cli"):
        assert (api / f"pendula.{layer}.html").is_file(), layer
