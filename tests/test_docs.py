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
GENERATED = (
    "_build",
    "auto_examples",
    "generated",
    "sg_execution_times.rst",
    "paper_walkthrough.ipynb",  # conf.py copies it from examples/
)
# the pages of the site that the README links to (docs/*.md are the guides moved from it)
PAGES = (
    "index",
    "getting_started",
    "user_guide",
    "paper_walkthrough",
    "design",
    "physics",
    "accuracy",
    "performance",
    "sweeps",
    "rigid",
    "nonlinear",
    "cli",
    "api/index",
)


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
    # this checkout's pendula first, then whatever the environment adds
    path = os.pathsep.join([str(ROOT / "src"), *filter(None, [os.environ.get("PYTHONPATH")])])
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=path)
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
    for page in PAGES:
        assert (site / "html" / f"{page}.html").is_file(), page


def test_readme_links_every_guide_and_they_exist() -> None:
    """The README's links to the documentation are relative paths to the sources (GitHub
    renders them), and each names a file that exists."""
    readme = (ROOT / "README.md").read_text()
    links = set(re.findall(r"\]\(((?:docs|examples)/[^)#]+)", readme))
    for page in ("user_guide", "design", "physics", "accuracy", "performance", "sweeps", "rigid"):
        assert any(link.startswith(f"docs/{page}.") for link in links), page
    for link in links:
        assert (ROOT / link).is_file(), link


# -- the site needs no network -----------------------------------------------------------------

#: attributes that make a browser fetch something (a script, a stylesheet, an icon, an image,
#: a font, a frame, media); a plain hyperlink (``<a href>``) fetches nothing until followed
FETCHING = {
    "script": ("src",),
    "link": ("href",),  # stylesheets, icons, preloads: every <link> is fetched or prefetched
    "img": ("src", "srcset"),
    "source": ("src", "srcset"),
    "video": ("src", "poster"),
    "audio": ("src",),
    "iframe": ("src",),
    "embed": ("src",),
    "object": ("data",),
    "image": ("href", "xlink:href"),  # SVG
    "use": ("href", "xlink:href"),
}
EXTERNAL = re.compile(r"^\s*(?:[a-z][a-z0-9+.-]*:)?//", re.IGNORECASE)  # http:, https:, //host
CSS_URL = re.compile(r"""(?:url\(\s*['"]?|@import\s+['"])([^'")\s]+)""", re.IGNORECASE)


def _fetched(html: str) -> list[str]:
    """Every address the page makes a browser load: the attributes above, and ``url(...)``
    and ``@import`` in its inline styles."""
    from html.parser import HTMLParser

    found: list[str] = []

    class Parser(HTMLParser):
        def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
            for name, value in attrs:
                if value is None:
                    continue
                if name in FETCHING.get(tag, ()):
                    parts = value.split(",") if name == "srcset" else [value]
                    found.extend(p.strip().split(" ")[0] for p in parts)
                if name == "style":
                    found.extend(CSS_URL.findall(value))

        def handle_data(self, data: str) -> None:
            if self.lasttag == "style":
                found.extend(CSS_URL.findall(data))

    Parser().feed(html)
    return found


def test_fetched_addresses_are_parsed() -> None:
    """The parser above finds what it must (a test of the test, on a made-up page)."""
    page = (
        '<link rel="stylesheet" href="https://cdn.example/x.css"><script src="//cdn.example/'
        'm.js"></script><img srcset="a.png 1x, http://h/b.png 2x"><a href="https://ok.example">'
        "</a><style>@import 'https://f.example/f.css'; b {background: url(i.png)}</style>"
    )
    got = _fetched(page)
    assert [u for u in got if EXTERNAL.match(u)] == [
        "https://cdn.example/x.css",
        "//cdn.example/m.js",
        "http://h/b.png",
        "https://f.example/f.css",
    ]
    assert "https://ok.example" not in got and "i.png" in got


def test_site_references_no_external_host(site: Path) -> None:
    """Offline, every page renders whole: no page and no stylesheet of the site loads a
    script, stylesheet, image, font or frame from another host (MathJax included: it is
    served from ``_static/mathjax``), and every local address it loads exists."""
    html = site / "html"
    # the site's pages (what _static holds as .html are the theme's Jinja templates)
    pages = sorted(p for p in html.rglob("*.html") if "_static" not in p.parts)
    assert len(pages) > 50
    external: list[tuple[str, str]] = []
    missing: list[tuple[str, str]] = []
    for page in pages:
        for url in _fetched(page.read_text(encoding="utf-8")):
            if EXTERNAL.match(url) or url.startswith(("data:", "#")):
                if not url.startswith(("data:", "#")):
                    external.append((str(page.relative_to(html)), url))
                continue
            target = (page.parent / url.split("?")[0].split("#")[0]).resolve()
            if not target.exists():
                missing.append((str(page.relative_to(html)), url))
    for css in html.rglob("*.css"):
        for url in CSS_URL.findall(css.read_text(encoding="utf-8", errors="replace")):
            if EXTERNAL.match(url):
                external.append((str(css.relative_to(html)), url))
    assert external == []
    assert missing == []


def test_math_is_typeset_by_the_local_mathjax(site: Path) -> None:
    """The physics page's formulas go to the MathJax copied into the site, with its fonts."""
    page = (site / "html" / "physics.html").read_text()
    assert page.count('class="math') > 40  # the page's formulas, inline and displayed
    scripts = re.findall(r'<script[^>]*src="([^"]*mathjax[^"]*)"', page)
    assert scripts == ["_static/mathjax/tex-chtml.js"], scripts
    mathjax = site / "html" / "_static" / "mathjax"
    assert (mathjax / "tex-chtml.js").stat().st_size > 500_000
    assert len(list((mathjax / "output" / "chtml" / "fonts" / "woff-v2").glob("*.woff"))) > 20
    assert (mathjax / "LICENSE").is_file()


def test_walkthrough_notebook_is_in_the_site_with_its_outputs(site: Path) -> None:
    """The notebook is stored without outputs; the site shows it run: its figures and its
    tables, and no error."""
    page = (site / "html" / "paper_walkthrough.html").read_text()
    assert "The paper, walked through with pendula" in page
    assert "Traceback" not in page and "Error" not in page.split("<footer")[0]
    assert page.count("<img") >= 2 and page.count("<table") >= 3
    assert 'href="paper_walkthrough.html"' in (site / "html" / "index.html").read_text()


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
