"""Report rows (the paper's quantitative statements beside pendula's values) and the
Markdown / HTML report."""

from __future__ import annotations

import html
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from ..core.atomic import write_text_atomic

__all__ = ["Row", "Panel", "write_report"]


@dataclass(frozen=True)
class Row:
    """One statement of the paper: its value, pendula's, and the tolerance that decides.

    ``kind``: ``"abs"`` (|computed - paper| <= tol), ``"rel"`` (relative), ``"max"``
    (computed <= paper value), ``"min"`` (computed >= paper value), ``"note"`` (reported, not
    judged; the reason is in ``note``).
    """

    figure: str
    statement: str
    paper: float | str
    computed: float | str
    tolerance: float = 0.0
    kind: str = "abs"
    unit: str = ""
    note: str = ""

    @property
    def ok(self) -> bool | None:
        if self.kind == "note":
            return None
        p, c = float(self.paper), float(self.computed)
        if self.kind == "abs":
            return abs(c - p) <= self.tolerance
        if self.kind == "rel":
            return abs(c - p) <= self.tolerance * abs(p)
        if self.kind == "max":
            return c <= p
        if self.kind == "min":
            return c >= p
        raise ValueError(f"unknown row kind {self.kind!r}")

    @property
    def status(self) -> str:
        return {True: "agrees", False: "DIFFERS", None: "note"}[self.ok]

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["ok"] = self.ok
        return d


@dataclass
class Panel:
    """A figure (or table) of the paper: its matplotlib figure, its data, its rows."""

    name: str
    title: str
    figure: Any = None
    data: Any = None
    rows: list[Row] = field(default_factory=list)
    text: str = ""


def _fmt(x: float | str) -> str:
    if isinstance(x, str):
        return x
    return f"{x:.4g}"


def _criterion(r: Row) -> str:
    return {
        "abs": f"within {r.tolerance:g}",
        "rel": f"within {100 * r.tolerance:g} %",
        "max": "at most the paper's",
        "min": "at least the paper's",
        "note": "not judged",
    }[r.kind]


def write_report(
    out: Path, panels: list[Panel], header: str, notes: list[str]
) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` in ``out``; returns both paths."""
    rows = [r for p in panels for r in p.rows]
    agree = sum(r.ok is True for r in rows)
    judged = sum(r.ok is not None for r in rows)
    md = [
        f"# {header}",
        "",
        f"{agree} of {judged} judged statements agree ({len(rows) - judged} notes).",
        "",
    ]
    md += [
        "| figure | statement | paper | pendula | criterion | status |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        unit = f" {r.unit}" if r.unit else ""
        md.append(
            f"| {r.figure} | {r.statement} | {_fmt(r.paper)}{unit} | "
            f"{_fmt(r.computed)}{unit} | {_criterion(r)} | {r.status} |"
        )
    md += ["", "## Figures", ""]
    for p in panels:
        if p.figure is not None:
            md += [f"### {p.name}: {p.title}", "", f"![{p.name}]({p.name}.png)", ""]
        if p.text:
            md += [p.text, ""]
    if notes:
        md += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
    md_path = write_text_atomic(out / "report.md", "\n".join(md))

    h = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>pendula reproduction</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;}"
        "table{border-collapse:collapse;}td,th{border:1px solid #bbb;padding:3px 6px;}"
        ".DIFFERS{background:#fdd}.agrees{background:#dfd}.note{background:#eef}</style>",
        "</head><body>",
        f"<h1>{html.escape(header)}</h1>",
        f"<p>{agree} of {judged} judged statements agree ({len(rows) - judged} notes).</p>",
        "<table><tr><th>figure</th><th>statement</th><th>paper</th><th>pendula</th>"
        "<th>criterion</th><th>status</th></tr>",
    ]
    for r in rows:
        unit = f" {r.unit}" if r.unit else ""
        h.append(
            f"<tr class='{r.status}'><td>{html.escape(r.figure)}</td>"
            f"<td>{html.escape(r.statement)}</td><td>{html.escape(_fmt(r.paper) + unit)}</td>"
            f"<td>{html.escape(_fmt(r.computed) + unit)}</td>"
            f"<td>{html.escape(_criterion(r))}</td><td>{r.status}</td></tr>"
        )
    h.append("</table>")
    for p in panels:
        if p.figure is not None:
            h.append(
                f"<h3>{html.escape(p.name)}: {html.escape(p.title)}</h3>"
                f"<img src='{p.name}.png' style='max-width:100%'>"
            )
        if p.text:
            h.append(f"<pre>{html.escape(p.text)}</pre>")
    if notes:
        h.append(
            "<h2>Notes</h2><ul>" + "".join(f"<li>{html.escape(n)}</li>" for n in notes) + "</ul>"
        )
    h.append("</body></html>")
    html_path = write_text_atomic(out / "report.html", "\n".join(h))
    return md_path, html_path
