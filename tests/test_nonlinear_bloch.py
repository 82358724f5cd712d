"""Nonlinear Bloch waves of the infinite uniform-tension chain (pendula.nonlinear.bloch).

Independent references: the closed-form linear dispersion of the diatomic beaded string and
pendula.lattice's equivalent-lattice dispersion (small amplitude); the hand-derived
monatomic coefficient ``c = omega_0 (3 - sec^2(k/2)) / 16`` and its long-wave limit, the
inextensible string's ``A^2 / 8`` (the perturbation formula); harmonic balance against the
perturbation result, the error falling as ``A^2``; a two-bead cell of identical beads
against the one-bead cell (a second route through the Bloch closure).
"""

from __future__ import annotations

import numpy as np
import pytest

from pendula import Chain, ParameterError
from pendula.nonlinear import bloch_gap_edges, nonlinear_dispersion, weak_bloch_dispersion
from pendula.nonlinear._bloch_cell import Cell, cell_of, linear_bloch, slopes
from pendula.nonlinear._bloch_hb import BlochSystem

CASE2 = Chain.from_ratios(8, mu=0.25, rho=1e3)
CASE3 = Chain.from_ratios(8, kappa=0.2, rho=1e3)
MONO = Chain.uniform(6, payload=1e3)
APERIODIC = Chain([1.0, 2.0, 3.0], [1.0, 1.0, 1.0], payload=1e3)


def diatomic(chain: Chain, k: np.ndarray) -> np.ndarray:
    """Both branches of the diatomic beaded string under tension T0 = g m_t, closed form:
    omega^4 - (s1 + s2)(1/m1 + 1/m2) omega^2 + 4 s1 s2 sin^2(k/2) / (m1 m2) = 0, s_i = T0/l_i."""
    T0 = chain.g * chain.payload
    (m1, m2), (l1, l2) = chain.masses[:2], chain.lengths[:2]
    s1, s2 = T0 / l1, T0 / l2
    b = (s1 + s2) * (1 / m1 + 1 / m2)
    c = 4 * s1 * s2 * np.sin(k / 2) ** 2 / (m1 * m2)
    disc = np.sqrt(b * b - 4 * c)
    return np.sqrt(np.stack(((b - disc) / 2, (b + disc) / 2)))


@pytest.mark.parametrize("chain", [CASE2, CASE3], ids=["case2", "case3"])
def test_small_amplitude_is_the_linear_dispersion(chain):
    # 1 nrad: the shift c A^2 is below 1e-18 c, under 1e-13 relative even at pi - 1e-3
    # where c ~ C / (pi - k)^2 ~ 1e8 rad/s (c measured below); the rest is rounding.
    # k = pi itself has no nonlinear Bloch wave (the chain would heave without bound).
    k = np.array([0.3, 1.5, 2.9, np.pi - 1e-3])
    exact = diatomic(chain, k)
    from pendula.lattice.bands import bloch_frequencies
    from pendula.lattice.equivalent import equivalent_lattice

    lattice = bloch_frequencies(equivalent_lattice(chain), k).T  # (branch, k)
    np.testing.assert_allclose(lattice, exact, rtol=1e-12)  # the same lattice
    for branch in (1, 2):
        d = nonlinear_dispersion(chain, k, [1e-9], branch=branch, harmonics=5)
        np.testing.assert_allclose(d.omega[0], exact[branch - 1], rtol=1e-9)
        np.testing.assert_allclose(d.linear_omega, exact[branch - 1], rtol=1e-12)


def test_monatomic_small_amplitude_and_closed_form_shift():
    k = np.array([0.02, 0.7, 1.9, 2.8])
    T0, m, l = MONO.g * MONO.payload, 1.0, 1.0
    w0 = 2 * np.sqrt(T0 / (m * l)) * np.sin(k / 2)
    d = nonlinear_dispersion(MONO, k, [1e-9], harmonics=3)
    np.testing.assert_allclose(d.omega[0], w0, rtol=1e-9)
    w = weak_bloch_dispersion(MONO, k)
    # the hand derivation (docs/nonlinear.md): c / omega_0 = (3 - sec^2(k/2)) / 16
    np.testing.assert_allclose(w.relative_shift, (3 - 1 / np.cos(k / 2) ** 2) / 16, rtol=1e-11)
    # long waves: the inextensible string's exact travelling wave has the tension
    # T0 / <cos phi>, so omega / omega_0 = 1 + A^2 / 8 + O(A^4) (k -> 0, error O(k^2))
    assert abs(w.relative_shift[0] - 1 / 8) < 1e-4


CASES = [
    (MONO, 1, 0.7), (MONO, 1, 2.4),
    (CASE2, 1, 0.5), (CASE2, 1, 2.2), (CASE2, 2, 1.0), (CASE2, 2, 2.6),
    (CASE3, 1, 1.2), (CASE3, 2, 2.0),
]  # fmt: skip


@pytest.mark.parametrize(("chain", "branch", "k"), CASES)
def test_harmonic_balance_tends_to_the_perturbation_result(chain, branch, k):
    # (omega - omega_0) / (c A^2) - 1 = d A^2 + O(A^4): the Lindstedt series is in A^2
    # (the motion is odd under phi -> -phi with a half-period shift), so halving A divides
    # the error by 4, up to a relative O(A^2) (A^2 / (pi - k)^2 < 0.03 here, the expansion
    # parameter near the zone's end); and at 5 mrad the error is well under 1 %.
    amps = np.array([5e-3, 1e-2])
    d = nonlinear_dispersion(chain, [k], amps, branch=branch, harmonics=7)
    err = (d.omega[:, 0] - d.linear_omega[0]) / (d.shift[0] * amps**2) - 1
    assert abs(err[0]) < 1e-2
    assert 3.6 < err[1] / err[0] < 4.4


def test_two_identical_beads_per_cell_are_the_monatomic_chain():
    # the same infinite chain seen with a cell of two beads: wavenumber 2k per cell, the
    # Bloch closure then couples different rods; frequencies must agree to the solver's
    # tolerance (1e-12 relative step, the two systems' rounding)
    one = cell_of(MONO)
    two = Cell(np.ones(2), np.ones(2), one.T0, one.omega0)
    k, A = 0.9, 0.05
    out = []
    for cell, kk in ((one, k), (two, 2 * k)):
        w0, U = linear_bloch(cell, kk, 1)
        sig = slopes(cell, kk, U)
        ref = int(np.argmax(np.abs(sig)))
        s = BlochSystem(cell, kk, 7)
        z, w = s.solve(s.linear_guess(U, sig, ref, 1e-6), w0, 1e-6, ref)
        for a in np.geomspace(1e-6, A, 12)[1:]:
            z, w = s.solve(z * 1.0, w, a, ref)
        out.append(w)
    assert abs(out[1] / out[0] - 1) < 1e-11


def test_lower_gap_edge_moves_linearly_with_amplitude():
    # near k = pi: omega_0 = w_e - alpha d^2 and c = -C / d^2, so the branch's largest
    # frequency at amplitude A is w_e - 2 sqrt(alpha C) A (at d^4 = C A^2 / alpha); the
    # next terms are O(A^2), so the slope's relative error falls as A (measured 1.2e-4 at
    # 0.1 mrad, 3.5e-4 at 0.3 mrad with 9 harmonics)
    e = bloch_gap_edges(CASE2, [1e-4, 4e-4], harmonics=5)
    e.plot()
    assert e.to_xarray()["lower"].size == 2
    assert e.linear[0] == pytest.approx(np.sqrt(2) * CASE2.omega0, rel=1e-12)
    slope = (e.lower - e.linear[0]) / e.amplitudes
    err = slope / e.lower_slope - 1
    assert np.all(np.abs(err) < 3e-3)
    assert 2.0 < err[1] / err[0] < 8.0
    # where: d^4 = C A^2 / alpha, i.e. d ~ sqrt(A)
    d = np.pi - e.lower_k
    assert 1.6 < d[1] / d[0] < 2.4


@pytest.mark.parametrize("mu", [0.25, 0.5])
def test_lower_edge_slope_closed_form(mu):
    # diatomic masses m, mu m (mu < 1), equal rods: at k = pi the heavy beads swing, the
    # light ones rest; alpha = s / (4 m w_e (1 - mu)) from the quartic, C = w_e (1 + mu) / 4
    # from the formula (docs/nonlinear.md), so 2 sqrt(alpha C) = sqrt((1 + mu) / (1 - mu)) / 2
    # in Omega units (s / m = omega0^2); the code's constants are Richardson-extrapolated
    # from d = 1e-3, 2e-3 (error O(d^4) ~ 1e-12)
    from pendula.nonlinear.bloch import _zone_edge_constants

    chain = Chain.from_ratios(6, mu=mu, rho=1e3)
    w_e, alpha, C = _zone_edge_constants(cell_of(chain), 1, np.pi)
    w0 = chain.omega0
    assert w_e == pytest.approx(np.sqrt(2) * w0, rel=1e-13)
    assert C == pytest.approx(w_e * (1 + mu) / 4, rel=1e-8)
    assert alpha == pytest.approx(w0**2 / (4 * w_e * (1 - mu)), rel=1e-8)
    assert 2 * np.sqrt(alpha * C) / w0 == pytest.approx(np.sqrt((1 + mu) / (1 - mu)) / 2, rel=1e-8)


def test_branch_above_falls_into_the_gap_towards_the_zone_end():
    # no smallest frequency: c = -C' / d^2 beats the linear rise alpha' d^2, so at fixed
    # amplitude the branch above keeps falling as d shrinks (harmonic balance, each wave
    # resolved: 9 and 13 harmonics agree to 1e-6)
    from pendula.nonlinear.bloch import _continue

    cell = cell_of(CASE2)
    A, prev, last = 1e-3, None, np.inf
    for d in (0.3, 0.05, 0.01, 0.004):
        k = np.pi - d
        w = _continue(BlochSystem(cell, k, 9), k, 2, np.array([A]), prev)[0]
        s13 = BlochSystem(cell, k, 13)
        phi, tau = BlochSystem(cell, k, 9).split(w.z)
        pad = np.zeros((cell.n, 8))
        z13 = s13.join(np.hstack((phi, pad)), np.hstack((tau, pad)))
        start = type(w)(w.omega, w.min_tension, z13)
        fine = _continue(s13, k, 2, np.array([A]), start)[0]
        assert w.omega < last and w.min_tension > 0
        assert abs(fine.omega / w.omega - 1) < 1e-6
        last, prev = w.omega, w
    assert last < 0.98 * linear_bloch(cell, np.pi, 2)[0]


def test_results_export_and_plot():
    d = nonlinear_dispersion(CASE2, [1.0, 2.0], [1e-3, 2e-2], harmonics=3, unit="Omega")
    ds = d.to_xarray()
    assert ds["omega"].shape == (2, 2) and ds["omega"].attrs["units"] == "rad/s"
    np.testing.assert_allclose(d.frequencies, d.omega / CASE2.omega0)
    assert "NonlinearDispersion" in repr(d)
    d.plot()
    w = weak_bloch_dispersion(CASE2, np.linspace(0.1, 3.0, 5), branch=2)
    assert w.to_xarray()["shift"].size == 5
    w.plot()
    np.testing.assert_allclose(w.omega(0.01), w.linear_omega + w.shift * 1e-4)
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: nonlinear_dispersion(CASE2, [0.0], [1e-3]), "wavenumbers"),
        (lambda: nonlinear_dispersion(CASE2, [np.pi], [1e-3]), "wavenumbers"),
        (lambda: nonlinear_dispersion(CASE2, [1.0], [1.5]), "amplitudes"),
        (lambda: nonlinear_dispersion(CASE2, [1.0], [-1e-3]), "amplitudes"),
        (lambda: nonlinear_dispersion(CASE2, [1.0], [1e-3], branch=3), "branch"),
        (lambda: nonlinear_dispersion(CASE2, [1.0], [1e-3], harmonics=0), "harmonics"),
        (lambda: nonlinear_dispersion(CASE2, [1.0], [1e-3], tension=-1.0), "tension"),
        (lambda: nonlinear_dispersion(Chain.uniform(3), [1.0], [1e-3]), "tension"),
        (lambda: nonlinear_dispersion(APERIODIC, [1.0], [1e-3]), "chain"),
        (lambda: nonlinear_dispersion("case2", [1.0], [1e-3]), "chain"),
        (lambda: weak_bloch_dispersion(CASE2, [1.0], branch=0), "branch"),
        (lambda: bloch_gap_edges(MONO, [1e-3]), "gap"),
        (lambda: nonlinear_dispersion(CASE2, [1.0], [1e-3], unit="furlong"), "unit"),
    ],
)
def test_bad_input_is_one_line_naming_the_parameter(call, name):
    with pytest.raises(ParameterError) as info:
        call()
    msg = str(info.value)
    assert name in msg and "\n" not in msg


def test_finite_chain_softening_is_the_payloads_not_the_lattices():
    # docs/nonlinear.md's comparison: the infinite chain's c / omega_0 does not depend on the
    # tension (omega scales as sqrt(T0), so does c: exact), while the finite chain's gap-edge
    # mode softens in proportion to its payload (the payload's heave at 2 omega swings the
    # common tension by 4 omega^2 dL / g, proportional to rho in Omega units): a quarter of
    # the payload, about a quarter of the coefficient (measured 4.2; the linear modes move
    # by 1 % between the two payloads), and three orders of magnitude above the lattice's
    from pendula import backbone

    k = [np.pi - np.pi / 8]
    rel = [weak_bloch_dispersion(CASE2, k, tension=t).relative_shift[0] for t in (1e3, 4e3)]
    assert rel[0] == pytest.approx(rel[1], rel=1e-12)
    coeff = []
    for rho in (1000.0, 250.0):
        chain = Chain.from_ratios(15, mu=0.25, rho=rho)
        b = backbone(chain, [1e-4], mode=8, harmonics=5)
        coeff.append((b.omega[0] / b.linear_omega - 1) / 1e-8)
    assert 3.5 < coeff[0] / coeff[1] < 5.0
    assert coeff[0] < 1000 * rel[0] < 0
