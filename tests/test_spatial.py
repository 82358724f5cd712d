"""Rigid-body chains (planar) and spherical chains in 3D: limits, invariants and the
decoupling of the linear 3D model into two planar ones (Pinocchio: test_pinocchio.py)."""

from __future__ import annotations

import numpy as np
import pytest

import pendula
from pendula import (
    Chain,
    Damping,
    Harmonic,
    ParameterError,
    RigidBodies,
    RigidSimulation,
    Simulation,
    ToneBurst,
    simulate,
    simulate_rigid,
    simulate_spherical,
)
from pendula.time import _nonlinear_jit, _rigid_jit, _spherical_jit
from pendula.time.bodies import body_constants

G = 9.81


def _bodies(rng: np.random.Generator, n: int) -> RigidBodies:
    return RigidBodies.of(
        n,
        link_masses=rng.uniform(0.0, 0.5, n),
        link_centers=rng.uniform(0.0, 1.0, n),
        link_inertias=rng.uniform(0.0, 0.05, n),
        bob_inertias=rng.uniform(0.0, 0.05, n),
    )


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("n", [1, 2, 5, 30])
def test_point_mass_limit_equals_the_rod_tension_kernel(make_random_chain, rng, n: int) -> None:
    chain = make_random_chain(n)
    m, ell = chain.point_masses, chain.lengths
    mu, ms, inertia = body_constants(RigidBodies.of(n), m, ell)
    for damped in (False, True):
        c = rng.uniform(0, 0.3, n) if damped else np.zeros(n)
        cd = rng.uniform(0, 0.5, n) if damped else np.zeros(n)
        phi, dphi = rng.uniform(-1.3, 1.3, n), rng.uniform(-2, 2, n)
        xdd, xd = rng.uniform(-3, 3), rng.uniform(-1, 1)
        ref = _nonlinear_jit.rhs_alloc(phi, dphi, xdd, xd, m, ell, G, c, cd)
        ours = _rigid_jit.rhs_alloc(phi, dphi, xdd, xd, mu, ms, inertia, ell, G, c, cd)
        assert _rel(ours, ref) < 1e-14


def test_simulate_keeps_point_masses_on_todays_path_and_hooks_rigid_chains(rng) -> None:
    chain = Chain.uniform(4, mass=0.3, length=0.4, payload=1.0)
    t = np.linspace(0, 1, 21)
    sim = simulate(chain, t, nonlinear=True, phi0=0.3)
    assert type(sim) is Simulation
    # a chain carrying the rigid-body fields (as Chain will once they are merged)
    b = _bodies(rng, 4)
    for name in ("link_masses", "link_centers", "link_inertias", "bob_inertias"):
        object.__setattr__(chain, name, getattr(b, name))
    hooked = simulate(chain, t, nonlinear=True, phi0=0.3, rtol=1e-11)
    direct = simulate_rigid(chain.with_(), t, bodies=b, phi0=0.3, rtol=1e-11)
    assert isinstance(hooked, RigidSimulation) and hooked.method == "dop853"
    np.testing.assert_array_equal(hooked.angles, direct.angles)
    assert np.max(np.abs(hooked.angles - sim.angles)) > 1e-3  # the bodies matter


def test_planar_rigid_energy_and_rk4(rng) -> None:
    n = 5
    chain = Chain(rng.uniform(0.3, 1, n), rng.uniform(0.2, 0.5, n), payload=0.5)
    b = _bodies(rng, n)
    t = np.linspace(0, 2, 201)
    phi0 = rng.uniform(-1, 1, n)
    sim = simulate_rigid(chain, t, bodies=b, phi0=phi0, rtol=1e-12, atol=1e-14)
    assert sim.energy_drift() < 1e-9
    assert sim.constraint_error() < 1e-12
    fixed = simulate_rigid(chain, t, bodies=b, phi0=phi0, method="rk4", substeps=20)
    assert np.max(np.abs(fixed.angles - sim.angles)) < 1e-6
    damped = simulate_rigid(chain, t, bodies=b, phi0=phi0, damping=Damping(joints=0.05, drag=0.2))
    assert np.all(np.diff(damped.energy) < 1e-9)  # never gains energy (to tolerance)
    assert damped.energy[-1] < damped.energy[0] - 1e-3


def test_rigid_energy_counts_the_bodies() -> None:
    # one uniform rod (no bob mass to speak of) swinging: E = (1/2) I w^2 - g r c l cos(phi)
    chain = Chain([1e-12], [2.0])
    b = RigidBodies.of(1, link_masses=3.0, link_inertias=3.0 * 4.0 / 12)
    sim = simulate_rigid(chain, np.linspace(0, 0.5, 6), bodies=b, phi0=0.4, dphi0=1.5)
    e0 = 0.5 * (3.0 * 4.0 / 3) * 1.5**2 - G * 3.0 * 1.0 * np.cos(0.4)
    assert abs(sim.energy[0] - e0) < 1e-9


@pytest.mark.parametrize("n", [1, 3, 12])
def test_spherical_reduces_to_the_planar_rigid_kernel(make_random_chain, rng, n: int) -> None:
    chain = make_random_chain(n)
    b = _bodies(rng, n)
    m, ell = chain.point_masses, chain.lengths
    mu, ms, inertia = body_constants(b, m, ell)
    c, cd = rng.uniform(0, 0.3, n), rng.uniform(0, 0.5, n)
    phi, dphi = rng.uniform(-1.3, 1.3, n), rng.uniform(-2, 2, n)
    z = np.zeros(n)
    ref = _rigid_jit.rhs_alloc(phi, dphi, 0.8, 0.4, mu, ms, inertia, ell, G, c, cd)
    # in the x-z plane (beta = 0): alpha is phi
    aa, ab = _spherical_jit.rhs_alloc(phi, z, dphi, z, 0.8, 0.0, 0.4, 0.0, mu, ms, inertia,
                                      ell, G, c, cd)  # fmt: skip
    assert _rel(aa, ref) < 1e-13 and np.max(np.abs(ab)) == 0.0
    # in the y-z plane (alpha = 0): beta is phi
    aa, ab = _spherical_jit.rhs_alloc(z, phi, z, dphi, 0.0, 0.8, 0.0, 0.4, mu, ms, inertia,
                                      ell, G, c, cd)  # fmt: skip
    assert _rel(ab, ref) < 1e-13 and np.max(np.abs(aa)) < 1e-14 * np.max(np.abs(ref))


def test_spherical_energy_constraints_and_rk4(rng) -> None:
    n = 4
    chain = Chain(rng.uniform(0.3, 1, n), rng.uniform(0.2, 0.5, n), payload=0.5)
    b = _bodies(rng, n)
    t = np.linspace(0, 2, 201)
    kw = {"alpha0": rng.uniform(-0.6, 0.6, n), "beta0": rng.uniform(-0.6, 0.6, n),
          "dalpha0": rng.uniform(-1, 1, n), "dbeta0": rng.uniform(-1, 1, n)}  # fmt: skip
    sim = simulate_spherical(chain, t, bodies=b, rtol=1e-12, atol=1e-14, **kw)
    assert sim.energy_drift() < 1e-9
    assert sim.constraint_error() < 1e-12
    assert np.ptp(sim.positions[:, -1, 1]) > 0.05  # a real 3D motion
    fixed = simulate_spherical(chain, t, bodies=b, method="rk4", substeps=20, **kw)
    assert np.max(np.abs(fixed.alpha - sim.alpha)) < 1e-6
    assert np.max(np.abs(fixed.beta - sim.beta)) < 1e-6
    damped = simulate_spherical(chain, t, bodies=b, damping=Damping(joints=0.05, drag=0.2), **kw)
    assert np.all(np.diff(damped.energy) < 1e-9)
    assert damped.energy[-1] < damped.energy[0] - 1e-3


def test_spherical_pendulum_conserves_vertical_angular_momentum() -> None:
    # one point mass: L_z = m (x y' - y x') is conserved (gravity has no moment about z)
    chain = Chain([1.0], [1.0])
    sim = simulate_spherical(chain, np.linspace(0, 3, 61), alpha0=0.8, dbeta0=1.2,
                             rtol=1e-12, atol=1e-14)  # fmt: skip
    p, v = sim.positions[:, 0], sim.velocities[:, 0]
    lz = p[:, 0] * v[:, 1] - p[:, 1] * v[:, 0]
    assert np.max(np.abs(lz - lz[0])) < 1e-9 and abs(lz[0]) > 0.1


def test_linear_3d_model_decouples_into_two_planar_ones() -> None:
    # isotropic (axisymmetric) links, small amplitude: the x and y motions are the planar
    # linear simulations under the x and the y excitation
    chain = Chain.from_ratios(6, mu=0.25, rho=5.0)
    t = np.linspace(0, 3, 151)
    amp = 1e-5
    ex = ToneBurst(f0=0.8, cycles=2, amplitude=amp)
    ey = Harmonic(frequency=0.5, amplitude=0.7 * amp)
    sim = simulate_spherical(chain, t, ex, ey, rtol=1e-12, atol=1e-20)
    lin_x = simulate(chain, t, ex, method="dop853", rtol=1e-12, atol=1e-20)
    lin_y = simulate(chain, t, ey, method="dop853", rtol=1e-12, atol=1e-20)
    # relative error O(amplitude^2) from the nonlinearity
    assert _rel(sim.alpha, lin_x.angles) < 2e-8  # measured 1.5e-9
    assert _rel(sim.beta, lin_y.angles) < 2e-8
    p = sim.positions
    assert _rel(p[..., 0], lin_x.positions) < 2e-8 and _rel(p[..., 1], lin_y.positions) < 2e-8


def test_rigid_linear_3d_model_decouples(rng) -> None:
    # rigid bodies: small-amplitude 3D motion = the planar rigid motion in each axis
    n = 4
    chain = Chain(rng.uniform(0.3, 1, n), rng.uniform(0.2, 0.5, n), payload=0.5)
    b = _bodies(rng, n)
    t = np.linspace(0, 2, 101)
    a0, b0 = 1e-5 * rng.uniform(-1, 1, n), 1e-5 * rng.uniform(-1, 1, n)
    sim = simulate_spherical(chain, t, bodies=b, alpha0=a0, beta0=b0, rtol=1e-12, atol=1e-20)
    px = simulate_rigid(chain, t, bodies=b, phi0=a0, rtol=1e-12, atol=1e-20)
    py = simulate_rigid(chain, t, bodies=b, phi0=b0, rtol=1e-12, atol=1e-20)
    assert _rel(sim.alpha, px.angles) < 1e-6 and _rel(sim.beta, py.angles) < 1e-6


def test_spherical_result_export_plots_and_animation(tmp_path) -> None:
    chain = Chain.uniform(3, mass=0.2, length=0.3, payload=1.0)
    sim = simulate_spherical(chain, np.linspace(0, 0.4, 9), alpha0=0.3, dbeta0=1.0)
    ds = sim.to_xarray()
    assert ds["position"].shape == (9, 3, 3) and list(ds["axis"].values) == ["x", "y", "z"]
    np.testing.assert_array_equal(ds["position"].values, sim.positions)
    for view in ("top", "time", "3d"):
        assert sim.plot(view=view, masses="all") is not None
    with pytest.raises(ParameterError, match="view"):
        sim.plot(view="side")
    out = sim.animate(str(tmp_path / "swing.gif"), fps=10)
    from PIL import Image

    with Image.open(out) as im:
        assert im.n_frames >= 3
    assert not list(tmp_path.glob("*.part"))
    assert "SphericalSimulation" in repr(sim)


def test_bad_inputs() -> None:
    chain = Chain.uniform(2)
    t = np.linspace(0, 1, 5)
    with pytest.raises(ParameterError, match="link_centers"):
        RigidBodies.of(2, link_centers=1.5)
    with pytest.raises(ParameterError, match="bob_inertias"):
        RigidBodies.of(2, bob_inertias=-1.0)
    with pytest.raises(ParameterError, match="link_masses"):
        RigidBodies.of(2, link_masses=[1.0, 2.0, 3.0])
    with pytest.raises(ParameterError, match="bodies"):
        simulate_spherical(chain, t, bodies=RigidBodies.of(3))
    with pytest.raises(ParameterError, match="method"):
        simulate_rigid(chain, t, bodies=RigidBodies.of(2, link_masses=1.0), method="newmark")
    with pytest.raises(ParameterError, match="beta0"):
        simulate_spherical(chain, t, beta0=np.pi / 2)
    with pytest.raises(ParameterError, match="damping"):
        simulate_spherical(chain, t, damping=Damping(zeta=0.01))
    with pytest.raises(ParameterError, match="substeps"):
        simulate_spherical(chain, np.linspace(0, 10, 3), method="rk4", alpha0=0.1)


def test_public_names() -> None:
    for name in ("simulate_spherical", "SphericalSimulation", "RigidBodies", "simulate_rigid"):
        assert name in pendula.__all__


@pytest.mark.parametrize("uniform", [False, True])
def test_rk4_top_frequency_estimate(rng, uniform: bool) -> None:
    # the power iteration through the O(n) kernel against the dense generalised eigenproblem
    from scipy.linalg import eigh

    from pendula.time.bodies import gravity_stiffness, planar_mass_matrix
    from pendula.time.rigid import top_frequency_rigid

    n = 60
    m = np.ones(n) if uniform else rng.uniform(0.3, 2, n)
    m[-1] += 50.0
    ell = np.full(n, 0.1) if uniform else rng.uniform(0.2, 1.5, n)
    b = RigidBodies.of(n, 0.1, 0.5, 1e-4, 1e-5) if uniform else _bodies(rng, n)
    k, m0 = gravity_stiffness(b, m, ell, G), planar_mass_matrix(b, m, ell, np.zeros(n))
    top = float(np.sqrt(eigh(np.diag(k), m0, eigvals_only=True)[-1]))
    est = top_frequency_rigid(*body_constants(b, m, ell), ell, G)
    # the estimate is 1.05 x a power iteration: compare the iteration with the top frequency
    # (measured 2.5e-5 below it uniform, 6.3e-4 random; 1e-2 is a 16x margin, and 1.05
    # covers it). The old bracket 1.04 < est / top < 1.06 said the same less directly.
    assert est / 1.05 == pytest.approx(top, rel=1e-2)
