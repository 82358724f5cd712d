"""Cross-check of the rigid-body chains (planar and spherical) against Pinocchio.

The same chain is built as a Pinocchio model (``benchmarks/pinocchio_chain.py``); mass
matrices (CRBA), forward dynamics (ABA, and the constrained formulation with the cart's
prismatic joints), linearised frequencies and trajectories must agree to 1e-10 relative
(1e-8 rad for trajectories over 1 s)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import eigh

from pendula import Chain, Harmonic, RigidBodies, ToneBurst, simulate_rigid, simulate_spherical
from pendula.time import _rigid_jit, _spherical_jit
from pendula.time.bodies import (
    body_constants,
    gravity_stiffness,
    planar_mass_matrix,
    spherical_mass_matrix,
)

pin = pytest.importorskip("pinocchio")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import pinocchio_chain as pc  # noqa: E402

SIZES = [1, 2, 3, 7, 20, 50]
G = 9.81


def _random(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, RigidBodies]:
    masses = rng.uniform(0.3, 2.0, n)
    masses[-1] += rng.uniform(0.5, 3.0)  # a payload
    lengths = rng.uniform(0.2, 1.5, n)
    bodies = RigidBodies.of(
        n,
        link_masses=rng.uniform(0.0, 1.0, n),
        link_centers=rng.uniform(0.0, 1.0, n),
        link_inertias=rng.uniform(0.0, 0.1, n),
        bob_inertias=rng.uniform(0.0, 0.1, n),
    )
    return masses, lengths, bodies


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def _difference(n: int) -> np.ndarray:
    return np.eye(n) - np.eye(n, k=-1)  # q = D phi (relative angles)


@pytest.mark.parametrize("n", SIZES)
def test_planar_mass_matrix_and_forward_dynamics(rng, n: int) -> None:
    m, ell, b = _random(rng, n)
    mu, ms, inertia = body_constants(b, m, ell)
    model, _ = pc.chain_model(m, ell, b)
    data = model.createData()
    cmodel, _ = pc.chain_model(m, ell, b, cart=True)
    cdata = cmodel.createData()
    d = _difference(n)
    c, cd = rng.uniform(0, 0.3, n), rng.uniform(0, 0.5, n)
    for _ in range(3):
        phi, dphi = rng.uniform(-1.2, 1.2, n), rng.uniform(-2, 2, n)
        xdd, xd = rng.uniform(-3, 3), rng.uniform(-1, 1)
        q, v = d @ phi, d @ dphi
        # mass matrix in the absolute angles: D^T M_pin D
        qdd_c, m_pin = pc.constrained_accelerations(cmodel, cdata, q, v, [xdd], [xd], G)
        assert _rel(d.T @ m_pin @ d, planar_mass_matrix(b, m, ell, phi)) < 1e-10
        # undamped: ABA (gravity g - a in the cart's frame), constrained form, kernel
        ours = _rigid_jit.rhs_alloc(phi, dphi, xdd, xd, mu, ms, inertia, ell, G, 0 * c, 0 * c)
        aba = np.cumsum(pc.gravity_aba(model, data, q, v, [xdd], G))
        assert _rel(ours, aba) < 1e-10
        assert _rel(np.cumsum(qdd_c), aba) < 1e-14 * np.linalg.cond(m_pin)
        # joint dampers (tau = -c q') and horizontal drag on the bobs (external forces)
        fext = pc.drag_forces(model, data, list(range(1, n + 1)), q, v, ell, cd, [xd, 0.0])
        aba = np.cumsum(pc.gravity_aba(model, data, q, v, [xdd], G, -c * v, fext))
        ours = _rigid_jit.rhs_alloc(phi, dphi, xdd, xd, mu, ms, inertia, ell, G, c, cd)
        assert _rel(ours, aba) < 1e-10


def _spherical_state(rng: np.random.Generator, n: int) -> tuple[np.ndarray, ...]:
    return (
        rng.uniform(-1.0, 1.0, n),
        rng.uniform(-1.0, 1.0, n),
        rng.uniform(-2, 2, n),
        rng.uniform(-2, 2, n),
    )


@pytest.mark.parametrize("n", SIZES)
def test_spherical_mass_matrix_and_forward_dynamics(rng, n: int) -> None:
    m, ell, b = _random(rng, n)
    mu, ms, inertia = body_constants(b, m, ell)
    model, ids = pc.chain_model(m, ell, b, spherical=True)
    data = model.createData()
    cmodel, _ = pc.chain_model(m, ell, b, spherical=True, cart=True)
    cdata = cmodel.createData()
    zero = np.zeros(n)
    cd = rng.uniform(0, 0.5, n)
    for _ in range(3):
        al, be, da, db = _spherical_state(rng, n)
        acc, vel = rng.uniform(-3, 3, 2), rng.uniform(-1, 1, 2)
        q = pc.to_pinocchio(al, be)
        jac = pc.direction_jacobians(model, data, ids, q, al, be)
        rates = np.empty(2 * n)
        rates[0::2], rates[1::2] = da, db
        v = jac @ rates
        qdd_c, m_pin = pc.constrained_accelerations(cmodel, cdata, q, v, acc, vel, G)
        # rounding of the 2n x 2n product J^T M J: measured 1.38e-11 at 50 links (the largest;
        # 0.138 of the old 1e-10), so 2e-10 is a 14x margin
        assert _rel(jac.T @ m_pin @ jac, spherical_mass_matrix(b, m, ell, al, be)) < 2e-10
        aba = pc.gravity_aba(model, data, q, v, acc, G)
        # the dense solve of the constrained form loses cond(M) eps (ABA does not)
        assert _rel(qdd_c, aba) < 1e-14 * np.linalg.cond(m_pin)
        ref = pc.pin_accelerations(model, data, ids, q, v, aba, al, be, da, db)
        ours = _spherical_jit.rhs_alloc(al, be, da, db, *acc, *vel, mu, ms, inertia, ell, G,
                                        zero, zero)  # fmt: skip
        assert _rel(np.concatenate(ours), np.concatenate(ref)) < 1e-10
        fext = pc.drag_forces(model, data, ids, q, v, ell, cd, vel)
        aba = pc.gravity_aba(model, data, q, v, acc, G, None, fext)
        ref = pc.pin_accelerations(model, data, ids, q, v, aba, al, be, da, db)
        ours = _spherical_jit.rhs_alloc(al, be, da, db, *acc, *vel, mu, ms, inertia, ell, G,
                                        zero, cd)  # fmt: skip
        assert _rel(np.concatenate(ours), np.concatenate(ref)) < 1e-10


def _pin_frequencies(model, to_absolute: np.ndarray | None = None) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Pinocchio's natural frequencies at the hanging state from ``M(0)`` and the gravity
    Hessian (``computeGeneralizedGravityDerivatives``). ``M(0)`` from CRBA, in Pinocchio's
    relative angles; or, with ``to_absolute = dq/dphi``, assembled in pendula's absolute
    angles from Pinocchio's joint Jacobians and spatial inertias,
    ``sum_k J_k^T I_k J_k`` (CRBA's relative-angle matrix carries rounding of the size
    ``eps |M_pin|``, far above that of the absolute-angle one, and its frequencies are good
    to ~1e-11 only: measured up to 1.3e-10 at n = 50)."""
    data = model.createData()
    model.gravity.linear = np.array([0.0, 0.0, -G])
    q0 = np.zeros(model.nq)
    k = pin.computeGeneralizedGravityDerivatives(model, data, q0)
    if to_absolute is None:
        m = pin.crba(model, data, q0)
        m = np.triu(m) + np.triu(m, 1).T
    else:
        pin.computeJointJacobians(model, data, q0)
        m = np.zeros((model.nv, model.nv))
        for j in range(1, model.njoints):
            jac = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.LOCAL)
            jac = jac.reshape(6, model.nv) @ to_absolute
            m += jac.T @ model.inertias[j].matrix() @ jac
        k = to_absolute.T @ k @ to_absolute
    return np.sqrt(eigh(0.5 * (k + k.T), m, eigvals_only=True))


@pytest.mark.parametrize("n", SIZES)
def test_linearised_frequencies(rng, n: int) -> None:
    m, ell, b = _random(rng, n)
    mu, ms, inertia = body_constants(b, m, ell)
    kd = gravity_stiffness(b, m, ell, G)
    ours = np.sqrt(eigh(np.diag(kd), planar_mass_matrix(b, m, ell, np.zeros(n)), eigvals_only=True))
    model, model3 = pc.chain_model(m, ell, b)[0], pc.chain_model(m, ell, b, spherical=True)[0]
    d = _difference(n)  # dq/dphi (at rest also for the universal joints, per axis)
    assert _rel(ours, _pin_frequencies(model, d)) < 1e-10
    assert _rel(ours, _pin_frequencies(model)) < 1e-9  # CRBA in relative angles
    z = np.zeros(n)
    m3 = spherical_mass_matrix(b, m, ell, z, z)
    ours3 = np.sqrt(eigh(np.diag(np.repeat(kd, 2)), m3, eigvals_only=True))
    assert _rel(ours3, _pin_frequencies(model3, np.kron(d, np.eye(2)))) < 1e-10
    assert _rel(ours3, _pin_frequencies(model3)) < 1e-9
    assert _rel(ours3, np.repeat(ours, 2)) < 1e-12  # every planar mode twice (x and y)
    # the O(n) kernels linearise to -M^-1 K (odd in the angles: the error is O(eps^2), measured
    # 4.3e-10 at eps = 1e-6 for 50 links, 0.43 of the bound; at 1e-8, 4.3e-14 plus rounding,
    # <= 5e-14 in all: a 2e4 margin)
    eps, x = 1e-8, rng.uniform(-1, 1, n)
    lin = -np.linalg.solve(planar_mass_matrix(b, m, ell, z), kd * x)
    acc = _rigid_jit.rhs_alloc(eps * x, z, 0.0, 0.0, mu, ms, inertia, ell, G, z, z) / eps
    assert _rel(acc, lin) < 1e-9
    aa, ab = _spherical_jit.rhs_alloc(eps * x, -eps * x, z, z, 0.0, 0.0, 0.0, 0.0, mu, ms,
                                      inertia, ell, G, z, z)  # fmt: skip
    assert _rel(aa / eps, lin) < 1e-9 and _rel(ab / eps, -lin) < 1e-9


def _dop853(f, y0: np.ndarray, t: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    sol = solve_ivp(f, (t[0], t[-1]), y0, method="DOP853", t_eval=t, rtol=1e-12, atol=1e-14)
    assert sol.success
    return sol.y.T


def test_planar_trajectories_agree(rng) -> None:
    n = 6
    m, ell, b = _random(rng, n)
    chain = Chain(m, ell)
    exc = Harmonic(amplitude=0.05, frequency=1.3)
    t = np.linspace(0.0, 1.0, 11)
    phi0, dphi0 = rng.uniform(-0.6, 0.6, n), rng.uniform(-1, 1, n)
    ours = simulate_rigid(chain, t, exc, bodies=b, phi0=phi0, dphi0=dphi0, rtol=1e-12,
                          atol=1e-14)  # fmt: skip
    model, _ = pc.chain_model(m, ell, b)
    data = model.createData()

    def f(tt: float, y: np.ndarray) -> np.ndarray:
        xdd = float(exc.acceleration(np.array([tt]))[0])
        return np.concatenate((y[n:], pc.gravity_aba(model, data, y[:n], y[n:], [xdd], G)))

    d = _difference(n)
    ref = _dop853(f, np.concatenate((d @ phi0, d @ dphi0)), t)
    err = np.max(np.abs(np.cumsum(ref[:, :n], axis=1) - ours.angles))
    assert err < 1e-8


def test_spherical_trajectories_agree(rng) -> None:
    n = 4
    m, ell, b = _random(rng, n)
    chain = Chain(m, ell)
    ex = Harmonic(amplitude=0.05, frequency=1.1)
    ey = ToneBurst(f0=2.0, cycles=2, amplitude=0.3)
    t = np.linspace(0.0, 1.0, 11)
    al, be, da, db = _spherical_state(rng, n)
    ours = simulate_spherical(chain, t, ex, ey, bodies=b, alpha0=0.5 * al, beta0=0.5 * be,
                              dalpha0=da, dbeta0=db, rtol=1e-12, atol=1e-14)  # fmt: skip
    model, ids = pc.chain_model(m, ell, b, spherical=True)
    data = model.createData()

    def f(tt: float, y: np.ndarray) -> np.ndarray:
        tv = np.array([tt])
        acc = [float(ex.acceleration(tv)[0]), float(ey.acceleration(tv)[0])]
        nv = 2 * n
        return np.concatenate((y[nv:], pc.gravity_aba(model, data, y[:nv], y[nv:], acc, G)))

    q0 = pc.to_pinocchio(0.5 * al, 0.5 * be)
    rates = np.empty(2 * n)
    rates[0::2], rates[1::2] = da, db
    v0 = pc.direction_jacobians(model, data, ids, q0, 0.5 * al, 0.5 * be) @ rates
    ref = _dop853(f, np.concatenate((q0, v0)), t)
    for k in range(t.size):
        a_ref, b_ref = pc.from_pinocchio(model, data, ids, ref[k, : 2 * n])
        assert np.max(np.abs(a_ref - ours.alpha[k])) < 1e-8
        assert np.max(np.abs(b_ref - ours.beta[k])) < 1e-8


def test_ball_joints_with_the_bobs_axial_inertia_give_the_same_motion(rng) -> None:
    # the model's claim: with true ball joints each body's spin about its link is free and
    # decoupled, so a chain started without spin moves as pendula's spherical chain even
    # when the bobs' axial inertia B is included
    n = 3
    m, ell, _ = _random(rng, n)
    b = RigidBodies.of(n, rng.uniform(0, 1, n), rng.uniform(0, 1, n), rng.uniform(0, 0.1, n),
                       rng.uniform(0.05, 0.2, n))  # fmt: skip
    chain = Chain(m, ell)
    ex, ey = Harmonic(amplitude=0.05, frequency=1.1), Harmonic(amplitude=0.04, frequency=0.7)
    t = np.linspace(0.0, 1.0, 6)
    al, be, da, db = _spherical_state(rng, n)
    al, be = 0.5 * al, 0.5 * be
    ours = simulate_spherical(chain, t, ex, ey, bodies=b, alpha0=al, beta0=be, dalpha0=da,
                              dbeta0=db, rtol=1e-12, atol=1e-14)  # fmt: skip
    model, ids = pc.ball_joint_model(m, ell, b)
    data = model.createData()
    q0, v0 = pc.ball_joint_state(al, be, da, db)

    def f(tt: float, y: np.ndarray) -> np.ndarray:
        tv = np.array([tt])
        acc = [float(ex.acceleration(tv)[0]), float(ey.acceleration(tv)[0])]
        q, v = y[: 4 * n].copy(), y[4 * n :]
        for k in range(n):
            q[4 * k : 4 * k + 4] /= np.linalg.norm(q[4 * k : 4 * k + 4])
        return np.concatenate(
            (pc.quaternion_rates(q, v), pc.gravity_aba(model, data, q, v, acc, G))
        )

    ref = _dop853(f, np.concatenate((q0, v0)), t)
    for k in range(t.size):
        q = ref[k, : 4 * n].copy()
        for j in range(n):
            q[4 * j : 4 * j + 4] /= np.linalg.norm(q[4 * j : 4 * j + 4])
        a_ref, b_ref = pc.from_pinocchio(model, data, ids, q)
        assert np.max(np.abs(a_ref - ours.alpha[k])) < 1e-8
        assert np.max(np.abs(b_ref - ours.beta[k])) < 1e-8


@pytest.mark.parametrize("n", SIZES)
def test_the_linear_models_frequencies_equal_pinocchios(rng, n: int) -> None:
    """``Chain.modes()`` of a rigid-body chain (the tridiagonal pencil in the joints'
    coordinates, :mod:`pendula.model.rigid`) against Pinocchio's linearisation of the same
    chain: two independent models of the same hardware."""
    m, ell, b = _random(rng, n)
    payload = 0.5 * m[-1]
    chain = Chain(
        np.r_[m[:-1], m[-1] - payload], ell, payload=payload, g=G,
        link_masses=b.link_masses, link_centers=b.link_centers,
        link_inertias=b.link_inertias, bob_inertias=b.bob_inertias,
    )  # fmt: skip
    model = pc.chain_model(m, ell, b)[0]
    assert _rel(chain.modes().omega, _pin_frequencies(model, _difference(n))) < 1e-10
