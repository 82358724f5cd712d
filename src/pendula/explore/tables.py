"""The explorer's text views: the gap edges line and the table of gaps, attenuation per
cell, isolation bands and the band of interest, as HTML (escaped)."""

from __future__ import annotations

import html

import numpy as np

from .compute import Views, gap_edges_text

__all__ = ["gap_edges_html", "summary_html", "NEPER_DB"]

#: dB per neper.
NEPER_DB = 20.0 / np.log(10.0)


def _unit(views: Views) -> str:
    return "Hz" if views.unit == "hz" else "Omega"


def gap_edges_html(views: Views) -> str:
    """The line of gap edges (``pe-gap-edges-value`` holds :func:`gap_edges_text`).

    >>> from pendula.explore import Settings, compute_views
    >>> gap_edges_html(compute_views(Settings(n=15)))
    '<b>Gap edges (Omega):</b> <span class="pe-gap-edges-value">1.4142 - 2.8284</span>'
    """
    return (
        f"<b>Gap edges ({_unit(views)}):</b> "
        f'<span class="pe-gap-edges-value">{gap_edges_text(views)}</span>'
    )


def _row(cells: list[str], tag: str = "td") -> str:
    return "<tr>" + "".join(f"<{tag}>{html.escape(c)}</{tag}>" for c in cells) + "</tr>"


def summary_html(views: Views) -> str:
    """Tables of the lattice's gaps (edges in both units, the largest attenuation per cell
    in nepers and dB), of the payload's isolation bands, and of the band of interest."""
    u = _unit(views)
    c = views.chain
    to_hz = (c.omega0 / (2 * np.pi)) if views.unit == "Omega" else 1.0
    out = [f"<b>{html.escape(repr(c))}</b><br>omega0 = {c.omega0:.6g} rad/s"]
    out.append("<table class='pe-gaps'>")
    out.append(
        _row(
            [
                "gap",
                f"low ({u})",
                f"high ({u})",
                "low (Hz)",
                "high (Hz)",
                "attenuation per cell (Np)",
                "(dB)",
            ],
            "th",
        )
    )
    for i, ((lo, hi), a) in enumerate(zip(views.gaps, views.attenuation, strict=True)):
        out.append(
            _row(
                [
                    str(i + 1),
                    f"{lo:.4f}",
                    f"{hi:.4f}",
                    f"{lo * to_hz:.4g}",
                    f"{hi * to_hz:.4g}",
                    f"{a:.4f}",
                    f"{a * NEPER_DB:.2f}",
                ]
            )
        )
    if not views.gaps:
        out.append(_row(["none", "", "", "", "", "", ""]))
    out.append("</table>")
    if views.isolation is not None:
        out.append("<table class='pe-isolation'>")
        out.append(
            _row(["isolation band", f"low ({u})", f"high ({u})", "worst (dB)", "kind"], "th")
        )
        shown = views.isolation[:20]
        for i, b in enumerate(shown):
            out.append(
                _row([str(i + 1), f"{b.low:.4f}", f"{b.high:.4f}", f"{b.worst_db:.1f}", b.kind])
            )
        if not views.isolation:
            out.append(_row(["none below the threshold", "", "", "", ""]))
        elif len(views.isolation) > len(shown):
            out.append(_row([f"... {len(views.isolation) - len(shown)} more", "", "", "", ""]))
        out.append("</table>")
    lo, hi = views.band
    out.append(
        f"<p>band of interest {lo:.4g} - {hi:.4g} {u}: worst payload level "
        f"{views.band_worst_db:.1f} dB, {views.band_modes} natural frequencies inside; "
        f"{views.mode_count} in view.</p>"
    )
    for note in views.notes:
        out.append(f"<p><i>{html.escape(note)}</i></p>")
    return "\n".join(out)
