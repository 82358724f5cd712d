"""Shapers designed from a chain's modes, and their robustness to the payload.

>>> from pendula import Chain
>>> from pendula.motion import Shaper
>>> s = Shaper.for_chain(Chain.uniform(3, mass=5.0, length=2.0, payload=100.0), kind="zv")
>>> s.kind, s.times.size        # only the first mode carries more than 1 % of the sway
('zv', 2)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ..core.results import Result
from ..time._excitation import Excitation
from .residual import participation, residual_sway

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain
    from ..model.damping import Damping
    from .shapers import Shaper

__all__ = [
    "shaper_for_chain",
    "select_modes",
    "mode_poles",
    "PayloadSensitivity",
    "payload_sensitivity",
]

Array = NDArray[np.float64]


def mode_poles(
    chain: Chain, index: ArrayLike, damping: Damping | None = None
) -> tuple[Array, Array]:
    """``(omega_n, zeta)`` of the modes ``index`` (0 = lowest): undamped frequencies, or
    with ``damping`` the damped poles ``p`` of :func:`pendula.pole_zero_map`
    (``omega_n = |p|``, ``zeta = -Re p / |p|``), each matched to its undamped mode."""
    idx = np.atleast_1d(np.asarray(index, dtype=int))
    if idx.size == 0 or idx.min() < 0 or idx.max() >= chain.n:
        raise ParameterError("modes", f"mode indices 0..{chain.n - 1}", index)
    w = np.asarray(chain.modes(k=int(idx.max()) + 1).omega, dtype=float)[idx]
    if damping is None:
        return w, np.zeros_like(w)
    from ..frequency.poles import pole_zero_map

    p = pole_zero_map(chain, damping, with_equivalent=False, zeros=False).poles
    p = p[(p.imag > 0) & (np.abs(p) > 0)]
    p = p[np.argsort(p.imag)]
    if p.size < idx.max() + 1:
        raise ParameterError("damping", "a damping that leaves every chosen mode underdamped")
    pp = p[idx]
    wn = np.abs(pp)
    return wn, -pp.real / wn


def _not_indices(value: Any) -> bool:
    """Anything but integers (no bools, text, fractions) as mode indices."""
    try:
        a = np.asarray(value)
    except (TypeError, ValueError):
        return True
    if a.dtype.kind in "iu":
        return a.ndim > 1
    if a.dtype.kind == "O" and a.ndim <= 1:
        return not all(
            isinstance(x, int | np.integer) and not isinstance(x, bool) for x in a.ravel()
        )
    return True


def select_modes(
    chain: Chain, modes: Any, threshold: float, excitation: Excitation | None = None
) -> NDArray[np.int64]:
    """The modes to cancel: ``modes`` as given, or those with more than ``threshold`` of
    the payload's residual sway after a step (or after ``excitation``)."""
    thr = v.positive_scalar("threshold", threshold)
    if modes is not None:
        allowed = f"mode indices 0..{chain.n - 1} (integers)"
        raw = list(modes) if isinstance(modes, range) else modes
        if isinstance(raw, str | bytes) or _not_indices(raw):
            raise ParameterError("modes", allowed, modes)
        idx = np.unique(np.atleast_1d(np.asarray(raw, dtype=np.int64)))
        if idx.size == 0 or idx.min() < 0 or idx.max() >= chain.n:
            raise ParameterError("modes", allowed, modes)
        return idx
    if excitation is None:
        return participation(chain).selected(thr)
    amp = residual_sway(chain, excitation, "payload").amplitudes[:, 0]
    return np.flatnonzero(amp > thr * amp.sum())


def shaper_for_chain(
    cls: type[Shaper],
    chain: Chain,
    kind: str,
    modes: Any,
    damping: Damping | None,
    threshold: float,
    tolerance: float,
    excitation: Excitation | None = None,
    simultaneous: bool = False,
) -> Shaper:
    """See :meth:`pendula.motion.Shaper.for_chain`."""
    idx = select_modes(chain, modes, threshold, excitation)
    wn, zeta = mode_poles(chain, idx, damping)
    if simultaneous:
        if kind not in ("zv", "zvd", "zvdd"):
            raise ParameterError("kind", "zv, zvd or zvdd (with simultaneous=True)", kind)
        return cls.simultaneous(wn, zeta, derivatives=len(kind) - 2)
    from .shapers import check_impulses

    singles = [
        cls.single(kind, float(w), float(z), tolerance) for w, z in zip(wn, zeta, strict=True)
    ]
    # coincident impulses merge, so the product of the sizes bounds the convolution's
    check_impulses(float(np.prod([float(s.times.size) for s in singles])), "modes")
    out = None
    for s in singles:
        out = s if out is None else out.convolve(s)
    assert out is not None
    if idx.size > 1:
        object.__setattr__(out, "kind", f"{kind} x {idx.size} modes")
    return out


@dataclass(frozen=True, repr=False)
class PayloadSensitivity(Result):
    """Residual payload sway of a shaped move against the payload mass (the shaper fixed,
    the chain's modes recomputed for each payload), as a fraction of the unshaped move's.

    Attributes
    ----------
    payloads : ndarray
        Payload masses, kg.
    shaped, unshaped : ndarray
        Peak residual payload offsets, m.
    """

    payloads: Array
    shaped: Array
    unshaped: Array

    @property
    def ratio(self) -> Array:
        """``shaped / unshaped``."""
        return np.asarray(self.shaped / np.maximum(self.unshaped, 1e-300), dtype=float)

    def __repr__(self) -> str:
        return (
            f"PayloadSensitivity({self.payloads[0]:g}..{self.payloads[-1]:g} kg, "
            f"worst {100 * self.ratio.max():.3g} %)"
        )

    def to_xarray(self) -> Any:
        import xarray as xr

        return xr.Dataset(
            {
                "shaped": ("payload", self.shaped, {"units": "m"}),
                "unshaped": ("payload", self.unshaped, {"units": "m"}),
                "ratio": ("payload", self.ratio, {"units": "1"}),
            },
            coords={"payload": ("payload", self.payloads, {"units": "kg"})},
        )

    def plot(self, ax: Any = None) -> Any:
        from ..plotting.motion import plot_payload_sensitivity

        return plot_payload_sensitivity(self, ax=ax)


def payload_sensitivity(
    chain: Chain, shaped: Excitation, base: Excitation, payloads: ArrayLike
) -> PayloadSensitivity:
    """Residual payload sway of ``shaped`` and of ``base`` for each payload in
    ``payloads`` (kg)."""
    pl = v.finite_array("payloads", payloads)
    if pl.ndim != 1 or pl.size == 0 or np.any(pl < 0):
        raise ParameterError("payloads", "a 1-D array of payload masses >= 0 (kg)", payloads)
    sh, un = np.empty(pl.size), np.empty(pl.size)
    for i, m in enumerate(pl):
        c = chain.with_(payload=float(m))
        md = c.modes(k=min(c.n, 200), shapes=True)
        sh[i] = residual_sway(c, shaped, "payload", modes=md).payload
        un[i] = residual_sway(c, base, "payload", modes=md).payload
    return PayloadSensitivity(payloads=pl, shaped=sh, unshaped=un)
