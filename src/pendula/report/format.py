"""Number formatting for reports and the command line (internal).

Values at round-off level relative to the largest of their group print as 0, so that a
cell whose foundation springs cancel exactly reads 0 rather than 4.6e-16.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

__all__ = ["fmt", "clean", "fmt_list", "format_summary", "db_level", "ROUNDOFF"]

#: Relative size below which a value prints as 0.
ROUNDOFF = 1e-12


def fmt(x: Any, digits: int = 4) -> str:
    """A number with ``digits`` significant digits (strings pass through).

    >>> fmt(1.4142135623730951), fmt(np.float64(2.5)), fmt("13.1 - 24.5")
    ('1.414', '2.5', '13.1 - 24.5')
    """
    if isinstance(x, str):
        return x
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    v = float(x)
    if v == 0:
        return "0"
    return f"{v:.{digits}g}"


def clean(values: Iterable[Any], scale: float | None = None) -> list[float]:
    """Plain floats, with entries below ``ROUNDOFF`` times ``scale`` (default: the largest
    magnitude) set to 0.

    >>> clean([1.0, 4.6e-16, -2.0])
    [1.0, 0.0, -2.0]
    """
    arr = np.asarray(list(values), dtype=float)
    if arr.size == 0:
        return []
    ref = float(np.max(np.abs(arr))) if scale is None else float(scale)
    arr = np.where(np.abs(arr) < ROUNDOFF * ref, 0.0, arr)
    return [float(x) for x in arr]


def fmt_list(values: Iterable[Any], scale: float | None = None, digits: int = 4) -> str:
    """Comma-separated numbers, round-off printed as 0.

    >>> fmt_list([1.0, 4.6e-16])
    '1, 0'
    """
    return ", ".join(fmt(x, digits) for x in clean(values, scale))


def format_summary(summary: dict[str, Any]) -> str:
    """An equivalent lattice's summary (:meth:`EquivalentLattice.summary`) as readable lines.

    Stiffnesses are in ``m omega0^2`` and masses in ``m``; round-off relative to the
    cell's springs prints as 0."""
    springs = summary.get("cell_springs", [])
    kscale = max((abs(float(k)) for k in springs), default=1.0) or 1.0
    lines = [
        f"classification: {summary['classification']}",
        f"cell: {summary['period']} link(s); boundaries: {summary['boundary_conditions']}",
        f"cell masses / m: {fmt_list(summary['cell_masses'])}",
        f"cell springs / (m w0^2): {fmt_list(springs)}",
        f"cell foundation springs / (m w0^2): {fmt_list(summary['cell_foundation'], kscale)}",
        f"boundary springs / (m w0^2): {fmt_list(summary['boundary_springs'], kscale)}",
    ]
    if "cell_inertances" in summary:
        lines.append(f"cell inerters / m: {fmt_list(summary['cell_inertances'])}")
    if "string_cell_masses" in summary:
        lines.append(
            "beaded-string picture (same frequencies): bead masses / m: "
            f"{fmt_list(summary['string_cell_masses'])}; springs / (m w0^2): "
            f"{fmt_list(summary['string_cell_springs'])}"
        )
    for key, label in (
        ("stiffness_ratio", "stiffness ratio (spring 1 / spring 2)"),
        ("mass_ratio", "mass ratio (mass 2 / mass 1)"),
        ("foundation_ratio", "foundation ratio (spring 2 / spring 1)"),
    ):
        if key in summary:
            lines.append(f"{label}: {fmt(summary[key])}")
    return "\n".join(lines)


def db_level(threshold_db: float, response_unit: str) -> str:
    """``"-20 dB"`` for a ratio, ``"-20 dB re 1 rad/m"`` otherwise.

    >>> db_level(-20, "1"), db_level(-40.5, "rad/m")
    ('-20 dB', '-40.5 dB re 1 rad/m')
    """
    unit = "" if response_unit in ("", "1") else f" re 1 {response_unit}"
    return f"{threshold_db:g} dB{unit}"
