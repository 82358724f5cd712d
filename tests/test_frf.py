"""Frequency responses against dense solves, the paper's closed forms and python-control."""

from __future__ import annotations

import numpy as np
import pytest

from pendula import Chain, Damping, ParameterError
from pendula.frequency.closed_forms import tf_case1, tf_case2, tf_case3
from pendula.frequency.fields import steady_state
from pendula.frequency.poles import equivalent_poles, pole_zero_map

DAMPINGS = [
    Damping(),
    Damping.joint(0.7),
    Damping.rayleigh(alpha=0.2, beta=2e-3),
    Damping(joints=0.3, alpha=0.1),
    Damping.modal(0.03),
]


def dense_response(chain: Chain, w: np.ndarray, damping: Damping) -> np.ndarray:
    """Angles per unit cart acceleration by dense complex solves of (K + iwC - w^2 M)."""
    lin = chain.linear()
    M, K, f = lin.mass_matrix(), np.diag(lin.stiffness), lin.forcing
    C = damping.phi_damping_matrix(chain)
    return np.array([np.linalg.solve(K + 1j * wi * C - wi**2 * M, f) for wi in w])


@pytest.mark.parametrize("damping", DAMPINGS, ids=lambda d: repr(d)[:40])
@pytest.mark.parametrize("n", [1, 7, 200])
def test_against_dense_complex_solve(make_random_chain, damping: Damping, n: int) -> None:  # type: ignore[no-untyped-def]
    chain = make_random_chain(n)
    w = np.linspace(0.1, 3.0, 23) * chain.modes().omega[-1]
    ref_phi = dense_response(chain, w, damping)
    ref_u = np.cumsum(ref_phi * chain.lengths, axis=1)
    scale = np.abs(ref_phi).max(axis=1, keepdims=True)
    r = chain.frequency_response(
        w, output="angle", masses="all", input="acceleration", damping=damping
    )
    assert np.max(np.abs(r.response - ref_phi) / scale) < 1e-8
    r = chain.frequency_response(w, output="offset", masses="all", damping=damping)
    np.testing.assert_allclose(r.response, -(w**2)[:, None] * ref_u, rtol=1e-7, atol=1e-9)
    r = chain.frequency_response(w, output="acceleration", masses=[n], damping=damping)
    np.testing.assert_allclose(r.response[:, 0], 1 + w**2 * ref_u[:, -1], rtol=1e-7, atol=1e-9)


def test_mass_order_and_units(case2: Chain) -> None:
    r = case2.frequency_response([0.5, 1.0], unit="Omega", masses=[9, 3, 15])
    r2 = case2.frequency_response(np.array([0.5, 1.0]) * case2.omega0, masses="all")
    np.testing.assert_allclose(r.response, r2.response[:, [8, 2, 14]])
    hz = case2.frequency_response(np.array([0.5, 1.0]) * case2.omega0 / (2 * np.pi), unit="hz")
    np.testing.assert_allclose(hz.response, r2.response[:, [14]])
    assert r.response_unit == "rad/m"
    np.testing.assert_allclose(r.column(3), r.response[:, 1])


def closed_form(case: str, n: int, s: np.ndarray, chain: Chain) -> np.ndarray:
    if case == "I":
        return tf_case1(s, n)
    if case == "II":
        return tf_case2(s, n, 0.25)
    return tf_case3(s, n, 0.2, equivalent_poles(chain) / chain.omega0)


CASES = [
    ("I", 10, 1.0, 1.0),
    ("II", 15, 0.25, 1.0),
    ("II", 14, 0.25, 1.0),
    ("III", 15, 1.0, 0.2),
    ("III", 14, 1.0, 0.2),
]


@pytest.mark.parametrize(("case", "n", "mu", "kappa"), CASES)
def test_equivalent_system_is_the_closed_form(case: str, n: int, mu: float, kappa: float) -> None:
    chain = Chain.from_ratios(n, mu=mu, kappa=kappa, rho=1e3)
    Om = np.linspace(0.05, 3.6, 400)
    r = chain.frequency_response(Om, unit="Omega", output="angle", equivalent=True)
    np.testing.assert_allclose(r.response[:, 0], closed_form(case, n, 1j * Om, chain), rtol=1e-8)


@pytest.mark.parametrize(("case", "n", "mu", "kappa"), CASES)
def test_actual_tends_to_closed_form_like_one_over_rho(
    case: str, n: int, mu: float, kappa: float
) -> None:
    errors = []
    for rho in (1e4, 1e5, 1e6):
        chain = Chain.from_ratios(n, mu=mu, kappa=kappa, rho=rho)
        poles = chain.modes().Omega
        Om = np.linspace(0.05, 3.6, 300)
        # stay away from the poles of both systems
        eq = equivalent_poles(chain) / chain.omega0
        far = np.min(np.abs(Om[:, None] - np.concatenate((poles, eq))[None, :]), axis=1) > 0.02
        Om = Om[far]
        actual = chain.frequency_response(Om, unit="Omega", output="angle").response[:, 0]
        paper = closed_form(case, n, 1j * Om, chain)
        errors.append(np.max(np.abs(actual / paper - 1)))
    # The gap to the closed form is ~C/rho, C <= 1.3e3 at 0.02 from a pole (measured
    # errors[-1] <= 1.25e-3 over CASES): 2e-2 is a 16x margin. The rate is the ratio check,
    # measured 10.0-10.8 per decade against the (5, 20) bounds.
    assert errors[-1] < 2e-2
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 5) & (ratios < 20)), errors


def test_against_python_control(make_random_chain) -> None:  # type: ignore[no-untyped-def]
    control = pytest.importorskip("control")
    from pendula.frequency.export import to_control, to_scipy

    chain = make_random_chain(9)
    d = Damping(joints=0.2, beta=1e-3)
    w = np.geomspace(0.3, 60, 80)
    for out in ("angle", "offset", "acceleration", "position"):
        sys = to_control(chain, out, 4, d)
        H = control.frequency_response(sys, w).complex.ravel()
        r = chain.frequency_response(w, output=out, masses=4, input="acceleration", damping=d)
        np.testing.assert_allclose(r.response[:, 0], H, rtol=1e-8)
    ss = to_scipy(chain, "angle", 9, d)
    H = np.array(
        [(ss.C @ np.linalg.solve(1j * wi * np.eye(ss.A.shape[0]) - ss.A, ss.B))[0, 0] for wi in w]
    )
    r = chain.frequency_response(w, output="angle", masses=9, input="acceleration", damping=d)
    np.testing.assert_allclose(r.response[:, 0], H, rtol=1e-8)


def char_poly_roots(chain: Chain, damping: Damping, out: str, mass: int):  # type: ignore[no-untyped-def]
    """Poles and zeros from the dense characteristic polynomial (sympy), cart acceleration in."""
    import sympy as sp

    s = sp.symbols("s")
    lin = chain.linear()
    n = chain.n

    def exact(a: np.ndarray) -> sp.Matrix:
        return sp.Matrix(a.shape[0], a.shape[1], [sp.Float(float(x), 30) for x in a.ravel()])

    M = exact(lin.mass_matrix())
    K = exact(np.diag(lin.stiffness))
    C = exact(damping.phi_damping_matrix(chain))
    P = M * s**2 + C * s + K
    f = exact(lin.forcing[:, None])
    c = sp.zeros(1, n)
    if out == "angle":
        c[0, mass - 1] = 1
    else:  # offset
        for j in range(mass):
            c[0, j] = sp.Float(float(chain.lengths[j]), 30)
    den = sp.Poly(sp.expand(P.det(method="berkowitz")), s)
    bordered = P.row_join(f).col_join(c.row_join(sp.zeros(1, 1)))
    num = sp.Poly(sp.expand(bordered.det(method="berkowitz")), s)
    poles = np.roots([float(x) for x in den.all_coeffs()])
    coeffs = [float(x) for x in num.all_coeffs()]
    zeros = np.roots(coeffs) if len(coeffs) > 1 else np.zeros(0)
    # a leading coefficient that is zero but for the round-off in the float inputs gives a
    # root near infinity: that is a zero at infinity
    return poles, zeros[np.abs(zeros) < 1e4 * np.abs(poles).max()]


def match(a: np.ndarray, b: np.ndarray, tol: float) -> None:
    assert a.size == b.size, (a, b)
    for z in a:
        assert np.min(np.abs(b - z)) < tol * max(1.0, abs(z)), (z, b)


@pytest.mark.parametrize("n", [1, 2, 4])
@pytest.mark.parametrize("out", ["angle", "offset"])
def test_poles_and_zeros_against_characteristic_polynomial(rng, n: int, out: str) -> None:  # type: ignore[no-untyped-def]
    chain = Chain(rng.uniform(0.5, 2, n), rng.uniform(0.5, 1.2, n), payload=rng.uniform(1, 3))
    damping = Damping(joints=0.05)
    mass = max(1, n - 1)
    poles, zeros = char_poly_roots(chain, damping, out, mass)
    pz = pole_zero_map(chain, damping=damping, output=out, mass=mass)
    match(np.sort_complex(pz.poles), np.sort_complex(poles), 1e-6)
    match(np.sort_complex(pz.zeros), np.sort_complex(zeros), 1e-5)
    undamped = pole_zero_map(chain, output=out, mass=mass)
    p0, _ = char_poly_roots(chain, Damping(), out, mass)
    match(np.sort_complex(undamped.poles), np.sort_complex(p0), 1e-6)


def test_zeros_of_absolute_motion_are_the_subchain_below(make_random_chain) -> None:  # type: ignore[no-untyped-def]
    chain = make_random_chain(7)
    i = 3
    pz = pole_zero_map(chain, output="acceleration", mass=i)
    sub = Chain(chain.masses[i:], chain.lengths[i:], payload=chain.payload, g=chain.g)
    w_sub = sub.modes().omega
    np.testing.assert_allclose(np.sort(pz.zeros.imag[pz.zeros.imag > 0]), w_sub, rtol=1e-8)
    assert pole_zero_map(chain).zeros.size == 0  # end-to-end: all poles


def test_steady_state_in_gap_and_pass_band(case2: Chain) -> None:
    gap = steady_state(case2, 2.2, unit="Omega")
    assert gap.payload_ratio < 0.01
    assert abs(gap.angles[-1] / gap.angles[0]) < 1e-3  # the wave dies (measured 6.2e-5)
    for Om in (0.6, 1.25, 3.05):  # the paper's pass-band points: a wave reaches the payload
        passband = steady_state(case2, Om, unit="Omega")
        # measured 1.45, 1.38, 0.60 (the gap's ratio above: 6.2e-5): 0.05 is 12x below the
        # smallest and 800x above the gap's
        assert abs(passband.angles[-1] / passband.angles[0]) > 0.05
    # the field equals the frequency response of every mass
    r = case2.frequency_response([2.2], unit="Omega", output="position", masses="all")
    np.testing.assert_allclose(gap.positions, r.response[0], rtol=1e-12)
    assert gap.to_xarray()["position"].dims == ("mass",)


def test_isolation_bands_edges(case2: Chain) -> None:
    Om = np.linspace(1.0, 3.4, 4000)
    r = case2.frequency_response(Om, unit="Omega", output="acceleration")
    dips = r.isolation_bands(-120.0, kind="all")
    assert len(dips) == 2  # the gap, and the roll-off above the optical band
    assert dips[1][0] > case2.modes().Omega[-1] and dips[1].kind == "dip"
    (band,) = r.isolation_bands(-120.0)  # only the gap
    lo, hi = band
    assert band.kind == "bragg" and band.mass == case2.n and band.unit == "Omega"
    assert np.sqrt(2) < lo < hi < 2 * np.sqrt(2)
    assert case2.sturm_count(lo, unit="Omega") == case2.sturm_count(hi, unit="Omega")
    at_edges = case2.frequency_response([lo, hi], unit="Omega", output="acceleration").db[:, 0]
    np.testing.assert_allclose(at_edges, -120.0, atol=0.05)
    inside = (Om >= lo) & (Om <= hi)
    assert band.worst_db == pytest.approx(r.db[inside, 0].max())


def test_isolation_bands_of_the_crane_and_case3(case3: Chain) -> None:
    """Issue 10: the undamped crane chain has one band, in its gap 10.4-20.8 Hz (kind
    'all' lists the seven dips between resonances beside it)."""
    from pathlib import Path

    crane = Chain.load(Path(__file__).parents[1] / "examples" / "crane.toml")
    r = crane.frequency_response(np.linspace(0.5, 40, 4000), unit="hz", output="acceleration")
    (band,) = r.isolation_bands(-20.0)
    assert band.kind == "bragg"
    assert 10.4 < band.low < 10.5 and 20.7 < band.high < 20.9
    assert len(r.isolation_bands(-20.0, kind="all")) >= 7
    # case III with an even n: the truncation mode at Omega^2 = 1 + 1/kappa splits the gap
    c = Chain.from_ratios(14, kappa=0.2, rho=1e3)
    r = c.frequency_response(np.linspace(0.5, 3.6, 4000), unit="Omega", output="acceleration")
    bands = r.isolation_bands(-40.0)
    assert [b.kind for b in bands] == ["truncation-split"] * 2
    # The bands meet at the chain's own truncation mode (like with like: exact, up to the
    # eigensolver's rounding) ...
    split = c.modes().Omega[7]
    assert bands[0].high == pytest.approx(split, rel=1e-12)
    assert bands[1].low == pytest.approx(split, rel=1e-12)
    # ... which is the lattice's sqrt(1 + 1/kappa) only as rho -> oo: 0.958/rho relative
    # (measured at rho = 1e3, 1e4, 1e5), so 1e-2 is a 10x margin at rho = 1e3.
    assert split == pytest.approx(np.sqrt(1 + 1 / 0.2), rel=1e-2)
    assert bands[0].to_dict()["kind"] == "truncation-split"
    with pytest.raises(ParameterError, match="^kind"):
        r.isolation_bands(kind="some")


def test_chain_method_signature_matches_the_function() -> None:
    import inspect

    import pendula

    f = inspect.signature(pendula.frequency_response)
    m = inspect.signature(Chain.frequency_response)
    assert list(m.parameters)[0] == "self"
    expect = [p for name, p in f.parameters.items() if name != "chain"]
    assert list(m.parameters.values())[1:] == expect


@pytest.mark.parametrize(
    ("kwargs", "match_"),
    [
        ({"unit": "kHz"}, "unit"),
        ({"output": "velocity"}, "output"),
        ({"masses": [0]}, "masses"),
        ({"masses": "top"}, "masses"),
        ({"input": "force"}, "input"),
        ({"damping": "lots"}, "damping"),
    ],
)
def test_bad_arguments(case2: Chain, kwargs: dict, match_: str) -> None:
    with pytest.raises(ParameterError, match=f"^{match_}"):
        case2.frequency_response([1.0], **kwargs)


def test_negative_or_nan_frequencies(case2: Chain) -> None:
    for bad in ([-1.0], [np.nan], []):
        with pytest.raises(ParameterError, match="^frequencies"):
            case2.frequency_response(bad)


def test_equivalent_needs_payload_and_no_damping() -> None:
    with pytest.raises(ParameterError, match="payload"):
        Chain.uniform(3).frequency_response([1.0], equivalent=True)
    with pytest.raises(ParameterError, match="damping"):
        Chain.uniform(3, payload=1.0).frequency_response(
            [1.0], equivalent=True, damping=Damping.joint(1.0)
        )


def test_frf_result_files(case2: Chain, tmp_path) -> None:  # type: ignore[no-untyped-def]
    import xarray as xr

    r = case2.frequency_response(np.linspace(0.1, 3, 50), unit="Omega", masses=[2, 15])
    path = r.save(tmp_path / "frf.nc")
    with xr.open_dataset(path, engine="scipy") as ds:
        back = ds["response_real"].values + 1j * ds["response_imag"].values
    np.testing.assert_allclose(back, r.response)
    assert r.to_xarray()["response"].dims == ("frequency", "mass")
