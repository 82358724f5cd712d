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
from ..plotting.exaggeration import marker_areas, resolve_scale
from ..time.excitations import ToneBurst
from ..time.simulation import Simulation

__all__ = ["Deflection", "deflection", "Animation", "burst_animation", "MAX_ANIMATED"]

#: Longest chain animated (a simulation is O(n) per step but needs many steps).
MAX_ANIMATED = 2000


def _drawn(n: int, max_points: int) -> NDArray[np.int64]:
    """Indices (0-based) of the masses drawn: all, or ``max_points`` spread evenly."""
    if n <= max_points:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, max_points).round().astype(np.int64))


def _marker_sizes(chain: Chain, idx: NDArray[np.int64]) -> NDArray[np.float64]:
    """Bokeh marker sizes (diameters, screen units) of the cart (as large as the heaviest
    mass) and the drawn masses, their areas proportional to the masses."""
    m = np.asarray(chain.point_masses, dtype=float)
    areas = marker_areas(np.concatenate(([m.max()], m[idx])))
    return np.asarray(np.sqrt(areas) * 1.2, dtype=float)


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
    sizes: NDArray[np.float64] | None = None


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
    return Deflection(float(frequency), unit, x, y, scale, payload_db, _marker_sizes(chain, idx))


@dataclass(frozen=True)
class Animation:
    """Precomputed frames of the chain under a tone burst.

    ``x[k]``, ``y[k]`` are the cart's and the drawn masses' drawn positions (m) at time
    ``t[k]``: the horizontal displacements from the hanging chain multiplied by ``scale``
    (see :func:`pendula.plotting.exaggeration.auto_scale`; 1 = true scale); ``cart`` and
    ``payload`` are the cart's and the payload's true horizontal positions at every frame.
    ``sizes`` are the drawn masses' marker sizes (diameters, screen units; the cart's first),
    their areas proportional to the masses.
    """

    t: NDArray[np.float64]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    cart: NDArray[np.float64]
    payload: NDArray[np.float64]
    frequency_hz: float
    nonlinear: bool
    scale: float = 1.0
    sizes: NDArray[np.float64] | None = None


def _every(sim: Simulation, step: int) -> Simulation:
    """The simulation at every ``step``-th sample."""
    from dataclasses import fields, replace

    cut = {
        f.name: getattr(sim, f.name)[::step]
        for f in fields(sim)
        if f.name in ("t", "angles", "angular_velocities") or f.name.startswith("cart_")
    }
    return replace(sim, **cut)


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
    scale: float | str | None = "auto",
) -> Animation:
    """Simulate ``chain`` under a tone burst of ``cycles`` cycles at ``frequency`` and keep
    ``frames`` frames: the burst and then as long again as the slowest mode's period
    (at most 30 bursts). ``scale`` multiplies the displacements (``"auto"``: the largest
    a tenth of the chain's length; 1 = true scale).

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
    # at least 12 frames a period of the burst (fewer alias it into a still chain), so a
    # fast burst's window is shorter, but the burst and as long again at least (fewer
    # frames a period when ``frames`` cannot cover that)
    t_end = min(t_end, max((int(frames) - 1) / (12 * f_hz), 2 * duration))
    # integrated on a grid of at least 24 steps a period, the frames taken from it
    sub = max(1, int(np.ceil(t_end / (int(frames) - 1) * 24 * f_hz)))
    fine = np.linspace(0.0, t_end, (int(frames) - 1) * sub + 1)
    sim = chain.simulate(fine, burst, nonlinear=nonlinear, damping=damping)
    sim = _every(sim, sub)
    t = sim.t
    idx = _drawn(chain.n, max_points)
    pos, hgt = sim.positions, sim.heights
    x = np.concatenate((sim.cart_position[:, None], pos[:, idx]), axis=1)
    y = np.concatenate((np.zeros((t.size, 1)), hgt[:, idx]), axis=1)
    factor = resolve_scale(scale, float(np.max(np.abs(x))), float(np.sum(chain.lengths)))
    sizes = _marker_sizes(chain, idx)
    return Animation(
        t, factor * x, y, sim.cart_position, pos[:, -1], f_hz, bool(nonlinear), factor, sizes
    )
