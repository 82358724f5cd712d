"""The paper's experiment (Section 4) as a model with explicit physical parameters.

The paper gives the mass ratio (1/3.46), the payload ratio (16.6), 19 masses, "moderate
damping", a 1-40 Hz sweep and the transfer functions from the cart to the even-numbered
masses 8..18 as horizontal accelerations; it gives neither the link length nor the masses.
Frequencies in Hz scale as ``sqrt(g / l)``; with the ratios fixed they do not depend on the
masses at all. The default link length, 4.81 cm, is the one for which the large-payload
gap bounds ``sqrt(2) omega0`` .. ``sqrt(2 / mu) omega0`` fall at the paper's simulated
13.1 Hz .. 24.4 Hz: the paper's simulated range has the ratio of those bounds (1.87).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import Chain, Damping, FrequencyResponse, ParameterError

__all__ = ["ExperimentModel", "MeasuredFRF", "load_measured_frf", "length_for_lower_edge"]

PAPER_SIMULATED_HZ = (13.1, 24.5)
PAPER_MEASURED_HZ = (14.7, 26.5)


def length_for_lower_edge(f_hz: float, rho: float, g: float = 9.81) -> float:
    """Link length (m) that puts the large-payload lower gap edge ``sqrt(2) omega0`` at
    ``f_hz``: ``omega0^2 = rho g / l``."""
    w0 = 2 * np.pi * f_hz / np.sqrt(2)
    return float(rho * g / w0**2)


@dataclass(frozen=True)
class ExperimentModel:
    """The experiment's chain: 19 masses alternating heavy ``mass`` and light
    ``mu * mass``, links of ``length``, payload ``rho * mass``, modal damping ``zeta``."""

    n: int = 19
    mu: float = 1 / 3.46
    rho: float = 16.6
    mass: float = 0.1
    length: float = length_for_lower_edge(PAPER_SIMULATED_HZ[0], 16.6)
    zeta: float = 0.03
    g: float = 9.81
    masses_measured: tuple[int, ...] = (8, 10, 12, 14, 16, 18)

    def chain(self) -> Chain:
        c = Chain.from_ratios(
            self.n, mu=self.mu, rho=self.rho, mass=self.mass, length=self.length, g=self.g
        )
        return c.with_(name="experiment model")

    @property
    def damping(self) -> Damping:
        return Damping.modal(self.zeta)

    def frf(self, f_hz: ArrayLike | None = None) -> FrequencyResponse:
        """Acceleration transfer functions from the cart to the measured masses."""
        f = np.linspace(1.0, 40.0, 2000) if f_hz is None else np.asarray(f_hz, dtype=float)
        return self.chain().frequency_response(
            f,
            unit="hz",
            output="acceleration",
            masses=list(self.masses_measured),
            damping=self.damping,
        )

    def gaps_hz(self) -> dict[str, tuple[float, float]]:
        """The gap in Hz two ways, as ``(low, high)`` pairs: ``"lattice"``, the large-payload
        lattice's bounds ``sqrt(2) omega0 .. sqrt(2 / mu) omega0``, and ``"finite_chain"``,
        the undamped finite chain's poles on either side of it (rho = 16.6).

        >>> g = ExperimentModel().gaps_hz()
        >>> [round(x, 1) for x in g["lattice"]], [round(x, 1) for x in g["finite_chain"]]
        ([13.1, 24.4], [16.6, 25.8])
        """
        from .. import finite_gaps

        c = self.chain()
        fg = finite_gaps(c)
        lattice = fg.predicted[0]
        chain_gap = fg.edges[0]
        return {
            "lattice": (lattice[0] / (2 * np.pi), lattice[1] / (2 * np.pi)),
            "finite_chain": (chain_gap[0] / (2 * np.pi), chain_gap[1] / (2 * np.pi)),
        }

    def sensitivity(self, lengths: ArrayLike, masses: ArrayLike) -> dict[str, Any]:
        """Gap edges (Hz) against the link length and against the heavy mass: rows of
        ``(value, lattice low, lattice high, finite-chain low, finite-chain high)``."""
        out: dict[str, Any] = {"length": [], "mass": []}
        for key, values in (("length", lengths), ("mass", masses)):
            for val in np.atleast_1d(values):
                kw = {"length": self.length, "mass": self.mass, key: float(val)}
                g = ExperimentModel(zeta=self.zeta, **kw).gaps_hz()  # type: ignore[arg-type]
                out[key].append((float(val), *g["lattice"], *g["finite_chain"]))
        return out


@dataclass(frozen=True)
class MeasuredFRF:
    """Measured transfer-function data: frequency (Hz) and magnitude in dB, with the
    complex response when the file gave it."""

    frequency: NDArray[np.float64]
    db: NDArray[np.float64]
    response: NDArray[np.complex128] | None = None
    label: str = "measured"


def load_measured_frf(path: str | Path) -> MeasuredFRF:
    """Read measured FRF data from CSV: ``frequency_hz, magnitude`` (linear, or dB if the
    header names ``db``) or ``frequency_hz, real, imag``. A header line is optional."""
    from ..core.validate import numeric_csv

    # every cell a finite number: an empty, text or NaN cell is an error naming its line
    header, data = numeric_csv("measured", path, min_columns=2, min_rows=2)
    first = header or ""
    f = data[:, 0]
    if (f < 0).any():
        row = int(np.flatnonzero(f < 0)[0])
        raise ParameterError("measured", "frequencies >= 0", detail=f"{path}: data row {row + 1}")
    if data.shape[1] >= 3:
        resp = data[:, 1] + 1j * data[:, 2]
        if (resp == 0).any():
            raise ParameterError("measured", "non-zero responses (real, imag)", detail=str(path))
        return MeasuredFRF(f, 20 * np.log10(np.abs(resp)), resp, "measured")
    mag = data[:, 1]
    if "db" in first.lower():
        return MeasuredFRF(f, mag, None, "measured")
    if (mag <= 0).any():
        raise ParameterError("measured", "positive linear magnitudes (or a 'db' header)")
    return MeasuredFRF(f, 20 * np.log10(mag), None, "measured")
