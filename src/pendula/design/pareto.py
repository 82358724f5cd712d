"""The trade-off between isolation and a budget: designs of one spec at several limits on the
total mass (payload included) or on the total length, each against the single pendulum of
the same length and mass.

The front is scalarised (epsilon-constraint): each point is the design at one budget, so
every point is a verified design (the exact FRF on a fine grid, every constraint checked).
A larger budget admits every chain of a smaller one, so the best design so far is a start
and a candidate of the next budget: the front never rises with the budget. A point that a
smaller budget still beats (possible only where the spec's other limits differ) would be
flagged ``dominated``, never hidden.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ..core.results import Result
from ..model.chain import Chain
from .optimize import DesignInfeasible, design
from .result import Design
from .spec import DesignSpec

__all__ = ["ParetoFront", "pareto_front", "BUDGETS"]

#: The budgets a front can trade against, with their unit.
BUDGETS = {"total_mass": "kg", "total_length": "m"}


@dataclass(frozen=True, repr=False)
class ParetoFront(Result):
    """Designs of one spec at several budgets (:func:`pareto_front`).

    Attributes
    ----------
    over : {"total_mass", "total_length"}
        The budget; ``unit`` its unit (kg, m).
    values : ndarray (points,)
        The budget of each design, ascending.
    worst_db : ndarray (points,)
        The design's worst level over the band (dB; NaN where no chain within the budget
        isolates the band: ``reasons`` says why).
    single_db : ndarray (points,)
        The single pendulum of the design's own length and mass (NaN where infeasible).
    used : ndarray (points,)
        The design's own total mass or length (at most the budget).
    dominated : ndarray of bool (points,)
        A design with a smaller budget is better (the optimiser's miss).
    beats_single : ndarray of bool (points,)
        The design beats the single pendulum of its own length and mass (False where
        infeasible); a point that does not is flagged in :meth:`table`.
    designs : tuple of Design or None
    reasons : tuple of str
        Empty where a design was found; the infeasibility message otherwise.
    """

    spec: DesignSpec
    over: str
    unit: str
    values: NDArray[np.float64]
    worst_db: NDArray[np.float64]
    single_db: NDArray[np.float64]
    used: NDArray[np.float64]
    dominated: NDArray[np.bool_]
    designs: tuple[Design | None, ...]
    reasons: tuple[str, ...]
    beats_single: NDArray[np.bool_] = field(default_factory=lambda: np.zeros(0, dtype=bool))

    @property
    def over_single_db(self) -> NDArray[np.float64]:
        """dB each design adds over its single pendulum (positive: the chain is better)."""
        return np.asarray(self.single_db - self.worst_db)

    def __repr__(self) -> str:
        ok = np.isfinite(self.worst_db)
        return (
            f"ParetoFront({self.over} {self.values[0]:.4g}-{self.values[-1]:.4g} {self.unit}, "
            f"{int(ok.sum())} of {self.values.size} feasible)"
        )

    def table(self) -> list[str]:
        """Markdown rows: budget, worst level, the single pendulum, what the chain adds."""
        rows = [
            f"| {self.over} ({self.unit}) | used | links | worst level (dB) | single "
            "pendulum (dB) | chain adds (dB) |",
            "| --- | --- | --- | --- | --- | --- |",
        ]
        for i, val in enumerate(self.values):
            d = self.designs[i]
            if d is None:
                rows.append(f"| {val:.4g} | | | infeasible | | |")
                continue
            mark = " (dominated)" if self.dominated[i] else ""
            if not d.beats_single:
                mark += " (no better than its single pendulum)"
            rows.append(
                f"| {val:.4g} | {self.used[i]:.4g} | {d.chain.n} | {self.worst_db[i]:.2f}{mark}"
                f" | {self.single_db[i]:.2f} | {self.over_single_db[i]:.1f} |"
            )
        return rows

    def to_xarray(self) -> Any:
        """Variables ``worst_db``, ``single_db``, ``used``, ``dominated`` against the budget."""
        import xarray as xr

        return xr.Dataset(
            {
                "worst_db": (self.over, self.worst_db, {"units": "dB"}),
                "single_db": (self.over, self.single_db, {"units": "dB"}),
                "used": (self.over, self.used, {"units": self.unit}),
                "dominated": (self.over, self.dominated),
            },
            coords={self.over: (self.over, self.values, {"units": self.unit})},
            attrs={
                "band_low": self.spec.band[0], "band_high": self.spec.band[1],
                "band_unit": self.spec.unit,
            },
        )  # fmt: skip

    def plot(self, ax: Any = None) -> Any:
        """Worst level against the budget, beside the single pendulum. Returns the figure."""
        from ..plotting.design import plot_pareto

        return plot_pareto(self, ax=ax)


def _default_values(spec: DesignSpec, over: str, points: int) -> NDArray[np.float64]:
    n_lo, n_hi = spec.links
    if over == "total_mass":
        least = spec.payload + n_lo * spec.mass_bounds[0]
        top = spec.total_mass if spec.total_mass is not None else (
            spec.payload + n_hi * spec.mass_bounds[1])  # fmt: skip
        lo = least + 0.25 * (top - least) / points
    else:
        least = n_lo * spec.length_bounds[0]
        top = spec.total_length
        lo = least + 0.25 * (top - least) / points
    return np.linspace(lo, top, points)


def pareto_front(
    spec: DesignSpec,
    over: str = "total_mass",
    values: Sequence[float] | None = None,
    points: int = 5,
    seed: int = 0,
    starts: int = 4,
    progress: Callable[[int, int], None] | None = None,
    search: str = "global",
) -> ParetoFront:
    """Designs of ``spec`` at several limits on ``over``: the trade-off of isolation against
    the total mass or the total length.

    Parameters
    ----------
    spec : DesignSpec
        Its own ``total_mass`` / ``total_length`` is the largest budget by default.
    over : {"total_mass", "total_length"}
    values : sequence of float, optional
        The budgets (kg or m); default ``points`` values from just above the lightest
        (shortest) chain the spec allows up to the spec's own limit.
    points : int
    seed, starts, search
        As for :func:`pendula.design_chain` (every point is a design of the global search by
        default: a budget is infeasible only when the search over every number of links
        finds no chain with the band free of modes).
    progress : callable(done, total), optional

    Examples
    --------
    >>> s = DesignSpec(band=(3, 8), payload=20, links=(3, 3), mass_bounds=(0.5, 8),
    ...                length_bounds=(0.1, 1.0), total_length=1.5, total_mass=40)
    >>> f = pareto_front(s, values=[30, 40], starts=2)
    >>> bool(f.worst_db[1] <= f.worst_db[0])
    True
    """
    if over not in BUDGETS:
        raise ParameterError("over", "'total_mass' or 'total_length'", over)
    if values is None:
        pts = v.positive_int("points", points, minimum=2)
        vals = _default_values(spec, over, pts)
    else:
        vals = np.sort(v.positive_array("values", values))
    total = int(vals.size)
    worst = np.full(total, np.nan)
    single = np.full(total, np.nan)
    used = np.full(total, np.nan)
    designs: list[Design | None] = []
    reasons: list[str] = []
    previous: list[Chain] = []  # the best design so far: feasible at every larger budget
    for i, val in enumerate(vals):
        try:
            change: dict[str, Any] = {over: float(val)}
            s_i = replace(spec, **change)
        except ParameterError as exc:
            designs.append(None)
            reasons.append(str(exc))
        else:
            try:
                d = design(s_i, seed=seed, starts=starts, initial=previous, search=search)
            except DesignInfeasible as exc:
                designs.append(None)
                reasons.append(str(exc))
            else:
                designs.append(d)
                reasons.append("")
                previous = [min((x for x in designs if x is not None),
                                key=lambda x: x.worst_db).chain]  # fmt: skip
                worst[i], single[i] = d.worst_db, d.single.worst_db
                used[i] = d.chain.total_mass if over == "total_mass" else d.chain.total_length
        if progress:
            progress(i + 1, total)
    best_so_far = np.fmin.accumulate(np.where(np.isfinite(worst), worst, np.inf))
    dominated = np.zeros(total, dtype=bool)
    dominated[1:] = np.isfinite(worst[1:]) & (worst[1:] > best_so_far[:-1] + 1e-9)
    return ParetoFront(
        spec=spec, over=over, unit=BUDGETS[over], values=vals, worst_db=worst,
        single_db=single, used=used, dominated=dominated, designs=tuple(designs),
        reasons=tuple(reasons),
        beats_single=np.array([d is not None and d.beats_single for d in designs], dtype=bool),
    )  # fmt: skip
