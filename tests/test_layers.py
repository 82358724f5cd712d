"""The package's layers: every module imports, and none imports from a higher layer.

The layers, lowest first, are listed in ``pendula.__doc__``. Two kinds of upward import are
the documented exceptions: :class:`pendula.Chain`'s analysis methods, a facade over the
analyses (lazy imports, and the type hints of their results), and the plotting methods of
result objects, which call :mod:`pendula.plotting` lazily.
"""

from __future__ import annotations

import ast
import importlib
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import pendula

LAYERS = [
    "core",
    "model",
    "spectrum",
    "lattice",
    "frequency",
    "time",
    "nonlinear",
    "motion",
    "design",
    "sweep",
    "plotting",
    "report",
    "paper",
    "explore",
    "cli",
]
RANK = {name: i for i, name in enumerate(LAYERS)}
ROOT = Path(pendula.__file__).parent
MODULES = sorted(
    m.name
    for m in pkgutil.walk_packages(pendula.__path__, prefix="pendula.")
    if m.name != "pendula.__main__"  # runs the command line when imported
)


def _layer(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in RANK else None


def _module_file(module: str) -> Path:
    rel = Path(*module.split(".")[1:])
    pkg = ROOT / rel / "__init__.py"
    return pkg if pkg.exists() else (ROOT / rel).with_suffix(".py")


def _imports(module: str) -> list[tuple[str, int, str | None, str | None]]:
    """(imported module, line, enclosing class, enclosing function) of every pendula import."""
    path = _module_file(module)
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    tree = ast.parse(path.read_text(), str(path))
    found: list[tuple[str, int, str | None, str | None]] = []

    def visit(node: ast.AST, cls: str | None, fn: str | None) -> None:
        for child in ast.iter_child_nodes(node):
            c, f = cls, fn
            if isinstance(child, ast.ClassDef):
                c = child.name
            elif isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                f = fn or child.name
            elif isinstance(child, ast.If) and ast.unparse(child.test) == "TYPE_CHECKING":
                f = "TYPE_CHECKING"
            if isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")
                    base = base[: len(base) - (child.level - 1)]
                    target = ".".join(base + ([child.module] if child.module else []))
                else:
                    target = child.module or ""
                targets = [target]
                if child.module is None:
                    targets = [f"{target}.{a.name}" for a in child.names]
                found.extend((t, child.lineno, c, f) for t in targets if t.startswith("pendula"))
            elif isinstance(child, ast.Import):
                found.extend(
                    (a.name, child.lineno, c, f)
                    for a in child.names
                    if a.name.startswith("pendula")
                )
            visit(child, c, f)

    visit(tree, None, None)
    return found


def test_the_layers_are_the_documented_ones():
    subpackages = sorted(p.name for p in ROOT.iterdir() if (p / "__init__.py").exists())
    assert subpackages == sorted(LAYERS)
    for name in LAYERS:
        assert f"``pendula.{name}``" in pendula.__doc__


@pytest.mark.parametrize("module", MODULES)
def test_every_module_imports(module):
    importlib.import_module(module)


@pytest.mark.parametrize("module", [m for m in MODULES if _layer(m)])
def test_no_module_imports_from_a_higher_layer(module):
    own = RANK[_layer(module)]  # type: ignore[index]
    bad = []
    for target, line, cls, fn in _imports(module):
        layer = _layer(target)
        if layer is None or RANK[layer] <= own:
            continue
        chain_facade = module == "pendula.model.chain" and (cls == "Chain" or fn == "TYPE_CHECKING")
        plot_method = layer == "plotting" and cls is not None and fn not in (None, "TYPE_CHECKING")
        if not (chain_facade or plot_method):
            bad.append(f"line {line}: {target}")
    assert not bad, f"{module} imports from higher layers: {bad}"


def test_import_pendula_stays_light():
    code = (
        "import sys, pendula; heavy = ['matplotlib', 'xarray', 'numba', 'scipy.optimize', "
        "'sympy', 'dask', 'distributed', 'zarr', 'pinocchio', 'panel', 'bokeh']; "
        "print([m for m in heavy if m in sys.modules])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_dir_shows_the_public_api_only():
    names = dir(pendula)
    assert names == sorted(pendula.__all__)
    assert not [n for n in names if n.startswith("_") and n != "__version__"]
    for name in pendula.__all__:
        assert getattr(pendula, name) is not None
