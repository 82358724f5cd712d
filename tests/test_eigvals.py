"""The Sturm-safeguarded Laguerre eigensolver against LAPACK's QR, closed forms and
high-precision arithmetic."""

from __future__ import annotations

import ctypes
from typing import Any

import mpmath
import numpy as np
import pytest
from scipy.linalg import cython_lapack, eigh_tridiagonal
from scipy.linalg.lapack import dsterf

from pendula import Chain
from pendula.spectrum.eigvals import (
    eigenvalues_by_index,
    ldl_eigenvalues,
    sturm_counts,
    tridiagonal_eigenvalues,
)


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
    # Both solvers start from the entries of T, so both are accurate to a fraction of
    # eps ||T|| only (lambda_1 / ||T|| is 6e-10 here: a relative error of ~1e-9 is all either
    # can promise). Measured: |lam - ref| <= 0.017 eps ||T|| (relative 1.2e-9), and against a
    # long-double bisection of the same d, e: lam 0.014, ref 0.012 eps ||T||. The bound, 0.2
    # eps ||T||, is a 12x margin and still 5x below the eps ||T|| of a QR solver.
    norm = np.abs(d).max() + 2 * np.abs(e).max()
    assert np.max(np.abs(lam - ref)) < 0.2 * np.finfo(float).eps * norm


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


def _dqds_squared(diag: np.ndarray, off: np.ndarray) -> np.ndarray:
    """Squared singular values (ascending) of the bidiagonal (diag, off) by LAPACK's dqds
    (dlasq1, through scipy's Cython LAPACK table): high relative accuracy, another
    algorithm."""
    api = ctypes.pythonapi
    api.PyCapsule_GetName.restype = ctypes.c_char_p
    api.PyCapsule_GetName.argtypes = [ctypes.py_object]
    api.PyCapsule_GetPointer.restype = ctypes.c_void_p
    api.PyCapsule_GetPointer.argtypes = [ctypes.py_object, ctypes.c_char_p]
    cap = cython_lapack.__pyx_capi__["dlasq1"]  # type: ignore[attr-defined]
    dp = ctypes.POINTER(ctypes.c_double)
    ip = ctypes.POINTER(ctypes.c_int)
    fn = ctypes.CFUNCTYPE(None, ip, dp, dp, dp, ip)(
        api.PyCapsule_GetPointer(cap, api.PyCapsule_GetName(cap))
    )
    n = diag.size
    d = np.array(diag, dtype=float)
    e = np.concatenate((off, [0.0]))
    work = np.empty(4 * n)
    info = ctypes.c_int(0)
    fn(ctypes.byref(ctypes.c_int(n)), *(a.ctypes.data_as(dp) for a in (d, e, work)), info)
    assert info.value == 0
    return np.sort(d) ** 2


@pytest.mark.parametrize(
    "chain",
    [
        Chain.uniform(3000, payload=0.0),
        Chain.from_ratios(3000, mu=0.25, rho=1e3),
        Chain.periodic(3000, masses=[1.0, 0.3, 2.0], lengths=[0.5, 1.0, 0.2], payload=50.0),
    ],
    ids=["hanging", "case2", "three-link-cell"],
)
def test_factored_string_to_full_relative_accuracy(chain: Chain) -> None:
    # lambda_1 / ||T|| is ~1e-8 here: the tridiagonal form loses ~1e-11 of relative accuracy,
    # the factored form none
    lin = chain.linear()
    k, m = lin.springs, lin.bead_masses
    exact = _dqds_squared(np.sqrt(k / m), np.sqrt(k[1:] / m[:-1]))
    lam = ldl_eigenvalues(*lin.ldl_factors)
    assert np.max(np.abs(lam / exact - 1)) < 1e-12
    assert np.allclose(chain.modes(k=5).omega ** 2, exact[:5], rtol=1e-12, atol=0)
    D, dl2 = lin.ldl_factors
    shifts = 0.5 * (exact[1:] + exact[:-1])[::97]
    assert np.array_equal(sturm_counts(D, dl2, shifts, ldl=True), np.arange(1, exact.size)[::97])


def test_factored_and_tridiagonal_forms_agree() -> None:
    rng = np.random.default_rng(7)
    D, dl2 = rng.uniform(0.1, 3.0, 400), rng.uniform(0.1, 3.0, 399)
    d = D + np.concatenate(([0.0], dl2))
    e = np.sqrt(dl2 * D[:-1])
    ref = _qr(d, e)
    lam = ldl_eigenvalues(D, dl2)
    assert np.max(np.abs(lam - ref)) < 1e-13 * ref[-1]
    part = ldl_eigenvalues(D, dl2, index_range=(10, 30))
    assert np.allclose(part, ref[10:30], rtol=1e-13)
    idx = np.array([0, 200, 399])
    assert np.allclose(eigenvalues_by_index(D, dl2, idx, ldl=True), ref[idx], rtol=1e-13)
    with pytest.raises(ValueError, match="positive pivots"):
        ldl_eigenvalues(-D, dl2)


def test_shapes_use_the_accurate_eigenvalues() -> None:
    # issue 10: modes(shapes=True).omega was 4e-10 off for the lowest mode (n = 3000)
    chain = Chain.from_ratios(3000, mu=0.25, rho=1e3)
    lin = chain.linear()
    k, m = lin.springs, lin.bead_masses
    exact = _dqds_squared(np.sqrt(k / m), np.sqrt(k[1:] / m[:-1]))
    md = chain.modes(shapes=True)
    assert np.max(np.abs(md.omega**2 / exact - 1)) < 1e-12
    np.testing.assert_array_equal(md.omega, chain.modes().omega)
