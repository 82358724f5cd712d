"""Poles and zeros of every output against exact arithmetic and the sub-chain theorems."""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
import sympy as sp

from pendula import Chain, Damping, ParameterError
from pendula.frequency.export import to_scipy
from pendula.frequency.poles import pole_zero_map
from pendula.frequency.zeros import undamped_zeros

OUTPUTS = ("angle", "offset", "position", "acceleration")


def exact_zeros(masses, lengths, payload, output: str, mass: int) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Zeros ``w`` (``s = +- i w``) of the undamped transfer function from the cart's
    acceleration, from the reduced rational function in ``lambda = w^2`` (sympy, exact)."""
    lam = sp.symbols("lam")
    n = len(masses)
    m = [sp.Rational(x) for x in masses]
    m[-1] += sp.Rational(payload)
    ell = [sp.Rational(x) for x in lengths]
    g = sp.Rational(981, 100)
    S = [sum(m[j:]) for j in range(n)]
    k = [g * S[j] / ell[j] for j in range(n)] + [0]
    Z = sp.zeros(n, n)
    for i in range(n):
        Z[i, i] = k[i] + k[i + 1] - lam * m[i]
        if i + 1 < n:
            Z[i, i + 1] = Z[i + 1, i] = -k[i + 1]
    y = Z.LUsolve(sp.Matrix(m))  # offsets per unit cart acceleration
    i = mass - 1
    if output == "offset":
        h = y[i]
    elif output == "angle":
        h = (y[i] - (y[i - 1] if i else 0)) / ell[i]
    else:  # X_i / x = 1 - u_i / x = 1 + lam y_i (position: the same over s^2)
        h = 1 + lam * y[i]
    num, _ = sp.fraction(sp.cancel(sp.together(h)))
    poly = sp.Poly(num, lam)
    if poly.degree() < 1:
        return np.zeros(0, dtype=complex)
    with mp.workdps(60):
        coeffs = [mp.mpf(sp.Rational(c).p) / mp.mpf(sp.Rational(c).q) for c in poly.all_coeffs()]
        roots = [complex(r) for r in mp.polyroots(coeffs, maxsteps=4000, extraprec=2000)]
    return np.sort_complex(np.sqrt(np.array(roots, dtype=complex)))


def assert_same(a: np.ndarray, b: np.ndarray, rtol: float) -> None:
    assert a.size == b.size, (a, b)
    for z in a:
        assert np.min(np.abs(b - z)) <= rtol * abs(z), (z, b)


CHAINS = [
    ([1], [1], 0),
    ([1, 2], [1, "1/2"], 3),
    (["1/2", 1, 3], [1, 2, "1/3"], 5),
    ([1, "1/4", 1, "1/4"], [1, 1, 1, 1], 1000),
    ([2, "1/1000", 1, 3], ["1/10", 1, 5, 1], 10**9),
]


@pytest.mark.parametrize("spec", CHAINS, ids=lambda c: f"n{len(c[0])}")
@pytest.mark.parametrize("output", OUTPUTS)
def test_undamped_zeros_against_sympy(spec, output: str) -> None:  # type: ignore[no-untyped-def]
    masses, lengths, payload = spec
    chain = Chain(
        [float(sp.Rational(x)) for x in masses],
        [float(sp.Rational(x)) for x in lengths],
        payload=float(payload),
    )
    for mass in range(1, chain.n + 1):
        ref = exact_zeros(masses, lengths, payload, output, mass)
        got = np.sort_complex(undamped_zeros(chain, output, mass))
        assert_same(got, ref, 1e-10)
        pz = pole_zero_map(chain, output=output, mass=mass)
        assert pz.zeros.size == 2 * ref.size


def test_experiment_chain_zero_counts_and_theorems(experiment: Chain) -> None:
    """Issue 10: n = 19. The payload's X_n has no zeros (the old dense pencil found 20 and
    32); mass 11 has the 2 x 8 natural frequencies of the 8 masses below it, held at 11."""
    n = experiment.n
    counts = {
        out: [pole_zero_map(experiment, output=out, mass=i).zeros.size for i in (19, 11, 1)]
        for out in OUTPUTS
    }
    assert counts["position"] == counts["acceleration"] == [0, 16, 36]
    assert counts["angle"] == [0, 16, 36]
    assert counts["offset"] == [36, 36, 36]
    sub = Chain(experiment.masses[11:], experiment.lengths[11:], payload=experiment.payload)
    z = pole_zero_map(experiment, output="acceleration", mass=11).zeros
    np.testing.assert_allclose(np.sort(z.imag[z.imag > 0]), sub.modes().omega, rtol=1e-13)
    # angle: the free-free sub-string of masses 11..19 (mass 11 free), dense and independent
    lin = experiment.linear()
    k, m = lin.springs[11:], lin.bead_masses[10:]
    Kff = np.zeros((m.size, m.size))
    for j, kj in enumerate(k):  # spring between bead j and j + 1 of the sub-string
        Kff[j : j + 2, j : j + 2] += kj * np.array([[1, -1], [-1, 1]])
    from scipy.linalg import eigh

    w2 = eigh(Kff, np.diag(m), eigvals_only=True)[1:]
    za = pole_zero_map(experiment, output="angle", mass=11).zeros
    np.testing.assert_allclose(np.sort(za.imag[za.imag > 0]), np.sqrt(w2), rtol=1e-10)
    # offsets: at each real zero the exact (mpmath) offset vanishes
    for i in (19, 11):
        for w in undamped_zeros(experiment, "offset", i):
            if abs(w.imag) > 0:
                continue
            h = 1e-6
            rel = _offset_mp(experiment, float(w.real), i) / _offset_mp(
                experiment, float(w.real) * (1 + h), i
            )
            # |u(w)| / |u(w (1 + h))| ~ |dw / w| / h, so h * rel is the zero's relative
            # error: measured 4.55e-11 (mass 19), 0.455 of the bound. Not loosened: the offset
            # zeros' accuracy (2e5 eps) is reported as an open question (issue 20 audit).
            assert h * rel < 1e-10
    assert n == 19


def _offset_mp(chain: Chain, w: float, i: int) -> float:
    with mp.workdps(40):
        lin = chain.linear()
        k = [mp.mpf(float(x)) for x in lin.springs] + [mp.mpf(0)]
        m = [mp.mpf(float(x)) for x in lin.bead_masses]
        n = chain.n
        lam = mp.mpf(w) ** 2
        Z = mp.matrix(n, n)
        for j in range(n):
            Z[j, j] = k[j] + k[j + 1] - lam * m[j]
            if j + 1 < n:
                Z[j, j + 1] = Z[j + 1, j] = -k[j + 1]
        y = mp.lu_solve(Z, mp.matrix(m))
        return float(abs(y[i - 1]))


def test_drag_poles_against_absolute_quadratic_eigenproblem(make_random_chain) -> None:  # type: ignore[no-untyped-def]
    chain = make_random_chain(6)
    d = Damping(joints=0.1, drag=np.linspace(0.2, 0.8, 6))
    pz = pole_zero_map(chain, damping=d, output="acceleration", mass=3)
    # the string in the offsets: m u'' + C_u u' + K_u u = ..., C_u from the dissipation
    n = chain.n
    T = np.diag(1 / chain.lengths) - np.diag(1 / chain.lengths[1:], -1)  # phi = T u
    Cp = d.phi_damping_matrix(chain) - np.linalg.inv(T).T @ np.diag(
        d.drag_coefficients(n)
    ) @ np.linalg.inv(T)  # the joints alone, from the angle form
    Cu = T.T @ Cp @ T + np.diag(d.drag_coefficients(n))
    Ku = chain.linear().string_stiffness_dense()
    M = np.diag(chain.linear().bead_masses)
    A = np.block(
        [[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, Ku), -np.linalg.solve(M, Cu)]]
    )
    ref = np.linalg.eigvals(A)
    assert_same(np.sort_complex(pz.poles), np.sort_complex(ref), 1e-9)
    assert np.all(pz.poles.real < 0)


@pytest.mark.parametrize("output", OUTPUTS)
def test_state_space_with_drag_matches_the_frf(make_random_chain, output: str) -> None:  # type: ignore[no-untyped-def]
    chain = make_random_chain(7)
    d = Damping(joints=0.2, drag=0.3, beta=1e-3)
    ss = to_scipy(chain, output, 4, d)
    w = np.geomspace(0.3, 60, 25)
    H = np.array(
        [(ss.C @ np.linalg.solve(1j * wi * np.eye(ss.A.shape[0]) - ss.A, ss.B))[0, 0] for wi in w]
    )
    r = chain.frequency_response(w, output=output, masses=4, input="acceleration", damping=d)
    scale = 1.0 if output != "acceleration" else 1.0
    np.testing.assert_allclose(r.response[:, 0] * scale, H, rtol=1e-8)


@pytest.mark.parametrize("damping", [Damping.air_drag(1e-9), Damping.rayleigh(beta=1e-12)])
@pytest.mark.parametrize("output", OUTPUTS)
def test_damped_zeros_tend_to_the_undamped_ones(experiment: Chain, damping, output) -> None:  # type: ignore[no-untyped-def]
    """Light drag or beta damping moves each zero by little and adds none but the slow
    real zero of drag's rigid-body decay (``|s| ~ c / m``)."""
    for mass in (19, 11, 1):
        z0 = pole_zero_map(experiment, output=output, mass=mass).zeros
        z1 = pole_zero_map(experiment, damping=damping, output=output, mass=mass).zeros
        z1 = z1[np.abs(z1) > 1e-6]
        assert_same(np.sort_complex(z1), np.sort_complex(z0), 1e-6)


@pytest.mark.parametrize(
    "damping", [Damping.joint(1e-3), Damping.rayleigh(alpha=0.1), Damping.modal(0.02)]
)
def test_unverified_damped_zeros_are_refused_not_guessed(experiment: Chain, damping) -> None:  # type: ignore[no-untyped-def]
    """Beyond the small chains where the dense pencil is checked, no zeros are returned by
    default (the status says so), and asking for them is a clear error."""
    pz = pole_zero_map(experiment, damping=damping, output="position", mass=11)
    assert pz.zeros.size == 0 and pz.zeros_status.startswith("not computed")
    assert pz.poles.size == 2 * experiment.n
    with pytest.raises(ParameterError, match="zeros"):
        pole_zero_map(experiment, damping=damping, output="position", mass=11, zeros=True)
    small = Chain.uniform(3, payload=1.0)
    assert pole_zero_map(small, damping=damping, output="position", mass=2).zeros_status == "dense"
