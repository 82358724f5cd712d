"""Band gaps of chains with rigid-body links: closed forms at beta = 0 and pi, the Bloch
eigenproblem and the transfer matrix agree; the point-mass limit is the paper's lattice;
long finite chains approach the lattice's gap."""

from __future__ import annotations

import numpy as np
import pytest

from pendula import Chain, band_gaps, complex_bands, dispersion, finite_gaps
from pendula.lattice.rigid import (
    diatomic_edges,
    rigid_bloch_frequencies,
    rigid_cell,
    rigid_half_trace,
    rigid_period,
)
from pendula.model.rigid import rod_inertia, sphere_inertia

CELLS = [
    {"link_masses": 0.01},
    {"bob_inertias": [1e-2, 1e-3]},
    {"link_masses": 0.05, "link_inertias": 0.01, "bob_inertias": [2e-2, 1e-3], "link_centers": 0.3},
    {"link_masses": [0.02, 0.08], "link_centers": [0.2, 0.9], "link_inertias": [0.0, 0.03]},
]


def crossings(cell, lo: float, hi: float) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Frequencies where |trace(T) / 2| crosses 1, by bisection on the transfer matrix."""
    w = np.linspace(lo, hi, 4001)
    ing = np.abs(rigid_half_trace(cell, w)) > 1
    out = []
    for i in np.flatnonzero(np.diff(ing.astype(int))):
        a, b = w[i], w[i + 1]
        fa = abs(rigid_half_trace(cell, a)[0]) > 1
        for _ in range(60):
            m = 0.5 * (a + b)
            if (abs(rigid_half_trace(cell, m)[0]) > 1) == fa:
                a = m
            else:
                b = m
        out.append(0.5 * (a + b))
    return np.array(out)


@pytest.mark.parametrize("kw", CELLS)
def test_closed_forms_equal_bloch_and_transfer_matrix(kw: dict) -> None:
    c = Chain.periodic(20, [1.0, 0.25], [1.0], payload=1e3, **kw)
    cell = rigid_cell(c)
    assert cell.period == 2
    lo, hi, top = diatomic_edges(cell)
    wb = rigid_bloch_frequencies(cell, [0.0, np.pi])
    assert np.allclose([wb[1, 0], wb[1, 1], wb[0, 1]], [lo, hi, top], rtol=1e-12)
    assert wb[0, 0] < 1e-6 * top  # the acoustic branch starts at zero
    x = crossings(cell, 0.5 * c.omega0, 1.2 * top)
    assert np.allclose(x, [lo, hi, top], rtol=1e-9)
    gaps = band_gaps(c)
    assert len(gaps) == 1 and np.allclose(gaps[0], (lo, hi), rtol=1e-12)


def test_equal_bonds_factor() -> None:
    """k_1 = k_2, d_1 = d_2: the edges at pi are 2 k / (b_i + 2 d)."""
    c = Chain.periodic(10, [1.0, 0.3], 0.5, payload=500.0, link_masses=0.02, bob_inertias=1e-3)
    cell = rigid_cell(c)
    lo, hi, _ = diatomic_edges(cell)
    k, d = cell.k[0], cell.d[0]
    assert np.allclose([lo, hi], np.sqrt(2 * k / (cell.b + 2 * d)), rtol=1e-13)


def test_point_mass_limit_is_the_papers_lattice(case2: Chain, case3: Chain) -> None:
    for c in (case2, case3, Chain.periodic(9, [1.0, 0.5, 0.2], [1.0, 0.6, 1.3], payload=1e3)):
        ref = band_gaps(c)
        rg = band_gaps(c.with_(link_masses=1e-300))
        assert len(ref) == len(rg)
        assert np.allclose(np.asarray(ref.rad_s), np.asarray(rg.rad_s), rtol=1e-10)


def test_monatomic_top() -> None:
    c = Chain.uniform(12, payload=100.0, length=0.5).with_(
        link_masses=0.1, link_inertias=rod_inertia(0.1, 0.5), bob_inertias=sphere_inertia(1, 0.05)
    )
    cell = rigid_cell(c)
    top = rigid_bloch_frequencies(cell, [np.pi])[0, 0]
    assert top == pytest.approx(np.sqrt(4 * cell.k[0] / (cell.b[0] + 4 * cell.d[0])), rel=1e-13)
    assert len(band_gaps(c)) == 0


def test_three_node_cell_bloch_vs_transfer_matrix() -> None:
    c = Chain.periodic(
        30, [1.0, 0.4, 0.1], [1.0, 0.7, 1.2], payload=1e3,
        link_masses=[0.05, 0.01, 0.02], bob_inertias=[0.02, 0.004, 0.0],
        link_centers=[0.5, 0.1, 0.8],
    )  # fmt: skip
    cell = rigid_cell(c)
    edges = np.sort(rigid_bloch_frequencies(cell, [0.0, np.pi]), axis=0).T.ravel()[1:]
    x = crossings(cell, 0.3 * c.omega0, 1.05 * edges.max())
    assert np.allclose(x, edges, rtol=1e-8)
    d = dispersion(c, nbeta=51)
    assert d.omega.shape == (51, 3) and len(d.gaps) == 2
    cb = complex_bands(c, np.mean(np.asarray(d.gaps.rad_s), axis=1))
    assert cb.in_gap.all()


def test_finite_chain_gap_tends_to_the_lattice_gap() -> None:
    kw = {"link_masses": 0.05, "link_inertias": 0.002, "bob_inertias": [0.01, 0.002]}
    lo, hi = band_gaps(Chain.periodic(40, [1.0, 0.25], 1.0, payload=1e6, **kw))[0]
    fg = finite_gaps(Chain.periodic(201, [1.0, 0.25], 1.0, payload=1e6, **kw))
    a, b = fg.edges[0]
    assert a < lo * (1 + 1e-3) and a > lo * 0.99 and b > hi * (1 - 1e-3) and b < hi * 1.01


def test_rigid_period_includes_the_rigid_fields() -> None:
    c = Chain.uniform(6, payload=1.0).with_(link_masses=[0.1, 0.2, 0.3] * 2)
    assert rigid_period(c) == 3 and rigid_cell(c).period == 3
