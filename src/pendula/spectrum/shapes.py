"""Mode shapes of a beaded string from its factored form, to the accuracy its eigenvalues
have (internal).

The string's mass-weighted offsets ``y = m^1/2 u`` are the eigenvectors of
``B^T B = m^-1/2 K_u m^-1/2``, ``B = k^1/2 Delta m^-1/2`` lower bidiagonal. ``B^T B`` is
``U U^T`` with ``U = B^T`` upper bidiagonal, i.e. read from the bottom up it is a factored
``L' D' L'^T`` with

    D'_i = k_i / m_i,   l'_i = -sqrt(m_i / m_{i-1})   (i = n .. 1, bottom first),

a relatively robust representation: its entries determine every eigenvalue and every
eigenvector (to within its relative gap) to high relative accuracy, however wide the
spectrum. Each vector comes from the twisted factorisation of ``L' D' L'^T - lambda I`` at
the eigenvalue found by :func:`~pendula.spectrum.eigvals.ldl_eigenvalues` (O(n) per vector;
Dhillon & Parlett 2004). Eigenvalues closer than ``CLUSTER_GAP`` (relative) form a cluster,
whose vectors follow from shifted inverse iteration made orthogonal within the cluster
(O(c^2 n) for c vectors); a large cluster at the top of the spectrum (the dense upper end of
a long chain, where relative and absolute gaps agree) is left to LAPACK's MRRR (``dstemr``)
on the tridiagonal, which is as accurate there and orthogonal by construction.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import eigh_tridiagonal

__all__ = ["string_shapes", "CLUSTER_GAP"]

#: Relative gap below which neighbouring eigenvalues are treated as one cluster.
CLUSTER_GAP = 1e-3
_BIG_CLUSTER = 48  # from this size, a cluster near the top of the spectrum goes to LAPACK
_TOP = 1e-2  # ... "near the top": lambda >= _TOP * lambda_max


@cache
def _compiled() -> Any:
    from . import _vectors_jit

    return _vectors_jit


def string_shapes(
    masses: NDArray[np.float64],
    springs: NDArray[np.float64],
    lam: NDArray[np.float64],
    index: NDArray[np.int64],
    tridiagonal: Any = None,
) -> NDArray[np.float64]:
    """Orthonormal ``y = m^1/2 u`` (rows) of the string with bead ``masses`` and
    ``springs`` (``k_1`` to the cart first) at its eigenvalues ``lam`` (ascending, rad^2/s^2,
    relatively accurate), whose positions in the spectrum are ``index``.

    ``tridiagonal`` is a callable returning ``(d, e)`` of ``m^-1/2 K_u m^-1/2``, used only
    for a large cluster at the top of the spectrum.

    Examples
    --------
    >>> import numpy as np
    >>> K = np.array([[3.0, -1.0], [-1.0, 1.0]])   # springs 2 and 1, unit masses
    >>> lam = np.array([2 - np.sqrt(2), 2 + np.sqrt(2)])
    >>> y = string_shapes(np.ones(2), np.array([2.0, 1.0]), lam, np.arange(2))
    >>> bool(np.allclose(y @ y.T, np.eye(2))), bool(np.allclose(K @ y[0], lam[0] * y[0]))
    (True, True)
    """
    n = masses.size
    lam = np.asarray(lam, dtype=float)
    if lam.size == 0:
        return np.zeros((0, n))
    if n == 1:
        return np.ones((lam.size, 1))
    # bottom first: D'_p = k/m, l'_p = -sqrt(m_i / m_{i-1}) for bead i = n-1-p
    D = (springs / masses)[::-1]
    ell = -np.sqrt(masses[1:] / masses[:-1])[::-1]
    scale = float(2.0 ** np.round(np.log2(D.max())))
    Ds = np.ascontiguousarray(D / scale)
    ell = np.ascontiguousarray(ell)
    ls = np.ascontiguousarray(lam / scale)
    pivmin = float(np.finfo(float).tiny) * 4
    k = _compiled()
    Z = k.twisted_vectors(Ds, ell, ls, pivmin)
    for a, b in _clusters(ls):
        if b - a >= _BIG_CLUSTER and ls[a] >= _TOP * ls[-1] and tridiagonal is not None:
            d, e = tridiagonal()
            _, vecs = eigh_tridiagonal(
                d,
                e,
                select="i",
                select_range=(int(index[a]), int(index[b - 1])),
                lapack_driver="stemr",
            )
            Z[a:b] = np.asarray(vecs).T[:, ::-1]  # bottom first, as Z
            continue
        sig = ls[a:b].copy()
        for j in range(1, sig.size):  # distinct shifts (as LAPACK's dstein)
            sig[j] = max(sig[j], sig[j - 1] * (1 + 16 * np.finfo(float).eps))
        block = np.ascontiguousarray(Z[a:b])
        k.cluster_vectors(Ds, ell, sig, pivmin, block, 3)
        Z[a:b] = block
    return np.ascontiguousarray(Z[:, ::-1])  # top (cart) first


def _clusters(lam: NDArray[np.float64]) -> list[tuple[int, int]]:
    """Index ranges ``[a, b)`` (b - a >= 2) of runs of neighbours closer than
    ``CLUSTER_GAP`` relative to the larger."""
    close = np.diff(lam) <= CLUSTER_GAP * lam[1:]
    out = []
    j = 0
    m = close.size
    while j < m:
        if close[j]:
            a = j
            while j < m and close[j]:
                j += 1
            out.append((a, j + 1))
        j += 1
    return out
