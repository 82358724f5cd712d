"""Sphinx configuration of pendula's documentation site.

Build (warnings are errors): ``sphinx-build -W --keep-going -b html docs docs/_build/html``.

Pages are reStructuredText (``.rst``) or MyST Markdown (``.md``: the guides moved from the
README keep its Markdown); the walkthrough notebook ``examples/paper_walkthrough.ipynb`` is
copied in and executed once per build by myst-nb (it is stored without outputs). The site
needs no network: MathJax is served from the built site (``_ext/offline_math.py``).
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))
if str(ROOT / "src") not in sys.path:  # a source checkout without ``pip install -e .``
    sys.path.insert(0, str(ROOT / "src"))
os.environ.setdefault("MPLBACKEND", "Agg")

import pendula  # noqa: E402

project = "pendula"
author = "pendula developers"
copyright = "pendula developers"  # noqa: A001 - Sphinx's name
release = version = pendula.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "offline_math",  # docs/_ext: sphinx.ext.mathjax with MathJax served from the site
    "sphinx.ext.intersphinx",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "myst_nb",  # Markdown pages (MyST) and the walkthrough notebook, executed at build
    "pendula_docs",  # docs/_ext: the CLI reference and the API list, generated
]

exclude_patterns = ["_build", "README.md", "**.ipynb_checkpoints", "auto_examples/*.ipynb"]
templates_path = ["_templates"]
default_role = "code"
smartquotes = False  # option names such as --v-max stay as typed
# sphinx_gallery_conf holds a function (reset_argv): it cannot be pickled, which only costs
# the incremental rebuild
suppress_warnings = ["config.cache"]

# -- Markdown pages and the walkthrough notebook (myst-nb) -------------------------------------
myst_heading_anchors = 3  # the guides' section links (#designing-a-chain-for-a-band)
myst_enable_extensions = ["dollarmath"]  # $...$ and $$...$$ in the guides (nonlinear.md)
# the notebook is stored without outputs (tests/test_notebook.py): the build runs it once, in
# a temporary folder (what it writes stays out of the tree), and a failing cell fails the build
NOTEBOOK = ROOT / "examples" / "paper_walkthrough.ipynb"
_copy = DOCS / "paper_walkthrough.ipynb"  # generated, not committed (.gitignore)
if not _copy.is_file() or _copy.read_bytes() != NOTEBOOK.read_bytes():
    shutil.copyfile(NOTEBOOK, _copy)
nb_execution_mode = "auto"  # execute notebooks stored without outputs
nb_execution_in_temp = True
nb_execution_timeout = 600
nb_execution_raise_on_error = True
nb_merge_streams = True
# the kernel is a subprocess: it imports the same pendula as this build
os.environ["PYTHONPATH"] = os.pathsep.join(
    [str(ROOT / "src"), *filter(None, [os.environ.get("PYTHONPATH")])]
)

# -- API reference: autosummary over pendula.__all__ and the subpackages ---------------------
autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {"members": True}
autodoc_typehints = "none"  # numpydoc's Parameters sections carry the types
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()

intersphinx_mapping = {
    "python": ("https://docs.python.org/3", None),
    "numpy": ("https://numpy.org/doc/stable", None),
}
intersphinx_disabled_reftypes = ["*"]
# the build must not need the network: intersphinx only when asked for
if not os.environ.get("PENDULA_DOCS_INTERSPHINX"):
    intersphinx_mapping = {}

# -- the gallery: every examples/*.py is run ---------------------------------------------------


def _example_argv(gallery_conf: dict, script_vars: dict) -> list[str]:  # type: ignore[type-arg]
    """The examples take an output folder as their first argument; give them one outside
    the source tree, so that a build writes nothing into examples/."""
    out = DOCS / "_build" / "example-output"
    out.mkdir(parents=True, exist_ok=True)
    return [str(out)]


sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/[a-z][a-z0-9_]*\.py$",  # run every example (not only plot_*)
    "ignore_pattern": r"/_",
    "reset_argv": _example_argv,
    "download_all_examples": False,
    "plot_gallery": "True",
    "abort_on_example_error": False,
    "only_warn_on_example_error": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "capture_repr": ("_repr_html_", "__repr__"),
    "show_memory": False,
    "min_reported_time": 1,
    # the execution-times page loads jQuery and DataTables from CDNs: the site needs no network
    "write_computation_times": False,
}

# -- HTML --------------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = "pendula"
html_static_path: list[str] = []
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}
# a section navigation only where pages have sub-pages (the API, the gallery); beside the
# guides (one level deep) the width goes to the text and its code
html_sidebars = {"*": [], "api/**": ["sidebar-nav-bs"], "auto_examples/**": ["sidebar-nav-bs"]}
html_show_sourcelink = False
