"""Time domain: nonlinear right-hand side, small-amplitude and energy limits, steady state,
excitations, 2D-FFT dispersion and animation."""

from __future__ import annotations

import numpy as np
import pytest

from pendula import Chain, Damping, ParameterError
from pendula.time._nonlinear import kernels
from pendula.time.excitations import (
    Harmonic,
    PointToPoint,
    Pulse,
    Rest,
    Sampled,
    Sweep,
    ToneBurst,
)
from pendula.time.fft2d import simulate_for_dispersion, spectral_dispersion


def dense_eq8(chain: Chain, phi, dphi, xdd: float, c, xd: float = 0.0, cd=None):  # type: ignore[no-untyped-def]
    """phi'' from the paper's Eq. 8 with its dense, configuration-dependent mass matrix,
    plus the generalised joint-damper torques and the generalised forces J^T F of a
    horizontal drag F_i = -cd_i X_i' (J = dX/dphi, dense)."""
    l, g, S, n = chain.lengths, chain.g, chain.hanging_masses, chain.n
    idx = np.arange(n)
    M0 = l[:, None] * l[None, :] * S[np.maximum.outer(idx, idx)]
    d = phi[:, None] - phi[None, :]
    rhs = l * S * xdd * np.cos(phi) - (M0 * np.sin(d)) @ (dphi**2) - g * l * S * np.sin(phi)
    rel = np.diff(dphi, prepend=0.0)
    Q = -c * rel
    Q[:-1] += c[1:] * rel[1:]
    if cd is not None:
        J = -np.tril(np.ones((n, n))) * (l * np.cos(phi))[None, :]  # dX_i/dphi_j
        F = -cd * (xd + J @ dphi)
        Q = Q + J.T @ F
    return np.linalg.solve(M0 * np.cos(d), rhs + Q)


@pytest.mark.parametrize("n", [1, 2, 3, 7, 20])
def test_nonlinear_rhs_against_dense_eq8(rng, make_random_chain, n: int) -> None:  # type: ignore[no-untyped-def]
    rhs = kernels()["rhs_alloc"]
    for _ in range(5):
        chain = make_random_chain(n)
        phi = rng.uniform(-1.5, 1.5, n)
        dphi = rng.uniform(-3, 3, n)
        c = rng.uniform(0, 0.5, n)
        cd = rng.uniform(0, 2.0, n) * (rng.uniform() < 0.8)
        xdd, xd = rng.uniform(-5, 5, 2)
        ours = rhs(phi, dphi, xdd, xd, chain.point_masses, chain.lengths, chain.g, c, cd)
        ref = dense_eq8(chain, phi, dphi, xdd, c, xd, cd)
        assert np.max(np.abs(ours - ref)) <= 1e-10 * np.max(np.abs(ref))


def test_small_amplitude_nonlinear_is_linear(make_random_chain) -> None:  # type: ignore[no-untyped-def]
    chain = make_random_chain(6)
    t = np.linspace(0, 6, 601)
    probe = chain.simulate(t, ToneBurst(f0=0.8, cycles=3, amplitude=1.0), method="dop853")
    # the linear response scales with the amplitude: choose it for 1e-4 rad at most
    exc = ToneBurst(f0=0.8, cycles=3, amplitude=1e-4 / np.abs(probe.angles).max())
    lin = chain.simulate(t, exc, method="dop853", rtol=1e-11, atol=1e-15)
    non = chain.simulate(t, exc, nonlinear=True, rtol=1e-11, atol=1e-15)
    scale = np.abs(lin.angles).max()
    assert scale == pytest.approx(1e-4, rel=1e-6)
    assert np.abs(non.angles - lin.angles).max() < 1e-3 * scale
    rk4 = chain.simulate(t, exc, nonlinear=True, method="rk4", substeps=20)
    assert np.abs(rk4.angles - non.angles).max() < 1e-6 * scale


def test_newmark_against_adaptive_linear(make_random_chain) -> None:  # type: ignore[no-untyped-def]
    chain = make_random_chain(8)
    exc = Pulse(f_peak=1.0, amplitude=1e-3)
    for damping in (Damping(), Damping(joints=0.05, alpha=0.1, beta=1e-3)):
        errors = []
        for nt in (4001, 8001, 16001):  # second order: the error falls by 4 per halving
            t = np.linspace(0, 4, nt)
            nm = chain.simulate(t, exc, damping=damping, substeps=1)
            ref = chain.simulate(t, exc, damping=damping, method="dop853", rtol=1e-11, atol=1e-15)
            errors.append(np.abs(nm.angles - ref.angles).max() / np.abs(ref.angles).max())
        assert errors[-1] < 1e-2
        ratios = np.array(errors[:-1]) / np.array(errors[1:])
        assert np.all((ratios > 3) & (ratios < 5)), errors


def test_energy_conserved_at_60_degrees() -> None:
    chain = Chain([1.0, 1.0], [1.0, 1.0])
    w = chain.modes().omega
    t_end = 1e4 * 2 * np.pi / w[0]  # 10^4 periods of the lowest mode
    dt = 2 * np.pi / w[-1] / 400
    nout = 2001
    sub = int(np.ceil(t_end / (nout - 1) / dt))
    sim = chain.simulate(
        np.linspace(0, t_end, nout), nonlinear=True, method="rk4", phi0=np.radians(60), substeps=sub
    )
    # RK4's drift, O(dt^4) per period, over 1e4 periods at 400 steps per top period: measured
    # 1.09e-7, so 2e-6 is an 18x margin
    assert sim.energy_drift() < 2e-6
    assert sim.constraint_error() < 1e-12


def test_linear_simulation_reaches_the_frequency_response(make_random_chain) -> None:  # type: ignore[no-untyped-def]
    chain = make_random_chain(5)
    damping = Damping.rayleigh(alpha=0.4, beta=2e-3)
    f = 0.37 * chain.modes().hz[2]
    t = np.linspace(0, 80, 80001)
    sim = chain.simulate(t, Harmonic(frequency=f, amplitude=1e-3), damping=damping)
    H = (
        chain.frequency_response(
            [f], unit="hz", output="angle", masses="all", damping=damping
        ).response[0]
        * 1e-3
    )
    last = t > 60  # transients have decayed
    w = 2 * np.pi * f
    # least-squares fit of a sin(wt) + b cos(wt) to the tail: amplitude and phase
    A = np.c_[np.sin(w * t[last]), np.cos(w * t[last])]
    coef, *_ = np.linalg.lstsq(A, sim.angles[last], rcond=None)
    fitted = coef[0] + 1j * coef[1]  # x = Im(e^{iwt}) -> phi = Im(H e^{iwt})
    np.testing.assert_allclose(fitted, H, rtol=1e-3, atol=1e-3 * np.abs(H).max())


@pytest.mark.parametrize(
    "exc",
    [
        Harmonic(frequency=1.3, amplitude=0.02, phase=0.3),
        ToneBurst(f0=2.0, cycles=4, amplitude=0.01, t0=0.5),
        Sweep(f_start=0.5, f_end=3.0, duration=4.0, kind="linear"),
        Sweep(f_start=0.5, f_end=3.0, duration=4.0, kind="log"),
        Pulse(f_peak=2.0),
        PointToPoint(distance=2.0, v_max=0.8, a_max=0.5, t0=0.2),
        PointToPoint(distance=0.1, v_max=0.8, a_max=0.5),
    ],
    ids=lambda e: type(e).__name__,
)
def test_excitations_are_consistent(exc) -> None:  # type: ignore[no-untyped-def]
    t = np.linspace(0, 4, 40001)
    x, xd, xdd = exc.position(t), exc.velocity(t), exc.acceleration(t)
    dt = t[1] - t[0]
    # second-order differences at the ends too: the default first-order ones err by
    # dt / 2 |x''| there (6.7e-5 for Harmonic, 0.2 of the bound, the largest error measured)
    xd_num = np.gradient(x, dt, edge_order=2)
    np.testing.assert_allclose(xd_num, xd, atol=2e-3 * max(np.abs(xd).max(), 1e-9))
    err = np.abs(np.gradient(xd, dt) - xdd)
    jumps = np.abs(np.diff(xdd, prepend=xdd[0])) > 1e-3 * np.abs(xdd).max() * 50
    jumps = np.convolve(jumps, np.ones(5), mode="same") > 0  # piecewise-constant profiles
    assert err[~jumps].max() < 3e-3 * max(np.abs(xdd).max(), 1e-9)
    f, spec = exc.spectrum(t)
    assert f.size == spec.size and np.isfinite(spec).all()


def test_point_to_point_reaches_target() -> None:
    move = PointToPoint(distance=2.0, v_max=0.8, a_max=0.5)
    t = np.linspace(0, move.duration + 1, 1001)
    assert move.position(t)[-1] == pytest.approx(2.0)
    assert move.velocity(t).max() == pytest.approx(0.8, rel=1e-3)


def test_sampled_excitation(tmp_path) -> None:  # type: ignore[no-untyped-def]
    t = np.linspace(0, 2, 401)
    ref = Harmonic(frequency=1.0, amplitude=0.1)
    s = Sampled(t, ref.position(t))
    tt = np.linspace(0.2, 1.8, 50)
    np.testing.assert_allclose(s.acceleration(tt), ref.acceleration(tt), rtol=1e-3, atol=1e-3)
    p = tmp_path / "cart.csv"
    np.savetxt(p, np.c_[t, ref.acceleration(t)], delimiter=",", header="t,a", comments="")
    sa = Sampled.from_csv(p, kind="acceleration")
    # Velocity by the trapezoid rule on the samples, then linear interpolation: errors at most
    # dt^2 / 12 * 2 max|a'| + dt^2 / 8 * max|a'| = 1.8e-4 (dt = 5e-3, max|a'| = 0.1 (2 pi)^3;
    # measured 1.68e-4): 5e-4 holds by that derivation (2.8x over the worst case).
    np.testing.assert_allclose(sa.velocity(tt), ref.velocity(tt) - ref.velocity(0.0), atol=5e-4)
    with pytest.raises(ParameterError, match="^t"):
        Sampled([0, 1, 1, 2], [0, 0, 0, 0])


def test_crane_move_payload_sway(make_random_chain) -> None:  # type: ignore[no-untyped-def]
    chain = Chain.periodic(6, [2.0, 0.5], [0.25], payload=50.0)
    move = PointToPoint(distance=3.0, v_max=1.0, a_max=0.5)
    t = np.linspace(0, move.duration + 5, 3001)
    sim = chain.simulate(t, move, nonlinear=True)
    # The payload arrived: the cart stops at 3 m and the payload swings about it (+-0.108 m,
    # which abs=0.2 on the last sample spanned at 0.46): the centre of its swing after the
    # move is the target, measured 1.6e-5 m off (60x below 1e-3).
    assert sim.cart_position[-1] == pytest.approx(3.0, abs=1e-12)
    x = sim.positions[t >= move.duration, -1]
    assert (x.max() + x.min()) / 2 == pytest.approx(3.0, abs=1e-3)
    # A step a in acceleration tilts a pendulum to at most 2 a / g = 0.102 rad; this chain's
    # links reach 0.1048 (measured): the bound says "of the order of the step response".
    assert np.abs(sim.angles).max() < 4 * move.a_max / chain.g
    # ... and at that amplitude the motion is linear: the linear model's largest angle
    # differs by 8.5e-4 relative (measured; 1e-2 is a 12x margin)
    lin = chain.simulate(t, move, method="dop853", rtol=1e-10, atol=1e-13)
    assert np.abs(sim.angles).max() == pytest.approx(np.abs(lin.angles).max(), rel=1e-2)


def test_rk4_step_too_large_is_refused() -> None:
    chain = Chain.uniform(10, mass=0.1, length=0.01)
    with pytest.raises(ParameterError, match="highest natural frequency"):
        chain.simulate(np.linspace(0, 1, 11), nonlinear=True, method="rk4", phi0=0.1)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"t": [0.0, 1.0, 1.5]}, "uniformly"),
        ({"t": [0.0]}, "t must be"),
        ({"method": "euler"}, "method"),
        ({"damping": Damping.modal(0.1)}, "damping"),
        ({"excitation": 3.0}, "excitation"),
    ],
)
def test_bad_simulation_arguments(kwargs: dict, match: str) -> None:
    chain = Chain.uniform(3, payload=1.0)
    kw = {"t": np.linspace(0, 1, 11), **kwargs}
    t = kw.pop("t")
    with pytest.raises(ParameterError, match=match):
        chain.simulate(t, **kw)


@pytest.mark.parametrize(
    ("n", "mu", "kappa", "rho", "delta", "target"),
    [
        (31, 1.0, 1.0, 1e3, 0.1, 0.6),
        (41, 0.25, 1.0, 1e3, 0.1, 0.6),
        (41, 1.0, 0.2, 1e3, 0.1, 0.6),
        (201, 1.0, 1.0, 1e5, 0.05, 0.9),
        (201, 0.25, 1.0, 1e5, 0.05, 0.9),
        (201, 1.0, 0.2, 1e5, 0.05, 0.9),
    ],
)
def test_dispersion_from_2d_fft(n, mu, kappa, rho, delta, target) -> None:  # type: ignore[no-untyped-def]
    chain = Chain.from_ratios(n, mu=mu, kappa=kappa, rho=rho)
    sd = spectral_dispersion(
        chain, simulate_for_dispersion(chain), space_window="hann" if n > 100 else "none"
    )
    # a quality threshold, not a tolerance: the short chains' spectra leak (finite size),
    # measured 0.84-0.90 against 0.6 (n = 31, 41) and >= 0.992 against 0.9 (n = 201)
    assert sd.figure_of_merit(delta) > target
    assert sd.magnitude.shape == (sd.Omega.size, sd.beta.size)


def test_animation_and_snapshots(tmp_path) -> None:  # type: ignore[no-untyped-def]
    chain = Chain.uniform(4, mass=0.1, length=0.1, payload=0.5)
    sim = chain.simulate(np.linspace(0, 1, 26), Harmonic(frequency=2.0, amplitude=0.01))
    out = sim.animate(str(tmp_path / "chain.gif"), fps=10)
    assert (tmp_path / "chain.gif").stat().st_size > 1000 and str(out).endswith(".gif")
    fig = sim.snapshots([0.2, 0.5], scale=5)
    assert len(fig.axes[0].lines) == 2
    ds = sim.to_xarray()
    assert ds["angle"].dims == ("time", "mass")
    path = sim.save(tmp_path / "sim.nc")
    assert path.exists()


def test_rest_excitation_keeps_chain_still() -> None:
    sim = Chain.uniform(3, payload=1.0).simulate(np.linspace(0, 1, 11), Rest())
    assert np.all(sim.angles == 0)
