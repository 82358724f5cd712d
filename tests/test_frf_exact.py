"""The exact frequency response against an independent high-precision reference.

The reference solves the paper's Eq. 10 (``M phi'' + C phi' + K phi = f x'' + L^T c x'``,
``M_ij = l_i l_j S_max(i,j)``, dense) in mpmath at 60-120 digits, and forms every output from
``phi`` in that precision: ``u = L phi``, ``X = x - u``. It shares no code with pendula's
beaded-string elimination.
"""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pendula import Chain, Damping
from pendula.frequency.fields import steady_state

OUTPUTS = ("angle", "offset", "position", "acceleration")


def reference(chain: Chain, w: float, damping: Damping | None = None, dps: int = 60):  # type: ignore[no-untyped-def]
    """``{output: {input: array over masses}}`` by a dense mpmath solve in angle coordinates."""
    d = damping or Damping()
    n = chain.n
    with mp.workdps(dps):
        m = [mp.mpf(float(x)) for x in chain.masses]
        m[-1] += mp.mpf(float(chain.payload))
        ell = [mp.mpf(float(x)) for x in chain.lengths]
        g = mp.mpf(float(chain.g))
        S = [mp.fsum(m[j:]) for j in range(n)]
        W = mp.mpf(float(w))
        s = mp.mpc(0, 1) * W
        M = mp.matrix(n, n)
        for i in range(n):
            for j in range(n):
                M[i, j] = ell[i] * ell[j] * S[max(i, j)]
        K = mp.diag([g * ell[i] * S[i] for i in range(n)])
        C = mp.matrix(n, n)
        cj = d.joint_coefficients(n) if d.has_joints else np.zeros(n)
        for i in range(n):  # joint i between link i-1 (or the cart) and link i
            c_ = mp.mpf(float(cj[i]))
            C[i, i] += c_
            if i > 0:
                C[i - 1, i - 1] += c_
                C[i, i - 1] -= c_
                C[i - 1, i] -= c_
        C += mp.mpf(d.alpha) * M + mp.mpf(d.beta) * K
        cd = d.drag_coefficients(n) if d.has_drag else np.zeros(n)
        Lm = mp.matrix(n, n)  # u = L phi
        for i in range(n):
            for j in range(i + 1):
                Lm[i, j] = ell[j]
        Dc = mp.diag([mp.mpf(float(x)) for x in cd])
        C += Lm.T * Dc * Lm
        if d.zeta:  # modal: C_u = m^1/2 V diag(2 zeta w) V^T m^1/2 from the string's modes
            k = [g * S[j] / ell[j] for j in range(n)] + [mp.mpf(0)]
            A = mp.matrix(n, n)
            for i in range(n):
                A[i, i] = (k[i] + k[i + 1]) / m[i]
                if i + 1 < n:
                    A[i, i + 1] = A[i + 1, i] = -k[i + 1] / mp.sqrt(m[i] * m[i + 1])
            lam, V = mp.eigsy(A)
            sq = mp.diag([mp.sqrt(x) for x in m])
            Dz = mp.diag([2 * mp.mpf(d.zeta) * mp.sqrt(x) for x in lam])
            C += Lm.T * (sq * V * Dz * V.T * sq) * Lm
        f = mp.matrix([ell[i] * S[i] for i in range(n)])
        # per unit cart displacement: x'' = s^2, x' = s
        rhs = f * s**2 + Lm.T * (Dc * mp.matrix([s] * n))
        phi = mp.lu_solve(M * s**2 + C * s + K, rhs)
        u = Lm * phi
        X = [1 - u[i] for i in range(n)]
        acc = s**2
        out = {
            "angle": ([phi[i] for i in range(n)], [phi[i] / acc for i in range(n)]),
            "offset": ([u[i] for i in range(n)], [u[i] / acc for i in range(n)]),
            "position": (X, [x / acc for x in X]),
            "acceleration": (X, X),
        }
        return {
            k: {
                "displacement": np.array([complex(z) for z in v[0]]),
                "acceleration": np.array([complex(z) for z in v[1]]),
            }
            for k, v in out.items()
        }


def reference_string(chain: Chain, w: float, damping: Damping | None = None, dps: int = 110):  # type: ignore[no-untyped-def]
    """The same by a top-down (Thomas) elimination of the beaded string in the offsets, in
    mpmath: O(n) for long chains; joints excluded (tridiagonal only)."""
    d = damping or Damping()
    assert not d.has_joints and not d.zeta
    n = chain.n
    with mp.workdps(dps):
        m = [mp.mpf(float(x)) for x in chain.masses]
        m[-1] += mp.mpf(float(chain.payload))
        ell = [mp.mpf(float(x)) for x in chain.lengths]
        S = [mp.fsum(m[j:]) for j in range(n)]
        k = [mp.mpf(float(chain.g)) * S[j] / ell[j] for j in range(n)] + [mp.mpf(0)]
        s = mp.mpc(0, 1) * mp.mpf(float(w))
        kt = [kj * (1 + s * mp.mpf(d.beta)) for kj in k]
        c = [mp.mpf(float(x)) for x in (d.drag_coefficients(n) if d.has_drag else np.zeros(n))]
        diag = [
            kt[i] + kt[i + 1] + s**2 * m[i] + s * (c[i] + mp.mpf(d.alpha) * m[i]) for i in range(n)
        ]
        rhs = [s**2 * m[i] + s * c[i] for i in range(n)]  # (-w^2 m + i w c) x
        # forward elimination from the top, back substitution from the payload
        cp, dp = [mp.mpc(0)] * n, [mp.mpc(0)] * n
        for i in range(n):
            den = diag[i] - (-kt[i]) * cp[i - 1] if i else diag[i]
            cp[i] = -kt[i + 1] / den
            dp[i] = (rhs[i] - (-kt[i]) * dp[i - 1]) / den if i else rhs[i] / den
        u = [mp.mpc(0)] * n
        u[n - 1] = dp[n - 1]
        for i in range(n - 2, -1, -1):
            u[i] = dp[i] - cp[i] * u[i + 1]
        X = [1 - ui for ui in u]
        phi = [(u[i] - (u[i - 1] if i else 0)) / ell[i] for i in range(n)]
        return {
            "position": np.array([complex(z) for z in X]),
            "angle": np.array([complex(z) for z in phi]),
        }


def worst_error(chain: Chain, w: float, damping: Damping | None = None, dps: int = 60) -> float:
    ref = reference(chain, w, damping, dps)
    err = 0.0
    for out in OUTPUTS:
        for inp in ("displacement", "acceleration"):
            r = chain.frequency_response(
                [w], output=out, masses="all", input=inp, damping=damping
            ).response[0]
            R = ref[out][inp]
            err = max(err, float(np.max(np.abs(r - R) / np.abs(R))))
    return err


def test_deep_in_the_gap_to_minus_670_db() -> None:
    """Issue 10: case II, n = 101, Omega = 2.2 gave exactly 0 (-inf dB)."""
    c = Chain.from_ratios(101, mu=0.25, rho=1e3)
    ref = reference_string(c, 2.2 * c.omega0)
    assert 20 * np.log10(abs(ref["position"][-1])) < -600
    for out, key in (("acceleration", "position"), ("position", "position"), ("angle", "angle")):
        r = c.frequency_response([2.2], unit="Omega", output=out, masses="all")
        np.testing.assert_allclose(r.response[0], ref[key], rtol=1e-12)
    # the string reference agrees with the dense angle-coordinate one on a shorter chain
    c = Chain.from_ratios(21, mu=0.25, rho=1e3)
    a = reference(c, 2.2 * c.omega0, dps=60)["position"]["displacement"]
    b = reference_string(c, 2.2 * c.omega0, dps=60)["position"]
    np.testing.assert_allclose(a, b, rtol=1e-25)


@pytest.mark.parametrize("rho", [1e6, 1e9, 1e12, 1e15])
def test_heavy_payload_with_a_light_mass(rho: float) -> None:
    """Issue 11: masses [1, 1e-5, 1, 1] at rho = 1e9 was 100 % off."""
    c = Chain([1.0, 1e-5, 1.0, 1.0], [1.0, 1.0, 1.0, 1.0], payload=rho)
    w1 = c.modes().omega[0]
    for w in (0.5 * w1, 3.0 * w1, 0.5 * (c.modes().omega[1] + c.modes().omega[2])):
        assert worst_error(c, w, dps=80) < 1e-12


def test_two_links_payload_1e15() -> None:
    """Issue 11: Chain.uniform(2, payload=1e15) at half its first frequency gave 0.16667."""
    c = Chain.uniform(2, payload=1e15)
    w = c.modes().omega[0] / 2
    r = c.frequency_response([w], output="angle", input="acceleration")
    ref = reference(c, w, dps=80)["angle"]["acceleration"][-1]
    np.testing.assert_allclose(r.response[0, 0], ref, rtol=1e-13)
    # the value the issue quotes (rad s^2/m), to its 6 decimals (ref: 80 digits, 2.3e-7 from
    # a rounding boundary)
    assert round(float(abs(ref)), 6) == 0.135916
    assert worst_error(c, w, dps=80) < 1e-13


DAMPINGS = [
    Damping.joint(0.3),
    Damping.air_drag(0.5),
    Damping.rayleigh(alpha=0.5),
    Damping.rayleigh(beta=1e-3),
    Damping(joints=0.1, drag=0.2, beta=1e-4),
    Damping(drag=0.2, alpha=0.1),
    Damping(joints=0.1, drag=0.2, alpha=0.1, beta=1e-4),
    Damping(joints=0.1, alpha=0.1),
    Damping.rayleigh(alpha=1e-4),  # xi = i alpha / w is tiny: formed on its own, not 1 - ...
    Damping.modal(0.02),
]


@pytest.mark.parametrize("damping", DAMPINGS, ids=lambda d: repr(d)[8:60])
@pytest.mark.parametrize("Om", [0.3, 2.0, 3.5])
def test_damped_against_reference(damping: Damping, Om: float) -> None:
    """Case II, n = 41: in the pass band and deep in the gap (about -300 dB with local
    damping)."""
    c = Chain.from_ratios(41, mu=0.25, rho=1e3)
    # modal: the modal sum cancels in the gap and above the top band (pendula.frequency.frf
    # documents 4e-10 here; measured 2.8e-10 at Om = 3.5, 6.9e-11 at 2.0): 3e-9 is a 10.7x
    # margin. Local damping: measured <= 2.6e-13 (DAMPINGS[:-1], every Om) against 1e-11.
    tol = 3e-9 if damping.zeta else 1e-11
    assert worst_error(c, Om * c.omega0, damping, dps=80) < tol


@settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    n=st.integers(1, 6),
    log_m=st.lists(st.floats(-6, 6), min_size=6, max_size=6),
    log_l=st.lists(st.floats(-3, 3), min_size=6, max_size=6),
    log_rho=st.one_of(st.just(None), st.floats(-3, 15)),
    where=st.floats(0.05, 0.95),
    damped=st.sampled_from(["none", "local", "modal"]),
)
def test_random_chains_against_reference(n, log_m, log_l, log_rho, where, damped) -> None:  # type: ignore[no-untyped-def]
    """Masses 1e+-6, lengths 1e+-3, payload 0 or up to 1e15, undamped and with joints and
    drag: every output, both inputs, every mass, to 1e-10 relative."""
    masses = 10.0 ** np.array(log_m[:n])
    lengths = 10.0 ** np.array(log_l[:n])
    payload = 0.0 if log_rho is None else float(10.0**log_rho * masses.max())
    c = Chain(masses, lengths, payload=payload)
    w = c.modes().omega
    # a frequency between two modes (or below the first), away from them
    edges = np.concatenate(([0.0], w))
    k = int(where * 997) % edges.size
    lo, hi = edges[k], (edges[k + 1] if k + 1 < edges.size else 2 * edges[k])
    freq = lo + (hi - lo) * (0.2 + 0.6 * where)
    d = {
        "none": None,
        "local": Damping(
            joints=1e-3 * masses[0] * lengths[0] ** 2 * w[0], drag=1e-2 * masses * w[0]
        ),
        "modal": Damping.modal(0.02),
    }[damped]
    assert worst_error(c, freq, d, dps=90) < (1e-8 if damped == "modal" else 1e-10)


def test_drag_against_dense_absolute_solve(make_random_chain) -> None:  # type: ignore[no-untyped-def]
    """Drag with joint dampers and Rayleigh terms against a dense complex solve of the
    beaded string in absolute coordinates (float64)."""
    chain = make_random_chain(9)
    d = Damping(joints=0.2, drag=np.linspace(0.1, 1.0, 9), alpha=0.1, beta=1e-3)
    lin = chain.linear()
    k, m = lin.springs, lin.bead_masses
    n = chain.n
    # T_phi = T (x - X): the dissipation in X coordinates assembled on the n + 1 positions
    P = np.zeros((n, n + 1))  # phi = P (x, X_1..X_n)
    for i in range(n):
        P[i, i], P[i, i + 1] = 1 / chain.lengths[i], -1 / chain.lengths[i]
    J = np.diff(np.vstack([np.zeros(n + 1), P]), axis=0)  # phi_i - phi_{i-1}
    Cfull = J.T @ np.diag(d.joint_coefficients(n)) @ J
    Cfull += d.beta * P.T @ np.diag(lin.stiffness) @ P  # beta K_phi
    Kfull = P.T @ np.diag(lin.stiffness) @ P
    Mrel = np.hstack([np.ones((n, 1)), -np.eye(n)])  # u = x - X
    Cfull += d.alpha * Mrel.T @ np.diag(m) @ Mrel
    Cfull[1:, 1:] += np.diag(d.drag_coefficients(n))
    ws = np.linspace(0.2, 2.5, 17) * chain.modes().omega[-1]
    X = np.empty((ws.size, n), dtype=complex)
    for j, w in enumerate(ws):
        Z = Kfull + 1j * w * Cfull
        Z[1:, 1:] -= w**2 * np.diag(m)
        X[j] = np.linalg.solve(Z[1:, 1:], -Z[1:, 0])
    r = chain.frequency_response(ws, output="position", masses="all", damping=d)
    np.testing.assert_allclose(r.response, X, rtol=1e-9)
    np.testing.assert_allclose(np.abs(k), lin.springs)  # the springs are g S / l
    np.testing.assert_allclose(lin.springs * chain.lengths, chain.g * chain.hanging_masses)


def test_drag_keeps_the_gap_modal_fills_it(case2: Chain) -> None:
    """Drag with the dissipation of a modal 0.02 at the gap centre stays within 20 dB of
    undamped; modal 0.02 and alpha M (dampers to the cart) do not."""
    w = 2.0 * case2.omega0
    zeta = 0.02

    def level(d: Damping | None) -> float:
        return float(case2.frequency_response([w], output="acceleration", damping=d).db[0, 0])

    # Classification thresholds on exact levels, not tolerances: the levels agree with an
    # 80-digit reference to ~1e-10 relative (test_damped_against_reference), ~1e-9 dB, and
    # measured drag -0.14, joint +13.7, modal +73.7, alpha +97.8 dB lie >= 6 dB from 20 dB.
    base = level(None)
    assert abs(level(Damping.air_drag(2 * zeta * case2.point_masses * w)) - base) < 20
    assert (
        abs(level(Damping.joint(2 * zeta * case2.masses[0] * case2.lengths[0] ** 2 * w)) - base)
        < 20
    )
    assert level(Damping.modal(zeta)) - base > 20
    assert level(Damping.rayleigh(alpha=0.5)) - base > 20


def test_exactly_at_a_resonance_is_inf_not_nan() -> None:
    c = Chain.uniform(1, payload=0.0)
    w = np.sqrt(c.g / c.lengths[0])  # k/m - w^2 == 0 in floating point
    for out in OUTPUTS:
        for inp in ("displacement", "acceleration"):
            r = c.frequency_response([0.5 * w, w], output=out, input=inp)
            assert not np.isnan(r.response).any()
            assert r.resonant.tolist() == [False, True]
            assert np.isinf(r.response[1, 0].real) and r.response[1, 0].imag == 0
            assert np.isinf(r.db[1, 0])


def test_zero_frequency_limits(case2: Chain) -> None:
    """At w = 0 every link tilts by x''/g; with drag there is no steady state."""
    r = case2.frequency_response([0.0, 1e-6], output="angle", masses="all", input="acceleration")
    np.testing.assert_allclose(r.response[0], 1 / case2.g, rtol=1e-14)
    np.testing.assert_allclose(r.response[1], 1 / case2.g, rtol=1e-9)
    u = case2.frequency_response([0.0], output="offset", masses="all", input="acceleration")
    np.testing.assert_allclose(u.response[0], np.cumsum(case2.lengths) / case2.g, rtol=1e-14)
    for out in OUTPUTS:
        x = case2.frequency_response([0.0], output=out, masses="all")
        assert not np.isnan(x.response).any()
    dr = case2.frequency_response(
        [0.0], output="offset", input="acceleration", damping=Damping.air_drag(1.0)
    )
    assert np.isinf(dr.response[0, 0].real)


def test_steady_state_field_deep_in_the_gap() -> None:
    c = Chain.from_ratios(101, mu=0.25, rho=1e3)
    for d in (None, Damping(drag=0.3, beta=1e-4)):
        f = steady_state(c, 2.2, unit="Omega", damping=d)
        ref = reference_string(c, 2.2 * c.omega0, d)
        np.testing.assert_allclose(f.positions, ref["position"], rtol=1e-11)
        np.testing.assert_allclose(f.angles, ref["angle"], rtol=1e-11)
