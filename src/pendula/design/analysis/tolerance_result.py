"""The result of :func:`pendula.tolerance_analysis`: the Monte Carlo samples, their
percentiles and yield, the most sensitive parameters, histograms."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...core.errors import ParameterError
from ...core.results import Result

__all__ = ["ToleranceAnalysis"]


def _quantile(x: NDArray[np.float64], q: float) -> float:
    # no interpolation: defined with infinite values (a mode in the band)
    return float(np.quantile(x, q / 100.0, method="inverted_cdf"))


@dataclass(frozen=True, repr=False)
class ToleranceAnalysis(Result):
    """Monte Carlo results of :func:`tolerance_analysis`.

    Attributes
    ----------
    band : (float, float)
        The band, in ``unit``; ``frequencies`` the grid over it.
    worst_db : ndarray (samples,)
        Highest payload level over the band (acceleration per cart acceleration), dB;
        ``inf`` where an undamped sample has a mode inside the band.
    worst_frequency : ndarray (samples,)
        Where it occurs, in ``unit``.
    modes_in_band : ndarray of int (samples,)
        Natural frequencies inside the band (undamped; 0 with damping).
    gap_lower, gap_upper : ndarray (samples, gaps)
        The poles around each of the nominal chain's gaps, in ``unit``.
    nominal_worst_db, nominal_gaps
        The same for the nominal chain.
    threshold_db : float or None
        The spec: ``worst_db <= threshold_db``; ``yield_fraction`` meets it.
    masses, lengths : ndarray (samples, n)
        The drawn parts.
    """

    mass_tol: float
    length_tol: float
    distribution: str
    band: tuple[float, float]
    unit: str
    frequencies: NDArray[np.float64]
    worst_db: NDArray[np.float64]
    worst_frequency: NDArray[np.float64]
    modes_in_band: NDArray[np.int64]
    gap_lower: NDArray[np.float64]
    gap_upper: NDArray[np.float64]
    nominal_worst_db: float
    nominal_gaps: tuple[tuple[float, float], ...]
    threshold_db: float | None
    masses: NDArray[np.float64] = field(repr=False)
    lengths: NDArray[np.float64] = field(repr=False)
    xi_mass: NDArray[np.float64] = field(repr=False)
    xi_length: NDArray[np.float64] = field(repr=False)
    seed: int = 0
    chain: Any = field(default=None, repr=False, compare=False)
    damping: Any = field(default=None, repr=False, compare=False)

    @property
    def samples(self) -> int:
        return int(self.worst_db.size)

    @property
    def yield_fraction(self) -> float | None:
        """Fraction of samples with ``worst_db <= threshold_db`` (None without a spec)."""
        if self.threshold_db is None:
            return None
        return float(np.mean(self.worst_db <= self.threshold_db))

    @property
    def yield_stderr(self) -> float | None:
        """Binomial standard error of :attr:`yield_fraction`."""
        y = self.yield_fraction
        return None if y is None else float(np.sqrt(y * (1 - y) / self.samples))

    def percentiles(self, q: tuple[float, ...] = (5, 50, 95)) -> dict[str, dict[float, float]]:
        """Percentiles (no interpolation) of ``worst_db`` and of every gap edge."""
        out = {"worst_db": {p: _quantile(self.worst_db, p) for p in q}}
        for j in range(self.gap_lower.shape[1]):
            out[f"gap{j + 1}_lower"] = {p: _quantile(self.gap_lower[:, j], p) for p in q}
            out[f"gap{j + 1}_upper"] = {p: _quantile(self.gap_upper[:, j], p) for p in q}
        return out

    def sensitivity(
        self, quantity: str = "worst_db", top: int = 5, method: str = "gradient"
    ) -> list[tuple[str, float]]:
        """The ``top`` parts that move ``quantity`` most: ``(name, slope)`` with the slope
        per unit relative change of the part, sorted by its contribution
        ``|slope| x tolerance`` (parts with a zero tolerance left out).

        ``quantity``: ``"worst_db"``, ``"gap1_lower"``, ``"gap1_upper"``, ...
        ``method``: ``"gradient"`` (exact derivatives of the nominal chain: the adjoint of
        the O(n) solve at the nominal worst frequency of the grid, eigenvalue derivatives
        for the gap edges) or ``"regression"`` (least squares on the samples; finite
        samples only). They agree at small tolerances; the regression also sees the
        curvature of larger ones.
        """
        if method not in ("gradient", "regression"):
            raise ParameterError("method", "'gradient' or 'regression'", method)
        gap = self._gap(quantity)
        names, tols, use_m, use_l = self._parts()
        if method == "regression":
            slopes = self._regression(quantity, gap, names, use_m, use_l)
        else:
            from ._sensitivity import gradient_slopes

            sm, sl = gradient_slopes(self, quantity, gap)
            slopes = np.concatenate(([sm] if use_m else []) + ([sl] if use_l else []))
        order = np.argsort(-np.abs(slopes) * tols, kind="stable")[:top]
        return [(names[i], float(slopes[i])) for i in order]

    def _gap(self, quantity: str) -> int | None:
        if quantity == "worst_db":
            return None
        if quantity.startswith("gap") and quantity.endswith(("_lower", "_upper")):
            try:
                j = int(quantity[3:].split("_")[0]) - 1
            except ValueError:
                j = -1
            if not 0 <= j < self.gap_lower.shape[1]:
                raise ParameterError("quantity", f"gap1 .. gap{self.gap_lower.shape[1]}", quantity)
            return j
        raise ParameterError("quantity", "'worst_db' or 'gapJ_lower' / 'gapJ_upper'", quantity)

    def _parts(self) -> tuple[list[str], NDArray[np.float64], bool, bool]:
        n = self.masses.shape[1]
        names: list[str] = []
        tols: list[float] = []
        use_m, use_l = self.mass_tol > 0, self.length_tol > 0
        if use_m:
            names += [f"mass {i + 1}" for i in range(n)]
            tols += [self.mass_tol] * n
        if use_l:
            names += [f"length {i + 1}" for i in range(n)]
            tols += [self.length_tol] * n
        if not names:
            raise ParameterError("mass_tol, length_tol", "a tolerance > 0 for a sensitivity")
        return names, np.asarray(tols, dtype=float), use_m, use_l

    def _regression(
        self, quantity: str, gap: int | None, names: list[str], use_m: bool, use_l: bool
    ) -> NDArray[np.float64]:
        if gap is None:
            y = self.worst_db
        else:
            y = (self.gap_lower if quantity.endswith("_lower") else self.gap_upper)[:, gap]
        cols = ([self.mass_tol * self.xi_mass] if use_m else []) + (
            [self.length_tol * self.xi_length] if use_l else []
        )
        ok = np.isfinite(y)
        if not cols or ok.sum() <= len(names) + 1:
            raise ParameterError(
                "samples", f"more than {len(names) + 1} finite samples for a regression"
            )
        X = np.hstack([np.ones((self.samples, 1)), *cols])[ok]
        coef = np.linalg.lstsq(X, y[ok], rcond=None)[0]
        return np.asarray(coef[1:], dtype=float)

    def summary(self) -> dict[str, Any]:
        """The percentiles, yield and most sensitive parts as plain data (for JSON)."""
        pct = self.percentiles()
        out: dict[str, Any] = {
            "samples": self.samples,
            "distribution": self.distribution,
            "mass_tol": self.mass_tol,
            "length_tol": self.length_tol,
            "band": list(self.band),
            "unit": self.unit,
            "nominal_worst_db": self.nominal_worst_db,
            "nominal_gaps": [list(g) for g in self.nominal_gaps],
            "percentiles": {k: {str(p): x for p, x in d.items()} for k, d in pct.items()},
            "fraction_with_mode_in_band": float(np.mean(self.modes_in_band > 0)),
            "threshold_db": self.threshold_db,
            "yield": self.yield_fraction,
            "yield_stderr": self.yield_stderr,
        }
        out["most_sensitive"] = []
        out["sensitivity_method"] = None
        for method in ("gradient", "regression"):
            try:
                out["most_sensitive"] = [
                    list(x) for x in self.sensitivity("worst_db", method=method)
                ]
            except ParameterError:
                continue
            out["sensitivity_method"] = method
            break
        return out

    def __repr__(self) -> str:
        med = _quantile(self.worst_db, 50)
        y = self.yield_fraction
        ytxt = "" if y is None else f", yield {y:.3f} at {self.threshold_db:g} dB"
        return (
            f"ToleranceAnalysis({self.samples} samples, {self.distribution} mass +-"
            f"{self.mass_tol:g} length +-{self.length_tol:g}, band {self.band[0]:g}-"
            f"{self.band[1]:g} {self.unit}, median worst {med:.1f} dB{ytxt})"
        )

    def to_xarray(self) -> Any:
        import xarray as xr

        return xr.Dataset(
            {
                "worst_db": ("sample", self.worst_db, {"units": "dB"}),
                "worst_frequency": ("sample", self.worst_frequency, {"units": self.unit}),
                "modes_in_band": ("sample", self.modes_in_band),
                "gap_lower": (("sample", "gap"), self.gap_lower, {"units": self.unit}),
                "gap_upper": (("sample", "gap"), self.gap_upper, {"units": self.unit}),
                "mass": (("sample", "link"), self.masses, {"units": "kg"}),
                "length": (("sample", "link"), self.lengths, {"units": "m"}),
            },
            coords={
                "sample": np.arange(self.samples),
                "gap": np.arange(1, self.gap_lower.shape[1] + 1),
                "link": np.arange(1, self.masses.shape[1] + 1),
            },
            attrs={
                "mass_tol": self.mass_tol,
                "length_tol": self.length_tol,
                "distribution": self.distribution,
                "band_low": self.band[0],
                "band_high": self.band[1],
                "unit": self.unit,
                "nominal_worst_db": self.nominal_worst_db,
                "threshold_db": "" if self.threshold_db is None else self.threshold_db,
                "seed": self.seed,
            },
        )

    def plot(self, ax: Any = None) -> Any:
        """Histograms of the worst in-band level and of the gap edges. Returns the figure."""
        from ...plotting.tolerance import plot_tolerance

        return plot_tolerance(self, ax=ax)
