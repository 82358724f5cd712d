"""The Monte Carlo draws of parts within their tolerances, shared by the tolerance
analysis and the robust design (the same generator, so both see the same chains)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:  # pragma: no cover
    from ...model.chain import Chain

__all__ = ["DISTRIBUTIONS", "draw_samples"]

DISTRIBUTIONS = ("uniform", "normal")


def draw_samples(
    chain: Chain, mass_tol: float, length_tol: float, distribution: str, samples: int, seed: int
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``(masses, lengths, xi_mass, xi_length)``, each of shape (samples, n)."""
    rng = np.random.default_rng(seed)
    n = chain.n
    if distribution == "uniform":
        xm = rng.uniform(-1.0, 1.0, (samples, n))
        xl = rng.uniform(-1.0, 1.0, (samples, n))
    else:
        xm = np.clip(rng.standard_normal((samples, n)), -3.0, 3.0)
        xl = np.clip(rng.standard_normal((samples, n)), -3.0, 3.0)
    return chain.masses * (1 + mass_tol * xm), chain.lengths * (1 + length_tol * xl), xm, xl
