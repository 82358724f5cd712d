"""Steady-state fields: the amplitude of every mass at one driving frequency.

Inside a pass band the field is a wave through the chain; inside a gap it dies before the
payload (the paper's panels 3d and 4d). One tridiagonal solve, O(n).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core.results import Result
from ..core.units import check_unit, to_rad_s
from ..model.damping import Damping, as_damping
from .frf import _responses

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["SteadyState", "steady_state"]


@dataclass(frozen=True, repr=False)
class SteadyState(Result):
    """Complex amplitudes of every mass per metre of cart displacement at ``omega``.

    Attributes
    ----------
    angles : ndarray (n,)
        ``phi_i`` per cart displacement, rad/m.
    offsets : ndarray (n,)
        ``u_i`` per cart displacement, m/m.
    positions : ndarray (n,)
        Absolute horizontal amplitude ``X_i`` per cart displacement, m/m.
    """

    frequency: float
    unit: str
    omega: float
    omega0: float
    angles: NDArray[np.complex128]
    offsets: NDArray[np.complex128]
    positions: NDArray[np.complex128]
    lengths: NDArray[np.float64]

    @property
    def payload_ratio(self) -> float:
        """``|X_n / x|``: the payload's amplitude over the cart's."""
        return float(np.abs(self.positions[-1]))

    def decay_per_mass(self, start: int = 0, stop: int | None = None) -> float:
        """Mean decay rate of ``|X_i|`` per mass (nepers) over masses ``start..stop``
        (0-based), by a least-squares fit of ``log|X_i|``."""
        y = np.log(np.abs(self.positions[start:stop]))
        x = np.arange(y.size)
        return float(-np.polyfit(x, y, 1)[0])

    def __repr__(self) -> str:
        return f"SteadyState({self.frequency:.4g} {self.unit}, |X_n/x| = {self.payload_ratio:.3g})"

    def to_xarray(self) -> Any:
        import xarray as xr

        mass = np.arange(1, self.angles.size + 1)
        return xr.Dataset(
            {
                "angle": ("mass", self.angles, {"units": "rad/m"}),
                "offset": ("mass", self.offsets, {"units": "m/m"}),
                "position": ("mass", self.positions, {"units": "m/m"}),
                "depth": ("mass", np.cumsum(self.lengths), {"units": "m"}),
            },
            coords={"mass": mass},
            attrs={"frequency": self.frequency, "frequency_unit": self.unit, "omega": self.omega},
        )

    def plot(self, ax: Any = None, *, scale: float | None = None, **kwargs: Any) -> Any:
        """Draw the chain's deflected shape (an in-phase snapshot). Returns the figure."""
        from ..plotting.fields import plot_field

        return plot_field(self, ax=ax, scale=scale, **kwargs)


def steady_state(
    chain: Chain,
    frequency: float,
    unit: str = "rad/s",
    damping: Damping | None = None,
    equivalent: bool = False,
) -> SteadyState:
    """The steady-state field of ``chain`` driven harmonically at ``frequency``.

    Every amplitude (angle, offset, absolute position) comes from the exact string
    elimination of :mod:`pendula.frequency.response`: accurate at any depth in a gap, with
    any damping (joints, drag, Rayleigh, modal).

    Examples
    --------
    >>> from pendula import Chain
    >>> from pendula.frequency.fields import steady_state
    >>> c = Chain.from_ratios(15, mu=0.25, rho=1e3)
    >>> steady_state(c, 2.2, unit="Omega").payload_ratio < 1e-3   # in the gap
    True
    """
    unit = check_unit(unit)
    w = float(to_rad_s(float(frequency), unit, chain.omega0))
    idx = np.arange(chain.n)
    keys = ("angle_x", "offset_x", "position_x")
    out = _responses(chain, np.array([w]), idx, as_damping(damping), equivalent, None, keys)
    return SteadyState(
        frequency=float(frequency),
        unit=unit,
        omega=w,
        omega0=chain.omega0,
        angles=out["angle_x"][0],
        offsets=out["offset_x"][0],
        positions=out["position_x"][0],
        lengths=chain.lengths,
    )
