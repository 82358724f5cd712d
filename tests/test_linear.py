"""The exact linear model against a symbolic Lagrangian derivation and the paper's matrices."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from pendula import Chain


def lagrangian_matrices(chain: Chain) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, K, f of the linearised chain, derived with sympy from positions and energies."""
    n = chain.n
    t = sp.symbols("t")
    x = sp.Function("x")(t)
    phis = [sp.Function(f"phi{i}")(t) for i in range(n)]
    masses = [sp.nsimplify(float(m)) for m in chain.point_masses]
    lengths = [sp.nsimplify(float(l)) for l in chain.lengths]
    g = sp.nsimplify(chain.g)
    T = 0
    V = 0
    for i in range(n):
        xi = x - sum(lengths[j] * sp.sin(phis[j]) for j in range(i + 1))
        yi = -sum(lengths[j] * sp.cos(phis[j]) for j in range(i + 1))
        T += masses[i] * (sp.diff(xi, t) ** 2 + sp.diff(yi, t) ** 2) / 2
        V += masses[i] * g * yi
    L = T - V
    eqs = [sp.diff(sp.diff(L, sp.diff(p, t)), t) - sp.diff(L, p) for p in phis]
    # linearise: second-order Taylor of L is enough; substitute small symbols
    q = sp.symbols(f"q0:{n}")
    qd = sp.symbols(f"qd0:{n}")
    qdd = sp.symbols(f"qdd0:{n}")
    xdd = sp.symbols("xdd")
    subs = {}
    for i, p in enumerate(phis):
        subs[sp.diff(p, t, 2)] = qdd[i]
        subs[sp.diff(p, t)] = qd[i]
    subs[sp.diff(x, t, 2)] = xdd
    lin = []
    for e in eqs:
        e = e.subs(subs)
        e = e.subs({p: q[i] for i, p in enumerate(phis)})
        e = e.subs(sp.diff(x, t), 0)
        # first-order expansion about the rest state
        zero = {s: 0 for s in (*q, *qd, *qdd, xdd)}
        lin.append(sum(sp.diff(e, s).subs(zero) * s for s in (*q, *qd, *qdd, xdd)))
    M = np.array([[float(sp.diff(e, qdd[j])) for j in range(n)] for e in lin])
    K = np.array([[float(sp.diff(e, q[j])) for j in range(n)] for e in lin])
    f = np.array([-float(sp.diff(e, xdd)) for e in lin])
    return M, K, f


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_matrices_against_sympy_lagrangian(make_random_chain, n: int) -> None:  # type: ignore[no-untyped-def]
    chain = make_random_chain(n)
    M, K, f = lagrangian_matrices(chain)
    lin = chain.linear()
    np.testing.assert_allclose(lin.mass_matrix(), M, rtol=1e-12)
    np.testing.assert_allclose(np.diag(lin.stiffness), K, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(lin.forcing, f, rtol=1e-12)
    # the tridiagonal inverse really is the inverse, and M^-1 f = e_1 / l_1
    minv = lin.minv_sparse().toarray()
    np.testing.assert_allclose(minv @ M, np.eye(n), atol=1e-10)
    e1 = np.zeros(n)
    e1[0] = 1 / chain.lengths[0]
    np.testing.assert_allclose(minv @ f, e1, atol=1e-12)


def paper_minv(case: str, n: int, mu: float, kappa: float, rho: float) -> np.ndarray:
    """The paper's closed-form M^-1 (Eqs. 19, 22, 29) in units of 1/(m l^2)."""
    a = np.zeros((n, n))
    if case == "I":
        d = np.full(n, 2.0)
        d[0] = 1.0
        d[-1] = (2 + rho) / (1 + rho)
        off = -np.ones(n - 1)
    elif case == "II":
        d = np.array([1 + 1 / mu] * n)
        d[0] = 1.0
        d[-1] = 1 + 1 / (mu + rho) if n % 2 == 0 else 1 / mu + 1 / (1 + rho)
        off = np.array([-1.0 if (i + 1) % 2 == 1 else -1 / mu for i in range(n - 1)])
    else:
        d = np.array([2.0 if (i + 1) % 2 == 1 else 2 / kappa**2 for i in range(n)])
        d[0] = 1.0
        d[-1] = (1 + 1 / (1 + rho)) / kappa**2 if n % 2 == 0 else 1 + 1 / (1 + rho)
        off = np.full(n - 1, -1 / kappa)
    a[np.arange(n), np.arange(n)] = d
    a[np.arange(n - 1), np.arange(1, n)] = off
    a[np.arange(1, n), np.arange(n - 1)] = off
    return a


@pytest.mark.parametrize("n", [6, 7])
@pytest.mark.parametrize(
    ("case", "mu", "kappa"), [("I", 1.0, 1.0), ("II", 0.25, 1.0), ("III", 1.0, 0.2)]
)
def test_closed_form_inverse_mass_matrix(case: str, mu: float, kappa: float, n: int) -> None:
    rho = 37.0
    chain = Chain.from_ratios(n, mu=mu, kappa=kappa, rho=rho)
    minv = chain.linear().minv_sparse().toarray()
    np.testing.assert_allclose(minv, paper_minv(case, n, mu, kappa, rho), rtol=1e-13)


def test_paper_uniform_matrices_without_payload() -> None:
    """Eq. 14-15: M_ij = n - max(i,j) + 1 and K = diag(n..1) for m = l = 1 (g/l factored)."""
    n = 5
    lin = Chain.uniform(n).linear()
    i = np.arange(1, n + 1)
    np.testing.assert_array_equal(lin.mass_matrix(), n - np.maximum.outer(i, i) + 1)
    np.testing.assert_allclose(lin.stiffness / 9.81, n - i + 1)


def test_beaded_string_is_the_same_system(make_random_chain) -> None:  # type: ignore[no-untyped-def]
    """u = L phi maps (M, K, f) onto (m, K_u, m 1): L^T m L = M, L^T K_u L = K."""
    chain = make_random_chain(6)
    lin = chain.linear()
    L = np.tril(np.ones((6, 6))) * chain.lengths[None, :]
    m = np.diag(chain.point_masses)
    np.testing.assert_allclose(L.T @ m @ L, lin.mass_matrix(), rtol=1e-13)
    np.testing.assert_allclose(
        L.T @ lin.string_stiffness_dense() @ L, np.diag(lin.stiffness), rtol=1e-12, atol=1e-9
    )
    np.testing.assert_allclose(L.T @ m @ np.ones(6), lin.forcing, rtol=1e-13)


def test_no_dense_inverse_in_package() -> None:
    import pathlib

    import pendula

    src = pathlib.Path(pendula.__file__).parent
    for path in src.rglob("*.py"):
        text = path.read_text()
        assert "linalg.inv(" not in text, path
        assert "inv(M" not in text, path


def test_linear_model_is_shared_and_read_only(case2: Chain) -> None:
    lin = case2.linear()
    assert case2.linear() is lin
    d, _ = lin.symmetric_tridiagonal
    for a in (lin.stiffness, lin.minv_diagonal, lin.springs, d):
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 1.0
    assert case2.with_(g=9.0).linear() is not lin
