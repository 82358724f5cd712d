"""The harmonic-balance Jacobian with the masses' horizontal harmonics eliminated (internal).

Each link's unknowns are its angle and tension (``q``, ``2N`` coefficients) and its mass's
horizontal position: the mean ``X_0`` and the harmonics ``X_h`` (``N - 1``). The horizontal
harmonics enter only their own link's force balance ``X_i'' = f_i^x`` (whose block in
``X_h`` is ``X''`` and the drag's ``D X``: the link's own, block-diagonal per harmonic) and,
through the drag, the angle and tension equations of links ``i`` and ``i + 1``; the means
only the kinematic rows ``X_i - X_{i-1} + <l sin phi_i> = 0``. So ``X_h`` is eliminated link
by link (a Schur complement ``A - B D^-1 C`` that keeps the block band, ``2N`` unknowns a
link instead of ``3N``), the reduced band is factorised (``(2/3)^3`` of the work, ``(2/3)^2``
of a solve), and ``X_h``, then ``X_0`` (a running sum), follow by substitution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ._banded import BandedLU

__all__ = ["ReducedLU", "reduce_blocks"]

Array = NDArray[np.float64]


@dataclass
class ReducedLU:
    """A factorised Jacobian through its reduction: :meth:`solve` as the full matrix's."""

    lu: BandedLU
    N: int
    width: int
    GT: Array  # (nc, n, 2N, N - 1): D_i^-1 C[i, o], transposed
    D: Array  # (n, N - 1, N - 1): each link's block of its horizontal harmonics, LU
    Dpiv: NDArray[np.int64]
    BxT: Array  # (nc, n, N - 1, 2N): B[i, o] transposed
    E0q: Array  # (n, nc, 2N): the mean rows' angle and tension coefficients
    E0x: Array  # (n, nc, N - 1): and their horizontal harmonics'

    @property
    def singular(self) -> bool:
        return self.lu.singular

    def solve(self, rhs: Array) -> Array:
        b = np.asarray(rhs, dtype=float)
        one = b.ndim == 1
        b2 = b.reshape(b.shape[0], -1)
        out = np.column_stack([self._solve1(b2[:, k]) for k in range(b2.shape[1])])
        return out[:, 0] if one else out

    def _solve1(self, r: Array) -> Array:
        from ._band_jit import back_substitute, reduce_rhs_t, small_solve

        N, w = self.N, self.width
        n = self.GT.shape[1]
        R = r.reshape(n, 3 * N)
        g = np.array(R[:, 2 * N + 1 :, None])
        small_solve(self.D, self.Dpiv, g)  # D_j^-1 r_X(j)
        g = g[:, :, 0]
        rq = np.array(R[:, : 2 * N])
        reduce_rhs_t(self.BxT, g, rq, w)
        q = self.lu.solve(rq.reshape(-1)).reshape(n, 2 * N)
        xh, x0 = back_substitute(self.GT, self.E0q, self.E0x, q, g, np.array(R[:, 2 * N]), w)
        out = np.concatenate((q, x0[:, None], xh), axis=1).reshape(-1)
        return np.asarray(out, dtype=np.float64)


def reduce_blocks(blocks: Array, width: int, N: int, band: Array | None = None
                  ) -> ReducedLU | None:  # fmt: skip
    """The reduction of the Jacobian's blocks (n, 2w + 1, 3N, 3N), factorised; None where
    the blocks lack the structure it relies on (then factorise the full band). The reduced
    band is assembled and factorised in ``band`` (n 2N, 3 kl + 1), if given: scratch, free
    again on return (the factors are packed into arrays of their own)."""
    from ._band_jit import reduce_to_band, reducible

    blocks = np.ascontiguousarray(blocks, dtype=float)
    n = blocks.shape[0]
    kl = (width + 1) * 2 * N - 1
    if band is None:
        band = np.empty((n * 2 * N, 3 * kl + 1))
    if not reducible(blocks, width, N):
        return None
    ok, D, Dpiv, singular, GT, BxT = reduce_to_band(blocks, width, N, band)
    if not ok or singular:
        return None
    X0 = 2 * N
    return ReducedLU(
        BandedLU.factor(band.T, kl, overwrite=True), N, width, GT, D, Dpiv, BxT,
        blocks[:, :, X0, :X0].copy(), blocks[:, :, X0, X0 + 1 :].copy(),
    )  # fmt: skip
