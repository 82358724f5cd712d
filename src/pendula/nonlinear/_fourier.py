"""Real Fourier bases of the harmonic balance (internal).

A periodic signal with ``H`` harmonics is held as its ``N = 2H + 1`` real coefficients
``[a0, a1, b1, a2, b2, ...]``, ``q(theta) = a0 + sum_k a_k cos(k theta) + b_k sin(k theta)``
with ``theta = omega t``. The alternating frequency-time (AFT) scheme synthesises ``M``
samples per period (``E``, M x N), evaluates the nonlinear terms there, and analyses them
back (``E_plus``, N x M). ``E_plus @ E = I`` exactly for ``M > 2H``; the analysis of a
product is exact (no aliasing) while the product's spectrum stays below ``M - H``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["FourierBasis", "default_samples"]

Array = NDArray[np.float64]


def default_samples(harmonics: int) -> int:
    """Samples per period: ``8 (H + 1)``, i.e. products of the signal with itself up to
    about the 7th power (the angles' sines and cosines) analysed without aliasing above
    that order; the omitted terms carry the 7th power of the (decaying) spectrum."""
    return 8 * (harmonics + 1)


@dataclass(frozen=True)
class FourierBasis:
    """Synthesis ``E`` (M x N), analysis ``E_plus`` (N x M) and the ``d/dtheta`` matrix
    ``D`` (N x N) of ``harmonics`` harmonics on ``samples`` points."""

    harmonics: int
    samples: int
    E: Array
    E_plus: Array
    D: Array

    @classmethod
    def make(cls, harmonics: int, samples: int | None = None) -> FourierBasis:
        H = int(harmonics)
        M = default_samples(H) if samples is None else int(samples)
        N = 2 * H + 1
        theta = 2 * np.pi * np.arange(M) / M
        E = np.empty((M, N))
        E[:, 0] = 1.0
        for k in range(1, H + 1):
            E[:, 2 * k - 1] = np.cos(k * theta)
            E[:, 2 * k] = np.sin(k * theta)
        E_plus = E.T * (2.0 / M)
        E_plus[0] = 1.0 / M
        D = np.zeros((N, N))
        for k in range(1, H + 1):  # d/dtheta: a cos + b sin -> k b cos - k a sin
            D[2 * k - 1, 2 * k] = k
            D[2 * k, 2 * k - 1] = -k
        return cls(H, M, E, E_plus, D)

    @property
    def size(self) -> int:
        """``N = 2H + 1``."""
        return 2 * self.harmonics + 1

    def complex_amplitudes(self, coeffs: Array) -> NDArray[np.complex128]:
        """Complex amplitudes ``c_k`` (k = 0..H) along the last axis, with
        ``q = Re(sum_k c_k e^{i k theta})``: ``c_0 = a0``, ``c_k = a_k - i b_k``."""
        c = np.asarray(coeffs)
        out = np.empty(c.shape[:-1] + (self.harmonics + 1,), dtype=complex)
        out[..., 0] = c[..., 0]
        out[..., 1:] = c[..., 1::2] - 1j * c[..., 2::2]
        return out
