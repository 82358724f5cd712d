"""Natural frequencies and mode shapes at extreme spreads against exact arithmetic (mpmath):
the regression examples of issues 10 and 11, and the reference itself checked against the
paper's angle form.

The reference builds the beaded string from the chain's float data exactly (rationals of
the given doubles, at a working precision chosen from the spread of the spectrum) and
solves it with mpmath's symmetric eigensolver; :mod:`test_spectrum_properties` uses it too.
"""

from __future__ import annotations

from typing import Any

import mpmath
import numpy as np
import pytest

import pendula.spectrum.modes as modes_module
import pendula.spectrum.shapes as shapes_module
from pendula import Chain
from pendula.core.errors import TooLargeError

# ---------------------------------------------------------------- the reference


def _string(chain: Chain) -> tuple[list[Any], list[Any]]:
    """Bead masses and springs ``k_i = g S_i / l_i`` in the current mpmath precision."""
    m = [mpmath.mpf(float(x)) for x in chain.masses]
    m[-1] += mpmath.mpf(float(chain.payload))
    ell = [mpmath.mpf(float(x)) for x in chain.lengths]
    g = mpmath.mpf(float(chain.g))
    n = len(m)
    S = [mpmath.fsum(m[i:]) for i in range(n)]
    return m, [g * S[i] / ell[i] for i in range(n)]


def _digits(chain: Chain) -> int:
    """Working digits: 24 beyond the decades between the norm and the smallest eigenvalue
    (a dense solver is accurate to 10^-dps of the norm)."""
    with mpmath.workdps(30):
        m, k = _string(chain)
        n = len(m)
        top = max((k[i] + (k[i + 1] if i < n - 1 else 0)) / m[i] for i in range(n))
        # trace of the inverse (the string's compliance, weighted by the masses):
        # 1 / trace <= lambda_min <= n / trace
        comp = mpmath.mpf(0)
        tr = mpmath.mpf(0)
        for i in range(n):
            comp += 1 / k[i]
            tr += m[i] * comp
        decades = int(mpmath.ceil(mpmath.log10(3 * top * tr)))
    return 24 + max(decades, 0)


def _string_matrix(chain: Chain) -> Any:
    m, k = _string(chain)
    n = len(m)
    A = mpmath.zeros(n, n)
    for i in range(n):
        A[i, i] = (k[i] + (k[i + 1] if i < n - 1 else 0)) / m[i]
        if i < n - 1:
            A[i, i + 1] = A[i + 1, i] = -k[i + 1] / mpmath.sqrt(m[i] * m[i + 1])
    return A


def reference_omega(chain: Chain) -> np.ndarray:
    """Natural frequencies (ascending, rad/s) of ``chain`` in exact arithmetic."""
    with mpmath.workdps(_digits(chain)):
        ev = mpmath.eigsy(_string_matrix(chain), eigvals_only=True)
        return np.array(sorted(float(mpmath.sqrt(x)) for x in ev))


def reference_shapes(chain: Chain) -> tuple[np.ndarray, np.ndarray]:
    """``omega^2`` (ascending) and the unit eigenvectors ``y = m^1/2 u`` (rows)."""
    with mpmath.workdps(_digits(chain) + 20):
        E, Q = mpmath.eigsy(_string_matrix(chain))
        n = chain.n
        order = sorted(range(n), key=lambda i: E[i])
        lam = np.array([float(E[i]) for i in order])
        Y = np.array([[float(Q[r, i]) for r in range(n)] for i in order])
    return lam, Y


def relative_gaps(lam: np.ndarray) -> np.ndarray:
    """Each eigenvalue's distance to its nearest neighbour over the larger of the two."""
    g = np.diff(lam) / lam[1:] if lam.size > 1 else np.zeros(0)
    return np.minimum(np.r_[np.inf, g], np.r_[g, np.inf])


def check_chain(chain: Chain, rtol: float = 1e-12) -> float:
    """Every frequency against the reference, ``modes(k)`` for every ``k``, band
    selections and Sturm counts against ``modes()``; returns the worst relative error."""
    ref = reference_omega(chain)
    full = chain.modes()
    err = float(np.max(np.abs(full.omega / ref - 1)))
    assert np.all(full.omega > 0)
    assert err <= rtol, (err, full.omega, ref)
    for k in range(1, chain.n + 1):
        np.testing.assert_allclose(chain.modes(k=k).omega, full.omega[:k], rtol=1e-14, atol=0)
    # a band around each frequency holds exactly that mode, with its index
    for j, w in enumerate(full.omega):
        band = chain.modes(band=(w * (1 - 1e-12), w * (1 + 1e-12)))
        assert band.index.tolist() == [j]
        np.testing.assert_allclose(band.omega, [w], rtol=1e-14)
    # Sturm counts: between neighbours, and just around each computed frequency
    mids = np.sqrt(ref[:-1] * ref[1:])
    probes = np.concatenate(([ref[0] / 2], mids, [2 * ref[-1]]))
    np.testing.assert_array_equal(chain.sturm_count(probes), np.arange(chain.n + 1))
    j = np.flatnonzero(relative_gaps(ref**2) > 1e-10)
    if j.size:
        below = chain.sturm_count(full.omega[j] * (1 - 1e-13))
        above = chain.sturm_count(full.omega[j] * (1 + 1e-13))
        np.testing.assert_array_equal(below, j)
        np.testing.assert_array_equal(above, j + 1)
    return err


def check_shapes(chain: Chain, rtol: float = 1e-12) -> tuple[float, float]:
    """Mode shapes against the reference eigenvectors (within ``rtol`` over the relative
    gap) and mass-orthonormal; returns (worst angle x gap, worst orthogonality)."""
    lam, Y = reference_shapes(chain)
    md = chain.modes(shapes=True)
    np.testing.assert_array_equal(md.omega, chain.modes().omega)
    assert md.offsets is not None and md.angles is not None
    y = md.offsets * np.sqrt(chain.point_masses)
    dist = np.minimum(np.linalg.norm(y - Y, axis=1), np.linalg.norm(y + Y, axis=1))
    scaled = dist * np.minimum(relative_gaps(lam), 1.0)
    assert np.max(scaled) <= rtol, (dist, relative_gaps(lam))
    orth = float(np.max(np.abs(y @ y.T - np.eye(chain.n))))
    assert orth <= 1e-12
    assert np.all(md.offsets[:, -1] >= 0)  # the sign convention
    phi = np.diff(md.offsets, axis=1, prepend=0.0) / chain.lengths
    np.testing.assert_allclose(md.angles, phi, rtol=1e-14, atol=0)
    return float(np.max(scaled)), orth


# ---------------------------------------------------------------- the reference, checked


def _phi_form_omega(chain: Chain, dps: int = 60) -> np.ndarray:
    """Frequencies from the paper's angle form ``K phi = omega^2 M phi`` (dense ``M``,
    Cholesky, mpmath): independent of the beaded-string algebra."""
    with mpmath.workdps(dps):
        m = [mpmath.mpf(float(x)) for x in chain.masses]
        m[-1] += mpmath.mpf(float(chain.payload))
        ell = [mpmath.mpf(float(x)) for x in chain.lengths]
        n = len(m)
        S = [mpmath.fsum(m[i:]) for i in range(n)]
        M = mpmath.matrix(n, n)
        for i in range(n):
            for j in range(n):
                M[i, j] = ell[i] * ell[j] * S[max(i, j)]
        R = mpmath.cholesky(M)
        Ri = mpmath.inverse(R)
        K = mpmath.diag([mpmath.mpf(float(chain.g)) * ell[i] * S[i] for i in range(n)])
        C = Ri * K * Ri.T
        C = (C + C.T) / 2
        ev = mpmath.eigsy(C, eigvals_only=True)
        return np.array(sorted(float(mpmath.sqrt(x)) for x in ev))


@pytest.mark.parametrize(
    "chain",
    [
        Chain.from_ratios(6, mu=0.25, rho=1e3),
        Chain([0.3, 2.0, 1.1, 0.7], [0.5, 1.3, 0.2, 0.9], payload=4.0, g=3.7),
        Chain([1e2, 1e-2, 1.0], [1e-1, 10.0, 1.0], payload=0.0),
    ],
)
def test_reference_agrees_with_the_angle_form(chain: Chain) -> None:
    np.testing.assert_allclose(reference_omega(chain), _phi_form_omega(chain), rtol=1e-30)


def test_reference_agrees_with_the_uniform_closed_form() -> None:
    # no payload, equal masses m and lengths l: springs k_i = g m (n - i + 1) / l; a closed
    # form exists for n = 2: omega^2 = (g / l)(2 +- sqrt 2)
    chain = Chain.uniform(2, mass=1.0, length=1.0, payload=0.0, g=9.81)
    expected = np.sqrt(9.81 * np.array([2 - np.sqrt(2), 2 + np.sqrt(2)]))
    np.testing.assert_allclose(reference_omega(chain), expected, rtol=1e-15)


# ---------------------------------------------------------------- issue 11's examples

ISSUE_CHAINS = {
    # (masses, lengths, payload), the values the issue quotes as the truth (and their rtol)
    "three-links-1e15": (
        ([1e5, 1e-6, 1e-5], [1e3, 1e3, 1e-3], 1e15),
        [0.0700356877, 14007.1375, 3.132e12],
        [1e-9, 4e-9, 2e-4],  # half a unit of the last quoted digit
    ),
    "alternating-1e12": (
        ([1e-12, 1e12] * 5, [1.0] * 10, 0.0),
        [1.137, 2.633, 4.200, 5.895, 7.874],
        1e-3,
    ),
    "light-link-1e15": (
        ([1, 1, 1, 1, 1e6, 1e-5, 1, 1, 1, 1, 1], [1, 1, 1, 1, 1, 1, 1e-3, 1, 1, 1, 100], 1e15),
        [0.29999862],
        1e-7,
    ),
    # the issue's constructor call as written (12 masses, 12 lengths, no payload)
    "near-degenerate-pair": (
        ([1] * 9 + [1e-4, 1e5, 1], [1, 1, 1, 1, 1, 0.1, 1, 1, 1e3, 1, 1e-2, 1e3], 0.0),
        None,
        None,
    ),
}


def _issue_chain(name: str) -> Chain:
    (masses, lengths, payload), _, _ = ISSUE_CHAINS[name]
    return Chain(masses, lengths, payload=payload)


@pytest.mark.parametrize("name", list(ISSUE_CHAINS))
def test_issue_examples_to_full_relative_accuracy(name: str) -> None:
    chain = _issue_chain(name)
    err = check_chain(chain)
    assert err <= 1e-14  # measured: 3.3e-16 at worst
    quoted, rtol = ISSUE_CHAINS[name][1:]
    if quoted is not None:
        w = chain.modes().omega[: len(quoted)]
        assert np.all(np.abs(w / np.asarray(quoted) - 1) <= np.asarray(rtol)), w


def test_near_degenerate_pair_is_resolved() -> None:
    chain = _issue_chain("near-degenerate-pair")
    ref = reference_omega(chain)
    assert ref[1] / ref[0] - 1 < 1e-2  # the pair
    w = chain.modes().omega
    np.testing.assert_allclose(w[:2], ref[:2], rtol=1e-14)


def test_light_link_lowest_mode_same_in_every_call() -> None:
    chain = _issue_chain("light-link-1e15")
    w0 = chain.modes().omega[0]
    assert w0 == chain.modes(k=1).omega[0] == chain.modes(shapes=True).omega[0]
    np.testing.assert_allclose(w0, reference_omega(chain)[0], rtol=1e-14)


@pytest.mark.parametrize("name", list(ISSUE_CHAINS))
def test_issue_examples_shapes(name: str) -> None:
    scaled, orth = check_shapes(_issue_chain(name))
    assert scaled <= 1e-14 and orth <= 1e-14  # measured: 4e-16, 2.4e-15


@pytest.mark.parametrize(
    "patch",
    [
        {"CLUSTER_GAP": 10.0},  # every mode in one cluster: inverse iteration, orthogonalised
        {"CLUSTER_GAP": 10.0, "_BIG_CLUSTER": 2, "_TOP": 0.0},  # ... handed to LAPACK's MRRR
    ],
    ids=["inverse-iteration", "mrrr"],
)
def test_cluster_paths_give_the_exact_vectors(
    patch: dict[str, float], monkeypatch: pytest.MonkeyPatch
) -> None:
    for name, value in patch.items():
        monkeypatch.setattr(shapes_module, name, value)
    chain = Chain([0.3, 2.0, 1.1, 0.7, 1.5, 0.9, 1.2], [0.5, 1.3, 0.2, 0.9, 1.0, 0.4, 0.7], 4.0)
    scaled, orth = check_shapes(chain, rtol=1e-12)
    # orthogonalised vectors: O(n eps); measured 1.11e-15 (5 eps), 10 n eps is a 14x margin
    assert orth <= 10 * chain.n * np.finfo(float).eps


def test_alternating_chain_shapes_solve_the_string() -> None:
    # the residual of the string's equation, in exact arithmetic, per mode and bead,
    # relative to the largest term of that bead's equation
    chain = Chain([1e-12, 1e12] * 5, 1.0)
    md = chain.modes(shapes=True)
    assert md.offsets is not None
    with mpmath.workdps(60):
        m, k = _string(chain)
        n = chain.n
        for w, u in zip(md.omega, md.offsets, strict=True):
            uu = [mpmath.mpf(float(x)) for x in u]
            w2 = mpmath.mpf(float(w)) ** 2
            for i in range(n):
                left = k[i] * (uu[i] - (uu[i - 1] if i else 0))
                right = k[i + 1] * (uu[i + 1] - uu[i]) if i < n - 1 else 0
                inertia = w2 * m[i] * uu[i]
                res = left - right - inertia
                scale = max(abs(k[i] * uu[i]), abs(inertia), abs(left), abs(right))
                scale = max(scale, abs(k[i] * (uu[i - 1] if i else 0)))
                if i < n - 1:
                    scale = max(scale, abs(k[i + 1] * uu[i + 1]))
                assert abs(res) <= 1e-12 * scale


def test_random_wide_chains_never_give_a_zero_frequency() -> None:
    # issue 11: 15 of 300 such chains returned a zero frequency
    rng = np.random.default_rng(300)
    worst = 0.0
    for _ in range(300):
        n = int(rng.integers(2, 13))
        chain = Chain(
            10 ** rng.uniform(-6, 6, n),
            10 ** rng.uniform(-3, 3, n),
            payload=0.0 if rng.random() < 0.3 else 10 ** rng.uniform(-6, 15),
        )
        ref = reference_omega(chain)
        w = chain.modes().omega
        assert np.all(w > 0)
        worst = max(worst, float(np.max(np.abs(w / ref - 1))))
    assert worst <= 1e-13  # measured: 6.7e-16


# ---------------------------------------------------------------- Sturm counts, refusals


def test_sturm_count_scalar_in_int_out(case2: Chain) -> None:
    from pendula import sturm_count

    c = case2.sturm_count(2.0, unit="Omega")
    assert type(c) is int and c == 8
    assert type(sturm_count(case2, 2.0, unit="Omega")) is int
    many = case2.sturm_count([1.0, 2.0], unit="Omega")
    assert isinstance(many, np.ndarray) and many.shape == (2,)
    one = case2.sturm_count([2.0], unit="Omega")
    assert isinstance(one, np.ndarray) and one.tolist() == [8]
    # the count is that of the frequencies: 8 below the gap (sqrt 2 .. 2 sqrt 2)
    Om = case2.modes().Omega
    assert int(np.sum(Om < 2.0)) == c


def test_all_modes_of_a_huge_chain_are_refused_with_an_estimate() -> None:
    chain = Chain.uniform(10**7, payload=1e3)
    with pytest.raises(TooLargeError, match=r"about .* h .*k=\.\.\..*band="):
        chain.modes()
    with pytest.raises(TooLargeError):
        chain.modes(shapes=True)


def test_work_limit_applies_to_bands_and_lets_k_through(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    chain = Chain.uniform(500, payload=10.0)
    w = chain.modes().omega
    monkeypatch.setattr(modes_module, "WORK_LIMIT", 500 * 100)
    with pytest.raises(TooLargeError, match="500-link"):
        chain.modes()
    with pytest.raises(TooLargeError):
        chain.modes(band=(0.0, float(w[-1])))
    np.testing.assert_allclose(chain.modes(k=100).omega, w[:100], rtol=1e-14)
    np.testing.assert_allclose(chain.modes(band=(0.0, float(w[50]))).omega, w[:51], rtol=1e-14)
