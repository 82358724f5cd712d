"""Residual sway after a move, from the chain's exact modes (a sum over modes).

In the beaded-string form ``m u'' + K_u u = m 1 x''`` the modal coordinates of the
mass-normalised shapes ``U_k`` obey ``q_k'' + omega_k^2 q_k = Gamma_k x''`` with
``Gamma_k = U_k^T m 1``. Once the cart's acceleration has ended (at ``t_b``)

    q_k(t) = Gamma_k / omega_k  Im[exp(i omega_k t) F(i omega_k)],

``F`` the Laplace transform of the cart's acceleration
(:func:`~pendula.motion.shaped.acceleration_transform`), and the offset of mass ``j`` from
the cart is ``u_j = sum_k U_kj q_k``. After a step ``a`` in acceleration mode ``k`` leaves
the payload an oscillation of amplitude ``|Gamma_k U_kn| a / omega_k^2``: its share of
the sum is the mode's *participation* in the payload's residual sway.

>>> from pendula import Chain
>>> p = participation(Chain.uniform(3, mass=5.0, length=2.0, payload=100.0))
>>> [round(float(s), 4) for s in p.share]
[0.9996, 0.0003, 0.0]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ..core.results import Result
from ..time._excitation import Excitation
from .shaped import acceleration_transform, support

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain
    from ..spectrum.modes import Modes

__all__ = ["Participation", "participation", "ResidualSway", "residual_sway", "default_k"]

Array = NDArray[np.float64]


def default_k(n: int) -> int:
    """Modes used by default: all of a chain up to 200 links, else the 40 lowest."""
    return n if n <= 200 else 40


def _modes(chain: Chain, k: int | None) -> Modes:
    kk = default_k(chain.n) if k is None else v.positive_int("k", k)
    return chain.modes(k=min(kk, chain.n), shapes=True)


@dataclass(frozen=True, repr=False)
class Participation(Result):
    """Each mode's part in the payload's residual sway after a step in cart acceleration.

    Attributes
    ----------
    omega : ndarray
        Natural frequencies, rad/s.
    gamma : ndarray
        Modal participation factors ``Gamma_k = U_k^T m 1`` (kg^1/2).
    residues : ndarray
        ``Gamma_k U_kn``: the payload offset's transfer function from the cart's
        acceleration is ``sum_k residues_k / (s^2 + omega_k^2)``.
    share : ndarray
        ``|residues_k| / omega_k^2`` over its sum.
    """

    omega: Array
    gamma: Array
    residues: Array
    share: Array

    def __repr__(self) -> str:
        top = ", ".join(f"{s:.3g}" for s in self.share[:5])
        return f"Participation({self.omega.size} modes, share [{top}{', ...' * (len(self) > 5)}])"

    def __len__(self) -> int:
        return int(self.omega.size)

    def selected(self, threshold: float = 0.01) -> NDArray[np.int64]:
        """Indices of the modes whose share exceeds ``threshold``."""
        return np.flatnonzero(self.share > threshold)

    def to_xarray(self) -> Any:
        import xarray as xr

        return xr.Dataset(
            {
                "omega": ("mode", self.omega, {"units": "rad/s"}),
                "gamma": ("mode", self.gamma),
                "residue": ("mode", self.residues),
                "share": ("mode", self.share, {"units": "1"}),
            },
            coords={"mode": np.arange(self.omega.size)},
        )


def _forced_masses(chain: Chain) -> NDArray[np.float64]:
    """The masses the cart's acceleration drives, ``M 1`` in the offsets: the bobs (with the
    payload) for point masses, the node masses ``b`` of :mod:`pendula.model.rigid` for
    rigid-body links."""
    return chain.linear().rigid.b if chain.is_rigid else chain.point_masses


def participation(chain: Chain, k: int | None = None) -> Participation:
    """The modes' shares of the payload's residual sway (``k`` lowest modes; default all
    up to 200 links, else 40). O(n) per mode."""
    md = _modes(chain, k)
    assert md.offsets is not None
    gamma = md.offsets @ _forced_masses(chain)
    res = gamma * md.offsets[:, -1]
    w = np.asarray(md.omega, dtype=float)
    weight = np.abs(res) / w**2
    return Participation(omega=w, gamma=gamma, residues=res, share=weight / weight.sum())


@dataclass(frozen=True, repr=False)
class ResidualSway(Result):
    """Residual sway of the masses after a move (undamped exact linear model).

    Attributes
    ----------
    omega : ndarray, shape (k,)
        Natural frequencies used, rad/s.
    amplitudes : ndarray, shape (k, len(masses))
        Amplitude of each mode in each mass's offset from the cart, m.
    peak : ndarray, shape (len(masses),)
        Largest ``|u_j|`` over ``window`` s after the move, m.
    masses : ndarray of int
        The masses (1-based; the payload is ``n``).
    end : float
        End of the cart's acceleration, s.
    """

    omega: Array
    amplitudes: Array
    peak: Array
    masses: NDArray[np.int64]
    end: float
    window: float

    @property
    def payload(self) -> float:
        """Peak residual offset of the last mass (the payload), m."""
        return float(self.peak[-1])

    def __repr__(self) -> str:
        return f"ResidualSway(payload {self.payload:.4g} m after t = {self.end:.4g} s)"

    def to_xarray(self) -> Any:
        import xarray as xr

        return xr.Dataset(
            {
                "amplitude": (("mode", "mass"), self.amplitudes, {"units": "m"}),
                "peak": ("mass", self.peak, {"units": "m"}),
                "omega": ("mode", self.omega, {"units": "rad/s"}),
            },
            coords={"mass": self.masses, "mode": np.arange(self.omega.size)},
            attrs={"end_s": self.end, "window_s": self.window},
        )


def residual_sway(
    chain: Chain,
    excitation: Excitation,
    masses: Any = "all",
    k: int | None = None,
    window: float | None = None,
    num: int = 4000,
    modes: Modes | None = None,
) -> ResidualSway:
    """Residual sway after ``excitation`` (a finite move) from the sum over modes.

    ``masses``: "all", "payload" or 1-based indices; ``k`` modes (default all up to 200
    links, else 40); ``window``: how long after the move the peak is sought (default two
    periods of the lowest mode), on ``num`` points. Cost ``O(k n)`` for the shapes plus
    ``O(k num)`` per mass."""
    md = modes if modes is not None else _modes(chain, k)
    if md.offsets is None:
        raise ParameterError("modes", "modes with shapes (chain.modes(shapes=True))")
    n = chain.n
    if isinstance(masses, str) and masses in ("all", "payload"):
        ids = np.arange(1, n + 1) if masses == "all" else np.array([n])
    else:
        ids = np.atleast_1d(np.asarray(masses, dtype=int))
        if ids.ndim != 1 or ids.size == 0 or ids.min() < 1 or ids.max() > n:
            raise ParameterError("masses", f"'all', 'payload' or indices 1..{n}", masses)
    w = np.asarray(md.omega, dtype=float)
    _, end = support(excitation)
    gamma = md.offsets @ _forced_masses(chain)
    f = acceleration_transform(excitation, 1j * w)
    z = gamma * f / w  # q_k(t) = Im(z_k exp(i w_k t))
    shapes = md.offsets[:, ids - 1]
    amps = np.abs(z)[:, None] * np.abs(shapes)
    win = 4 * np.pi / w[0] if window is None else v.positive_scalar("window", window)
    tt = end + np.linspace(0.0, win, v.positive_int("num", num, minimum=2))
    q = np.imag(z[:, None] * np.exp(1j * np.multiply.outer(w, tt)))  # (k, nt)
    u = shapes.T @ q  # (masses, nt)
    peak = np.abs(u).max(axis=1)
    return ResidualSway(omega=w, amplitudes=amps, peak=peak, masses=ids, end=end, window=win)
