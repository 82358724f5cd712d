"""The Sturm-safeguarded Laguerre eigensolver against LAPACK's QR, closed forms and
high-precision arithmetic."""

from __future__ import annotations

from typing import Any

import mpmath
import numpy as np
import pytest
from scipy.linalg import eigh_tridiagonal
from scipy.linalg.lapack import dsterf

from pendula import Chain
from pendula._eigvals import eigenvalues_by_index, sturm_counts, tridiagonal_eigenvalues


def _qr(d: Any, e: Any) -> np.ndarray:
    """All eigenvalues by LAPACK's Pal-Walker-Kahan QR (a different algorithm)."""
    w, info = dsterf(np.array(d, dtype=float), np.array(e, dtype=float))
    assert info == 0
    return np.sort(w)


def _family(name: str) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(abs(hash(name)) % 2**32)
    if name.startswith("random"):
        n = int(name.split("-")[1])
        return rng.normal(size=n), rng.normal(size=n - 1)
    if name == "wilkinson21":
        return np.abs(np.arange(21) - 10.0), np.ones(20)
    if name == "glued-wilkinson":  # 20 pairs of eigenvalues closer than 1e-13
        d = np.tile(np.abs(np.arange(21) - 10.0), 20)
        e = np.tile(np.concatenate((np.ones(20), [1e-10])), 20)[:-1]
        return d, e
    if name == "diagonal-repeated":  # e = 0: each eigenvalue 50 times
        return np.repeat([1.0, 2.0, 3.0], 50), np.zeros(149)
    if name == "partly-decoupled":
        e = rng.normal(size=199)
        e[rng.random(199) < 0.2] = 0.0
        return rng.normal(size=200), e
    if name == "graded":
        d = np.logspace(0, 12, 400)
        return d, 0.3 * np.sqrt(d[:-1] * d[1:])
    if name == "huge":
        return 1e200 * rng.uniform(1, 2, 300), 1e200 * rng.uniform(0.1, 0.5, 299)
    if name == "tiny":
        return 1e-200 * rng.uniform(1, 2, 300), 1e-200 * rng.uniform(0.1, 0.5, 299)
    raise KeyError(name)


FAMILIES = [
    "random-2",
    "random-3",
    "random-17",
    "random-300",
    "wilkinson21",
    "glued-wilkinson",
    "diagonal-repeated",
    "partly-decoupled",
    "graded",
    "huge",
    "tiny",
]


@pytest.mark.parametrize("name", FAMILIES)
def test_all_eigenvalues_match_lapack_qr(name: str) -> None:
    d, e = _family(name)
    lam = tridiagonal_eigenvalues(d, e)
    ref = _qr(d, e)
    assert lam.shape == ref.shape
    assert np.all(np.diff(lam) >= 0)
    norm = np.abs(ref).max()
    assert np.max(np.abs(lam - ref)) <= 1e-13 * norm * max(1.0, np.log2(d.size))


def test_second_difference_closed_form() -> None:
    n = 3000
    lam = tridiagonal_eigenvalues(np.full(n, 2.0), np.full(n - 1, -1.0))
    exact = 4 * np.sin(np.arange(1, n + 1) * np.pi / (2 * (n + 1))) ** 2
    assert np.max(np.abs(lam - exact)) < 1e-14 * 4


@pytest.mark.parametrize(
    "chain",
    [
        Chain.uniform(60, payload=0.0),  # the hanging chain: eigenvalues over 4 decades
        Chain.from_ratios(60, mu=0.25, rho=1e6),
        Chain(np.linspace(0.5, 2.0, 60), np.linspace(1.5, 0.5, 60), payload=5.0),
    ],
    ids=["hanging", "case2-heavy", "graded-masses"],
)
def test_chain_spectra_to_full_relative_precision(chain: Chain) -> None:
    d, e = chain.linear().symmetric_tridiagonal
    n = d.size
    mpmath.mp.dps = 40
    A = mpmath.zeros(n, n)
    for i in range(n):
        A[i, i] = mpmath.mpf(float(d[i]))
        if i < n - 1:
            A[i, i + 1] = A[i + 1, i] = mpmath.mpf(float(e[i]))
    exact = np.array(sorted(float(x) for x in mpmath.eigsy(A, eigvals_only=True)))
    lam = tridiagonal_eigenvalues(d, e)
    assert np.max(np.abs(lam / exact - 1)) < 1e-12


def test_value_and_index_ranges_are_slices_of_the_spectrum() -> None:
    d, e = _family("random-300")
    full = _qr(d, e)
    norm = np.abs(full).max()
    lo, hi = -0.5, 0.7
    band = tridiagonal_eigenvalues(d, e, value_range=(lo, hi))
    ref = full[(full >= lo) & (full < hi)]
    assert band.shape == ref.shape and np.allclose(band, ref, rtol=0, atol=1e-13 * norm)
    for first, last in [(0, 20), (100, 140), (290, 300), (0, 300)]:
        part = tridiagonal_eigenvalues(d, e, index_range=(first, last))
        assert np.allclose(part, full[first:last], rtol=0, atol=1e-13 * norm)
    assert tridiagonal_eigenvalues(d, e, value_range=(50.0, 60.0)).size == 0
    assert tridiagonal_eigenvalues(d, e, index_range=(5, 5)).size == 0


def test_lowest_modes_of_a_long_chain_match_bisection() -> None:
    # LAPACK's bisection (dstebz) with a tight tolerance as the independent reference
    d, e = Chain.from_ratios(20_000, mu=0.5, rho=1e3).linear().symmetric_tridiagonal
    lam = tridiagonal_eigenvalues(d, e, index_range=(0, 12))
    ref = eigh_tridiagonal(
        d, e, eigvals_only=True, select="i", select_range=(0, 11), lapack_driver="stebz", tol=1e-300
    )
    # far below the normwise eps ||T|| of a QR solver: lambda_1 / ||T|| is 1e-9 here
    norm = np.abs(d).max() + 2 * np.abs(e).max()
    assert np.max(np.abs(lam - ref)) < 0.05 * np.finfo(float).eps * norm
    assert np.max(np.abs(lam / ref - 1)) < 1e-8


def test_sturm_counts_between_eigenvalues() -> None:
    d, e = _family("random-300")
    lam = _qr(d, e)
    shifts = np.concatenate(([lam[0] - 1], 0.5 * (lam[1:] + lam[:-1]), [lam[-1] + 1]))
    assert np.array_equal(sturm_counts(d, e, shifts), np.arange(lam.size + 1))
    assert np.array_equal(sturm_counts(d, e, shifts[::37]), np.arange(lam.size + 1)[::37])


def test_eigenvalues_by_index_with_and_without_brackets() -> None:
    d, e = _family("random-300")
    lam = _qr(d, e)
    idx = np.array([7, 150, 3, 299])
    assert np.allclose(eigenvalues_by_index(d, e, idx), lam[idx], atol=1e-12)
    lo, hi = lam[idx] - 0.3, lam[idx] + 0.3  # brackets holding neighbours too
    assert np.allclose(eigenvalues_by_index(d, e, idx, brackets=(lo, hi)), lam[idx], atol=1e-12)


def test_one_by_one() -> None:
    assert tridiagonal_eigenvalues([3.0], []).tolist() == [3.0]
    assert tridiagonal_eigenvalues([3.0], [], value_range=(0.0, 2.0)).size == 0


@pytest.mark.parametrize(
    ("d", "e"),
    [([1.0, np.nan], [0.5]), ([1.0, 2.0], [np.inf]), ([1.0, 2.0], [0.5, 0.5]), ([], [])],
)
def test_bad_matrices_are_refused(d: list, e: list) -> None:
    with pytest.raises(ValueError, match="tridiagonal"):
        tridiagonal_eigenvalues(d, e)
