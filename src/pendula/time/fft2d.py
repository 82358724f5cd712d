"""Dispersion from simulation: the spatiotemporal 2D FFT of a chain's transient response
(the paper's Figures 2c, 3e and 4e).

A long chain is driven by a broadband pulse of the cart; the response of one sublattice
(every ``p``-th mass, ``p`` the cell's period) is windowed, zero-padded and transformed in
time and cell index. ``|U(beta, Omega)|`` concentrates on the branches of the equivalent
lattice; the figure of merit is the fraction of the spectral energy at positive ``Omega``
lying within ``+- delta`` (in Omega) of an analytic branch at the same ``beta``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core.errors import ParameterError
from ..core.results import Result
from ..lattice.bands import bloch_frequencies
from .excitations import Pulse

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain
    from .simulate import Simulation

__all__ = ["SpectralDispersion", "spectral_dispersion", "simulate_for_dispersion"]

Array = NDArray[np.float64]


@dataclass(frozen=True, repr=False)
class SpectralDispersion(Result):
    """``|U(beta, Omega)|`` on a grid: ``beta`` (rad per cell, 0..pi), ``Omega`` (>= 0),
    ``magnitude`` of shape (len(Omega), len(beta)) (frequency first), with the analytic
    branches of the equivalent lattice (``branches``: (len(beta), p), in Omega)."""

    beta: Array
    Omega: Array
    magnitude: Array
    branches: Array
    omega0: float

    def figure_of_merit(self, delta: float = 0.1, omega_max: float | None = None) -> float:
        """Fraction of spectral energy (``|U|^2``, ``0 < Omega <= omega_max``) within
        ``+- delta`` of a branch at the same ``beta``."""
        if delta <= 0:
            raise ParameterError("delta", "> 0", delta)
        top = float(np.nanmax(self.branches)) * 1.25 if omega_max is None else omega_max
        sel = (self.Omega > 0) & (self.Omega <= top)
        E = self.magnitude[sel] ** 2
        dist = np.min(np.abs(self.Omega[sel, None, None] - self.branches[None, :, :]), axis=2)
        return float(E[dist <= delta].sum() / E.sum())

    def to_xarray(self) -> Any:
        import xarray as xr

        return xr.Dataset(
            {
                "magnitude": (("Omega", "beta"), self.magnitude, {"long_name": "|U(beta, Omega)|"}),
                "branch": (("beta", "branch_index"), self.branches, {"units": "1"}),
            },
            coords={"Omega": self.Omega, "beta": ("beta", self.beta, {"units": "rad/cell"})},
            attrs={"omega0": self.omega0},
        )

    def plot(self, ax: Any = None, *, omega_max: float | None = None, levels: int = 8) -> Any:
        """Contours of ``|U|`` (dB) with the analytic branches dashed."""
        from ..plotting.fft2d import plot_spectral

        return plot_spectral(self, ax=ax, omega_max=omega_max, levels=levels)


def simulate_for_dispersion(
    chain: Chain,
    periods: float = 150.0,
    samples_per_period: int = 24,
    amplitude: float = 1e-3,
    pulse_peak: float = 0.8,
) -> Simulation:
    """The transient response to a broadband pulse, sampled finely enough for the lattice's
    top branch and long enough to resolve it (``periods`` periods of ``omega0``)."""
    lat = chain.equivalent_lattice()
    top = float(bloch_frequencies(lat, np.array([0.0, np.pi])).max())
    dt = 2 * np.pi / (top * samples_per_period)
    t_end = periods * 2 * np.pi / chain.omega0
    t = np.arange(int(np.ceil(t_end / dt)) + 1) * dt
    pulse = Pulse(f_peak=pulse_peak * top / (2 * np.pi), amplitude=amplitude)
    # a phase error of 0.05 rad over the run shifts a spectral line by < 1 % of the FFT's
    # frequency bin: far below what the 2D transform resolves
    return chain.simulate(t, pulse, phase_error=0.05)


def spectral_dispersion(
    chain: Chain,
    sim: Simulation | None = None,
    field: str = "angle",
    time_window: str = "hann",
    space_window: str = "none",
    pad_time: int = 2,
    pad_space: int = 8,
    skip: float = 0.0,
) -> SpectralDispersion:
    """The 2D FFT dispersion of ``chain`` from a simulation (run here if not given).

    Parameters
    ----------
    field : {"angle", "offset", "position"}
        Which response to transform.
    time_window, space_window : {"hann", "none"}
    pad_time, pad_space : int
        Zero-padding factors.
    skip : float
        Fraction of the record at its start left out (the forcing pulse itself).
    """
    if sim is None:
        sim = simulate_for_dispersion(chain)
    data = {"angle": sim.angles, "offset": sim.offsets, "position": sim.positions}.get(field)
    if data is None:
        raise ParameterError("field", "one of 'angle', 'offset', 'position'", field)
    for name, w in (("time_window", time_window), ("space_window", space_window)):
        if w not in ("hann", "none"):
            raise ParameterError(name, "'hann' or 'none'", w)
    lat = chain.equivalent_lattice()
    p = lat.period
    start = int(skip * sim.t.size)
    u = data[start:, ::p]  # one sublattice: one sample per cell
    nt, nc = u.shape
    if nc < 4:
        raise ParameterError("chain", f"at least 4 cells for a spatial FFT (got {nc})", chain.n)
    u = u - u.mean(axis=0)
    if time_window == "hann":
        u = u * np.hanning(nt)[:, None]
    if space_window == "hann":
        u = u * np.hanning(nc)[None, :]
    NT, NC = pad_time * nt, pad_space * nc
    U = np.fft.fft2(u, s=(NT, NC))
    dt = float(sim.t[1] - sim.t[0])
    Om = np.fft.fftfreq(NT, dt) * 2 * np.pi / chain.omega0
    beta = np.fft.fftfreq(NC, 1.0) * 2 * np.pi
    pos_w = Om >= 0
    U = np.abs(U[pos_w])
    Om = Om[pos_w]
    # fold +-beta (waves travel both ways after reflections)
    order = np.argsort(beta)
    beta_s = beta[order]
    U = U[:, order]
    keep = beta_s >= 0
    b_pos = beta_s[keep]
    folded = U[:, keep].copy()
    for j, b in enumerate(b_pos):
        if 0 < b < np.pi:
            k = int(np.argmin(np.abs(beta_s + b)))
            folded[:, j] = np.sqrt(folded[:, j] ** 2 + U[:, k] ** 2)
    branches = bloch_frequencies(lat, b_pos) / chain.omega0
    return SpectralDispersion(
        np.asarray(b_pos, dtype=float),
        np.asarray(Om, dtype=float),
        np.asarray(folded, dtype=float),
        branches,
        chain.omega0,
    )
