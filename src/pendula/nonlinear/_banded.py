"""Block-banded linear algebra of the harmonic balance (internal).

The Jacobian couples link ``i`` to links ``i - w .. i + w`` (``w = 1``, or 2 with joint
dampers), each coupling a dense block of ``B = 3 (2H + 1)`` unknowns. It is stored in
LAPACK's band format and factorised with partial pivoting (``dgbtrf``'s algorithm, in
:mod:`pendula.nonlinear._band_jit`): half-bandwidth
``(w + 1) B - 1``, so a factorisation costs ``O(n B ((w + 1) B)^2) = O(n H^3)`` and a solve
``O(n H^2)`` — linear in the number of links, never a dense matrix of size ``n B``.
Extra unknowns (frequency, amplitude, an unfolding parameter) and their equations border
the banded matrix and are eliminated through a few extra right-hand sides.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

__all__ = ["BandedLU", "Factors", "assemble", "bordered_solve", "band_matvec"]

Array = NDArray[np.float64]


class Factors(Protocol):
    """A factorised Jacobian: :class:`BandedLU` or the reduced one of
    :mod:`pendula.nonlinear._reduced`."""

    @property
    def singular(self) -> bool: ...

    def solve(self, rhs: Array) -> Array: ...


def assemble(blocks: Array, width: int) -> tuple[Array, int]:
    """LAPACK band storage (with the ``kl`` extra rows ``dgbtrf`` needs) of the block-banded
    matrix whose block ``(i, i + o)`` is ``blocks[i, o + width]`` (n, 2 width + 1, B, B);
    returns ``(ab, kl)`` with ``kl = ku``."""
    from ._band_jit import band_storage

    B = blocks.shape[2]
    kl = (width + 1) * B - 1
    return band_storage(np.ascontiguousarray(blocks, dtype=float), width, kl), kl


def band_matvec(ab: Array, kl: int, x: Array) -> Array:
    """``A @ x`` from the band storage of :func:`assemble` (before factorisation)."""
    P = ab.shape[1]
    y = np.zeros(P)
    for d in range(-kl, kl + 1):  # diagonal d: A[r, r + d] = ab[2 kl - d, r + d]
        row = 2 * kl - d
        if d >= 0:
            y[: P - d] += ab[row, d:] * x[d:]
        else:
            y[-d:] += ab[row, : P + d] * x[: P + d]
    return y


#: Entries of the factors below this fraction of the matrix's largest are flushed to zero:
#: they are the rounding noise (1e-17 .. 1e-40 of it) of entries that vanish in exact
#: arithmetic, and dropping them is a perturbation of the factors below their own rounding.
FLUSH = 1e-17


@dataclass
class BandedLU:
    """An LU factorisation of a banded matrix (``dgbtrf``), reusable for many solves; the
    factors are kept packed (:func:`pendula.nonlinear._band_jit.pack`), each column's
    nonzero run contiguous, so that a solve streams only what is nonzero."""

    L: Array  # L's columns below the diagonal, each from the diagonal to its last nonzero
    offL: NDArray[np.int64]  # column j's run is L[offL[j] : offL[j + 1]]
    U: Array  # U's columns above the diagonal, each from its first nonzero to the diagonal
    offU: NDArray[np.int64]
    diag: Array  # U's diagonal
    piv: NDArray[np.int64]
    singular: bool

    @classmethod
    def factor(cls, ab: Array, kl: int, overwrite: bool = False) -> BandedLU:
        """Factorise the band storage ``ab`` (in place with ``overwrite``, if it is a
        Fortran-ordered float array; else a copy; the factors are then copied out, packed:
        ``ab`` is free again on return)."""
        from ._band_jit import gbtrf, max_abs, pack

        lu = np.asfortranarray(ab, dtype=float) if overwrite else np.array(ab, order="F")
        flat = lu.reshape(-1, order="F")  # a view: lu is Fortran-ordered
        scale = max_abs(flat)
        piv, singular = gbtrf(lu, kl)
        L, offL, U, offU, diag = pack(flat, lu.shape[0], kl, FLUSH * scale)
        return cls(L, offL, U, offU, diag, piv, bool(singular))

    def solve(self, rhs: Array) -> Array:
        from ._band_jit import packed_solve

        b = np.asarray(rhs, dtype=float)
        one = b.ndim == 1
        bt = np.array(b.reshape(b.shape[0], -1).T, order="C")  # (k, P): each contiguous
        packed_solve(self.L, self.offL, self.U, self.offU, self.diag, self.piv, bt)
        return bt[0] if one else np.ascontiguousarray(bt.T)


def bordered_solve(
    lu: Factors, C: Array, Bt: Array, D: Array, f: Array, g: Array
) -> tuple[Array, Array]:
    """Solve ``[[A, C], [Bt, D]] [x, y] = [f, g]`` by block elimination with ``A``
    factorised in ``lu`` (``C`` is (P, k), ``Bt`` (k, P), ``D`` (k, k))."""
    k = D.shape[0]
    if k == 0:
        return lu.solve(f), np.zeros(0)
    sol = lu.solve(np.column_stack((f, C)))
    x0, Y = sol[:, 0], sol[:, 1:]
    schur = D - Bt @ Y
    y = np.asarray(np.linalg.solve(schur, g - Bt @ x0), dtype=float)
    return x0 - Y @ y, y
