"""The result of :func:`pendula.design`: the chain, its verified worst level, the
constraints that bind, the convergence history and the comparison with the trivial answers.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core.results import Result
from ..model.chain import Chain

if TYPE_CHECKING:  # pragma: no cover
    from .spec import DesignSpec

__all__ = ["Design", "Constraint", "Comparison", "SearchEffort"]


@dataclass(frozen=True)
class Constraint:
    """One constraint of the spec on the design: ``value`` against ``limit``; ``holds`` and
    ``active`` (binding: at the limit within 0.1 %)."""

    name: str
    value: float
    limit: float
    unit: str
    holds: bool
    active: bool


@dataclass(frozen=True)
class Comparison:
    """A reference chain and its worst level over the band (exact FRF, fine grid)."""

    label: str
    chain: Chain
    worst_db: float
    worst_frequency: float
    modes_in_band: int = 0

    def level_text(self) -> str:
        """The worst level, or "mode in band" when a natural frequency lies inside it
        (undamped, the level there is unbounded; the grid's value would mean nothing)."""
        if self.modes_in_band:
            return f"mode in band ({self.modes_in_band}; undamped: unbounded)"
        return f"{self.worst_db:.2f} dB"

    def adds_text(self, worst_db: float) -> str:
        """What a design of ``worst_db`` adds over this chain."""
        if self.modes_in_band:
            return "the design has no mode in the band"
        return f"the design adds {self.worst_db - worst_db:.1f} dB"


@dataclass(frozen=True)
class SearchEffort:
    """What the search behind a design did.

    Attributes
    ----------
    method : str
        ``"global"`` (a population search per number of links, then SLSQP) or ``"local"``
        (SLSQP from the best chains of a coarse periodic grid).
    link_counts : tuple of int
        The numbers of links searched.
    evaluations : int
        Chains scored by the global stage's kernels (0 for ``"local"``).
    polished : int
        Local optima polished by SLSQP.
    best : tuple of (links, worst dB)
        The best few distinct verified candidates (exact FRF, fine grid), best first.
    seconds : float
        Wall time of the whole design.
    """

    method: str
    link_counts: tuple[int, ...]
    evaluations: int
    polished: int
    best: tuple[tuple[int, float], ...]
    seconds: float

    @property
    def spread_db(self) -> float:
        """Worst minus best level of :attr:`best` (0 with one candidate)."""
        return float(self.best[-1][1] - self.best[0][1]) if self.best else 0.0

    def line(self) -> str:
        """One line for a report."""
        counts = self.link_counts
        span = (f"{counts[0]}-{counts[-1]}" if len(counts) > 1 and
                tuple(range(counts[0], counts[-1] + 1)) == counts
                else ", ".join(str(n) for n in counts))  # fmt: skip
        few = ", ".join(f"{db:.2f} dB ({n} links)" for n, db in self.best)
        return (
            f"search ({self.method}): links {span}, {self.evaluations} chains screened, "
            f"{self.polished} local optima polished, {self.seconds:.1f} s; the best "
            f"{len(self.best)} distinct: {few} (spread {self.spread_db:.2f} dB)"
        )


@dataclass(frozen=True, repr=False)
class Design(Result):
    """A designed chain.

    Attributes
    ----------
    spec : DesignSpec
    chain : Chain
        The design.
    worst_db : float
        Worst level of the spec's output over the band, dB, by the exact FRF of
        :mod:`pendula.frequency` on a fine grid with its maximum refined (not the
        optimiser's grid).
    worst_frequency : float
        Where it occurs, in the spec's unit.
    constraints : tuple of Constraint
        Every constraint, whether it holds and whether it binds.
    history : tuple of (start, iteration, worst dB on the optimiser's grid, violation)
    origin : str
        ``"optimised"`` or ``"grid"`` (a seed of the grid was better).
    periodic, uniform, single : Comparison
        The best periodic chain of the coarse grid (None if it had none with a gap over the
        band), the uniform chain of the same total length and mass, and the single pendulum
        of the hook height (``spec.total_length``) hanging the same mass (the trivial answer).
    evaluations : int
        Level-and-gradient evaluations of the optimiser.
    margin : float
        The relative frequency margin: no natural frequency within
        ``low / (1 + margin) .. high * (1 + margin)`` (what ``objective="margin"``
        maximises).
    starts : int
    unrounded_db : float or None
        With the spec's ``resolution``: the verified level of the best chain before rounding
        (the design is the rounded chain, verified again).
    search : SearchEffort or None
        What the search did (link counts, evaluations, local optima, the best few).
    robust : Robustness or None
        The robust objective, if the design minimised it; then ``percentile_db`` is the
        design's percentile of the worst level over the perturbed chains and
        ``nominal_percentile_db`` that of the nominally best chain (same samples).
    """

    spec: DesignSpec
    chain: Chain
    worst_db: float
    worst_frequency: float
    constraints: tuple[Constraint, ...]
    history: tuple[tuple[int, int, float, float], ...]
    origin: str
    periodic: Comparison | None
    uniform: Comparison
    single: Comparison
    margin: float = 0.0
    evaluations: int = 0
    starts: int = 0
    robust: Any = None
    percentile_db: float | None = None
    nominal_percentile_db: float | None = None
    search: SearchEffort | None = None
    unrounded_db: float | None = None

    @property
    def beats_single(self) -> bool:
        """Whether the design's worst level is below that of the single pendulum of the same
        hook height and hanging mass (the trivial answer). When it is not, the chain is no
        design: :meth:`summary` says so in its first line."""
        return bool(self.worst_db < self.single.worst_db)

    # ------------------------------------------------------------------ numbers
    @property
    def over_single_db(self) -> float:
        """dB the design adds over the single pendulum (positive: the design is better)."""
        return self.single.worst_db - self.worst_db

    @property
    def over_periodic_db(self) -> float | None:
        """dB the design adds over the best periodic chain of the grid."""
        return None if self.periodic is None else self.periodic.worst_db - self.worst_db

    @property
    def attenuation_margin_db(self) -> float | None:
        """``required_db - worst_db``: how far below the spec's requirement the design
        stays (None without a requirement; negative: not met)."""
        r = self.spec.required_db
        return None if r is None else r - self.worst_db

    @property
    def over_uniform_db(self) -> float:
        return self.uniform.worst_db - self.worst_db

    @property
    def binding(self) -> list[Constraint]:
        """The constraints at their limits."""
        return [c for c in self.constraints if c.active]

    def __repr__(self) -> str:
        return (
            ("" if self.beats_single else "NOT BETTER THAN A SINGLE PENDULUM: ")
            + f"Design({self.chain.n} links, worst {self.worst_db:.2f} dB at "
            f"{self.worst_frequency:.4g} {self.spec.unit_label}, {self.over_single_db:+.1f} dB "
            "over the single pendulum)"
        )

    def summary(self) -> list[str]:
        """The report's lines: the design and what it adds over the trivial answers."""
        s = self.spec
        c = self.chain
        lines = (
            []
            if self.beats_single
            else [
                f"NO BETTER THAN A SINGLE PENDULUM: the best chain found ({c.n} links, "
                f"{self.worst_db:.2f} dB) does not beat one pendulum of the hook height "
                f"hanging the same mass "
                f"({self.single.worst_db:.2f} dB); build the single pendulum"
            ]
        )
        lines += [
            f"band {s.band[0]:g}-{s.band[1]:g} {s.unit_label}, payload {s.payload:g} kg, "
            f"{s.form} chain of {s.links[0]}-{s.links[1]} links"
            + (
                f" (no mode within {s.guard_band[0]:.4g}-{s.guard_band[1]:.4g} {s.unit_label}: "
                f"margin {100 * s.margin:g} %)"
                if s.margin
                else ""
            ),
            f"design: {c.n} links, total length {c.total_length:.4g} m, total mass "
            f"{c.total_mass:.4g} kg (payload included)",
            f"worst level over the band {self.worst_db:.2f} dB at {self.worst_frequency:.4g} "
            f"{s.unit_label} (exact FRF, fine grid); no mode within {100 * self.margin:.1f} % of "
            "the band's edges",
            f"single pendulum of the hook height ({s.total_length:g} m) and the same mass: "
            f"{self.single.worst_db:.2f} dB "
            f"(it isolates above its resonance as (w1/w)^2): the chain adds "
            f"{self.over_single_db:.1f} dB",
            f"uniform chain of the same length and mass: {self.uniform.level_text()}: "
            + self.uniform.adds_text(self.worst_db),
        ]
        if self.periodic is not None:
            lines.append(
                f"best periodic chain of the grid ({self.periodic.chain.n} links): "
                f"{self.periodic.level_text()}: " + self.periodic.adds_text(self.worst_db)
            )
        am = self.attenuation_margin_db
        if am is not None:
            lines.append(
                f"requirement {s.required_db:g} dB: "
                + (f"met with an attenuation margin of {am:.1f} dB" if am >= 0
                   else f"NOT met, {-am:.1f} dB above it")
                + (" (objective: the widest frequency margin at the requirement)"
                   if s.objective == "margin" else "")
            )  # fmt: skip
        r = self.robust
        if r is not None and self.percentile_db is not None:
            lines.append(
                f"robust: {r.percentile:g}th percentile of the worst level over {r.samples} "
                f"chains with {100 * r.mass_tol:g} % mass and {100 * r.length_tol:g} % length "
                f"tolerances: {self.percentile_db:.2f} dB (the nominally best chain: "
                f"{self.nominal_percentile_db:.2f} dB)"
            )
        if self.unrounded_db is not None and s.resolution is not None:
            lines.append(
                f"rounded to {1e3 * s.resolution[0]:g} g and {1e3 * s.resolution[1]:g} mm "
                f"(verified again): {self.worst_db:.2f} dB; before rounding "
                f"{self.unrounded_db:.2f} dB"
            )
        if self.search is not None:
            lines.append(self.search.line())
        bind = self.binding
        lines.append(
            "binding constraints: " + (", ".join(b.name for b in bind) if bind else "none")
        )
        return lines

    def table(self) -> list[tuple[int, float, float]]:
        """``(link, mass kg, length m)`` from the cart down."""
        return [
            (i + 1, float(m), float(ell))
            for i, (m, ell) in enumerate(zip(self.chain.masses, self.chain.lengths, strict=True))
        ]

    # ------------------------------------------------------------------ data
    def curves(self, points: int = 800) -> tuple[NDArray[np.float64], dict[str, Any]]:
        """Frequencies (spec's unit, a decade around the band) and the level (dB) of the
        design and of each reference chain."""
        s = self.spec
        lo, hi = s.band_rad_s
        w = np.geomspace(lo / 4, hi * 2.5, points)
        out: dict[str, Any] = {}
        refs = [("design", self.chain)]
        refs += [] if self.periodic is None else [("best periodic", self.periodic.chain)]
        refs += [("uniform", self.uniform.chain), ("single pendulum", self.single.chain)]
        for label, ch in refs:
            r = ch.frequency_response(
                w, output="acceleration", masses=s.mass_index(ch.n) + 1,
                damping=s.damping_for(ch.n),
            )  # fmt: skip
            out[label] = r.db[:, 0]
        return np.asarray(s.to_unit(w)), out

    def to_xarray(self) -> Any:
        """The curves (dimension ``frequency``, one variable per chain, dB) and the design's
        masses and lengths (dimension ``link``)."""
        import xarray as xr

        f, curves = self.curves()
        data: dict[str, Any] = {
            k.replace(" ", "_") + "_db": ("frequency", v, {"units": "dB"})
            for k, v in curves.items()
        }
        data["mass"] = ("link", self.chain.masses, {"units": "kg"})
        data["length"] = ("link", self.chain.lengths, {"units": "m"})
        return xr.Dataset(
            data,
            coords={
                "frequency": ("frequency", f, {"units": self.spec.unit}),
                "link": ("link", np.arange(1, self.chain.n + 1)),
            },
            attrs={
                "band_low": self.spec.band[0], "band_high": self.spec.band[1],
                "worst_db": self.worst_db, "worst_frequency": self.worst_frequency,
                "over_single_db": self.over_single_db,
            },
        )  # fmt: skip

    def plot(self, ax: Any = None) -> Any:
        """FRF of the design beside the best periodic chain, the uniform chain and the
        single pendulum, the band shaded. Returns the figure."""
        from ..plotting.design import plot_design

        return plot_design(self, ax=ax)

    def save(self, path: str | Path) -> Path:
        """Write the design's chain as a chain file (TOML, or JSON by extension)."""
        return self.chain.save(path)
