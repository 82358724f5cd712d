"""The harmonic balance's solver parts against second routes: the Jacobian's blocks against
the dense AFT product and the complex-step derivative of the whole residual, the chunked
assembly against one pass, the reduced factorisation against the full band, and the chord
corrector's stopping rule on a reproducer."""

from __future__ import annotations

import numpy as np
import pytest

from pendula import Chain, Damping
from pendula.nonlinear._banded import assemble, band_matvec
from pendula.nonlinear._fourier import FourierBasis
from pendula.nonlinear.system import HBSystem


def test_blocks_hold_the_dense_aft_product():
    """The Jacobian's blocks hold ``E_plus diag(p) E`` in its Toeplitz-plus-Hankel form from
    the samples' DFT (``fill_blocks``): against the dense triple product."""
    from pendula.nonlinear._band_jit import fill_blocks

    b = FourierBasis.make(6)
    p = np.random.default_rng(0).normal(size=(4, b.samples))
    dense = np.einsum("am,km,mb->kab", b.E_plus, p, b.E)
    d = np.zeros((4, 4, 1, 3, b.samples))  # links, part, variable, offset, samples
    d[:, 0, 0, 1] = p  # the angle rows' derivative by the link's own angle (no G, no scale)
    live = np.zeros((4, 1, 3), dtype=bool)
    live[0, 0, 1] = True
    blocks = np.zeros((4, 3, 3, b.size, 3, b.size))
    fill_blocks(d, live, np.array([0]), 6, 1.0, np.ones(4), np.ones(4), 1.0, 1, 0, blocks)
    # both are sums of M products of O(1) terms: rounding ~ M eps
    assert np.abs(blocks[:, 1, 0, :, 0, :] - dense).max() < 1e-13


@pytest.mark.parametrize(
    "damping, kappa",
    [("none", 0.0), ("joints+drag", 0.0), ("drag", 0.0), ("joints", 0.0), ("none", 0.2)],
)
def test_banded_jacobian_equals_the_dense_derivative(damping, kappa):
    """Every path of the Jacobian (the rates, accelerations and velocities in closed form,
    the angles and tensions by complex steps; joint dampers' rates by steps; the unfolding
    drag kappa) against the complex-step derivative of the whole residual."""
    chain = Chain([1.0, 0.5, 2.0, 0.7, 1.2], [0.5, 0.3, 0.4, 0.6, 0.2], payload=3.0)
    drag = [0.1, 0.2, 0.3, 0.4, 0.5]
    d = {"none": Damping(), "joints+drag": Damping(joints=0.3, drag=drag),
         "drag": Damping(drag=drag), "joints": Damping(joints=0.3)}[damping]  # fmt: skip
    s = HBSystem.from_chain(chain, d, 3)
    z = np.random.default_rng(1).normal(size=s.size) * 0.1
    w, a = 3.0, 0.05
    dense = np.empty((s.size, s.size))
    for j in range(s.size):  # complex step on the full residual, column by column
        e = np.zeros(s.size, complex)
        e[j] = 1e-30j
        dense[:, j] = s.residual(z + e, w, a, kappa).imag / 1e-30
    ab, kl = assemble(s.jacobian_blocks(z, w, a, kappa), s.width)
    banded = np.column_stack([band_matvec(ab, kl, col) for col in np.eye(s.size)])
    # the same derivatives by two routes, entries O(1): rounding only
    assert np.abs(dense - banded).max() < 1e-13 * np.abs(dense).max()
    assert kl == (s.width + 1) * 3 * s.N - 1  # block-banded, not dense


@pytest.mark.parametrize("joints", [0.0, 0.01])
def test_jacobian_in_chunks_equals_the_whole(monkeypatch, joints):  # type: ignore[no-untyped-def]
    """The pointwise derivatives taken over chunks of links (with a halo of 2w links each
    side, whose rows are dropped) give the same Jacobian, to the last bit, as one pass over
    the chain: every row's residuals reach only w neighbours (7-link chunks of a 50-link
    chain with joint dampers, w = 2, cut everywhere a chunk can)."""
    import pendula.nonlinear.system as system

    chain = Chain.periodic(50, masses=[1.0, 0.25], lengths=0.02, payload=10.0)
    s = HBSystem.from_chain(chain, Damping(drag=0.05, joints=joints), 3)
    z = np.random.default_rng(0).normal(size=s.size) * 1e-2
    whole = s.jacobian_blocks(z, 3.0, 1e-3)
    monkeypatch.setattr(system, "CHUNK", 7)
    assert np.array_equal(s.jacobian_blocks(z, 3.0, 1e-3), whole)


@pytest.mark.parametrize("kappa", [0.0, 0.3])
@pytest.mark.parametrize("drag", [0.0, 0.05])
def test_closed_form_derivatives_equal_the_complex_steps(monkeypatch, drag, kappa):  # type: ignore[no-untyped-def]
    """The angles' and tensions' pointwise derivatives in closed form (no joint dampers)
    against the complex steps of the time residual itself, at large angles (0.5 rad, where
    every sin and cos term counts) on a chain with uneven masses and lengths, its first and
    last links included. Complex steps are exact to rounding, so the two blocks agree to
    rounding: each entry a sum of M = 8 (H + 1) samples' products, ~1e-15 of the largest
    entry; 1e-12 is a thousandfold margin (a wrong term is O(1) of its entries)."""
    import pendula.nonlinear.system as system

    chain = Chain([1.0, 0.25, 2.0, 0.5, 3.0], [0.1, 0.3, 0.2, 0.25, 0.15])
    s = HBSystem.from_chain(chain, Damping(drag=drag), 3)
    z = np.random.default_rng(1).normal(size=s.size) * 0.5
    closed = s.jacobian_blocks(z, 3.0, 1e-2, kappa)
    monkeypatch.setattr(system, "CLOSED_FORM", False)
    steps = s.jacobian_blocks(z, 3.0, 1e-2, kappa)
    assert np.abs(closed - steps).max() < 1e-12 * np.abs(steps).max()


@pytest.mark.parametrize(
    "damping", [Damping(), Damping(drag=0.05), Damping(drag=0.05, joints=0.01)]
)
def test_reduced_solve_equals_the_full_band(monkeypatch, damping):  # type: ignore[no-untyped-def]
    """The Jacobian with the horizontal harmonics eliminated link by link solves as the full
    banded LU does: two backward-stable solves of one system, apart by the condition number
    times rounding (~1e4 x 1e-16 here; 1e-10 leaves a hundredfold margin). The chains'
    Jacobians have the structure the reduction needs, so it is the one used."""
    import pendula.nonlinear.system as system
    from pendula.nonlinear._reduced import ReducedLU

    chain = Chain.periodic(30, masses=[1.0, 0.25], lengths=0.03, payload=10.0)
    s = HBSystem.from_chain(chain, damping, 3)
    rng = np.random.default_rng(0)
    z, r = rng.normal(size=s.size) * 1e-2, rng.normal(size=(s.size, 2))
    reduced = s.factor(z, 3.0, 1e-3)
    assert isinstance(reduced, ReducedLU)
    monkeypatch.setattr(system, "REDUCE", False)
    full = s.factor(z, 3.0, 1e-3).solve(r)
    assert np.abs(reduced.solve(r) - full).max() < 1e-10 * np.abs(full).max()


def test_chord_does_not_stop_on_an_accidentally_small_rate():  # type: ignore[no-untyped-def]
    """The review's reproducer: R = z - z*, a kept factorisation whose chord contracts the
    error's components by 0 and 0.2, a start error (1e-3, 1e-9). The second step's ratio to
    the first is 1.6e-7 (the fast component gone), which a measured-rate estimate took for
    the rate and stopped with 4e-11 left, 40 tol; bounded by the admissible rate RATE the
    error left at the stop is below tol."""
    from pendula.nonlinear.newton import TOL, Linearization, newton_bordered

    zstar = np.array([1.0, 1.0])

    class System:
        def residual(self, z, omega, amplitude):  # type: ignore[no-untyped-def]
            return z - zstar

    class Old:
        singular = False

        def solve(self, r):  # type: ignore[no-untyped-def]
            return np.asarray(r) * np.array([1.0, 0.8])  # J_old^-1: contractions 0, 0.2

    lin = Linearization(Old(), np.zeros(2), np.zeros(2))  # type: ignore[arg-type]
    z0 = zstar + np.array([1e-3, 1e-9])
    sol, _ = newton_bordered(System(), z0, 1.0, "omega", 0.0, np.zeros(2), 1.0, 1.0,  # type: ignore[arg-type]
                             lin)  # fmt: skip
    assert np.abs(sol.z - zstar).max() <= TOL


@pytest.mark.parametrize("kl", [1, 4, 9])
def test_banded_lu_solves_as_a_dense_lu(kl):  # type: ignore[no-untyped-def]
    """The banded LU (pivot search over each column's nonzero extent, the factors packed by
    their columns' nonzero runs) against numpy's dense LU on random banded matrices whose
    small diagonal forces row interchanges, with structural zeros inside the band (the
    runs then stop short of the band's edge), several right-hand sides at once. Both are
    backward stable: they agree to the condition number times rounding; the bound uses the
    computed condition number with a hundredfold margin on eps."""
    from pendula.nonlinear._banded import BandedLU

    rng = np.random.default_rng(kl)
    P = 60
    A = np.zeros((P, P))
    for d in range(-kl, kl + 1):
        i = np.arange(max(0, -d), min(P, P - d))
        A[i, i + d] = rng.normal(size=i.size) * (rng.random(i.size) < 0.7)
    A[np.arange(P), np.arange(P)] *= 1e-3  # pivoting is needed
    A[np.arange(P), np.arange(P)] += 1e-6
    ab = np.zeros((3 * kl + 1, P))
    for d in range(-kl, kl + 1):  # A[r, r + d] = ab[2 kl - d, r + d]
        i = np.arange(max(0, -d), min(P, P - d))
        ab[2 * kl - d, i + d] = A[i, i + d]
    assert np.allclose(band_matvec(ab, kl, np.ones(P)), A @ np.ones(P), rtol=0, atol=1e-12)
    lu = BandedLU.factor(ab, kl)
    assert not lu.singular
    assert np.any(lu.piv != np.arange(P))  # rows were interchanged
    b = rng.normal(size=(P, 3))
    x, ref = lu.solve(b), np.linalg.solve(A, b)
    bound = 100 * np.finfo(float).eps * np.linalg.cond(A)
    assert np.abs(x - ref).max() <= bound * np.abs(ref).max()
    assert np.abs(lu.solve(b[:, 0]) - x[:, 0]).max() == 0.0  # one column as several


@pytest.mark.parametrize(
    "where", ["X_h coupled to a neighbour", "a mean in a dynamic row", "B G beyond the band"]
)
def test_reduction_refuses_blocks_without_its_structure(where):  # type: ignore[no-untyped-def]
    """The reduction relies on the horizontal harmonics entering only their own link's
    diagonal block and the means only the kinematic rows; blocks without that structure
    are refused (None: the caller factorises the full band), never reduced wrongly."""
    from pendula.nonlinear._reduced import reduce_blocks

    chain = Chain.periodic(6, masses=[1.0, 0.25], lengths=0.1, payload=10.0)
    s = HBSystem.from_chain(chain, Damping(drag=0.05), 2)
    z = np.random.default_rng(0).normal(size=s.size) * 1e-2
    blocks = s.jacobian_blocks(z, 3.0, 1e-3)
    N, w = s.N, s.width
    assert reduce_blocks(blocks, w, N) is not None
    bad = blocks.copy()
    if where == "X_h coupled to a neighbour":
        bad[2, w + 1, 2 * N + 1, 2 * N + 2] = 0.1
    elif where == "a mean in a dynamic row":
        bad[2, w, 0, 2 * N] = 0.1
    else:  # row 2's q coupled to the X_h of link 3, whose G reaches link 4: offset 2 > w
        bad[2, w + 1, 0, 2 * N + 1] = 0.1
        bad[3, w + 1, 2 * N + 1, 0] = 0.1
    assert reduce_blocks(bad, w, N) is None


def test_factorisations_reusing_scratch_stay_independent():  # type: ignore[no-untyped-def]
    """A system reuses its factorisation's scratch arrays (the blocks, the reduced band):
    a factorisation made earlier must still solve as it did after later ones overwrote
    them (its factors are its own), and a later one as a fresh system's, bit for bit."""
    chain = Chain.periodic(12, masses=[1.0, 0.25], lengths=0.05, payload=10.0)
    rng = np.random.default_rng(3)
    s = HBSystem.from_chain(chain, Damping(drag=0.05), 3)
    z1, z2 = rng.normal(size=(2, s.size)) * 1e-2
    r = rng.normal(size=s.size)
    first = s.factor(z1, 3.0, 1e-3)
    before = first.solve(r)
    second = s.factor(z2, 2.0, 1e-3)
    assert np.array_equal(first.solve(r), before)
    fresh = HBSystem.from_chain(chain, Damping(drag=0.05), 3)
    assert np.array_equal(second.solve(r), fresh.factor(z2, 2.0, 1e-3).solve(r))
    assert np.array_equal(before, fresh.factor(z1, 3.0, 1e-3).solve(r))


@pytest.mark.parametrize("joints", [0.0, 1e-3])
def test_memory_estimate_counts_the_factorisations_arrays(joints):  # type: ignore[no-untyped-def]
    """The memory guard's peak (``peak_bytes``) against the arrays a factorisation really
    holds: the scratch (blocks and reduced band) exactly, each factorisation's arrays at
    most its bound (packed factors within the band), and two factorisations' worth."""
    from pendula.nonlinear._setup import peak_bytes

    chain = Chain.periodic(10, masses=[1.0, 0.25], lengths=0.05, payload=10.0)
    s = HBSystem.from_chain(chain, Damping(drag=0.05, joints=joints), 3)
    z = np.random.default_rng(0).normal(size=s.size) * 1e-2
    lu = s.factor(z, 3.0, 1e-3)
    scratch = sum(a.nbytes for a in s._scratch.values())
    held = sum(getattr(lu, k).nbytes for k in ("GT", "D", "BxT"))
    held += sum(getattr(lu.lu, k).nbytes for k in ("L", "U", "diag"))
    N, n, w = s.N, s.n, s.width
    q, nc = 2 * N, 2 * w + 1
    band = 8 * n * q * (3 * ((w + 1) * q - 1) + 1)
    assert scratch == 8 * n * nc * (3 * N) ** 2 + band
    bound = (peak_bytes(n, 3, w) - scratch) / 2  # one factorisation's share
    assert held <= bound
    assert held >= 0.5 * bound  # a bound, not a guess: the factors fill most of the band
