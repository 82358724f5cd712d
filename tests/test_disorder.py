"""Lyapunov exponents of periodic and random chains against the complex band structure, an
independent transfer-matrix loop and weak-disorder perturbation theory."""

from __future__ import annotations

import numpy as np
import pytest

from pendula import (
    Chain,
    ParameterError,
    complex_bands,
    disorder_gap_map,
    disorder_lyapunov,
    finite_gaps,
    lyapunov_exponent,
    random_chain,
    weak_disorder_lyapunov,
)

FREQS = np.linspace(0.05, 3.6, 90)


@pytest.mark.parametrize(
    "cell",
    [
        {"masses": [1.0, 0.25]},
        {"masses": [1.0], "lengths": [1.0, 0.2]},
        {"masses": [1.0, 0.5, 2.0], "lengths": [1.0, 0.6, 0.8]},
    ],
)
def test_periodic_chain_equals_complex_bands(cell: dict) -> None:  # type: ignore[type-arg]
    """In the gaps gamma = alpha / p to 1e-8 (relative); in the pass bands it vanishes up to
    the O(1/n) of a bounded product."""
    n = 30_000
    c = Chain.periodic(n, payload=1e3, **cell)
    p = max(len(cell.get("masses", [1])), len(cell.get("lengths", [1])))
    ls = lyapunov_exponent(c, FREQS, "Omega")
    ref = complex_bands(c, FREQS, "Omega").alpha / p
    np.testing.assert_allclose(ls.periodic_gamma, ref, rtol=1e-14)
    gap = ref > 2e-3  # away from the edges, where the transient is short
    assert gap.sum() > 10 and (ref == 0).sum() > 10
    np.testing.assert_allclose(ls.gamma[gap], ref[gap], rtol=1e-8)
    assert np.all(ls.gamma[ref == 0] < 20.0 / n)


def test_kernel_equals_a_plain_transfer_matrix_loop() -> None:
    """The compiled, renormalised product against 2x2 matrices multiplied in Python from the
    string's equations, normalised every step."""
    base = Chain.periodic(2, masses=[1.0, 0.3], lengths=[1.0, 0.5], payload=500.0)
    rc = random_chain(base, 3000, mass_disorder=0.3, length_disorder=0.2, seed=4)
    freqs = np.array([0.4, 1.3, 2.2, 3.0])
    ls = lyapunov_exponent(rc, freqs, "Omega", discard=0.5)
    k = rc.g * rc.payload / rc.lengths
    m = rc.masses
    w = freqs * rc.omega0
    start = (rc.n - 1) // 2
    for f, wf in enumerate(w):
        v = np.array([1.0, 0.0])  # (u_1, u_0)
        total = 0.0
        ref = 0.0
        for i in range(rc.n - 1):
            T = np.array(
                [[(k[i] + k[i + 1] - wf**2 * m[i]) / k[i + 1], -k[i] / k[i + 1]], [1.0, 0.0]]
            )
            v = T @ v
            nv = np.linalg.norm(v)
            total += np.log(nv)
            v /= nv
            if i + 1 == start:
                ref = total
        gamma = (total - ref) / (rc.n - 1 - start)
        assert ls.gamma[f] == pytest.approx(max(gamma, 0.0), rel=1e-10, abs=1e-14)


@pytest.mark.parametrize(("distribution", "strength"), [("uniform", 0.3), ("normal", 0.12)])
def test_weak_mass_disorder_agrees_with_perturbation_theory(
    distribution: str, strength: float
) -> None:
    """Uniform string (large payload: uniform tension g m_t), masses m (1 + d xi): gamma
    within 10 % of sigma^2 w^2 / (2 (4k/m - w^2)) across the pass band."""
    base = Chain.uniform(4, payload=1e3)
    f = np.array([0.3, 0.6, 0.9, 1.2, 1.6, 1.8])
    ls = disorder_lyapunov(base, f, "Omega", mass_disorder=strength,
                           distribution=distribution, links=3_000_000, seed=2)  # fmt: skip
    assert ls.perturbative is not None
    ratio = ls.gamma / ls.perturbative
    assert np.all(np.abs(ratio - 1) < 0.10), ratio
    # the low-frequency limit sigma^2 m w^2 / (8 k) (Matsuda and Ishii)
    k = base.g * base.payload / base.lengths[0]
    var = strength**2 / 3 if distribution == "uniform" else None
    if var is not None:
        w = 1e-3 * base.omega0
        assert weak_disorder_lyapunov(w, 1.0, k, var)[0] == pytest.approx(var * w**2 / (8 * k))


def test_disorder_localises_the_pass_bands_and_keeps_the_gap() -> None:
    base = Chain.from_ratios(2, mu=0.25, rho=1e3)
    f = np.array([0.5, 1.0, 2.1, 3.0])  # pass band, pass band, mid-gap, upper pass band
    ls = disorder_lyapunov(base, f, "Omega", mass_disorder=0.2, links=500_000)
    assert ls.periodic_gamma is not None
    assert np.all(ls.periodic_gamma[[0, 1, 3]] == 0) and np.all(ls.gamma[[0, 1, 3]] > 1e-4)
    assert ls.gamma[2] == pytest.approx(ls.periodic_gamma[2], rel=0.1)
    assert np.isfinite(ls.localisation_links).all()
    assert ls.localisation_length[0] == pytest.approx(ls.localisation_links[0] * ls.mean_length)
    assert ls.isolation_db(100)[2] < -100


def test_gap_map_starts_at_the_periodic_chain() -> None:
    base = Chain.from_ratios(15, mu=0.25, rho=1e3)
    f = np.linspace(0.5, 3.4, 40)
    gm = disorder_gap_map(base, [0.0, 0.1, 0.3], f, "Omega", links=20_000, samples=40)
    assert gm.gamma.shape == (3, 40) and gm.edge_lower.shape == (3, 1)
    assert gm.periodic_gamma is not None
    gap = gm.periodic_gamma > 2e-3
    np.testing.assert_allclose(gm.gamma[0, gap], gm.periodic_gamma[gap], rtol=1e-8)
    fg = finite_gaps(base)
    assert gm.edge_lower[0, 0] * base.omega0 == pytest.approx(fg.edges[0][0], rel=1e-10)
    assert gm.edge_upper[0, 0] * base.omega0 == pytest.approx(fg.edges[0][1], rel=1e-10)
    # stronger disorder localises the pass band more
    pb = gm.periodic_gamma == 0
    assert np.all(gm.gamma[2, pb] > gm.gamma[1, pb])
    ds = gm.to_xarray()
    assert ds["gamma"].dims == ("strength", "frequency")
    assert len(gm.plot().axes) == 2


def test_plots_and_export() -> None:
    ls = disorder_lyapunov(Chain.uniform(1, payload=1e3), FREQS, "Omega", mass_disorder=0.2,
                           links=10_000)  # fmt: skip
    ds = ls.to_xarray()
    assert set(ds.data_vars) >= {"gamma", "periodic_gamma", "perturbative"}
    assert ls.plot().axes[0].get_yscale() == "log"
    assert "LyapunovSpectrum" in repr(ls)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda c: lyapunov_exponent(c.with_(payload=0.0), [1.0]), "payload"),
        (lambda c: lyapunov_exponent(c, [1.0], discard=1.0), "discard"),
        (lambda c: random_chain(c, 100, mass_disorder=1.0), "mass_disorder"),
        (
            lambda c: random_chain(c, 100, length_disorder=0.4, distribution="normal"),
            "length_disorder",
        ),  # fmt: skip
        (lambda c: random_chain(c, 100, distribution="cauchy"), "distribution"),
        (lambda c: random_chain(c, 2), "links"),
        (lambda c: disorder_gap_map(c, [0.1], [1.0], kind="size"), "kind"),
    ],
)
def test_bad_inputs(call, name: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ParameterError, match=name):
        call(Chain.from_ratios(10, mu=0.25, rho=1e3))
