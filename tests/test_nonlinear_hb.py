"""Harmonic balance of the nonlinear chain (pendula.nonlinear) against independent results:
the linear FRF at small amplitude, the exact period of a pendulum, long nonlinear time
simulations (levels and stability), and a dense harmonic balance of the angle equations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import root
from scipy.special import ellipk

from pendula import Chain, Damping, ParameterError, simulate
from pendula.nonlinear import backbone, isolation_limit, nonlinear_frequency_response
from pendula.nonlinear._banded import assemble, band_matvec
from pendula.nonlinear._fourier import FourierBasis, product_matrices
from pendula.nonlinear._setup import start
from pendula.nonlinear.continuation import trace
from pendula.nonlinear.floquet import initial_state, is_stable, multipliers
from pendula.nonlinear.system import HBSystem
from pendula.time.excitations import Harmonic

G = 9.81


# ---------------------------------------------------------------------- building blocks
def test_product_matrices_equal_the_dense_aft_product():
    b = FourierBasis.make(6)
    p = np.random.default_rng(0).normal(size=(4, b.samples))
    dense = np.einsum("am,km,mb->kab", b.E_plus, p, b.E)
    # both are sums of M products of O(1) terms: rounding ~ M eps
    assert np.abs(product_matrices(p, 6) - dense).max() < 1e-13


@pytest.mark.parametrize("damped", [False, True])
def test_banded_jacobian_equals_the_dense_derivative(damped):
    chain = Chain([1.0, 0.5, 2.0, 0.7, 1.2], [0.5, 0.3, 0.4, 0.6, 0.2], payload=3.0)
    d = Damping(joints=0.3, drag=[0.1, 0.2, 0.3, 0.4, 0.5]) if damped else Damping()
    s = HBSystem.from_chain(chain, d, 3)
    z = np.random.default_rng(1).normal(size=s.size) * 0.1
    w, a = 3.0, 0.05
    dense = np.empty((s.size, s.size))
    for j in range(s.size):  # complex step on the full residual, column by column
        e = np.zeros(s.size, complex)
        e[j] = 1e-30j
        dense[:, j] = s.residual(z + e, w, a).imag / 1e-30
    ab, kl = assemble(s.jacobian_blocks(z, w, a), s.width)
    banded = np.column_stack([band_matvec(ab, kl, col) for col in np.eye(s.size)])
    # the same derivatives by two routes, entries O(1): rounding only
    assert np.abs(dense - banded).max() < 1e-13 * np.abs(dense).max()
    assert kl == (s.width + 1) * 3 * s.N - 1  # block-banded, not dense


# ---------------------------------------------------------------------- a. linear limit
@pytest.mark.parametrize(
    "damping", [Damping(), Damping(joints=0.05, drag=0.02)], ids=["undamped", "joints+drag"]
)
def test_small_amplitude_equals_the_linear_frf(damping):
    chain = Chain.from_ratios(15, mu=0.25, rho=1e3)
    s = HBSystem.from_chain(chain, damping, 3)
    amp = 1e-9  # m: angles <= 1e-7 rad, so the nonlinear terms are ~1e-14 of the linear
    worst = 0.0
    # below the gap, near its lower edge, inside it (-150 dB) and above the top band
    for Om in (0.5, 1.2, 2.0, 3.5):
        w = Om * chain.omega0
        sol = start(s, w, amp)
        phi, _, X = s.split(sol.z)
        ph1 = s.basis.complex_amplitudes(phi)[:, 1] / amp
        X1 = s.basis.complex_amplitudes(X)[:, 1] / amp
        u1 = 1.0 - X1  # the offset x - X
        for output, got in (("angle", ph1), ("position", X1), ("offset", u1),
                            ("acceleration", X1)):  # fmt: skip
            ref = chain.frequency_response([w], output=output, masses="all", damping=damping)
            worst = max(worst, float(np.max(np.abs(got / ref.response[0] - 1))))
    assert worst < 1e-9, worst


# ---------------------------------------------------------------------- b. backbone
def test_pendulum_backbone_equals_the_elliptic_period():
    amps = np.array([0.01, 0.3, 1.0, 1.5, 2.0])
    b = backbone(Chain([1.0], [0.7]), amps, harmonics=25)
    exact = np.pi / (2 * ellipk(np.sin(amps / 2) ** 2)) * np.sqrt(G / 0.7)
    # 25 harmonics: the Fourier coefficients fall like q^(k/2) (nome q = 0.074 at 2 rad),
    # so the truncation is ~1e-14 there
    assert np.max(np.abs(b.omega / exact - 1)) < 1e-9
    assert np.max(np.abs(b.kappa)) < 1e-12  # no dissipation on a periodic orbit
    assert b.linear_omega == pytest.approx(np.sqrt(G / 0.7), rel=1e-12)


def test_chain_backbone_orbit_is_periodic_in_a_simulation():
    chain = Chain.from_ratios(3, mu=0.5, rho=5)
    b = backbone(chain, [0.05, 0.2], mode=1, harmonics=11)
    assert b.omega[1] < b.omega[0] < b.linear_omega  # the mode softens
    # the orbit's state at t = 0 (turning point) returns after one period
    p0, period = b.turning_angles[1], 2 * np.pi / b.omega[1]
    sim = simulate(chain, np.linspace(0, period, 101), nonlinear=True, phi0=p0,
                   rtol=1e-12, atol=1e-14)  # fmt: skip
    assert np.abs(sim.angles[-1] - p0).max() < 1e-8 * np.abs(p0).max()
    assert np.abs(sim.angular_velocities[-1]).max() < 1e-7 * np.abs(p0).max() * b.omega[1]
