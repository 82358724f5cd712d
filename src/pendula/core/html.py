"""Compact HTML views of pendula's objects for notebooks (``_repr_html_``).

Each ``*_html`` function reads the object's public fields (duck-typed: this module sits in
the lowest layer and imports nothing above it) and returns a small HTML table, with an inline
SVG figure drawn here from the numbers where one helps (the FRF, the poles, a time history):
no matplotlib, and every piece of text escaped. Long lists are shortened to their first and
last rows, so the view stays small for any n.

>>> table([("name", "<b> & c")])
'<table class="pendula"><tbody><tr><th>name</th><td>&lt;b&gt; &amp; c</td></tr></tbody></table>'
"""

from __future__ import annotations

import html
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from .units import from_rad_s

__all__ = [
    "fmt",
    "table",
    "grid",
    "svg_plot",
    "chain_html",
    "modes_html",
    "frf_html",
    "band_gaps_html",
    "simulation_html",
]

#: Rows of a long list shown at its start and at its end.
HEAD_ROWS, TAIL_ROWS = 8, 2
#: Points of an inline SVG curve (an envelope of min and max per bin keeps the peaks).
SVG_POINTS = 400

_STYLE = "border-collapse:collapse;font-size:90%"


def fmt(x: Any) -> str:
    """A number as 6 significant digits (integers and text as they are).

    >>> fmt(3.14159265), fmt(7), fmt(float("inf")), fmt("a")
    ('3.14159', '7', 'inf', 'a')
    """
    if isinstance(x, (bool, np.bool_)):
        return str(bool(x))
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if isinstance(x, (float, np.floating)):
        return f"{float(x):.6g}"
    return str(x)


def _e(x: Any) -> str:
    return html.escape(fmt(x), quote=True)


def _ax(x: float) -> str:
    """An axis label: 3 significant digits, short for any magnitude.

    >>> _ax(-0.000975), _ax(12.5), _ax(0.0)
    ('-9.75e-04', '12.5', '0')
    """
    if x == 0 or 1e-2 <= abs(x) < 1e4:
        return html.escape(f"{x:.3g}")
    return html.escape(f"{x:.2e}")


def table(rows: Iterable[tuple[str, Any]], caption: str = "") -> str:
    """A two-column table of ``(label, value)`` rows."""
    cap = f"<caption>{_e(caption)}</caption>" if caption else ""
    body = "".join(f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>" for k, v in rows)
    return f'<table class="pendula">{cap}<tbody>{body}</tbody></table>'


def _shorten(n: int) -> list[int | None]:
    """Row indices to show of ``n`` rows; ``None`` marks the elided middle."""
    if n <= HEAD_ROWS + TAIL_ROWS + 1:
        return list(range(n))
    return [*range(HEAD_ROWS), None, *range(n - TAIL_ROWS, n)]


def grid(header: Sequence[str], rows: Sequence[Sequence[Any]], caption: str = "") -> str:
    """A table with a header row; long tables show their first and last rows only."""
    cap = f"<caption>{_e(caption)}</caption>" if caption else ""
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = []
    for i in _shorten(len(rows)):
        if i is None:
            hidden = len(rows) - HEAD_ROWS - TAIL_ROWS
            body.append(f'<tr><td colspan="{len(header)}">... {hidden} more rows ...</td></tr>')
        else:
            body.append("<tr>" + "".join(f"<td>{_e(v)}</td>" for v in rows[i]) + "</tr>")
    return (
        f'<table class="pendula">{cap}<thead><tr>{head}</tr></thead>'
        f"<tbody>{''.join(body)}</tbody></table>"
    )


def _envelope(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """At most ``SVG_POINTS`` points: the min and the max of each bin, in order."""
    if x.size <= SVG_POINTS:
        return x, y
    bins = np.array_split(np.arange(x.size), SVG_POINTS // 2)
    xs, ys = [], []
    for b in bins:
        lo, hi = b[np.argmin(y[b])], b[np.argmax(y[b])]
        for k in sorted((lo, hi)):
            xs.append(x[k])
            ys.append(y[k])
    return np.asarray(xs), np.asarray(ys)


def svg_plot(
    x: Any,
    y: Any,
    *,
    xlabel: str = "",
    ylabel: str = "",
    shade: Sequence[tuple[float, float]] = (),
    ticks: Any = (),
    width: int = 420,
    height: int = 150,
    yaxis: bool = True,
) -> str:
    """A small inline SVG line chart of ``y`` against ``x`` (non-finite values clipped to the
    finite range), with shaded intervals of ``x`` and vertical tick marks at ``ticks``."""
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    ok = np.isfinite(y)
    if x.size < 2 or not ok.any():
        return ""
    y = np.clip(y, np.min(y[ok]), np.max(y[ok]))
    y = np.where(np.isnan(y), np.min(y[ok]), y)
    x, y = _envelope(x, y)
    pad_l, pad_b, pad_t, pad_r = 66, 28, 6, 8
    w, h = width - pad_l - pad_r, height - pad_t - pad_b
    x0, x1 = float(x.min()), float(x.max())
    y0, y1 = float(y.min()), float(y.max())
    x1 = x1 if x1 > x0 else x0 + 1.0
    y1 = y1 if y1 > y0 else y0 + 1.0

    def px(v: Any) -> Any:
        return pad_l + (np.asarray(v, dtype=float) - x0) / (x1 - x0) * w

    def py(v: Any) -> Any:
        return pad_t + (y1 - np.asarray(v, dtype=float)) / (y1 - y0) * h

    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
        f'viewBox="0 0 {width} {height}" font-size="10" font-family="sans-serif">',
        f'<rect x="{pad_l}" y="{pad_t}" width="{w}" height="{h}" fill="none" stroke="#888"/>',
    ]
    for lo, hi in shade:
        a, b = (float(np.clip(px(v), pad_l, pad_l + w)) for v in (lo, hi))
        if b > a:
            parts.append(
                f'<rect x="{a:.1f}" y="{pad_t}" width="{b - a:.1f}" height="{h}" fill="#ddd"/>'
            )
    for t in np.asarray(ticks, dtype=float).ravel():
        if x0 <= t <= x1:
            parts.append(
                f'<line x1="{px(t):.1f}" x2="{px(t):.1f}" y1="{pad_t + h}" '
                f'y2="{pad_t + h - 8}" stroke="#c33"/>'
            )
    pts = " ".join(f"{a:.1f},{b:.1f}" for a, b in zip(px(x), py(y), strict=True))
    parts.append(f'<polyline fill="none" stroke="#1f77b4" stroke-width="1" points="{pts}"/>')
    bottom = pad_t + h
    parts += [
        f'<text x="{pad_l}" y="{bottom + 12}">{_ax(x0)}</text>',
        f'<text x="{pad_l + w}" y="{bottom + 12}" text-anchor="end">{_ax(x1)}</text>',
        f'<text x="{pad_l + w / 2:.0f}" y="{bottom + 24}" text-anchor="middle">{_e(xlabel)}</text>',
    ]
    if yaxis:
        parts += [
            f'<text x="{pad_l - 3}" y="{pad_t + 9}" text-anchor="end">{_ax(y1)}</text>',
            f'<text x="{pad_l - 3}" y="{bottom}" text-anchor="end">{_ax(y0)}</text>',
            f'<text x="10" y="{pad_t + h / 2:.0f}" text-anchor="middle" '
            f'transform="rotate(-90 10 {pad_t + h / 2:.0f})">{_e(ylabel)}</text>',
        ]
    parts.append("</svg>")
    return "".join(parts)


def _box(title: str, *blocks: str) -> str:
    inner = "".join(f'<div style="margin:2px 8px 2px 0">{b}</div>' for b in blocks if b)
    return (
        f'<div class="pendula-repr"><style>table.pendula{{{_STYLE}}}'
        "table.pendula td,table.pendula th{padding:1px 6px;text-align:right}"
        f"</style><strong>{html.escape(title)}</strong>"
        f'<div style="display:flex;flex-wrap:wrap;align-items:flex-start">{inner}</div></div>'
    )


def chain_html(chain: Any) -> str:
    """A :class:`~pendula.Chain`: its totals and normalisation, and its links."""
    summary = table(
        [
            ("name", chain.name or "(none)"),
            ("links n", chain.n),
            ("payload (kg)", chain.payload),
            ("total mass (kg)", chain.total_mass),
            ("total length (m)", chain.total_length),
            ("g (m/s^2)", chain.g),
            ("rho = payload / m1", chain.rho),
            ("omega0 (rad/s)", chain.omega0),
            ("omega0 / 2 pi (Hz)", chain.omega0 / (2 * np.pi)),
        ]
    )
    masses, lengths = np.asarray(chain.masses), np.asarray(chain.lengths)
    links = grid(
        ["link", "mass (kg)", "length (m)"],
        [(i + 1, masses[i], lengths[i]) for i in range(chain.n)],
    )
    return _box(f"Chain of {chain.n} links", summary, links)


def modes_html(modes: Any) -> str:
    """:class:`~pendula.Modes`: the frequencies in rad/s, Hz and Omega, and a pole chart."""
    omega, hz, big = np.asarray(modes.omega), np.asarray(modes.hz), np.asarray(modes.Omega)
    rows = [(int(modes.index[i]) + 1, omega[i], hz[i], big[i]) for i in range(omega.size)]
    freq = grid(["mode", "omega (rad/s)", "f (Hz)", "Omega"], rows)
    info = table([("modes", omega.size), ("omega0 (rad/s)", modes.omega0)])
    chart = ""
    if omega.size:
        top = float(big.max()) * 1.05 or 1.0
        chart = svg_plot([0.0, top], [0.0, 0.0], xlabel="Omega", ticks=big, height=60, yaxis=False)
    return _box(f"Modes: {omega.size} natural frequencies", info, freq, chart)


def frf_html(frf: Any) -> str:
    """A :class:`~pendula.FrequencyResponse`: what it measures, its range and levels per
    mass, and the last mass's level against frequency with the gaps shaded."""
    f = np.asarray(frf.frequencies)
    db = np.asarray(frf.db)
    masses = np.asarray(frf.masses)
    unit = frf.unit
    info = table(
        [
            ("output", f"{frf.output} ({frf.response_unit})"),
            (
                "per cart",
                "either (a ratio of accelerations)" if frf.output == "acceleration" else frf.input,
            ),
            ("frequencies", f.size),
            (f"from ({unit})", f[0] if f.size else ""),
            (f"to ({unit})", f[-1] if f.size else ""),
            ("label", frf.label or "(none)"),
        ]
    )
    rows: list[tuple[Any, ...]] = []
    for j, m in enumerate(masses):
        col = db[:, j]
        ok = np.isfinite(col)
        if ok.any():
            k = int(np.flatnonzero(ok)[np.argmax(col[ok])])
            rows.append((int(m), float(col[ok].min()), float(col[k]), f[k]))
        else:
            rows.append((int(m), "", "", ""))
    levels = grid(["mass", "min dB", "max dB", f"at ({unit})"], rows)
    gaps = [
        (float(from_rad_s(lo, unit, frf.omega0)), float(from_rad_s(hi, unit, frf.omega0)))
        for lo, hi in (frf.gaps or ())
    ]  # the field holds rad/s
    chart = ""
    if f.size > 1 and db.size:
        chart = svg_plot(f, db[:, -1], xlabel=unit, ylabel="dB", shade=gaps)
    blocks = [info, levels]
    if gaps:
        blocks.append(grid([f"gap from ({unit})", f"to ({unit})"], gaps))
    return _box(f"Frequency response: {frf.description}", *blocks, chart)


def band_gaps_html(gaps: Any) -> str:
    """:class:`~pendula.BandGaps`: each gap in rad/s, Hz and Omega, and its width ratio."""
    rows = []
    for (lo, hi), (flo, fhi), (olo, ohi) in zip(gaps.rad_s, gaps.hz, gaps.Omega, strict=True):
        rows.append((lo, hi, flo, fhi, olo, ohi, hi / lo if lo > 0 else float("inf")))
    header = [
        "from (rad/s)",
        "to (rad/s)",
        "from (Hz)",
        "to (Hz)",
        "from (Omega)",
        "to (Omega)",
        "to / from",
    ]
    info = table([("gaps", len(rows)), ("omega0 (rad/s)", gaps.omega0)])
    return _box(f"Band gaps: {len(rows)}", info, grid(header, rows) if rows else "")


def simulation_html(sim: Any) -> str:
    """A :class:`~pendula.Simulation`: its run, the largest swings, and the payload's offset
    against time."""
    t = np.asarray(sim.t)
    angles = np.asarray(sim.angles)
    offsets = np.asarray(sim.offsets)
    kind = "nonlinear" if sim.nonlinear else "linear"
    info = table(
        [
            ("model", kind),
            ("method", sim.method),
            ("samples", t.size),
            ("t end (s)", t[-1] if t.size else ""),
            ("links", angles.shape[1]),
            ("max |angle| (rad)", float(np.abs(angles).max()) if angles.size else ""),
            ("max |payload offset| (m)", float(np.abs(offsets[:, -1]).max()) if t.size else ""),
            ("payload travel (m)", float(np.ptp(sim.positions[:, -1])) if t.size else ""),
            ("cart travel (m)", float(np.ptp(sim.cart_position)) if t.size else ""),
        ]
    )
    chart = svg_plot(t, offsets[:, -1], xlabel="t (s)", ylabel="payload offset (m)")
    return _box(f"Simulation ({kind}, {t.size} samples)", info, chart)
