"""Natural frequencies: reference spectra, limits, a second algorithm, Sturm counts."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.special import jn_zeros

from pendula import Chain

# PHYSICS.md reference numbers (exact model, m = l = 1, g = 9.81)
REFERENCE = [
    ({"n": 10, "rho": 1e3}, 7, [0.314, 0.620], None),
    ({"n": 15, "mu": 0.25, "rho": 1e3}, 7, [1.409, 2.838], (np.sqrt(2), 2 * np.sqrt(2))),
    ({"n": 15, "kappa": 0.2, "rho": 1e3}, 7, [1.388, 3.188], (np.sqrt(2), np.sqrt(10))),
    ({"n": 19, "mu": 1 / 3.46, "rho": 16.6}, 9, [1.795, 2.785], (np.sqrt(2), np.sqrt(2 * 3.46))),
]


@pytest.mark.parametrize(("params", "first", "expected", "gap"), REFERENCE)
def test_reference_poles(params: dict, first: int, expected: list, gap) -> None:  # type: ignore[no-untyped-def]
    params = dict(params)  # the table is shared by every run
    n = params.pop("n")
    chain = Chain.from_ratios(n, **params)
    Om = chain.modes().Omega
    # The reference numbers are printed to 3 decimals: the computed ones rounded the same way
    # (like with like; every one lies >= 1e-4 from a rounding boundary, 1e10 times the
    # eigenvalues' rounding error).
    if gap is None:  # case I: first poles 0.010, 0.314, 0.620 and the top 1.981
        assert [round(float(x), 3) for x in Om[[0, 1, 2, -1]]] == [0.010, 0.314, 0.620, 1.981]
        # rho -> oo limits, each reached like 1/rho: the payload's slow swing 1/sqrt(n rho)
        # (measured 8.2e-4 relative at rho = 1e3) and the fixed-end lattice 2 sin(i pi / 2n)
        # (3.7e-3): 1e-2 and 4e-2 are >= 10x margins.
        np.testing.assert_allclose(Om[0], 1 / np.sqrt(n * params["rho"]), rtol=1e-2)
        theta = np.arange(1, n) * np.pi / n
        np.testing.assert_allclose(Om[1:], 2 * np.sin(theta / 2), rtol=4e-2)
    else:
        assert [round(float(x), 3) for x in Om[first : first + 2]] == expected
        lo, hi = gap
        assert Om[first] < hi and Om[first + 1] > lo
        assert not np.any((Om > Om[first] + 1e-9) & (Om < Om[first + 1] - 1e-9))


def test_hanging_chain_bessel_limit() -> None:
    L, n = 1.0, 400
    chain = Chain.uniform(n, mass=1.0 / n, length=L / n)
    w = chain.modes(k=3).omega
    expected = jn_zeros(0, 3) / 2 * np.sqrt(chain.g / L)
    # The beads' discretisation error is first order, -0.25 / n relative (measured -6.24e-4,
    # -3.12e-4, -1.56e-4 at n = 400, 800, 1600): 7e-3 is an 11x margin; halving the links
    # halves it (ratio measured within 4.3e-3 of 2, checked to 5e-2), and one Richardson step
    # leaves O(1/n^2), measured <= 2.7e-6 relative (checked to 3e-5).
    np.testing.assert_allclose(w, expected, rtol=7e-3)
    fine = Chain.uniform(2 * n, mass=0.5 / n, length=L / (2 * n)).modes(k=3).omega
    np.testing.assert_allclose((w - expected) / (fine - expected), 2.0, rtol=5e-2)
    np.testing.assert_allclose(2 * fine - w, expected, rtol=3e-5)


def test_against_dense_generalized_eigenproblem(make_random_chain) -> None:  # type: ignore[no-untyped-def]
    chain = make_random_chain(200, payload=3.0)
    lin = chain.linear()
    w2_dense = sla.eigh(np.diag(lin.stiffness), lin.mass_matrix(), eigvals_only=True)
    np.testing.assert_allclose(chain.modes().omega ** 2, w2_dense, rtol=1e-10)


def test_huge_payload_long_chain_is_finite_and_matches_lattice() -> None:
    n = 10**5
    chain = Chain.uniform(n, payload=1e12)
    k = 50
    Om = chain.modes(k=k).Omega
    assert np.isfinite(Om).all() and np.all(np.diff(Om) > 0)
    # large-payload monatomic free-free lattice: Omega_i = 2 sin((i-1) pi / (2 n))
    lattice = 2 * np.sin(np.arange(k) * np.pi / (2 * n))
    np.testing.assert_allclose(Om, lattice, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("n", [1, 2, 9])
def test_shapes_solve_the_eigenproblem(make_random_chain, n: int) -> None:  # type: ignore[no-untyped-def]
    chain = make_random_chain(n)
    m = chain.modes(shapes=True)
    lin = chain.linear()
    K, M = np.diag(lin.stiffness), lin.mass_matrix()
    for w, phi in zip(m.omega, m.angles, strict=True):
        np.testing.assert_allclose(
            K @ phi, w**2 * (M @ phi), rtol=1e-8, atol=1e-8 * np.abs(K @ phi).max()
        )
    # mass-normalised offsets
    gram = m.offsets @ np.diag(chain.point_masses) @ m.offsets.T
    np.testing.assert_allclose(gram, np.eye(n), atol=1e-10)


def test_lowest_and_band_selection(case2: Chain) -> None:
    full = case2.modes()
    # the factored form: every eigenvalue to relative accuracy, whichever call finds it
    np.testing.assert_allclose(case2.modes(k=4).omega, full.omega[:4], rtol=1e-14, atol=0)
    band = case2.modes(band=(1.0, 2.9), unit="Omega")
    sel = (full.Omega >= 1.0) & (full.Omega <= 2.9)
    np.testing.assert_allclose(band.omega, full.omega[sel], rtol=1e-10)
    np.testing.assert_array_equal(band.index, np.flatnonzero(sel))


def test_sturm_count_matches_eigenvalues(make_random_chain) -> None:  # type: ignore[no-untyped-def]
    chain = make_random_chain(300)
    w = chain.modes().omega
    probes = np.concatenate(([0.0], (w[:-1] + w[1:]) / 2, [w[-1] * 1.01]))
    np.testing.assert_array_equal(chain.sturm_count(probes), np.arange(w.size + 1))


def test_result_views_and_xarray(case2: Chain) -> None:
    m = case2.modes(shapes=True)
    np.testing.assert_allclose(m.hz * 2 * np.pi, m.omega)
    np.testing.assert_allclose(m.Omega * case2.omega0, m.omega)
    ds = m.to_xarray()
    assert ds["omega"].attrs["units"] == "rad/s"
    assert ds["offset_shape"].dims == ("mode", "mass")


def test_save_modes_netcdf(case2: Chain, tmp_path) -> None:  # type: ignore[no-untyped-def]
    import xarray as xr

    path = case2.modes().save(tmp_path / "modes.nc")
    with xr.open_dataset(path, engine="scipy") as ds:
        np.testing.assert_allclose(ds["omega"].values, case2.modes().omega)


@pytest.mark.parametrize(
    "chain",
    [
        Chain.uniform(1500, payload=0.0),
        Chain.from_ratios(1500, mu=0.25, rho=1e3),  # a dense cluster at the top
        Chain([1e-12, 1e12] * 300, 1.0),
        Chain(np.geomspace(1e-3, 1e3, 800), np.geomspace(10.0, 0.1, 800), payload=1e6),
        # small clusters of close modes (inverse iteration within each)
        Chain(
            np.random.default_rng(1).uniform(0.5, 2, 1000),
            np.random.default_rng(2).uniform(0.5, 1.5, 1000),
            payload=5.0,
        ),
    ],
    ids=["hanging", "case2", "alternating", "graded", "random"],
)
def test_long_chain_shapes_orthonormal_and_solve_the_string(chain: Chain) -> None:
    md = chain.modes(shapes=True)
    np.testing.assert_array_equal(md.omega, chain.modes().omega)
    y = md.offsets * np.sqrt(chain.point_masses)
    # orthogonality of shapes computed one by one is O(n eps) (as for LAPACK's MRRR): measured
    # <= 0.91 n eps over these chains (2.0e-13 on "random"), so 10 n eps is an 11x margin
    eps = np.finfo(float).eps
    assert np.max(np.abs(y @ y.T - np.eye(chain.n))) < 10 * chain.n * eps
    # normwise residual of the scaled string, m^-1/2 K_u m^-1/2 y = omega^2 y
    d, e = chain.linear().symmetric_tridiagonal
    Ty = d * y
    Ty[:, :-1] += e * y[:, 1:]
    Ty[:, 1:] += e * y[:, :-1]
    norm = np.abs(d).max() + 2 * np.abs(e).max()
    res = np.linalg.norm(Ty - md.omega[:, None] ** 2 * y, axis=1)
    assert np.max(res) < 1e-13 * norm  # measured <= 12 eps ||T|| (case2): 37x
    # a subset: the same vectors as in the full set
    part = chain.modes(k=10, shapes=True)
    np.testing.assert_allclose(part.offsets, md.offsets[:10], rtol=0, atol=1e-9)
