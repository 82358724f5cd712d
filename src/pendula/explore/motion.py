"""The chain's shapes the explorer draws: the steady-state deflection at one frequency and
the frames of a tone-burst animation (linear or nonlinear).

Both come from pendula's public API (:func:`pendula.steady_state`, :meth:`Chain.simulate`
with a :class:`~pendula.ToneBurst`); long chains are drawn with at most ``max_points``
masses (the payload always among them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..core.errors import ParameterError
from ..core.units import to_rad_s
from ..frequency.fields import steady_state
from ..model.chain import Chain
from ..model.damping import Damping
from ..time.excitations import ToneBurst

__all__ = ["Deflection", "deflection", "Animation", "burst_animation", "MAX_ANIMATED"]

#: Longest chain animated (a simulation is O(n) per step but needs many steps).
MAX_ANIMATED = 2000


def _drawn(n: int, max_points: int) -> NDArray[np.int64]:
    """Indices (0-based) of the masses drawn: all, or ``max_points`` spread evenly."""
    if n <= max_points:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, max_points).round().astype(np.int64))


@dataclass(frozen=True)
class Deflection:
    """The steady-state deflected chain at ``frequency`` (in ``unit``), drawn at phase 0.

    ``x`` (cart first, then the drawn masses) is the real part of each absolute horizontal
    position per unit cart displacement, divided by ``scale`` (the largest amplitude, at
    least the cart's) so that it lies in [-1, 1]; ``y`` the height below the cart, m.
    ``payload_db`` is the payload's amplitude per the cart's, dB.
    """

    frequency: float
    unit: str
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    scale: float
    payload_db: float


def deflection(
    chain: Chain,
    frequency: float,
    unit: str = "Omega",
    damping: Damping | None = None,
    max_points: int = 2000,
) -> Deflection:
    """The steady-state deflection of ``chain`` driven at ``frequency``.

    >>> from pendula import Chain
    >>> d = deflection(Chain.from_ratios(15, mu=0.25, rho=1e3), 2.2)
    >>> float(d.x[0]), d.payload_db < -60          # the cart moves; in the gap the payload does not
    (1.0, True)
    """
    if not (np.isfinite(frequency) and frequency > 0):
        raise ParameterError("picked frequency", "> 0 and finite", frequency)
    ss = steady_state(chain, float(frequency), unit=unit, damping=damping)
    idx = _drawn(chain.n, max_points)
    pos = np.asarray(ss.positions)
    scale = float(max(1.0, np.max(np.abs(pos))))
    heights = -np.cumsum(chain.lengths)
    x = np.concatenate(([1.0], pos[idx].real)) / scale
    y = np.concatenate(([0.0], heights[idx]))
    with np.errstate(divide="ignore"):
        payload_db = float(20 * np.log10(abs(pos[-1])))
    return Deflection(float(frequency), unit, x, y, scale, payload_db)


@dataclass(frozen=True)
class Animation:
    """Precomputed frames of the chain under a tone burst.

    ``x[k]``, ``y[k]`` are the cart's and the drawn masses' absolute positions (m) at time
    ``t[k]``; ``payload`` is the payload's horizontal position at every frame.
    """

    t: NDArray[np.float64]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    cart: NDArray[np.float64]
    payload: NDArray[np.float64]
    frequency_hz: float
    nonlinear: bool


def burst_animation(
    chain: Chain,
    frequency: float,
    unit: str = "Omega",
    damping: Damping | None = None,
    cycles: int = 5,
    amplitude: float = 0.01,
    nonlinear: bool = False,
    frames: int = 150,
    max_points: int = 400,
) -> Animation:
    """Simulate ``chain`` under a tone burst of ``cycles`` cycles at ``frequency`` and keep
    ``frames`` frames: the burst and then as long again as the slowest mode's period
    (at most 30 bursts).

    >>> from pendula import Chain
    >>> a = burst_animation(Chain.from_ratios(6, mu=0.25, rho=100.0), 2.2, frames=20)
    >>> a.x.shape, float(a.cart[0])
    ((20, 7), 0.0)
    """
    if chain.n > MAX_ANIMATED:
        raise ParameterError("n", f"<= {MAX_ANIMATED} links for the animation", chain.n)
    if not (np.isfinite(frequency) and frequency > 0):
        raise ParameterError("burst frequency", "> 0 and finite", frequency)
    f_hz = float(to_rad_s(float(frequency), unit, chain.omega0)) / (2 * np.pi)
    burst = ToneBurst(f0=f_hz, cycles=int(cycles), amplitude=float(amplitude))
    duration = int(cycles) / f_hz
    slowest = 2 * np.pi / float(chain.modes(k=1).omega[0])
    t_end = min(duration + max(duration, 1.5 * slowest), 30 * duration)
    t = np.linspace(0.0, t_end, int(frames))
    sim = chain.simulate(t, burst, nonlinear=nonlinear, damping=damping)
    idx = _drawn(chain.n, max_points)
    pos, hgt = sim.positions, sim.heights
    x = np.concatenate((sim.cart_position[:, None], pos[:, idx]), axis=1)
    y = np.concatenate((np.zeros((t.size, 1)), hgt[:, idx]), axis=1)
    return Animation(t, x, y, sim.cart_position, pos[:, -1], f_hz, bool(nonlinear))
