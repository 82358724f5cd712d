"""Equivalent lattice, Bloch dispersion, band gaps, complex bands and finite-chain gaps."""

from __future__ import annotations

import numpy as np
import pytest

from pendula import Chain, dispersion
from pendula.frequency.closed_forms import (
    case3_lattice_springs,
    dispersion_appendix_a,
    dispersion_appendix_b,
    dispersion_diatomic,
    dispersion_monatomic,
)
from pendula.frequency.fields import steady_state
from pendula.lattice.bands import bloch_frequencies, complex_bands, half_trace
from pendula.lattice.equivalent import detect_period
from pendula.lattice.maps import finite_gaps, gap_map, pole_evolution

BETA = np.linspace(0, np.pi, 101)


@pytest.mark.parametrize("ratio", [0.2, 0.25, 0.5, 2.0, 5.0])
@pytest.mark.parametrize("which", ["mu", "kappa"])
def test_bloch_vs_analytic_diatomic(which: str, ratio: float) -> None:
    chain = Chain.from_ratios(20, rho=1e3, **{which: ratio})
    lat = chain.equivalent_lattice()
    Om = bloch_frequencies(lat, BETA) / chain.omega0
    lo, hi = dispersion_diatomic(BETA, ratio)
    # compared in Omega^2: a root near zero is only as accurate as sqrt(eps)
    np.testing.assert_allclose(Om[:, 0] ** 2, lo**2, atol=1e-10)
    np.testing.assert_allclose(Om[:, 1] ** 2, hi**2, atol=1e-10)
    # the transfer matrix (second algorithm) gives cos(beta) on both branches
    for j in range(2):
        np.testing.assert_allclose(
            half_trace(lat, Om[:, j] * chain.omega0), np.cos(BETA), atol=1e-9
        )


def test_bloch_vs_analytic_monatomic() -> None:
    chain = Chain.from_ratios(10, rho=1e3)
    Om = dispersion(chain, nbeta=101).Omega[:, 0]
    np.testing.assert_allclose(Om**2, dispersion_monatomic(BETA) ** 2, atol=1e-10)


def test_appendix_formulas() -> None:
    mu, kappa = 0.25, 0.2
    lat2 = Chain.from_ratios(20, mu=mu, rho=1e3).equivalent_lattice()
    k1, k2 = lat2.nd("cell_springs")[::-1]  # the paper's k1 = 1/mu, k2 = mu k1
    a, b = dispersion_appendix_a(BETA, 1.0, k1, k2)
    np.testing.assert_allclose(
        np.c_[a, b] ** 2, (bloch_frequencies(lat2, BETA) / lat2.omega0) ** 2, atol=1e-10
    )
    c = case3_lattice_springs(kappa)
    a, b = dispersion_appendix_b(BETA, c["m1"], c["m2"], c["k"], c["k1"], c["k2"])
    lat3 = Chain.from_ratios(20, kappa=kappa, rho=1e3).equivalent_lattice()
    np.testing.assert_allclose(
        np.c_[a, b] ** 2, (bloch_frequencies(lat3, BETA) / lat3.omega0) ** 2, atol=1e-10
    )


@pytest.mark.parametrize("ratio", [0.2, 0.25, 1 / 3.46, 0.7, 3.0])
def test_gap_bounds(ratio: float) -> None:
    for which in ("mu", "kappa"):
        ((lo, hi),) = Chain.from_ratios(12, rho=1e3, **{which: ratio}).band_gaps().Omega
        expected = sorted([np.sqrt(2), np.sqrt(2 / ratio)])
        np.testing.assert_allclose([lo, hi], expected, rtol=1e-12)
    assert len(Chain.from_ratios(12, rho=1e3).band_gaps()) == 0


@pytest.mark.parametrize("n", [14, 15])
def test_table1_entries(n: int) -> None:
    """The paper's Table 1, read off the extracted lattices."""
    mu, kappa = 0.25, 0.2
    one = Chain.from_ratios(n, rho=1e3).equivalent_lattice()
    assert one.classification == "monatomic lattice"
    assert one.boundary_conditions == ("free", "free")
    np.testing.assert_allclose(one.nd("cell_springs"), [1.0])  # k = m omega0^2

    two = Chain.from_ratios(n, mu=mu, rho=1e3).equivalent_lattice()
    s = two.summary()
    assert two.classification == "diatomic lattice with alternating stiffnesses"
    assert s["stiffness_ratio"] == pytest.approx(mu)  # k2/k1 = mu
    assert s["mass_ratio"] == pytest.approx(1.0)
    assert two.boundary_conditions == ("free", "free")
    np.testing.assert_allclose(sorted(two.nd("cell_springs")), [1.0, 1 / mu])

    three = Chain.from_ratios(n, kappa=kappa, rho=1e3).equivalent_lattice()
    s = three.summary()
    c = case3_lattice_springs(kappa)
    assert three.classification.startswith("diatomic lattice with elastic foundation")
    assert "alternating masses" in three.classification and three.foundation_cancels
    assert s["mass_ratio"] == pytest.approx(1 / kappa)
    assert s["foundation_ratio"] == pytest.approx(-1 / kappa)
    np.testing.assert_allclose(three.nd("cell_springs"), [c["k"], c["k"]])
    np.testing.assert_allclose(three.nd("cell_foundation"), [c["k1"], c["k2"]])
    k_xi = c["k_xi_even"] if n % 2 == 0 else c["k_xi_odd"]
    np.testing.assert_allclose(three.nd("boundary"), [c["k_eta"], k_xi])
    assert three.boundary_conditions == ("grounded", "grounded")


def test_lattice_reproduces_the_chain_spectrum(make_random_chain) -> None:  # type: ignore[no-untyped-def]
    """The exact (graded) lattice has exactly the chain's natural frequencies."""
    chain = make_random_chain(30)
    lat = chain.equivalent_lattice(exact=True)
    K = np.diag(lat.diagonal) - np.diag(lat.springs, 1) - np.diag(lat.springs, -1)
    s = 1 / np.sqrt(lat.masses)
    w2 = np.linalg.eigvalsh(K * s[:, None] * s[None, :])
    np.testing.assert_allclose(np.sqrt(np.clip(w2, 0, None)), chain.modes().omega, rtol=1e-9)


def test_detect_period() -> None:
    assert detect_period(np.ones(5), np.ones(5)) == 1
    assert detect_period(np.array([1.0, 2, 1, 2, 1]), np.ones(5)) == 2
    assert detect_period(np.ones(6), np.array([1.0, 2, 3, 1, 2, 3])) == 3
    assert detect_period(np.array([1.0, 2, 3]), np.ones(3)) == 3


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_three_link_cells(seed: int) -> None:
    rng = np.random.default_rng(seed)
    cm, cl = rng.uniform(0.3, 2, 3), rng.uniform(0.3, 1.5, 3)
    ncells = 400
    chain = Chain.periodic(3 * ncells, cm, cl, payload=1e8 * cm[0])
    lat = chain.equivalent_lattice()
    assert lat.period == 3 and lat.classification.startswith("3-atomic")
    gaps = list(chain.band_gaps())
    assert len(gaps) >= 1
    w = chain.modes().omega
    fg = finite_gaps(chain)
    for (lo, hi), trunc in zip(gaps, fg.inside, strict=True):
        inside = w[(w > lo) & (w < hi)]
        assert inside.size <= 2
        # each in-gap pole is a truncation mode, or a band-edge pole shifted by the finite
        # payload (relative 1e-4 here: the tension varies by n / rho along the chain)
        for x in inside:
            near_edge = min(abs(x - lo), abs(x - hi)) < 1e-4 * hi
            assert near_edge or np.min(np.abs(trunc - x)) < 1e-9 * x
    edges = [0.0] + [x for g in gaps for x in g] + [np.inf]
    per_band = [((w >= edges[2 * i]) & (w <= edges[2 * i + 1])).sum() for i in range(len(gaps) + 1)]
    assert all(ncells - 2 <= c <= ncells for c in per_band)
    in_gaps = sum(((w > lo) & (w < hi)).sum() for lo, hi in gaps)
    assert sum(per_band) + in_gaps == chain.n


@pytest.mark.parametrize(("which", "ratio"), [("mu", 0.25), ("kappa", 0.2)])
@pytest.mark.parametrize("Om", [1.6, 2.0, 2.4])
def test_attenuation_matches_decay_of_steady_field(which: str, ratio: float, Om: float) -> None:
    chain = Chain.from_ratios(200, rho=1e8, **{which: ratio})
    alpha = complex_bands(chain, [Om], unit="Omega").alpha[0]
    field = np.abs(steady_state(chain, Om, unit="Omega").angles)
    k = np.arange(10, 80, 2)  # one sublattice, away from the ends
    decay = -np.polyfit(np.arange(k.size), np.log(field[k]), 1)[0]
    assert decay == pytest.approx(alpha, rel=0.05)


def test_predicted_isolation_of_n_cells(case2: Chain) -> None:
    """Attenuation per cell predicts the drop of the angle amplitude along N cells."""
    chain = case2.with_(payload=1e8)
    Om = 2.0
    ss = steady_state(chain, Om, unit="Omega")
    cb = complex_bands(chain, [Om], unit="Omega")
    ncells = 6
    measured = 20 * np.log10(abs(ss.angles[2 * ncells] / ss.angles[0]))
    assert measured == pytest.approx(cb.isolation_db(ncells)[0], rel=0.05)


@pytest.mark.parametrize("n", [14, 15])
def test_truncation_modes_case3(n: int) -> None:
    kappa = 0.2
    fg = finite_gaps(Chain.from_ratios(n, kappa=kappa, rho=1e8))
    Om = fg.truncation_modes / fg.omega0
    if n % 2 == 0:
        np.testing.assert_allclose(Om, [np.sqrt(1 + 1 / kappa)], rtol=1e-6)
    else:
        assert Om.size == 0


def test_finite_gaps_large_chain_path_agrees(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    import pendula.lattice.maps as pm

    for chain in (
        Chain.from_ratios(600, kappa=0.2, rho=1e9),
        Chain.from_ratios(600, mu=0.3, rho=1e9),
    ):
        small = finite_gaps(chain)
        monkeypatch.setattr(pm, "LARGE_CHAIN", 10)
        large = finite_gaps(chain)
        monkeypatch.undo()
        np.testing.assert_allclose(large.edges, small.edges, rtol=1e-8)
        np.testing.assert_allclose(large.truncation_modes, small.truncation_modes, rtol=1e-8)


def test_experiment_gap_from_poles(experiment: Chain) -> None:
    fg = finite_gaps(experiment)
    # The published edges are rounded to 3 decimals: round the computed ones the same way
    # (like with like; a tolerance would have to span the rounding, 5e-4). Computed 1.795367,
    # 2.785278: 1.3e-4 from a rounding boundary, ~1e10 times the solver's rounding error.
    assert [round(float(x) / fg.omega0, 3) for x in fg.edges[0]] == [1.795, 2.785]


def test_gap_maps_and_pole_evolution() -> None:
    gm = gap_map("kappa", [0.2, 0.5])
    np.testing.assert_allclose(gm.upper[:, 0] / gm.omega0, np.sqrt(2 / np.array([0.2, 0.5])))
    np.testing.assert_allclose(gm.lower[:, 0] / gm.omega0, np.sqrt(2))
    gr = gap_map("rho", [10.0, 1e3, 1e6], n=20, mu=0.25)
    width = (gr.upper[:, 0] - gr.lower[:, 0]) / gr.omega0
    assert width[0] < 0.9 * width[-1]  # a light payload narrows the gap
    # The heavy end of the map is that chain's own gap (like with like, exact) ...
    heavy = finite_gaps(Chain.from_ratios(20, mu=0.25, rho=1e6))
    np.testing.assert_allclose(
        [gr.lower[-1, 0] / gr.omega0, gr.upper[-1, 0] / gr.omega0],
        np.array(heavy.edges[0]) / heavy.omega0,
        rtol=1e-12,
    )
    # ... near the lattice's sqrt(2), 2 sqrt(2) up to the finite chain: measured 3.2e-6 (the
    # payload, ~n / rho) and 4.0e-3 (20 links; 1.0e-3, 2.7e-4 at 40, 80: O(1/n^2)) relative,
    # so 5e-5 and 5e-2 are >= 12x margins
    assert gr.lower[-1, 0] / gr.omega0 == pytest.approx(np.sqrt(2), rel=5e-5)
    assert gr.upper[-1, 0] / gr.omega0 == pytest.approx(2 * np.sqrt(2), rel=5e-2)
    gc = gap_map("cells", [5, 20, 80], mu=0.25, rho=1e8)
    assert np.all(np.diff(gc.lower[:, 0]) > 0)  # edges approach sqrt(2) from below
    assert gc.lower[-1, 0] / gc.omega0 == pytest.approx(np.sqrt(2), rel=1e-3)
    pe = pole_evolution(Chain.from_ratios(19, mu=1 / 3.46), [1.0, 16.6, 1e6])
    chain = Chain.from_ratios(19, mu=1 / 3.46, rho=1e6)
    np.testing.assert_allclose(pe.Omega[-1], chain.modes().Omega)
    assert pe.to_xarray()["Omega"].dims == ("rho", "mode")


def test_dispersion_result(case3: Chain, tmp_path) -> None:  # type: ignore[no-untyped-def]
    d = dispersion(case3)
    np.testing.assert_allclose(
        d.edges / case3.omega0, [[0, np.sqrt(2)], [np.sqrt(10), np.sqrt(12)]], atol=1e-7
    )
    assert d.save(tmp_path / "d.nc").exists()
    assert d.to_xarray()["omega"].dims == ("beta", "branch")


@pytest.mark.parametrize(
    "cell", [([1.0, 0.25], [1.0]), ([1.0], [1.0, 0.2]), ([1.0, 0.4, 0.15], [0.3, 0.2, 0.1])]
)
def test_beaded_string_picture_has_the_same_bands(cell) -> None:  # type: ignore[no-untyped-def]
    masses, lengths = cell
    chain = Chain.periodic(30, masses, lengths, payload=1e4)
    lat = chain.equivalent_lattice()
    string = lat.string_picture()
    assert not string.has_foundation
    np.testing.assert_allclose(
        bloch_frequencies(string, BETA) ** 2,
        bloch_frequencies(lat, BETA) ** 2,
        atol=1e-10 * lat.omega0**2,
    )
    exact = chain.equivalent_lattice(exact=True).string_picture()
    np.testing.assert_allclose(exact.masses, chain.point_masses)
    np.testing.assert_allclose(exact.springs, chain.linear().springs[1:])


def test_aperiodic_chains(rng) -> None:  # type: ignore[no-untyped-def]
    from pendula import ParameterError

    chain = Chain(rng.uniform(1, 2, 3000), 1.0, payload=10.0)
    assert detect_period(chain.masses, chain.lengths) == 3000
    assert chain.equivalent_lattice().classification.startswith("no repeating cell")
    with pytest.raises(ParameterError, match="^chain must be periodic"):
        chain.band_gaps()
    assert chain.frequency_response([1.0]).gaps == ()
    periodic = Chain.from_ratios(20, mu=0.25, rho=1e3)
    assert periodic.frequency_response([1.0]).gaps == tuple(periodic.band_gaps())


def test_a_one_cell_chain_has_each_gap_once():
    """A chain that is a single cell (any graded chain) has as many lattice gaps as its
    lattice, each between its own pair of poles (they were all the widest spacing)."""
    from pendula import band_gaps, finite_gaps

    chain = Chain([1.0, 2.0, 3.0], [1.0, 0.5, 0.7], payload=50.0)
    w = chain.modes().omega
    fg = finite_gaps(chain)
    assert len(band_gaps(chain)) == 2
    assert fg.edges[0] == pytest.approx((w[0], w[1]), rel=1e-10)
    assert fg.edges[1] == pytest.approx((w[1], w[2]), rel=1e-10)
