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
    ``mu * mass``, links of ``length``, payload ``rho * mass``, damped by joint friction
    and air drag.

    The paper says only "moderate damping". The defaults are physical, local dampers, which
    keep the band gap (see :class:`pendula.Damping`):

    ``joint_damping = 1e-4`` N m s/rad
        viscous friction of each pivot. With the default masses and length it gives damping
        ratios of 0.2-3 % to the modes between 8 and 35 Hz (0.9 % at the gap's lower edge,
        2.1 % at its upper edge): moderate, resonances still sharp.
    ``drag = 2e-5`` N s/m
        air on each bob: a steel ball of 0.1 kg has a radius of 1.45 cm; Stokes' term
        ``6 pi mu_air r`` is 5e-6 N s/m and the quadratic drag ``rho_air C_d A |v| / 2``
        (C_d = 0.47), linearised at 1 mm amplitude and 15 Hz (``8 / (3 pi)`` of the peak
        velocity), 1.5e-5 N s/m. It is negligible beside the joints and stated to say so.

    ``zeta > 0`` replaces both by modal damping, for comparison only: modal damping is a
    damper from every mass to the cart and fills the gap.
    """

    n: int = 19
    mu: float = 1 / 3.46
    rho: float = 16.6
    mass: float = 0.1
    length: float = length_for_lower_edge(PAPER_SIMULATED_HZ[0], 16.6)
    joint_damping: float = 1e-4
    drag: float = 2e-5
    zeta: float = 0.0
    g: float = 9.81
    masses_measured: tuple[int, ...] = (8, 10, 12, 14, 16, 18)

    def chain(self) -> Chain:
        c = Chain.from_ratios(
            self.n, mu=self.mu, rho=self.rho, mass=self.mass, length=self.length, g=self.g
        )
        return c.with_(name="experiment model")

    @property
    def damping(self) -> Damping:
        """Joint friction and air drag, or modal damping when ``zeta > 0``."""
        if self.zeta > 0:
            return Damping.modal(self.zeta)
        return Damping(joints=self.joint_damping, drag=self.drag)

    @property
    def damping_label(self) -> str:
        """The damping in words, for titles and reports."""
        if self.zeta > 0:
            return f"modal zeta = {self.zeta:g}"
        return f"joints {self.joint_damping:g} N m s/rad, drag {self.drag:g} N s/m"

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
                g = ExperimentModel(**kw).gaps_hz()  # type: ignore[arg-type]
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
