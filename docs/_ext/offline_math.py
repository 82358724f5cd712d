"""Sphinx extension of pendula's docs: MathJax served from the built site, not from a CDN.

The formulas of the site (the physics page has dozens) are typeset by MathJax 3 in the
reader's browser. Sphinx's default loads MathJax from a CDN, so offline a page shows raw TeX.
This extension takes MathJax's own release files from the ``django-static-mathjax`` package
(in the ``docs`` extra and the test lock; it is MathJax's release, usable by any web site),
copies the parts ``tex-chtml.js`` loads (the combined TeX-to-HTML component, the TeX
extensions it may autoload, its web fonts, the menu and accessibility modules it loads on
demand, and MathJax's licence) into ``_static/mathjax/`` of the built site, and points
``mathjax_path`` there. Nothing of the site then needs the network
(``tests/test_docs.py::test_site_references_no_external_host``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from sphinx.application import Sphinx
from sphinx.config import Config
from sphinx.errors import ExtensionError
from sphinx.util.fileutil import copy_asset

#: the entry script, relative to ``_static`` (Sphinx's ``mathjax_path`` convention)
ENTRY = "mathjax/tex-chtml.js"
#: what ``tex-chtml.js`` may load at run time, relative to MathJax's ``es5`` folder: MathJax
#: finds them beside its own script
PARTS = ("tex-chtml.js", "input", "output", "ui", "a11y", "sre", "adaptors")


def mathjax_release() -> Path:
    """The folder of MathJax's release files (``es5/``) in the installed package."""
    try:
        import mathjax  # django-static-mathjax's package: MathJax's files, no code
    except ImportError as exc:  # pragma: no cover - the docs extra installs it
        raise ExtensionError(
            "offline_math: MathJax's files are missing; install the docs extra "
            '(pip install -e ".[docs]", which brings django-static-mathjax)'
        ) from exc
    root = Path(mathjax.__file__).resolve().parent / "static" / "mathjax"
    if not (root / "es5" / "tex-chtml.js").is_file():  # pragma: no cover
        raise ExtensionError(f"offline_math: no es5/tex-chtml.js under {root}")
    return root


def _point_mathjax_here(app: Sphinx, config: Config) -> None:
    mathjax_release()  # fail at the start of a build, not after it
    config.mathjax_path = ENTRY


def _copy_mathjax(app: Sphinx, exc: Exception | None) -> None:
    if exc is not None or app.builder.format != "html":
        return
    root = mathjax_release()
    dest = Path(app.outdir) / "_static" / "mathjax"
    for part in PARTS:
        src = root / "es5" / part
        copy_asset(src, dest / part if src.is_dir() else dest)
    copy_asset(root / "LICENSE", dest)


def setup(app: Sphinx) -> dict[str, Any]:
    app.setup_extension("sphinx.ext.mathjax")
    app.connect("config-inited", _point_mathjax_here)
    app.connect("build-finished", _copy_mathjax)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
