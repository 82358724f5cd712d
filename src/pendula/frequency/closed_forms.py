"""The paper's closed forms: end-to-end transfer functions and dispersion relations.

All in the paper's non-dimensional variables: ``s`` is the Laplace variable over
``omega0`` (``s = i Omega`` on the frequency axis), ``beta`` the wavenumber per unit cell
(rad), ``ell`` the first link's length (m). The transfer functions are ``phi_n(s) / x(s)``
of the *equivalent* (large-payload) system, with the cart's displacement as input and the
forcing ``e_1 / l`` of the actual chain kept (rad/m).

Examples
--------
>>> import numpy as np
>>> from pendula.frequency.closed_forms import dispersion_diatomic
>>> lo, hi = dispersion_diatomic(np.pi, 0.25)   # band edges at the zone boundary
>>> round(float(lo), 6), round(float(hi), 6)    # sqrt(2), sqrt(2 / mu)
(1.414214, 2.828427)
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "tf_case1",
    "tf_case2",
    "tf_case3",
    "dispersion_monatomic",
    "dispersion_diatomic",
    "dispersion_appendix_a",
    "dispersion_appendix_b",
    "case3_lattice_springs",
]


def tf_case1(s: ArrayLike, n: int, ell: float = 1.0) -> NDArray[np.complex128]:
    """Eq. 21: uniform chain, ``phi_n / x = (s^2/l) / prod_{i=1}^n (s^2 + 4 sin^2(theta_i/2))``,
    ``theta_i = (i - 1) pi / n``."""
    s2 = np.asarray(s, dtype=complex) ** 2
    theta = np.arange(n) * np.pi / n
    den = np.prod(s2[..., None] + 4 * np.sin(theta / 2) ** 2, axis=-1)
    return np.asarray(s2 / ell / den)


def tf_case2(s: ArrayLike, n: int, mu: float, ell: float = 1.0) -> NDArray[np.complex128]:
    """Eqs. 27-28: masses alternating ``m, mu m``; ``theta_i = 2 i pi / n``."""
    s2 = np.asarray(s, dtype=complex) ** 2
    h = n // 2
    if n % 2 == 0:
        i = np.arange(1, h)
        num = (1 / mu) ** (h - 1) / ell
        extra = s2 + 2
    else:
        i = np.arange(1, h + 1)
        num = (1 / mu) ** h / ell
        extra = np.ones_like(s2)
    theta = 2 * i * np.pi / n
    quartic = (
        s2[..., None] ** 2 + 2 * (1 + 1 / mu) * s2[..., None] + 4 / mu * np.sin(theta / 2) ** 2
    )
    return np.asarray(num / (extra * np.prod(quartic, axis=-1)))


def tf_case3(
    s: ArrayLike, n: int, kappa: float, poles: ArrayLike, ell: float = 1.0
) -> NDArray[np.complex128]:
    """Eq. 33: lengths alternating ``l, kappa l``:
    ``phi_n / x = s^2 kappa^-floor(n/2) / (l prod_i (s^2 + Omega_i^2))`` with the
    normalised poles ``Omega_i`` of the equivalent system (computed numerically; see
    :func:`pendula.lattice.equivalent_poles`)."""
    s2 = np.asarray(s, dtype=complex) ** 2
    Om = np.asarray(poles, dtype=float)
    if Om.size != n:
        raise ValueError(f"poles must have n = {n} entries (got {Om.size})")
    den = np.prod(s2[..., None] + Om**2, axis=-1)
    return np.asarray(s2 * (1 / kappa) ** (n // 2) / (ell * den))


def dispersion_monatomic(beta: ArrayLike) -> NDArray[np.float64]:
    """Eq. 24: ``Omega = sqrt(2 (1 - cos beta))``."""
    return np.sqrt(2 * (1 - np.cos(np.asarray(beta, dtype=float))))


def dispersion_diatomic(
    beta: ArrayLike, ratio: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Eqs. 26 and 32: ``Omega^4 - 2 (1 + 1/r) Omega^2 + (4/r) sin^2(beta/2) = 0`` with
    ``r = mu`` (case II) or ``kappa`` (case III). Returns the (acoustic, optical) branches."""
    b = np.asarray(beta, dtype=float)
    p = 1 + 1 / ratio
    disc = np.sqrt(np.maximum(p**2 - 4 / ratio * np.sin(b / 2) ** 2, 0.0))
    return np.sqrt(np.maximum(p - disc, 0.0)), np.sqrt(p + disc)


def dispersion_appendix_a(
    beta: ArrayLike, m: float, k1: float, k2: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Appendix A: diatomic lattice of equal masses ``m`` and springs ``k1, k2``:
    ``m^2 w^4 - 2 m (k1 + k2) w^2 + 4 k1 k2 sin^2(beta/2) = 0``. Returns omega (rad/s)."""
    b = np.asarray(beta, dtype=float)
    a, bb, c = m**2, -2 * m * (k1 + k2), 4 * k1 * k2 * np.sin(b / 2) ** 2
    disc = np.sqrt(np.maximum(bb**2 - 4 * a * c, 0.0))
    return np.sqrt(np.maximum((-bb - disc) / (2 * a), 0)), np.sqrt((-bb + disc) / (2 * a))


def dispersion_appendix_b(
    beta: ArrayLike, m1: float, m2: float, k: float, k1: float, k2: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Appendix B: diatomic lattice with masses ``m1, m2``, springs ``k`` and foundation
    springs ``k1, k2``:
    ``m1 m2 w^4 - [m1 (2k + k2) + m2 (2k + k1)] w^2 + 2k (k1 + k2) + k1 k2
    + 4 k^2 sin^2(beta/2) = 0`` (the determinant of the Bloch problem,
    ``(2k + k1)(2k + k2) - 4 k^2 cos^2(beta/2)``). Returns omega (rad/s)."""
    b = np.asarray(beta, dtype=float)
    a = m1 * m2
    bb = -(m1 * (2 * k + k2) + m2 * (2 * k + k1))
    c = 2 * k * (k1 + k2) + k1 * k2 + 4 * k**2 * np.sin(b / 2) ** 2
    disc = np.sqrt(np.maximum(bb**2 - 4 * a * c, 0.0))
    return np.sqrt(np.maximum((-bb - disc) / (2 * a), 0)), np.sqrt((-bb + disc) / (2 * a))


def case3_lattice_springs(kappa: float, m: float = 1.0, omega0: float = 1.0) -> dict[str, float]:
    """The paper's case III lattice constants (Section 3.3 and Table 1):
    ``k = m omega0^2 / kappa``, foundations ``k1 = 2k (kappa - 1)``, ``k2 = -k1 / kappa``,
    boundary springs ``k_eta = -k1/2`` and ``k_xi = k_eta`` (odd n) or ``-k2/2`` (even n),
    masses ``m1 = m``, ``m2 = m / kappa``."""
    k = m * omega0**2 / kappa
    k1 = 2 * k * (kappa - 1)
    k2 = -k1 / kappa
    return {
        "k": k,
        "k1": k1,
        "k2": k2,
        "k_eta": -k1 / 2,
        "k_xi_odd": -k1 / 2,
        "k_xi_even": -k2 / 2,
        "m1": m,
        "m2": m / kappa,
    }
