"""Time-domain accuracy against independent references: closed forms, the exact modal
solution (scipy's expm of the augmented linear system), scipy's solve_ivp on the dense
equations in absolute coordinates, and a dense Lagrangian for the nonlinear chain."""

from __future__ import annotations

import inspect

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from pendula import Chain, Damping
from pendula.time._nonlinear import kernels
from pendula.time.excitations import Harmonic, Pulse, ToneBurst
from pendula.time.simulate import simulate

# ------------------------------------------------------------------ dense references


def dense_string(chain: Chain, drag=0.0, joints=0.0):  # type: ignore[no-untyped-def]
    """Masses, K_u, C_u (joint dampers, relative to the cart) and drag, built densely from
    the definitions (springs g S_j / l_j; joint dampers on phi_i - phi_{i-1})."""
    n = chain.n
    m = np.array(chain.masses, dtype=float)
    m[-1] += chain.payload
    ell = np.array(chain.lengths, dtype=float)
    S = np.cumsum(m[::-1])[::-1]
    k = chain.g * S / ell
    K = np.diag(k + np.r_[k[1:], 0.0]) - np.diag(k[1:], 1) - np.diag(k[1:], -1)
    cj = np.broadcast_to(np.asarray(joints, dtype=float), (n,))
    Cphi = np.diag(cj + np.r_[cj[1:], 0.0]) - np.diag(cj[1:], 1) - np.diag(cj[1:], -1)
    D = np.diag(1 / ell) @ (np.eye(n) - np.eye(n, k=-1))  # phi = D u
    Cu = D.T @ Cphi @ D
    cd = np.broadcast_to(np.asarray(drag, dtype=float), (n,)).copy()
    return m, ell, K, Cu, cd


def exact_harmonic(chain, t, amplitude=0.0, f=1.0, phase=0.0, phi0=0.0, drag=0.0, joints=0.0):  # type: ignore[no-untyped-def]
    """Angles on ``t`` from expm of the augmented system (offsets, their rates and the
    harmonic drive's (sin, cos)): the exact linear solution, in the offsets
    ``m u'' + (C_u + c) u' + K_u u = m x'' + c x'``."""
    n = chain.n
    m, ell, K, Cu, cd = dense_string(chain, drag, joints)
    w = 2 * np.pi * f
    F = np.zeros((2 * n + 2, 2 * n + 2))
    F[:n, n : 2 * n] = np.eye(n)
    F[n : 2 * n, :n] = -K / m[:, None]
    F[n : 2 * n, n : 2 * n] = -(Cu + np.diag(cd)) / m[:, None]
    F[n : 2 * n, 2 * n] = -amplitude * w * w  # x'' = -A w^2 sin
    F[n : 2 * n, 2 * n + 1] = cd / m * amplitude * w  # c x' / m, x' = A w cos
    F[2 * n, 2 * n + 1] = w
    F[2 * n + 1, 2 * n] = -w
    L = np.tril(np.ones((n, n))) * ell
    z = np.r_[L @ np.broadcast_to(phi0, (n,)), np.zeros(n), np.sin(phase), np.cos(phase)]
    E = expm(F * (t[1] - t[0]))
    Z = np.empty((t.size, z.size))
    Z[0] = z
    for i in range(1, t.size):
        Z[i] = E @ Z[i - 1]
    return np.diff(Z[:, :n], axis=1, prepend=0.0) / ell


def absolute_ivp(chain, t, exc, drag=0.0, joints=0.0):  # type: ignore[no-untyped-def]
    """Angles from solve_ivp on the dense equations in absolute coordinates:
    ``m X'' = -K_u (X - x) - C_u (X' - x') - c X'``."""
    n = chain.n
    m, ell, K, Cu, cd = dense_string(chain, drag, joints)
    one = np.ones(n)

    def f(tt, y):  # type: ignore[no-untyped-def]
        x, xd = float(exc.position(tt)), float(exc.velocity(tt))
        X, V = y[:n], y[n:]
        return np.r_[V, (-K @ (X - x * one) - Cu @ (V - xd * one) - cd * V) / m]

    sol = solve_ivp(
        f,
        (t[0], t[-1]),
        np.zeros(2 * n),
        method="DOP853",
        t_eval=t,
        rtol=1e-12,
        atol=1e-15,
        max_step=0.01,
    )
    u = exc.position(t)[:, None] - sol.y[:n].T
    return np.diff(u, axis=1, prepend=0.0) / ell


def dense_lagrangian(chain, phi, dphi, xdd, xd, joints, drag):  # type: ignore[no-untyped-def]
    """phi'' of the nonlinear chain from d'Alembert's principle with the dense Jacobian
    of the mass positions: (J^T m J) phi'' = J^T (F - m (Jdot phi' + a_cart)) + Q_joints,
    the drag horizontal, F_x = -c X'."""
    n = chain.n
    m, ell, *_ = dense_string(chain)
    low = np.tril(np.ones((n, n)))
    Jx = -low * (ell * np.cos(phi))[None, :]
    Jy = low * (ell * np.sin(phi))[None, :]
    qx = low @ (ell * np.sin(phi) * dphi**2)  # Jdot phi', x
    qy = low @ (ell * np.cos(phi) * dphi**2)  # Jdot phi', y
    Xd = xd + Jx @ dphi
    Fx = -drag * Xd - m * (qx + xdd)
    Fy = -m * chain.g - m * qy
    M = Jx.T @ (m[:, None] * Jx) + Jy.T @ (m[:, None] * Jy)
    rel = np.diff(dphi, prepend=0.0)
    Q = -joints * rel
    Q[:-1] += joints[1:] * rel[1:]
    return np.linalg.solve(M, Jx.T @ Fx + Jy.T @ Fy + Q)


def _err(a, b):  # type: ignore[no-untyped-def]
    return float(np.abs(a - b).max() / np.abs(b).max())


# ------------------------------------------------------------------ Newmark's step


def test_newmark_phase_error_single_pendulum_closed_form() -> None:
    """The case of the issue: omega dt = 0.3 over 10 s. One step per output lags the
    phase by about 1 rad (~ 100 % off); the chosen substeps keep it below the bound."""
    w = 13.0
    chain = Chain([1.0], [9.81 / w**2])
    t = np.arange(int(10 / (0.3 / w)) + 1) * (0.3 / w)
    ref = 0.01 * np.cos(w * t)  # linear pendulum, exact
    old = chain.simulate(t, phi0=0.01, substeps=1)
    lag = w * t[-1] * 0.3**2 / 12
    assert lag == pytest.approx(0.975, rel=1e-2)
    # Newmark (trapezoidal) keeps this undamped pendulum's amplitude and lags its phase by
    # delta(t), growing to info["phase_error"] at the end, so the error is at most
    # 0.01 * 2 sin(delta / 2) <= 0.01 * delta: a theorem, not a tolerance (measured 0.98 of
    # it, the samples missing the worst phase, on every run below).
    assert _err(old.angles[:, 0], ref) > 0.8  # the old default: 2 sin(0.961 / 2) = 0.925
    # the reported lag is the exact one, sum of w h - 2 arctan(w h / 2) (`lag` above is its
    # cubic approximation, 1.3 % larger here)
    h = 0.3 / w
    exact_lag = (t.size - 1) * (w * h - 2 * np.arctan(w * h / 2))
    assert old.info["phase_error"] == pytest.approx(exact_lag, rel=1e-12)
    new = chain.simulate(t, phi0=0.01)
    assert new.info["substeps"] > 20
    assert new.info["phase_error"] <= 1e-3  # the substeps are chosen for it
    assert _err(new.angles[:, 0], ref) <= new.info["phase_error"]
    for bound in (1e-5, 1e-7):  # second order down to round-off (acceleration form)
        tight = chain.simulate(t, phi0=0.01, phase_error=bound)
        assert _err(tight.angles[:, 0], ref) <= tight.info["phase_error"] <= bound


@pytest.mark.parametrize("damped", [False, True])
def test_newmark_against_exact_modal_solution(damped: bool) -> None:
    chain = Chain([1.0, 0.5, 2.0], [0.4, 1.0, 0.7], payload=1.0)
    w_top = float(chain.modes().omega[-1])
    t = np.arange(int(10 / (0.3 / w_top)) + 1) * (0.3 / w_top)
    exc = Harmonic(frequency=0.9 * w_top / (2 * np.pi), amplitude=0.01, phase=0.4)
    drag, joints = (0.3, 0.05) if damped else (0.0, 0.0)
    d = Damping(drag=drag, joints=joints)
    ref = exact_harmonic(chain, t, 0.01, exc.frequency, 0.4, drag=drag, joints=joints)
    old = _err(chain.simulate(t, exc, damping=d, substeps=1).angles, ref)
    sim = chain.simulate(t, exc, damping=d)
    new = _err(sim.angles, ref)
    assert old > 0.04  # one step per output: measured 0.30 undamped, 0.041 damped
    # The predicted phase error bounds each mode's lag, not the sum of several modes' errors
    # (no theorem here, unlike the single pendulum): measured 0.73 (undamped) and 0.10
    # (damped) of it, so 10x the prediction; the prediction itself is <= 1e-3 by construction.
    assert new < 10 * sim.info["phase_error"] and sim.info["phase_error"] <= 1e-3
    assert (
        _err(chain.simulate(t, exc, damping=d, method="dop853", rtol=1e-11, atol=1e-15).angles, ref)
        < 1e-8
    )


def test_newmark_step_follows_the_excitation_band() -> None:
    chain = Chain.uniform(30, mass=0.1, length=0.05, payload=1.0)
    t = np.linspace(0, 20, 2001)
    low = chain.simulate(t, ToneBurst(f0=0.3, cycles=10))
    broad = chain.simulate(t, Pulse(f_peak=2.0))
    assert low.info["omega_resolved"] < broad.info["omega_resolved"] <= broad.info["omega_top"]
    assert low.info["substeps"] < broad.info["substeps"]
    free = chain.simulate(t, phi0=1e-3)
    assert free.info["omega_resolved"] == free.info["omega_top"]


def test_newmark_in_the_gap_resolves_the_mode_below(case2: Chain) -> None:
    """A harmonic inside the case-II gap: the accumulated phase is resolved at the highest
    mode below the drive (8 modes lie below Omega = 2), the forced part at the drive."""
    w = 2.0 * case2.omega0
    t = np.linspace(0, 30, 1501)
    exc = Harmonic(frequency=w / (2 * np.pi), amplitude=1e-3)
    sim = case2.simulate(t, exc)
    omega = case2.modes().omega
    assert sim.info["omega_resolved"] == pytest.approx(omega[7], rel=1e-12)
    assert sim.info["omega_forced"] == pytest.approx(w)
    ref = exact_harmonic(case2, t, 1e-3, exc.frequency)
    assert _err(sim.angles, ref) < sim.info["phase_error"] <= 1e-3


def test_newmark_refuses_too_many_steps() -> None:
    from pendula.core.errors import TooLargeError

    chain = Chain.uniform(2000, mass=0.01, length=0.001, payload=1.0)
    with pytest.raises(TooLargeError, match="phase_error"):
        chain.simulate(np.linspace(0, 1000, 1001), phi0=1e-3)


# ------------------------------------------------------------------ linear drag


@pytest.mark.parametrize("method", ["newmark", "dop853"])
def test_linear_drag_against_absolute_coordinates(method: str) -> None:
    chain = Chain([0.3, 0.2, 0.5, 0.4], [0.3, 0.2, 0.25, 0.4], payload=2.0)
    exc = ToneBurst(f0=1.2, cycles=3, amplitude=0.02, t0=0.1)
    t = np.linspace(0, 6, 601)
    drag, joints = np.array([0.4, 0.1, 0.2, 1.5]), 0.03
    ref = absolute_ivp(chain, t, exc, drag, joints)
    kw = {"rtol": 1e-11, "atol": 1e-15} if method == "dop853" else {"phase_error": 1e-6}
    sim = chain.simulate(t, exc, damping=Damping(drag=drag, joints=joints), method=method, **kw)
    assert _err(sim.angles, ref) < 1e-8
    # drag matters here: the undamped run differs by far more than the tolerance
    bare = chain.simulate(t, exc, method=method, **kw)
    assert _err(bare.angles, ref) > 1e-2


# ------------------------------------------------------------------ nonlinear drag


@pytest.mark.parametrize("n", [1, 3, 7])
def test_nonlinear_rhs_against_dense_lagrangian(rng, make_random_chain, n: int) -> None:  # type: ignore[no-untyped-def]
    rhs = kernels()["rhs_alloc"]
    for _ in range(10):
        chain = make_random_chain(n)
        phi, dphi = rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)
        joints, drag = rng.uniform(0, 0.5, n), rng.uniform(0, 3.0, n)
        xdd, xd = rng.uniform(-5, 5, 2)
        m, ell = chain.point_masses, chain.lengths
        ours = rhs(phi, dphi, xdd, xd, m, ell, chain.g, joints, drag)
        ref = dense_lagrangian(chain, phi, dphi, xdd, xd, joints, drag)
        assert np.abs(ours - ref).max() <= 1e-10 * np.abs(ref).max()


def test_nonlinear_drag_trajectory_against_dense_lagrangian() -> None:
    chain = Chain([0.5, 0.3, 1.0], [0.3, 0.5, 0.4], payload=0.5)
    exc = ToneBurst(f0=1.0, cycles=2, amplitude=0.3)
    drag, joints = np.array([0.8, 0.2, 1.2]), np.array([0.02, 0.0, 0.05])
    t = np.linspace(0, 5, 501)

    def f(tt, y):  # type: ignore[no-untyped-def]
        xd, xdd = float(exc.velocity(tt)), float(exc.acceleration(tt))
        return np.r_[y[3:], dense_lagrangian(chain, y[:3], y[3:], xdd, xd, joints, drag)]

    y0 = np.r_[0.6, -0.3, 0.2, 0.0, 1.0, 0.0]
    ref = solve_ivp(f, (0, 5), y0, method="DOP853", t_eval=t, rtol=1e-12, atol=1e-14).y[:3].T
    d = Damping(drag=drag, joints=joints)
    kw = {"phi0": y0[:3], "dphi0": y0[3:], "damping": d, "nonlinear": True}
    dop = chain.simulate(t, exc, rtol=1e-12, atol=1e-14, **kw)
    assert _err(dop.angles, ref) < 1e-8
    r4 = chain.simulate(t, exc, method="rk4", substeps=40, **kw)
    assert _err(r4.angles, ref) < 1e-6


def test_nonlinear_drag_small_amplitude_is_linear() -> None:
    chain = Chain([0.3, 0.2, 0.5, 0.4], [0.3, 0.2, 0.25, 0.4], payload=2.0)
    d = Damping(drag=[0.4, 0.1, 0.2, 1.5], joints=0.02)
    t = np.linspace(0, 6, 601)
    exc = ToneBurst(f0=1.2, cycles=3, amplitude=1e-5)
    lin = chain.simulate(t, exc, damping=d, method="dop853", rtol=1e-11, atol=1e-16)
    non = chain.simulate(t, exc, damping=d, nonlinear=True, rtol=1e-11, atol=1e-16)
    scale = np.abs(lin.angles).max()
    assert 1e-6 < scale < 1e-3
    assert np.abs(non.angles - lin.angles).max() < 1e-4 * scale


@pytest.mark.parametrize("method", ["dop853", "rk4"])
def test_energy_decays_monotonically_with_drag(method: str) -> None:
    chain = Chain([1.0, 0.5, 0.8], [0.5, 0.4, 0.3])
    # 4001 outputs (RK4's step unchanged): the trapezoid rule below errs by O(dt^2), measured
    # 1.48e-4 of the excess at 1001 outputs (0.74 of the bound), 9.1e-6 at 4001 (22x margin)
    t = np.linspace(0, 10, 4001)
    kw = {"rtol": 1e-11, "atol": 1e-13} if method == "dop853" else {"substeps": 5}
    sim = chain.simulate(
        t, nonlinear=True, phi0=[1.0, -0.5, 0.8], method=method, damping=Damping.air_drag(0.2), **kw
    )
    e = sim.energy
    excess = e[0] - e.min()
    assert excess > 0.3 * (e[0] + 9.81 * np.sum(chain.point_masses * np.cumsum(chain.lengths)))
    assert np.all(np.diff(e) <= 1e-9 * excess)
    # the dissipated power is sum c X'^2: E(0) - E(t) equals its integral
    from scipy.integrate import cumulative_trapezoid

    lost = cumulative_trapezoid(0.2 * np.sum(sim.horizontal_velocities**2, axis=1), t, initial=0)
    np.testing.assert_allclose(e[0] - e, lost, atol=2e-4 * excess)


def test_chain_simulate_signature_matches() -> None:
    ours = inspect.signature(simulate)
    method = inspect.signature(Chain.simulate)
    a = [(p.name, p.default, p.kind) for p in ours.parameters.values() if p.name != "chain"]
    b = [(p.name, p.default, p.kind) for p in method.parameters.values() if p.name != "self"]
    assert a == b
