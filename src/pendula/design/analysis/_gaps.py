"""The gap edges of many samples of a chain: the poles around each of the nominal chain's
gaps (:func:`pendula.finite_gaps`), followed by mode number in every sample (internal)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ...core.units import from_rad_s
from ._mc_kernels import eigenvalue_by_index

if TYPE_CHECKING:  # pragma: no cover
    from ...model.chain import Chain

__all__ = ["nominal_gap_indices", "gap_edges"]


def nominal_gap_indices(chain: Chain) -> list[tuple[int, int, float, float]]:
    """``(index below, index above, edge below, edge above)`` (0-based mode numbers,
    rad/s) of the poles around each of the chain's gaps (:func:`pendula.finite_gaps`);
    empty without a payload or a repeating cell."""
    from ...lattice.bands import MAX_CELL
    from ...lattice.equivalent import detect_period
    from ...lattice.maps import finite_gaps

    if chain.payload <= 0 or detect_period(chain.masses, chain.lengths) > MAX_CELL:
        return []
    out: list[tuple[int, int, float, float]] = []
    for a, b in finite_gaps(chain).edges:
        if not (np.isfinite(a) and np.isfinite(b)):
            continue
        ia = int(chain.sturm_count(a * (1 + 1e-9))) - 1
        ib = int(chain.sturm_count(b * (1 - 1e-9)))
        if any(o[0] == ia and o[1] == ib for o in out):
            continue  # two lattice gaps between the same two poles: one gap of the chain
        out.append((ia, ib, float(a), float(b)))
    return out


def gap_edges(
    chain: Chain, springs: NDArray[np.float64], beads: NDArray[np.float64], unit: str
) -> tuple[NDArray[np.float64], NDArray[np.float64], tuple[tuple[float, float], ...]]:
    """Lower and upper edges (sample, gap) in ``unit`` of the strings ``(springs, beads)``
    (shape (sample, n)) by bisection on Sturm counts, and the nominal edges."""
    idx = nominal_gap_indices(chain)
    ns = springs.shape[0]
    gl = np.empty((ns, len(idx)))
    gu = np.empty((ns, len(idx)))
    nominal = []
    for j, (ia, ib, a, b) in enumerate(idx):
        gl[:, j] = from_rad_s(eigenvalue_by_index(springs, beads, ia), unit, chain.omega0)
        gu[:, j] = from_rad_s(eigenvalue_by_index(springs, beads, ib), unit, chain.omega0)
        nominal.append(
            (float(from_rad_s(a, unit, chain.omega0)), float(from_rad_s(b, unit, chain.omega0)))
        )
    return gl, gu, tuple(nominal)
