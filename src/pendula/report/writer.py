"""Report rows (the paper's quantitative statements beside pendula's values) and the
Markdown / HTML report.

Each :class:`Row` keeps three things apart: what the paper says (``paper``: its own value
or words, nothing else), what pendula computes (``computed``) and pendula's own pass
criterion (``kind``, ``reference``, ``tolerance``; shown in the "criterion" column). A row
whose agreement follows from a parameter fitted to the paper (``fitted=True``, e.g. the
experiment's link length fitted to the 13.1 Hz edge) is still checked but marked
"fitted", and the headline counts only the independent agreements.
"""

from __future__ import annotations

import html
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from ..core.atomic import write_text_atomic
from .format import fmt

__all__ = ["Row", "Panel", "write_report", "headline", "counts"]

KINDS = ("abs", "rel", "max", "min", "check", "note")


@dataclass(frozen=True)
class Row:
    """One statement of the paper: the paper's value, pendula's, and pendula's criterion.

    Parameters
    ----------
    figure, statement : str
    paper : float or str
        The paper's own value, formula or words (for a qualitative statement).
    computed : float or str
        pendula's value.
    kind : {"abs", "rel", "max", "min", "check", "note"}
        ``"abs"``: ``|computed - reference| <= tolerance``; ``"rel"``: relative to
        ``|reference|``; ``"max"``: ``computed <= reference``; ``"min"``: ``computed >=
        reference``; ``"check"``: ``holds`` decides (``criterion`` says what was checked);
        ``"note"``: reported, not judged.
    reference : float, optional
        What the criterion compares with; by default the paper's value (when numeric).
    tolerance : float
    criterion : str, optional
        The criterion in words; by default generated from ``kind``.
    holds : bool, optional
        The outcome of a ``"check"`` row.
    fitted : bool
        The row agrees by construction (a parameter was fitted to the paper's value).
    unit, note : str

    Examples
    --------
    >>> Row("fig3c", "gap edge", 1.4142, 1.409, kind="abs", tolerance=0.03).status
    'agrees'
    >>> Row("fig3d", "in-gap ratio", "nearly zero", 6e-5, kind="max", reference=0.01).criterion
    '<= 0.01'
    """

    figure: str
    statement: str
    paper: float | str
    computed: float | str
    kind: str = "abs"
    reference: float | None = None
    tolerance: float = 0.0
    criterion: str = ""
    holds: bool | None = None
    fitted: bool = False
    unit: str = ""
    note: str = ""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"unknown row kind {self.kind!r}")
        if not self.criterion:
            object.__setattr__(self, "criterion", self._criterion_text())

    @property
    def ref(self) -> float:
        """The value the criterion compares with."""
        if self.reference is not None:
            return float(self.reference)
        return float(self.paper)

    def _criterion_text(self) -> str:
        if self.kind in ("note", "check"):
            return "not judged" if self.kind == "note" else "holds"
        r = fmt(self.ref)
        return {
            "abs": f"|pendula - {r}| <= {self.tolerance:g}",
            "rel": f"within {100 * self.tolerance:g} % of {r}",
            "max": f"<= {r}",
            "min": f">= {r}",
        }[self.kind]

    @property
    def ok(self) -> bool | None:
        if self.kind == "note":
            return None
        if self.kind == "check":
            return bool(self.holds)
        p, c = self.ref, float(self.computed)
        if self.kind == "abs":
            return abs(c - p) <= self.tolerance
        if self.kind == "rel":
            return abs(c - p) <= self.tolerance * abs(p)
        if self.kind == "max":
            return c <= p
        return c >= p

    @property
    def status(self) -> str:
        ok = self.ok
        if ok is None:
            return "note"
        if not ok:
            return "DIFFERS"
        return "fitted" if self.fitted else "agrees"

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["ok"] = self.ok
        d["status"] = self.status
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


def counts(rows: list[Row]) -> dict[str, int]:
    """``agree``/``judged`` (independent rows only), ``fitted``, ``differ`` and ``notes``."""
    independent = [r for r in rows if not r.fitted and r.ok is not None]
    return {
        "agree": sum(r.ok is True for r in independent),
        "judged": len(independent),
        "fitted": sum(r.status == "fitted" for r in rows),
        "differ": sum(r.ok is False for r in rows),
        "notes": sum(r.ok is None for r in rows),
    }


def headline(rows: list[Row]) -> str:
    """The report's first sentence: independent agreements, fitted rows and notes."""
    c = counts(rows)
    if c["judged"] == 0 and c["fitted"] == 0:
        return f"{c['notes']} values reported (none judged)."
    text = f"{c['agree']} of {c['judged']} independent statements agree"
    if c["fitted"]:
        text += f"; {c['fitted']} more agree by construction (fitted to the paper)"
    wrong = sum(r.ok is False for r in rows if r.fitted)
    if wrong:
        text += f"; {wrong} fitted rows DIFFER"
    if c["notes"]:
        text += f"; {c['notes']} notes (not judged)"
    return text + "."


def _md_cell(text: str) -> str:
    return text.replace("\\", "\\\\").replace("|", "\\|").replace("\n", " ")


def _value(x: float | str, unit: str) -> str:
    s = fmt(x)
    numeric = not isinstance(x, str) or s[:1].isdigit() or s[:1] in "+-." and len(s) > 1
    return f"{s} {unit}" if unit and numeric else s


def write_report(
    out: Path,
    panels: list[Panel],
    header: str,
    notes: list[str],
    notes_title: str = "Notes",
    notes_first: bool = False,
) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` in ``out``; returns both paths.

    The table of rows (and the headline) is left out when no panel has rows; the notes
    come last, or right after the header with ``notes_first``."""
    rows = [r for p in panels for r in p.rows]
    cols = ("figure", "statement", "paper", "pendula", "criterion", "status")

    def cells(r: Row) -> list[str]:
        return [
            r.figure,
            r.statement,
            _value(r.paper, r.unit),
            _value(r.computed, r.unit),
            r.criterion,
            r.status,
        ]

    md = [f"# {header}", ""]
    md_notes = [f"## {notes_title}", ""] + [f"- {n}" for n in notes] + [""] if notes else []
    if notes_first:
        md += md_notes
    if rows:
        md += [headline(rows), ""]
        md += [
            "The paper column holds the paper's own values or words; the criterion column "
            "is pendula's test; *fitted* rows agree by construction and are not counted.",
            "",
        ]
        md += ["| " + " | ".join(cols) + " |", "|" + " --- |" * len(cols)]
        md += ["| " + " | ".join(_md_cell(c) for c in cells(r)) + " |" for r in rows]
        md += [""]
    md += ["## Figures", ""]
    for p in panels:
        if p.figure is not None:
            md += [f"### {p.name}: {p.title}", "", f"![{p.name}]({p.name}.png)", ""]
        elif p.text:
            md += [f"### {p.name}: {p.title}", ""]
        if p.text:
            md += [p.text, ""]
    if not notes_first:
        md += md_notes
    md_path = write_text_atomic(out / "report.md", "\n".join(md))

    e = html.escape
    h = [
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{e(header)}</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;}"
        "table{border-collapse:collapse;}td,th{border:1px solid #bbb;padding:3px 6px;}"
        ".DIFFERS{background:#fdd}.agrees{background:#dfd}.fitted{background:#ffd}"
        ".note{background:#eef}</style>",
        "</head><body>",
        f"<h1>{e(header)}</h1>",
    ]
    h_notes = (
        [f"<h2>{e(notes_title)}</h2><ul>" + "".join(f"<li>{e(n)}</li>" for n in notes) + "</ul>"]
        if notes
        else []
    )
    if notes_first:
        h += h_notes
    if rows:
        h.append(f"<p>{e(headline(rows))}</p>")
        h.append(
            "<p>The paper column holds the paper's own values or words; the criterion "
            "column is pendula's test; <i>fitted</i> rows agree by construction and are "
            "not counted.</p>"
        )
        h.append("<table><tr>" + "".join(f"<th>{c}</th>" for c in cols) + "</tr>")
        for r in rows:
            h.append(
                f"<tr class='{r.status}'>" + "".join(f"<td>{e(c)}</td>" for c in cells(r)) + "</tr>"
            )
        h.append("</table>")
    for p in panels:
        if p.figure is not None or p.text:
            h.append(f"<h3>{e(p.name)}: {e(p.title)}</h3>")
        if p.figure is not None:
            h.append(f"<img src='{e(p.name)}.png' style='max-width:100%'>")
        if p.text:
            h.append(f"<pre>{e(p.text)}</pre>")
    if not notes_first:
        h += h_notes
    h.append("</body></html>")
    html_path = write_text_atomic(out / "report.html", "\n".join(h))
    return md_path, html_path
