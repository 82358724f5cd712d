"""Sphinx extension of pendula's docs: the CLI reference and the API lists, generated.

* ``.. pendula-cli::`` renders ``pendula --help`` and ``pendula <command> --help`` for every
  command registered in the typer application (its click command tree), so the reference
  cannot drift from the code.
* At ``config-inited`` (before Sphinx looks for source files and before autosummary writes
  its stubs) ``api/generated/public.rst`` and ``api/generated/subpackages.rst`` are written
  from ``pendula.__all__`` and the layer table of ``pendula``'s docstring: a new public name
  or a new layer appears without editing the docs.
"""

from __future__ import annotations

import inspect
import re
import types
from pathlib import Path
from typing import Any

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles

WIDTH = 96


def cli_commands() -> dict[str, Any]:
    """The registered commands, name -> click command, from the typer application."""
    import typer.main

    from pendula.cli.app import _register, app

    _register()
    group = typer.main.get_command(app)
    return dict(sorted(group.commands.items()))  # type: ignore[attr-defined]


def cli_help(args: list[str]) -> str:
    """The text of ``pendula ARGS --help`` as a user's terminal shows it (no colour)."""
    from typer.testing import CliRunner

    from pendula.cli.app import _register, app

    _register()
    env = {"COLUMNS": str(WIDTH), "NO_COLOR": "1", "TERM": "dumb"}
    res = CliRunner().invoke(app, [*args, "--help"], env=env, terminal_width=WIDTH)
    if res.exit_code != 0:
        raise RuntimeError(f"pendula {' '.join(args)} --help failed: {res.output}")
    return "\n".join(line.rstrip() for line in res.output.strip("\n").splitlines())


def _rst_escape(text: str) -> str:
    """Plain text for an rst cell: markup characters escaped."""
    return re.sub(r"([\\*`|_\[\]])", r"\\\1", text)


class PendulaCli(SphinxDirective):
    """Every command's ``--help``, one section per command, with a summary table."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        cmds = cli_commands()
        lines = [".. list-table::", "   :header-rows: 1", "   :widths: 20 80", ""]
        lines += ["   * - command", "     - what it does"]
        for name, cmd in cmds.items():
            first = _rst_escape((cmd.help or "").strip().split("\n\n")[0].replace("\n", " "))
            lines += [f"   * - :ref:`pendula {name} <cli-{name}>`", f"     - {first}"]
        lines += ["", "``pendula --help``:", "", ".. code-block:: text", ""]
        lines += ["   " + s for s in cli_help([]).splitlines()]
        for name, cmd in cmds.items():
            title = f"pendula {name}"
            lines += ["", f".. _cli-{name}:", "", title, "-" * len(title), ""]
            lines += [".. code-block:: text", ""]
            lines += ["   " + s if s else "" for s in cli_help([name]).splitlines()]
            for sub in sorted(getattr(cmd, "commands", {})):  # a group: each subcommand
                title = f"pendula {name} {sub}"
                lines += ["", f".. _cli-{name}-{sub}:", "", title, "~" * len(title), ""]
                lines += [".. code-block:: text", ""]
                lines += ["   " + s if s else "" for s in cli_help([name, sub]).splitlines()]
        container = nodes.container(classes=["pendula-cli"])
        nested_parse_with_titles(self.state, StringList(lines, source="pendula --help"), container)
        return container.children


def _layers() -> list[str]:
    """The layers in their order, from the table in ``pendula``'s docstring."""
    import pendula

    return re.findall(r"^``(pendula\.\w+)``", pendula.__doc__ or "", flags=re.M)


def _home(value: Any) -> str:
    if isinstance(value, types.ModuleType):
        return value.__name__
    return getattr(value, "__module__", "") or ""


def public_names() -> dict[str, list[str]]:
    """``pendula.__all__`` grouped by layer (its home module's subpackage), layers in
    order; modules re-exported under another name are grouped under ``"modules"``."""
    import pendula

    layers = _layers()
    groups: dict[str, list[str]] = {layer: [] for layer in layers}
    groups["modules"] = []
    for name in sorted(pendula.__all__, key=str.lower):
        if name.startswith("__"):
            continue
        value = getattr(pendula, name)
        if isinstance(value, types.ModuleType):
            groups["modules"].append(name)
            continue
        layer = ".".join(_home(value).split(".")[:2])
        groups.setdefault(layer, []).append(name)
    return {k: v for k, v in groups.items() if v}


def _summary_line(obj: Any) -> str:
    doc = inspect.getdoc(obj) or ""
    return doc.strip().split("\n\n")[0].replace("\n", " ")


def write_api_pages(srcdir: Path) -> list[Path]:
    """Write the generated API pages (their content changes only when the API does)."""
    import pendula

    out = srcdir / "api" / "generated"
    out.mkdir(parents=True, exist_ok=True)
    lines = [
        "Public API: ``pendula.*``",
        "=========================",
        "",
        "Every name in ``pendula.__all__``, grouped by the layer it lives in (generated from",
        "the package; ``import pendula`` loads the heavier ones on first use).",
        "",
        ".. currentmodule:: pendula",
        "",
    ]
    for layer, names in public_names().items():
        if layer == "modules":
            continue
        title = f"From ``{layer}``"
        lines += [title, "-" * len(title), "", ".. autosummary::", "   :toctree: .", ""]
        lines += [f"   {n}" for n in names] + [""]
    mods = public_names().get("modules", [])
    if mods:
        lines += ["Modules", "-------", "", ".. list-table::", "   :widths: 30 70", ""]
        for n in mods:
            real = getattr(pendula, n).__name__
            lines += [f"   * - ``pendula.{n}``", f"     - :mod:`{real}`"]
        lines += [""]
    public = out / "public.rst"
    sub = out / "subpackages.rst"
    slines = [
        "Subpackages",
        "===========",
        "",
        "The layers, lowest first (each imports only from the layers before it); every module",
        "with its own public names (generated).",
        "",
        ".. autosummary::",
        "   :toctree: .",
        "   :recursive:",
        "",
    ]
    slines += [f"   {layer}" for layer in _layers()] + [""]
    written = []
    for path, text in ((public, "\n".join(lines)), (sub, "\n".join(slines))):
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
        written.append(path)
    return written


def _typer_docstring(app: Any, what: str, name: str, obj: Any, options: Any, lines: list) -> None:  # type: ignore[type-arg]
    """The typer application object (``pendula.cli.app``, which shadows its module's name in
    ``pendula.cli``) carries typer's own docstring; describe it instead."""
    if type(obj).__name__ == "Typer":
        lines[:] = ["The ``pendula`` command's typer application (see :doc:`/cli`)."]


def _config_inited(app: Any, config: Any) -> None:
    write_api_pages(Path(app.srcdir))


def setup(app: Any) -> dict[str, Any]:
    app.add_directive("pendula-cli", PendulaCli)
    app.connect("config-inited", _config_inited)
    app.connect("autodoc-process-docstring", _typer_docstring)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
