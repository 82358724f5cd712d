"""The rigid-body linear model against a sympy Lagrangian derivation (n = 1..3).

The full nonlinear Lagrangian in the angles (cart position x(t), link masses, centres and
inertias, bob inertias, payload) is linearised at rest; its mass matrix, stiffness and the
cart's forcing are compared (a) exactly, in rational arithmetic, with the closed forms of
:mod:`pendula.model.rigid` (node masses ``b``, couplings ``e``, springs ``k``; ``M_phi = L^T
M_u L``), and (b) with pendula's floating-point model, to rounding.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from pendula import Chain

R = sp.Rational


def _params(n: int, seed: int) -> dict[str, list[sp.Rational]]:
    rng = np.random.default_rng(seed)

    def dy(lo: int, hi: int, den: int) -> list[sp.Rational]:  # dyadic rationals
        return [R(int(k), den) for k in rng.integers(lo, hi, n)]

    return {
        "m": dy(1, 40, 16),
        "l": dy(2, 20, 8),
        "r": dy(0, 20, 32),
        "c": dy(0, 9, 8),
        "J": dy(0, 10, 256),
        "B": dy(0, 10, 512),
        "mt": [R(int(rng.integers(0, 50)), 4)],
        "g": [R(981, 100)],
    }


def _lagrangian_linear(p: dict[str, list[sp.Rational]], n: int) -> tuple[sp.Matrix, ...]:
    t = sp.symbols("t")
    x = sp.Function("x")(t)
    phi = [sp.Function(f"phi{i}")(t) for i in range(n)]
    m, ell, r, c, J, B = (p[k] for k in ("m", "l", "r", "c", "J", "B"))
    mt, g = p["mt"][0], p["g"][0]
    T = 0
    V = 0
    px, py = x, sp.Integer(0)  # the upper joint of the current link
    for j in range(n):
        s, co = sp.sin(phi[j]), sp.cos(phi[j])
        cx, cy = px - c[j] * ell[j] * s, py - c[j] * ell[j] * co  # link's centre of mass
        qx, qy = px - ell[j] * s, py - ell[j] * co  # its lower joint, the bob
        vc2 = sp.diff(cx, t) ** 2 + sp.diff(cy, t) ** 2
        vq2 = sp.diff(qx, t) ** 2 + sp.diff(qy, t) ** 2
        bob = m[j] + (mt if j == n - 1 else 0)
        T += R(1, 2) * (r[j] * vc2 + bob * vq2 + (J[j] + B[j]) * sp.diff(phi[j], t) ** 2)
        V += g * (r[j] * cy + bob * qy)
        px, py = qx, qy
    q = sp.symbols(f"q0:{n}")
    dq = sp.symbols(f"dq0:{n}")
    dx = sp.symbols("dx")
    subs = {}
    for j in range(n):
        subs[sp.diff(phi[j], t)] = dq[j]
    subs[sp.diff(x, t)] = dx
    Ts = T.subs(subs)
    Vs = V
    for j in range(n):
        Ts = Ts.subs(phi[j], q[j])
        Vs = Vs.subs(phi[j], q[j])
    rest = {qq: 0 for qq in q}
    M = sp.Matrix(n, n, lambda i, k: sp.diff(Ts, dq[i], dq[k]).subs(rest))
    K = sp.Matrix(n, n, lambda i, k: sp.diff(Vs, q[i], q[k]).subs(rest))
    # the cart's forcing: M phi'' + K phi = f x'', f_i = -d^2 T / dx' dphi_i'
    f = sp.Matrix(n, 1, lambda i, _: -sp.diff(Ts, dx, dq[i]).subs(rest))
    return sp.simplify(M), sp.simplify(K), sp.simplify(f)


def _closed_forms(p: dict[str, list[sp.Rational]], n: int) -> tuple[sp.Matrix, ...]:
    """pendula's formulas (model.rigid), in exact arithmetic."""
    m, ell, r, c, J, B = (list(p[k]) for k in ("m", "l", "r", "c", "J", "B"))
    m[-1] += p["mt"][0]
    g = p["g"][0]
    b = [m[i] + c[i] * r[i] + ((1 - c[i + 1]) * r[i + 1] if i + 1 < n else 0) for i in range(n)]
    e = [r[j] * c[j] * (1 - c[j]) - (J[j] + B[j]) / ell[j] ** 2 for j in range(n)]
    T = [sum(m[j:]) + sum(r[j + 1 :]) + c[j] * r[j] for j in range(n)]
    Mu = sp.zeros(n, n)
    for i in range(n):
        Mu[i, i] = b[i] - e[i] - (e[i + 1] if i + 1 < n else 0)
        if i + 1 < n:
            Mu[i, i + 1] = Mu[i + 1, i] = e[i + 1]
    L = sp.Matrix(n, n, lambda i, j: ell[j] if j <= i else 0)
    M = L.T * Mu * L
    K = sp.diag(*[g * ell[j] * T[j] for j in range(n)])
    f = L.T * sp.Matrix(b)
    return M, K, f


def _chain(p: dict[str, list[sp.Rational]]) -> Chain:
    fl = {k: [float(x) for x in val] for k, val in p.items()}
    return Chain(
        fl["m"], fl["l"], payload=fl["mt"][0], g=fl["g"][0], link_masses=fl["r"],
        link_centers=fl["c"], link_inertias=fl["J"], bob_inertias=fl["B"],
    )  # fmt: skip


@pytest.mark.parametrize("n", [1, 2, 3])
@pytest.mark.parametrize("seed", [0, 1])
def test_lagrangian_equals_closed_forms_exactly(n: int, seed: int) -> None:
    p = _params(n, seed)
    M, K, f = _lagrangian_linear(p, n)
    Mc, Kc, fc = _closed_forms(p, n)
    assert sp.simplify(M - Mc) == sp.zeros(n, n)
    assert sp.simplify(K - Kc) == sp.zeros(n, n)
    assert sp.simplify(f - fc) == sp.zeros(n, 1)
    # and pendula's floating-point model equals the exact one to rounding
    lin = _chain(p).linear()
    Mf = np.array(M.evalf(30).tolist(), dtype=float)
    Kf = np.array(K.evalf(30).tolist(), dtype=float)
    ff = np.array(f.evalf(30).tolist(), dtype=float)[:, 0]
    assert np.allclose(lin.mass_matrix(), Mf, rtol=1e-14, atol=0)
    assert np.allclose(np.diag(lin.stiffness), Kf, rtol=1e-14, atol=0)
    assert np.allclose(lin.forcing, ff, rtol=1e-14, atol=0)


def test_point_masses_recover_the_papers_model() -> None:
    """Zero link mass and inertia: the Lagrangian gives M_ij = l_i l_j S_max(i,j)."""
    p = _params(3, 5)
    p["r"] = [R(0)] * 3
    p["J"] = [R(0)] * 3
    p["B"] = [R(0)] * 3
    M, K, f = _lagrangian_linear(p, 3)
    pm = Chain([float(x) for x in p["m"]], [float(x) for x in p["l"]], payload=float(p["mt"][0]))
    lin = pm.with_(g=9.81).linear()
    assert np.allclose(lin.mass_matrix(), np.array(M.evalf(30).tolist(), float), rtol=1e-14)
    assert np.allclose(lin.forcing, np.array(f.evalf(30).tolist(), float)[:, 0], rtol=1e-14)
