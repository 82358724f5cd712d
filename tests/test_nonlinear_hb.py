"""Harmonic balance of the nonlinear chain (pendula.nonlinear) against independent results:
the linear FRF at small amplitude, the exact period of a pendulum, long nonlinear time
simulations (levels and stability), and a dense harmonic balance of the angle equations.
The solver's own parts are checked in tests/test_nonlinear_solver.py, the command line in
tests/test_nonlinear_cli.py."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import root
from scipy.special import ellipk

import pendula
from pendula import Chain, Damping, ParameterError, simulate
from pendula.nonlinear import backbone, isolation_limit, nonlinear_frequency_response
from pendula.nonlinear._fourier import FourierBasis
from pendula.nonlinear._setup import start
from pendula.nonlinear.continuation import trace
from pendula.nonlinear.floquet import initial_state, is_stable, multipliers
from pendula.nonlinear.system import HBSystem
from pendula.time.excitations import Harmonic

G = 9.81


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


# ---------------------------------------------------------------------- c. time simulation
def _sim_harmonics(chain, damping, omega, amp, y0, periods, H):
    """Angle harmonics (n, 2H + 1) of the last of ``periods`` periods simulated from
    ``y0`` (DOP853, the full nonlinear model), and the state there."""
    T = 2 * np.pi / omega
    M = 64
    t = np.arange(periods * M + 1) * (T / M)
    exc = Harmonic(omega / (2 * np.pi), amp, np.pi / 2)  # A sin(w t + pi/2) = A cos(w t)
    n = chain.n
    sim = simulate(chain, t, exc, nonlinear=True, damping=damping, phi0=y0[:n],
                   dphi0=y0[n:], rtol=1e-12, atol=1e-14)  # fmt: skip
    last = sim.angles[-M - 1 : -1]  # one full period, theta = 0 .. 2 pi (1 - 1/M)
    b = FourierBasis.make(H, M)
    coeffs = last.T @ b.E_plus.T
    end = np.concatenate((sim.angles[-1], sim.angular_velocities[-1]))
    return coeffs, end


PENDULUM = Chain.uniform(1, mass=1.0, length=1.0)
PENDULUM_DAMPING = Damping(drag=0.1)
GAP_CHAIN = Chain.from_ratios(6, mu=0.25, rho=10)
GAP_DAMPING = Damping(drag=0.05 * GAP_CHAIN.point_masses, joints=0.01)
W1 = np.sqrt(G)


@pytest.fixture(scope="module")
def fold_branch():
    """The single pendulum's branch through its two folds (cart amplitude 3 cm)."""
    s = HBSystem.from_chain(PENDULUM, PENDULUM_DAMPING, 11)
    w0 = 0.92 * W1
    first = start(s, w0, 0.03)
    br = trace(s, first.z, w0, 0.99 * W1, "omega", 0.03, ds_max=0.05)
    assert br.folds.size == 2  # a softening resonance: up, back, up again
    return s, br


def _branch_point(br, part, omega):
    """The point of sub-branch ``part`` (0 below the first fold, 1 between, 2 after) nearest
    to ``omega``."""
    f = br.folds
    edges = [0, f[0] + 1, f[1] + 1, len(br.omega)]
    idx = np.arange(edges[part], edges[part + 1])
    k = idx[np.argmin(np.abs(np.asarray(br.omega)[idx] - omega))]
    return br.z[k], br.omega[k]


FOLD_POINTS = [  # (sub-branch, omega / w1): both sides of the folds and between them
    (0, 0.93),
    (0, 0.95),
    (1, 0.95),
    (2, 0.945),
    (2, 0.95),
    (2, 0.98),
]


@pytest.mark.parametrize("part, ratio", FOLD_POINTS)
def test_fold_branches_match_a_long_simulation(fold_branch, part, ratio):
    s, br = fold_branch
    z, w = _branch_point(br, part, ratio * W1)
    phi = s.split(z)[0]
    y0 = initial_state(s, z, w)
    got, _ = _sim_harmonics(PENDULUM, PENDULUM_DAMPING, w, 0.03, y0, 8, s.basis.harmonics)
    # the simulation starts on the balance's orbit; what differs after 8 periods is the
    # truncation (13th harmonic ~1e-8 of the 1st at the peak) and DOP853's 1e-12 tolerance
    assert np.abs(got - phi).max() < 1e-6 * np.abs(phi).max()


@pytest.mark.parametrize("Om, amp", [(0.3, 0.02), (1.6, 0.01), (2.5, 0.01), (4.0, 0.005)],
                         ids=["first-mode", "near-resonance", "in-gap", "above-bands"])  # fmt: skip
def test_gap_chain_matches_a_long_simulation(Om, amp):
    chain, d = GAP_CHAIN, GAP_DAMPING
    s = HBSystem.from_chain(chain, d, 9)
    w = Om * chain.omega0
    z = start(s, w, amp).z
    phi = s.split(z)[0]
    got, _ = _sim_harmonics(chain, d, w, amp, initial_state(s, z, w), 6, 9)
    assert np.abs(got - phi).max() < 1e-6 * np.abs(phi).max()


def test_stability_verdict_matches_a_perturbed_simulation(fold_branch):
    s, br = fold_branch
    top = float(W1)
    rng = np.random.default_rng(3)
    verdicts = []
    for part in (0, 1, 2):  # three coexisting solutions at the same frequency
        z, w = _branch_point(br, part, 0.95 * W1)
        stable = is_stable(multipliers(s, z, w, 0.03, top))
        y0 = initial_state(s, z, w)
        kick = 1e-4 * np.abs(y0).max() * rng.normal(size=y0.size)
        _, end = _sim_harmonics(PENDULUM, PENDULUM_DAMPING, w, 0.03, y0 + kick, 12, 3)
        # after 12 periods the kick has shrunk (|mu| <= 0.94: by 0.47 at least) or grown
        # (|mu| >= 1.05 on the middle branch: by 1.8 at least)
        grew = np.abs(end - y0).max() > np.abs(kick).max()
        verdicts.append(stable)
        assert stable == (not grew)
    assert verdicts == [True, False, True]


# ---------------------------------------------------------------------- d. dense HB
def _dense_hb(chain, damping, omega, amp, H, guess):
    """A dense harmonic balance of the angle equations phi'' = f(phi, phi', t) (the
    time-domain kernel's right-hand side), solved by scipy's root on its full Jacobian."""
    from pendula.time._nonlinear import kernels

    f = kernels()["rhs_alloc"]
    n = chain.n
    b = FourierBasis.make(H, 4 * (2 * H + 1))
    m, ell = chain.point_masses, chain.lengths
    c = damping.joint_coefficients(n) if damping.has_joints else np.zeros(n)
    cd = damping.drag_coefficients(n) if damping.has_drag else np.zeros(n)
    theta = 2 * np.pi * np.arange(b.samples) / b.samples
    xdd = -amp * omega**2 * np.cos(theta)
    xd = -amp * omega * np.sin(theta)
    Dw = omega * b.D

    def residual(x):
        P = x.reshape(n, b.size)
        ph, dph, ddph = P @ b.E.T, (P @ Dw.T) @ b.E.T, (P @ (Dw @ Dw).T) @ b.E.T
        acc = np.column_stack([f(ph[:, k], dph[:, k], xdd[k], xd[k], m, ell, chain.g, c, cd)
                               for k in range(b.samples)])  # fmt: skip
        return ((ddph - acc) @ b.E_plus.T).reshape(-1) / omega**2

    sol = root(residual, guess.reshape(-1), method="hybr", options={"xtol": 1e-13})
    # "no further improvement" at the rounding floor is a solution too: check the residual
    assert np.abs(residual(sol.x)).max() < 1e-13 * np.abs(sol.x).max(), sol.message
    return sol.x.reshape(n, b.size)


@pytest.mark.parametrize("n", [2, 3])
def test_banded_hb_equals_a_dense_hb(n):
    chain = Chain.uniform(n, mass=1.0, length=0.4, payload=0.5)
    d = Damping(joints=0.02, drag=0.05)
    w1 = chain.modes().omega[0]
    H = 15
    s = HBSystem.from_chain(chain, d, H)
    for ratio, amp in ((0.9, 0.01), (1.5, 0.02)):
        w = ratio * w1
        phi = s.split(start(s, w, amp).z)[0]
        lin = chain.frequency_response([w], output="angle", masses="all", damping=d)
        guess = np.zeros((n, s.N))
        guess[:, 1] = amp * lin.response[0].real
        guess[:, 2] = -amp * lin.response[0].imag
        dense = _dense_hb(chain, d, w, amp, H, guess)
        # two formulations (tensions vs angles only), each truncated at 15 harmonics:
        # they agree to the truncation, the 16th harmonic (~1e-12 of the 1st here)
        assert np.abs(dense - phi).max() < 1e-8 * np.abs(phi).max()


# ---------------------------------------------------------------------- results
@pytest.fixture(scope="module")
def pendulum_response():
    return nonlinear_frequency_response(
        PENDULUM, np.linspace(0.9, 1.0, 11) * W1, [1e-5, 0.03], harmonics=7,
        damping=PENDULUM_DAMPING,
    )  # fmt: skip


def test_response_levels_folds_and_stability(pendulum_response):
    small, large = pendulum_response.branches
    lin = PENDULUM.frequency_response(small.omega, output="acceleration",
                                      damping=PENDULUM_DAMPING)  # fmt: skip
    # 1e-5 m: angles ~1e-4 rad, nonlinear terms ~1e-8 of the linear (x the resonance's 30)
    assert np.max(np.abs(small.fundamental / np.abs(lin.response[:, 0]) - 1)) < 1e-6
    assert small.folds.size == 0 and small.stable.all()
    assert large.folds.size == 2
    f0, f1 = large.folds
    assert large.frequencies[f0] > large.frequencies[f1]  # softening: forward, back, forward
    # the middle branch (between the folds) is unstable, the outer ones stable
    assert not large.stable[f0 + 2 : f1 - 1].any()
    assert large.stable[: f0 - 1].all() and large.stable[f1 + 2 :].all()
    assert np.all(large.total >= large.fundamental)  # the RMS holds every harmonic
    assert large.stability_known and np.isfinite(large.max_multiplier).all()


def test_response_exports_and_plots(pendulum_response, tmp_path):
    ds = pendulum_response.to_xarray()
    k = sum(b.omega.size for b in pendulum_response.branches)
    assert ds.sizes == {"point": k, "harmonic": 8}
    assert ds["frequency"].attrs["units"] == "rad/s" and int(ds["fold"].sum()) == 2
    assert "2 folds" in repr(pendulum_response)
    fig = pendulum_response.plot()
    path = tmp_path / "nl.png"
    fig.savefig(path)
    assert path.stat().st_size > 0
    lines = fig.axes[0].get_lines()
    assert any(line.get_linestyle() == "--" for line in lines)  # the unstable branch


def test_isolation_limit_brackets_the_failure():
    band, thr = (2.0, 2.88), 20.0
    r = isolation_limit(PENDULUM, band, thr, damping=PENDULUM_DAMPING, start=0.03,
                        rtol=0.3, points=12, harmonics=3)  # fmt: skip
    assert r.failed and 0 < r.amplitude < r.failure_amplitude <= 1.3 * r.amplitude
    # re-traced independently on a finer grid: below at the limit, above at the failure
    for amp, below in ((r.amplitude, True), (r.failure_amplitude, False)):
        resp = nonlinear_frequency_response(PENDULUM, np.linspace(*band, 13), [amp],
                                            harmonics=3, damping=PENDULUM_DAMPING,
                                            stability=False)  # fmt: skip
        worst = float(resp.worst(*band)[0][0])
        assert (20 * np.log10(worst) <= thr) == below
    assert r.to_xarray().attrs["limit_m"] == r.amplitude


def test_isolation_limit_zero_when_the_linear_chain_fails():
    r = isolation_limit(PENDULUM, (2.0, 2.88), 0.0, damping=PENDULUM_DAMPING, points=10)
    assert r.amplitude == 0.0 and r.failed and r.tried.size == 1


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"harmonics": 0}, "harmonics"),
        ({"harmonics": 61}, "harmonics"),
        ({"amplitudes": [-1e-3]}, "amplitudes"),
        ({"amplitudes": [5.0]}, "amplitudes"),
        ({"frequencies": [3.0, 2.0]}, "frequencies"),
        ({"frequencies": [3.0]}, "frequencies"),
        ({"damping": Damping(alpha=0.1)}, "damping"),
        ({"output": "angle"}, "output"),
        ({"unit": "khz"}, "unit"),
        ({"stability": "yes"}, "stability"),
    ],
)
def test_bad_inputs_name_the_parameter(kwargs, name):
    args = {"frequencies": [2.0, 3.0], "amplitudes": [1e-3]} | kwargs
    with pytest.raises(ParameterError, match=name):
        nonlinear_frequency_response(PENDULUM, **args)


def test_bad_backbone_and_isolation_inputs():
    with pytest.raises(ParameterError, match="amplitudes"):
        backbone(PENDULUM, [3.5])
    with pytest.raises(ParameterError, match="mode"):
        backbone(PENDULUM, [0.1], mode=2)
    with pytest.raises(ParameterError, match="band"):
        isolation_limit(PENDULUM, (3.0, 2.0), -20.0)
    with pytest.raises(ParameterError, match="rtol"):
        isolation_limit(PENDULUM, (2.0, 3.0), -20.0, rtol=2.0)
    rigid = Chain.uniform(2, payload=1.0).with_(link_masses=0.1)
    with pytest.raises(ParameterError):
        nonlinear_frequency_response(rigid, [2.0, 3.0], [1e-3])
    for fn in (backbone, nonlinear_frequency_response, isolation_limit):
        with pytest.raises(ParameterError, match="^chain must be a pendula Chain"):
            fn("crane", [0.1, 0.2], [1e-3])  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="harmonics"):
        backbone(PENDULUM, [0.1], harmonics=61)


# ---------------------------------------------------------------------- more checks


@pytest.mark.parametrize("chain", [PENDULUM, Chain.from_ratios(4, mu=0.25, rho=10)],
                         ids=["pendulum", "4 links"])  # fmt: skip
def test_undamped_multipliers_lie_on_the_unit_circle(chain):
    """Without damping det(monodromy) = 1 and a stable orbit's multipliers have |mu| = 1:
    the integration's error, which floquet.TOL (1e-6) must sit far above."""
    s = HBSystem.from_chain(chain, Damping(), 9)
    w1, top = chain.modes().omega[[0, -1]]
    for ratio, amp in ((0.7, 0.05), (1.3, 0.02)):
        mu = multipliers(s, start(s, ratio * w1, amp).z, ratio * w1, amp, top)
        assert np.abs(np.abs(mu) - 1).max() < 1e-8  # measured 4e-9 at most
        assert abs(np.prod(mu) - 1) < 2e-8
        assert is_stable(mu)


def test_tensions_equal_the_time_kernels():
    """The balance's rod tensions (unknowns of its local form) against the tensions the
    time-domain kernel solves for from the same state (its tridiagonal system), at every
    sample of the period; and the smallest of them reported per point.

    Joint dampers only: the kernel applies drag as normal force pairs with the same
    generalised forces (the same angles) but other rod forces, so with drag its tensions
    are not the rods' (they differ by ~1e-5 of the static tension here, at any H)."""
    from pendula.nonlinear._setup import min_tension
    from pendula.time._nonlinear import kernels

    rhs = kernels()["rhs"]
    chain, d = GAP_CHAIN, Damping(joints=0.01)
    s = HBSystem.from_chain(chain, d, 15)
    w, amp = 1.6 * chain.omega0, 0.02
    z = start(s, w, amp).z
    phi, tau, _ = s.split(z)
    b, n = s.basis, chain.n
    Dw = w * b.D
    p_t, v_t = phi @ b.E.T, (phi @ Dw.T) @ b.E.T
    gS = chain.g * chain.hanging_masses
    theta = 2 * np.pi * np.arange(b.samples) / b.samples
    ratios = []
    for k, th in enumerate(theta):
        T = np.empty(n)
        rhs(p_t[:, k], v_t[:, k], -amp * w * w * np.cos(th), -amp * w * np.sin(th),
            1 / chain.point_masses, 1 / chain.lengths, chain.lengths, chain.g,
            d.joint_coefficients(n), d.drag_coefficients(n), T, np.zeros(n), np.empty(n),
            np.zeros(n), np.empty(n), np.empty(n), np.empty(n))  # fmt: skip
        hb = gS + tau @ b.E[k]
        # truncated at 15 harmonics: the 16th is ~1e-10 of the 1st in the angles; the
        # tensions, solved from the angles' rates through the tension system (condition
        # ~ rho n^2 = 360 here), carry it amplified: below 1e-7 of the static tension
        assert np.abs(T - hb).max() < 1e-7 * gS.max()
        ratios.append(np.min(T / gS))
    assert min_tension(s, z) == pytest.approx(min(ratios), abs=1e-7)
    assert min(ratios) < 0.999  # the tensions do swing at this amplitude


def test_no_convergence_reaches_the_user_as_one_line():
    from pendula import PendulaError
    from pendula.nonlinear.newton import NoConvergence

    assert issubclass(NoConvergence, PendulaError)  # the CLI prints it, exit code 2
    s = HBSystem.from_chain(PENDULUM, PENDULUM_DAMPING, 3)
    with pytest.raises(NoConvergence, match="steps"):
        from pendula.nonlinear.newton import newton_fixed

        newton_fixed(s, np.zeros(s.size), W1, 0.5, max_iter=1)  # 50 cm at resonance


@pytest.mark.parametrize("mode", [8, 9])
def test_case2_gap_edge_backbones_are_periodic_in_a_simulation(mode):
    """The modes beside case II's gap soften fast (its rods' common tension swings): the
    backbone's orbit at 1 mrad returns after its own period, not after the linear one."""
    chain = Chain.from_ratios(15, mu=0.25, rho=1e3)
    b = backbone(chain, [1e-3], mode=mode, harmonics=9)
    p0 = b.turning_angles[0]
    periods = (2 * np.pi / b.omega[0], 2 * np.pi / b.linear_omega)
    miss = []
    for T in periods:
        sim = simulate(chain, np.linspace(0, T, 101), nonlinear=True, phi0=p0,
                       rtol=1e-12, atol=1e-15)  # fmt: skip
        miss.append(np.abs(sim.angles[-1] - p0).max() / np.abs(p0).max())
    assert miss[0] < 1e-9  # measured 6e-12 / 3e-12: DOP853's tolerance and 9 harmonics
    assert miss[1] > 1e-4  # the linear period misses by 3e-4 / 3e-3
    assert b.omega[0] < 0.997 * b.linear_omega


def test_amplitude_continuation_meets_the_frequency_branch(fold_branch):
    """Continuation in amplitude at a fixed frequency (from rest up to 3 cm, inside the
    fold's range) ends on the lower of the three coexisting solutions the frequency
    continuation found there."""
    from pendula.nonlinear.newton import newton_fixed

    s, br = fold_branch
    w = 0.95 * W1
    sols = [newton_fixed(s, _branch_point(br, part, w)[0], w, 0.03).z for part in (0, 1, 2)]
    first = newton_fixed(s, np.zeros(s.size), w, 1e-4)
    path = trace(s, first.z, 1e-4, 0.03, "amplitude", w, ds_max=0.05)
    assert path.amplitude[-1] == 0.03 and path.folds.size == 0
    dist = [np.abs(path.z[-1] - z).max() / np.abs(z).max() for z in sols]
    assert dist[0] < 1e-9 < min(dist[1:])  # both converged to 1e-12: the same solution


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda c: pendula.isolation_limit(c, (2.0, 2.88), 20.0, points=10**9), "points"),
        (lambda c: pendula.nonlinear_frequency_response(c, np.linspace(1, 3, 10**7), [1e-3]),
         "frequencies"),
        (lambda c: pendula.nonlinear_frequency_response(
            Chain.uniform(100_000, mass=1.0, length=0.01), [1.0, 2.0], [1e-3], harmonics=60),
         "harmonics"),
    ],
)  # fmt: skip
def test_runaway_requests_are_refused_before_any_work(call, name) -> None:  # type: ignore[no-untyped-def]
    """Work beyond an hour (by the per-step estimate) or a Jacobian beyond the memory bound
    is one line naming the parameter, raised before the first Newton step."""
    c = Chain.uniform(1, mass=1.0, length=1.0)
    with pytest.raises(pendula.TooLargeError, match=rf"^{name}: "):
        call(c)
