"""Rigid-body links in the exact linear model: frequencies, shapes and responses against
dense references of the (Lagrangian-checked, see test_rigid_sympy.py) angle-coordinate
model, the point-mass limit, and the hanging chain's continuum limit."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sl
from scipy.special import jn_zeros

from pendula import Chain, Damping, ParameterError
from pendula.model.rigid import rod_inertia, sphere_inertia


def rigid_random(rng: np.random.Generator, n: int, payload: float = 3.0) -> Chain:
    return Chain(
        rng.uniform(0.3, 2.0, n),
        rng.uniform(0.2, 1.5, n),
        payload=payload,
        link_masses=rng.uniform(0.0, 1.0, n),
        link_centers=rng.uniform(0.0, 1.0, n),
        link_inertias=rng.uniform(0.0, 0.1, n),
        bob_inertias=rng.uniform(0.0, 0.05, n),
    )


def dense_phi(chain: Chain, d: Damping) -> tuple[np.ndarray, ...]:
    """M, C, K, f and the drag forcing L^T c in the angles (dense, small n)."""
    lin = chain.linear()
    n = chain.n
    M = lin.mass_matrix()
    K = np.diag(lin.stiffness)
    L = np.tril(np.broadcast_to(chain.lengths, (n, n)))
    pd, po = d.phi_damping_tridiagonal(chain)
    C = np.diag(pd) + np.diag(po, 1) + np.diag(po, -1) + d.alpha * M + d.beta * K
    c = d.drag_coefficients(n) if d.has_drag else np.zeros(n)
    C = C + L.T @ (c[:, None] * L)
    return M, C, K, lin.forcing, L.T @ c, L


@pytest.mark.parametrize("n", [1, 2, 5, 20, 50])
def test_frequencies_equal_dense_generalized_eigh(rng, n: int) -> None:  # type: ignore[no-untyped-def]
    c = rigid_random(rng, n)
    M, _, K, *_ = dense_phi(c, Damping())
    ref = np.sqrt(sl.eigh(K, M, eigvals_only=True))
    m = c.modes(shapes=True)
    assert np.allclose(m.omega, ref, rtol=1e-12, atol=0)
    # shapes: M-orthonormal eigenvectors of the angle model
    P = m.angles
    assert np.allclose(P @ M @ P.T, np.eye(n), atol=1e-10)
    assert np.allclose(K @ P.T, M @ P.T * m.omega**2, rtol=0, atol=1e-9 * np.abs(K).max())
    # Sturm counts, k lowest and a band agree with the same eigenvalues
    mid = np.sqrt(m.omega[:-1] * m.omega[1:])
    if n > 1:
        assert c.sturm_count(mid).tolist() == list(range(1, n))
    assert np.array_equal(c.modes(k=min(n, 3)).omega, m.omega[: min(n, 3)])
    if n >= 5:
        b = c.modes(band=(mid[1], mid[3]))
        assert b.index.tolist() == [2, 3]


@pytest.mark.parametrize(
    "damping",
    [
        Damping(),
        Damping(drag=0.3),
        Damping(joints=0.05),
        Damping(joints=0.05, drag=[0.1, 0.2, 0.3, 0.4]),
        Damping(alpha=0.2, beta=1e-3),
        Damping(alpha=0.2, joints=0.02, drag=0.1),
    ],
    ids=["undamped", "drag", "joints", "joints+drag", "rayleigh", "all"],
)
@pytest.mark.parametrize("output", ["angle", "offset", "position", "acceleration"])
def test_frf_equals_dense_solve(rng, damping: Damping, output: str) -> None:  # type: ignore[no-untyped-def]
    c = rigid_random(rng, 4)
    w = np.array([0.3, 1.7, 4.0, 11.0, 40.0])
    M, C, K, f, fd, L = dense_phi(c, damping)
    phi = np.array(
        [np.linalg.solve(K - x**2 * M + 1j * x * C, -(x**2) * f + 1j * x * fd) for x in w]
    )
    u = phi @ L.T
    ref = {"angle": phi, "offset": u, "position": 1 - u, "acceleration": 1 - u}[output]
    r = c.frequency_response(w, output=output, masses="all", damping=damping).response
    # normwise per frequency (1 - u loses digits in the float reference) ...
    err = np.abs(r - ref).max(axis=1) / np.abs(ref).max(axis=1)
    assert err.max() < 2e-12  # measured <= 1.1e-13 (drag): an 18x margin
    # ... and every component against 40-digit arithmetic
    exact = mp_response(c, damping, w)[output]
    assert np.allclose(r, exact, rtol=1e-12, atol=0)


def mp_response(chain: Chain, d: Damping, w: np.ndarray, dps: int = 40) -> dict[str, np.ndarray]:
    """Angles, offsets and positions per unit cart displacement in 40-digit arithmetic,
    from the closed forms of the model (checked against the Lagrangian in sympy)."""
    import mpmath as mp

    mp.mp.dps = dps
    n = chain.n
    F = [mp.mpf(float(x)) for x in chain.point_masses]
    ell = [mp.mpf(float(x)) for x in chain.lengths]
    r = [mp.mpf(float(x)) for x in chain.link_masses]
    cc = [mp.mpf(float(x)) for x in chain.link_centers]
    rot = [
        (mp.mpf(float(a)) + mp.mpf(float(b))) / ell[j] ** 2
        for j, (a, b) in enumerate(zip(chain.link_inertias, chain.bob_inertias, strict=True))
    ]
    g = mp.mpf(chain.g)
    T = [sum(F[j:]) + sum(r[j + 1 :]) + cc[j] * r[j] for j in range(n)]
    k = [g * T[j] / ell[j] for j in range(n)]
    e = [r[j] * cc[j] * (1 - cc[j]) - rot[j] for j in range(n)]
    b = [F[i] + cc[i] * r[i] + ((1 - cc[i + 1]) * r[i + 1] if i + 1 < n else 0) for i in range(n)]
    Mu = mp.zeros(n, n)
    Ku = mp.zeros(n, n)
    for i in range(n):
        nxt = i + 1 < n
        Mu[i, i] = b[i] - e[i] - (e[i + 1] if nxt else 0)
        Ku[i, i] = k[i] + (k[i + 1] if nxt else 0)
        if nxt:
            Mu[i, i + 1] = Mu[i + 1, i] = e[i + 1]
            Ku[i, i + 1] = Ku[i + 1, i] = -k[i + 1]
    Tm = mp.zeros(n, n)  # phi = T u
    for i in range(n):
        Tm[i, i] = 1 / ell[i]
        if i:
            Tm[i, i - 1] = -1 / ell[i]
    cj = [mp.mpf(float(x)) for x in d.joint_coefficients(n)]
    Cp = mp.zeros(n, n)
    for i in range(n):
        Cp[i, i] = cj[i] + (cj[i + 1] if i + 1 < n else 0)
        if i + 1 < n:
            Cp[i, i + 1] = Cp[i + 1, i] = -cj[i + 1]
    drag = [mp.mpf(float(x)) for x in (d.drag_coefficients(n) if d.has_drag else np.zeros(n))]
    C = Tm.T * Cp * Tm + mp.mpf(d.alpha) * Mu + mp.mpf(d.beta) * Ku + mp.diag(drag)
    out: dict[str, list] = {"angle": [], "offset": [], "position": []}
    for x in w:
        x = mp.mpf(float(x))
        Z = Ku - x**2 * Mu + 1j * x * C
        rhs = mp.matrix([-(x**2) * b[i] + 1j * x * drag[i] for i in range(n)])
        u = mp.lu_solve(Z, rhs)
        out["offset"].append([complex(u[i]) for i in range(n)])
        out["position"].append([complex(1 - u[i]) for i in range(n)])
        ph = Tm * u
        out["angle"].append([complex(ph[i]) for i in range(n)])
    res = {key: np.array(val) for key, val in out.items()}
    res["acceleration"] = res["position"]
    return res


@pytest.mark.parametrize("damping", [Damping(), Damping(joints=1e-3)], ids=["undamped", "joints"])
def test_frf_deep_in_the_gap(damping: Damping) -> None:
    """Case II with plates and bob inertia, n = 41, in the gap (-270 to -282 dB): every
    mass's absolute position to 2e-13 against 120-digit arithmetic (measured 1.04e-14)."""
    c = Chain.periodic(41, [1.0, 0.25], 1.0, payload=1e3, link_masses=0.05, bob_inertias=1e-3)
    w = np.array([2.0, 2.4]) * c.omega0
    exact = mp_response(c, damping, w, dps=120)["position"]
    assert 20 * np.log10(np.abs(exact[:, -1])).max() < -260
    r = c.frequency_response(w, output="position", masses="all", damping=damping).response
    assert np.allclose(r, exact, rtol=2e-13, atol=0)


@pytest.mark.parametrize("output", ["angle", "offset", "position"])
def test_modal_damping_equals_dense_solve(rng, output: str) -> None:  # type: ignore[no-untyped-def]
    c = rigid_random(rng, 6)
    d = Damping.modal(0.03)
    M, _, K, f, _, L = dense_phi(c, Damping())
    C = d.phi_damping_matrix(c)  # M P diag(2 zeta w) P^T M from the dense model
    w = np.array([0.5, 2.0, 7.0, 20.0])
    phi = np.array([np.linalg.solve(K - x**2 * M + 1j * x * C, -(x**2) * f) for x in w])
    u = phi @ L.T
    ref = {"angle": phi, "offset": u, "position": 1 - u}[output]
    r = c.frequency_response(w, output=output, masses="all", damping=d).response
    err = np.abs(r - ref).max(axis=1) / np.abs(ref).max(axis=1)
    assert err.max() < 1e-10


def test_frf_per_acceleration_and_static_limit(rng) -> None:  # type: ignore[no-untyped-def]
    c = rigid_random(rng, 3)
    r = c.frequency_response([0.0, 2.0], output="angle", masses="all", input="acceleration")
    assert np.allclose(r.response[0], 1 / c.g)
    M, _, K, f, _, _ = dense_phi(c, Damping())
    assert np.allclose(r.response[1], np.linalg.solve(K - 4 * M, f), rtol=1e-12)


def test_resonance_is_flagged(rng) -> None:  # type: ignore[no-untyped-def]
    c = rigid_random(rng, 6)
    w1 = c.modes(k=1).omega[0]
    r = c.frequency_response([0.5 * w1, w1 * (1 + 1e-7)], output="position")
    assert abs(r.response[1, 0]) > 1e4 * abs(r.response[0, 0])


@pytest.mark.parametrize("n", [1, 7, 40])
def test_zero_link_inertia_limit_equals_point_masses(rng, n: int) -> None:  # type: ignore[no-untyped-def]
    """Rigid-body fields of 1e-300 take the rigid path; it must give the point-mass results
    to 1e-14 (frequencies) and rounding (responses)."""
    masses, lengths = rng.uniform(0.3, 2.0, n), rng.uniform(0.2, 1.5, n)
    pm = Chain(masses, lengths, payload=5.0)
    rg = pm.with_(link_masses=1e-300, bob_inertias=1e-300)
    assert rg.is_rigid and not pm.is_rigid
    assert np.allclose(rg.modes().omega, pm.modes().omega, rtol=1e-14, atol=0)
    w = np.geomspace(0.2, 30, 13)
    for out in ("angle", "position"):
        for d in (Damping(), Damping(joints=0.01, drag=0.02)):
            a = pm.frequency_response(w, output=out, masses="all", damping=d).response
            b = rg.frequency_response(w, output=out, masses="all", damping=d).response
            assert np.allclose(a, b, rtol=1e-14, atol=0)


def test_point_mass_chains_stay_on_the_fast_path(case2: Chain) -> None:
    """A point-mass chain's results are bit-for-bit today's (the rigid code is never run)."""
    from pendula.frequency.response import string_response

    w = np.linspace(0.1, 3.0, 50) * case2.omega0
    r = case2.frequency_response(w, output="position", masses="all")
    X, *_ = string_response(case2, w, np.arange(case2.n), Damping())
    assert np.array_equal(r.response, X)
    from pendula.spectrum.eigvals import ldl_eigenvalues

    D, dl2 = case2.linear().ldl_factors
    assert np.array_equal(case2.modes().omega, np.sqrt(ldl_eigenvalues(D, dl2)))


def test_hanging_chain_of_rigid_rods_tends_to_bessel() -> None:
    """A heavy chain of n uniform rods (negligible bobs) -> the hanging chain,
    J0(2 omega sqrt(L/g)) = 0; the rods converge as n^-2 (point masses as n^-1)."""
    L, g = 2.0, 9.81
    ref = jn_zeros(0, 4) / 2 * np.sqrt(g / L)
    err = []
    for n in (100, 200):
        r, ell = 1.0 / n, L / n
        c = Chain(np.full(n, 1e-12 * r), ell, link_masses=r, link_inertias=rod_inertia(r, ell))
        err.append(c.modes(k=4).omega / ref - 1)
    # measured: 2.96e-4 at n = 200, and err[0] / err[1] within 0.054 of 4 (the next order,
    # ~1/n); 3e-3 and rtol=0.15 are >= 10x margins, and [3.4, 4.6] still excludes the first
    # order (2) and the third (8)
    assert np.abs(err[1]).max() < 3e-3
    assert np.allclose(err[0] / err[1], 4.0, rtol=0.15)  # second order in 1/n


def test_unsupported_analyses_refuse_rigid_chains(rng) -> None:  # type: ignore[no-untyped-def]
    c = rigid_random(rng, 3)
    with pytest.raises(ParameterError, match="link_masses"):
        c.frequency_response([1.0], equivalent=True)
    with pytest.raises(ParameterError, match="link_masses"):
        c.transfer_function_poles()
    with pytest.raises(ParameterError, match="link_masses"):
        c.simulate(np.linspace(0, 1, 11))
    with pytest.raises(ParameterError, match="link_masses"):
        c.equivalent_lattice()
    from pendula import tolerance_analysis

    with pytest.raises(ParameterError, match="link_masses"):
        tolerance_analysis(c, 0.01, 0.01, band=(1.0, 2.0))
    from pendula import lyapunov_exponent

    with pytest.raises(ParameterError, match="link_masses"):
        lyapunov_exponent(c, [1.0])


def test_sphere_and_rod_inertias() -> None:
    assert sphere_inertia(0.1, 0.02) == pytest.approx(0.4 * 0.1 * 0.02**2, rel=1e-15)
    assert rod_inertia(0.3, 0.5) == pytest.approx(0.3 * 0.25 / 12, rel=1e-15)


def test_modal_participation_sums_to_the_static_tilt(rng) -> None:  # type: ignore[no-untyped-def]
    """The cart drives each mode through u_k^T b (b = M_X 1, not the bob masses): the modal
    sum of the payload's static offset is sum(l) / g (every link tilted by x'' / g)."""
    from pendula.motion.residual import participation

    c = rigid_random(rng, 8)
    p = participation(c, k=c.n)
    assert np.sum(p.residues / p.omega**2) == pytest.approx(c.total_length / c.g, rel=1e-12)


@pytest.mark.parametrize("trial", range(4))
def test_frequencies_to_full_relative_accuracy(trial: int) -> None:
    """Masses 1e+-4, lengths 1e-2..10, rigid-body fields over decades, payload 0 or 1e12
    times the largest mass: every frequency to a few ulps of an 80-digit eigensolve of
    the pencil (Cholesky-reduced in mpmath)."""
    import mpmath as mp

    rng = np.random.default_rng(100 + trial)
    n = 6
    m, ell = 10 ** rng.uniform(-4, 4, n), 10 ** rng.uniform(-2, 1, n)
    c = Chain(
        m, ell, payload=(trial % 2) * 1e12 * m.max(), link_masses=m * 10 ** rng.uniform(-3, 0, n),
        link_centers=rng.uniform(0, 1, n), link_inertias=m * ell**2 * 10 ** rng.uniform(-4, -1, n),
        bob_inertias=m * ell**2 * 10 ** rng.uniform(-4, -1, n),
    )  # fmt: skip
    mp.mp.dps = 80
    Mu, Ku = mp.zeros(n, n), mp.zeros(n, n)
    # the same closed forms as mp_response, in exact arithmetic from the chain's fields
    F = [mp.mpf(float(x)) for x in c.point_masses]
    L = [mp.mpf(float(x)) for x in c.lengths]
    r = [mp.mpf(float(x)) for x in c.link_masses]
    cc = [mp.mpf(float(x)) for x in c.link_centers]
    rot = [
        (mp.mpf(float(a)) + mp.mpf(float(b))) / L[j] ** 2
        for j, (a, b) in enumerate(zip(c.link_inertias, c.bob_inertias, strict=True))
    ]
    T = [sum(F[j:]) + sum(r[j + 1 :]) + cc[j] * r[j] for j in range(n)]
    k = [mp.mpf(c.g) * T[j] / L[j] for j in range(n)]
    e = [r[j] * cc[j] * (1 - cc[j]) - rot[j] for j in range(n)]
    b = [F[i] + cc[i] * r[i] + ((1 - cc[i + 1]) * r[i + 1] if i + 1 < n else 0) for i in range(n)]
    for i in range(n):
        nx = i + 1 < n
        Mu[i, i] = b[i] - e[i] - (e[i + 1] if nx else 0)
        Ku[i, i] = k[i] + (k[i + 1] if nx else 0)
        if nx:
            Mu[i, i + 1] = Mu[i + 1, i] = e[i + 1]
            Ku[i, i + 1] = Ku[i + 1, i] = -k[i + 1]
    Li = mp.inverse(mp.cholesky(Mu))
    ref = np.sqrt(np.array(sorted(float(x) for x in mp.eigsy(Li * Ku * Li.T, eigvals_only=True))))
    # the claim itself, a few ulps (the reference is exact, then rounded): measured 1 ulp
    assert np.allclose(c.modes().omega, ref, rtol=8 * np.finfo(float).eps, atol=0)
