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


def product_matrices(samples: Array, harmonics: int) -> Array:
    """``E_plus diag(p) E`` for every row of ``samples`` (..., M): the matrix that maps the
    coefficients of ``q`` to those of the AFT product ``p q``, in ``O(N^2)`` each.

    The quadrature ``(1/M) sum_t p(theta_t) e^{i (k - j) theta_t}`` is the discrete
    Fourier coefficient ``p_hat_{j-k}`` exactly, so the matrix is the Toeplitz-plus-Hankel
    form of ``p_hat`` (``p cos k theta`` has the complex coefficients
    ``(p_{j-k} + p_{j+k}) / 2``, ``p sin k theta`` has ``(p_{j-k} - p_{j+k}) / 2i``),
    identical to the dense product up to rounding.
    """
    H = int(harmonics)
    M = samples.shape[-1]
    ph = np.fft.rfft(samples, axis=-1) / M  # p_hat_m, m = 0 .. M/2
    j = np.arange(H + 1)[:, None]
    k = np.arange(H + 1)[None, :]
    dm = j - k  # -H .. H
    Tm = ph[..., np.abs(dm)]
    Tm = np.where(dm < 0, np.conj(Tm), Tm)
    Tp = ph[..., j + k]
    N = 2 * H + 1
    out = np.zeros(samples.shape[:-1] + (N, N))
    cos_c = 0.5 * (Tm + Tp)  # column k = cos k theta (k = 0: the constant)
    sin_c = -0.5j * (Tm - Tp)  # column k = sin k theta
    ccol = np.concatenate(([0], 2 * np.arange(1, H + 1) - 1))
    scol = 2 * np.arange(1, H + 1)
    # rows: a_0 = Re c_0, a_j = 2 Re c_j, b_j = -2 Im c_j
    out[..., 0, ccol] = cos_c[..., 0, :].real
    out[..., 0, scol] = sin_c[..., 0, 1:].real
    out[..., 1::2, :][..., ccol] = 2 * cos_c[..., 1:, :].real
    out[..., 2::2, :][..., ccol] = -2 * cos_c[..., 1:, :].imag
    out[..., 1::2, :][..., scol] = 2 * sin_c[..., 1:, 1:].real
    out[..., 2::2, :][..., scol] = -2 * sin_c[..., 1:, 1:].imag
    return out
