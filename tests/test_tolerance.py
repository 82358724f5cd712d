"""Monte Carlo tolerance analysis against plain loops over Chain objects."""

from __future__ import annotations

import numpy as np
import pytest

import pendula
from pendula import Chain, Damping, ParameterError, finite_gaps, tolerance_analysis

BAND = (1.7, 2.6)  # inside the case-II gap, Omega


@pytest.fixture
def chain() -> Chain:
    return Chain.from_ratios(15, mu=0.25, rho=1e3)


def _loop_worst(c: Chain, masses, lengths, w, damping=None):  # type: ignore[no-untyped-def]
    """Worst payload level (dB) and modes in the band by a plain loop over chains."""
    worst, modes = [], []
    for m, ell in zip(masses, lengths, strict=True):
        cc = Chain(m, ell, payload=c.payload, g=c.g)
        r = cc.frequency_response(w, "rad/s", "acceleration", damping=damping)
        poles = cc.modes().omega
        inside = int(np.sum((poles > w[0]) & (poles < w[-1])))
        modes.append(inside if damping is None else 0)
        worst.append(np.inf if modes[-1] else float(r.db[:, 0].max()))
    return np.array(worst), np.array(modes)


@pytest.mark.parametrize("distribution", ["uniform", "normal"])
@pytest.mark.parametrize("damped", [False, True])
def test_same_samples_as_a_loop(chain: Chain, distribution: str, damped: bool) -> None:
    d = Damping(drag=0.05) if damped else None
    res = tolerance_analysis(chain, 0.05, 0.03, distribution, 40, (1.409, 2.6), "Omega",
                             seed=3, damping=d, points=150)  # fmt: skip
    w = res.frequencies * chain.omega0
    worst, modes = _loop_worst(chain, res.masses, res.lengths, w, d)
    np.testing.assert_array_equal(res.modes_in_band, modes)
    if not damped:
        assert (modes > 0).any() and (modes == 0).any()  # the band holds the lower edge
    fin = np.isfinite(worst)
    np.testing.assert_array_equal(np.isfinite(res.worst_db), fin)
    np.testing.assert_allclose(res.worst_db[fin], worst[fin], rtol=0, atol=1e-7)
    # gap edges: the poles around the nominal gap (finite_gaps), per sample from modes()
    fg = finite_gaps(chain)
    np.testing.assert_allclose(np.array(res.nominal_gaps) * chain.omega0, fg.edges, rtol=1e-12)
    ia = int(chain.sturm_count(fg.edges[0][0] * 1.000001)) - 1
    for s in range(res.samples):
        poles = Chain(res.masses[s], res.lengths[s], payload=chain.payload).modes().omega
        lo, hi = res.gap_lower[s, 0] * chain.omega0, res.gap_upper[s, 0] * chain.omega0
        assert lo == pytest.approx(poles[ia], rel=1e-11)
        assert hi == pytest.approx(poles[ia + 1], rel=1e-11)


def test_yield_and_percentiles_agree_with_an_independent_loop(chain: Chain) -> None:
    """An independent draw (the test's own generator) by a plain loop: the loop's fraction
    below each MC percentile and its yield agree to sampling error (4 standard errors)."""
    tol_m, tol_l = 0.05, 0.03
    nominal = tolerance_analysis(chain, 0, 0, samples=1, band=BAND, unit="Omega")
    mc = tolerance_analysis(chain, tol_m, tol_l, samples=4000, band=BAND, unit="Omega",
                            seed=11, points=120)  # fmt: skip
    spec = float(np.median(mc.worst_db))
    mc = tolerance_analysis(chain, tol_m, tol_l, samples=4000, band=BAND, unit="Omega",
                            seed=11, points=120, threshold_db=spec)  # fmt: skip
    rng = np.random.default_rng(12345)
    n_loop = 600
    masses = chain.masses * (1 + tol_m * rng.uniform(-1, 1, (n_loop, chain.n)))
    lengths = chain.lengths * (1 + tol_l * rng.uniform(-1, 1, (n_loop, chain.n)))
    worst, _ = _loop_worst(chain, masses, lengths, mc.frequencies * chain.omega0)
    assert np.isfinite(worst).all() and nominal.nominal_worst_db < spec + 5
    for q, x in mc.percentiles((5, 50, 95))["worst_db"].items():
        frac = np.mean(worst <= x)
        se = np.sqrt(q / 100 * (1 - q / 100) * (1 / n_loop + 1 / mc.samples))
        assert abs(frac - q / 100) < 4 * se + 1 / mc.samples, (q, frac)
    y_loop = float(np.mean(worst <= spec))
    y = mc.yield_fraction
    assert y is not None and mc.yield_stderr is not None
    se = np.sqrt(y * (1 - y) * (1 / n_loop + 1 / mc.samples))
    assert abs(y - y_loop) < 4 * se


@pytest.mark.parametrize("method", ["gradient", "regression"])
def test_sensitivity_equals_finite_differences(method: str) -> None:
    """Slopes of the lower gap edge (exact eigenvalue derivatives, or a regression at a tiny
    tolerance) are the derivatives by central finite differences on the nominal chain (per
    unit relative change)."""
    c = Chain.from_ratios(8, mu=0.25, rho=1e3)
    res = tolerance_analysis(c, 1e-4, 1e-4, samples=300, band=BAND, unit="Omega", seed=1,
                             points=2)  # fmt: skip
    ia = int(c.sturm_count(finite_gaps(c).edges[0][0] * 1.000001)) - 1
    top = res.sensitivity("gap1_lower", top=6, method=method)
    h = 1e-6
    for name, slope in top:
        kind, num = name.split()
        j = int(num) - 1
        vals = []
        for sgn in (1, -1):
            m, ell = c.masses.copy(), c.lengths.copy()
            (m if kind == "mass" else ell)[j] *= 1 + sgn * h
            vals.append(Chain(m, ell, payload=c.payload).modes().omega[ia] / c.omega0)
        fd = (vals[0] - vals[1]) / (2 * h)
        assert slope == pytest.approx(fd, rel=2e-3, abs=1e-6 * abs(top[0][1])), name


@pytest.mark.parametrize("damping", [None, Damping(drag=0.05), Damping(joints=0.01, drag=0.02)])
@pytest.mark.parametrize("quantity", ["worst_db", "gap1_lower", "gap1_upper"])
def test_gradient_sensitivity_equals_the_regression_at_small_tolerances(
    damping: Damping | None, quantity: str
) -> None:
    """The adjoint (worst level) and eigenvalue (gap edges) derivatives of the nominal chain
    against the least-squares slopes of samples at 1e-6 tolerances: the same parts in the
    same order, the same slopes to 2e-4 of the largest. The regression differs by the
    curvature, in proportion to the tolerances: measured 4.6e-5 of the largest at 1e-5
    (gap1_upper, 0.23 of the bound), 4.6e-6 at 1e-6 (a 43x margin)."""
    c = Chain.from_ratios(6, mu=0.3, rho=1e3)
    res = tolerance_analysis(c, 1e-6, 2e-6, samples=200, band=BAND, unit="Omega", seed=2,
                             damping=damping, points=40)  # fmt: skip
    grad = res.sensitivity(quantity, top=12, method="gradient")
    reg = dict(res.sensitivity(quantity, top=12, method="regression"))
    assert len(grad) == 12 and set(reg) == {name for name, _ in grad}
    scale = abs(grad[0][1])
    assert scale > 0
    for name, slope in grad:
        assert slope == pytest.approx(reg[name], abs=2e-4 * scale), name


def test_gradient_sensitivity_needs_a_finite_nominal_level(chain: Chain) -> None:
    res = tolerance_analysis(chain, 0.02, 0.01, samples=20, band=(0.9, 1.2), unit="Omega")
    with pytest.raises(ParameterError, match="method"):
        res.sensitivity("worst_db")
    with pytest.raises(ParameterError, match="method"):
        res.sensitivity("worst_db", method="adjoint")
    assert res.summary()["most_sensitive"] == []


def test_mode_in_band_is_infinite_and_fails_the_spec(chain: Chain) -> None:
    res = tolerance_analysis(chain, 0.02, 0.0, samples=50, band=(0.9, 1.2), unit="Omega",
                             threshold_db=0.0)  # fmt: skip
    assert np.isinf(res.worst_db).all() and (res.modes_in_band > 0).all()
    assert res.yield_fraction == 0.0 and np.isinf(res.nominal_worst_db)
    assert res.percentiles()["worst_db"][50] == np.inf


def test_zero_tolerance_reproduces_the_nominal_chain(chain: Chain) -> None:
    res = tolerance_analysis(chain, 0.0, 0.0, samples=5, band=BAND, unit="Omega")
    r = chain.frequency_response(res.frequencies, "Omega", "acceleration")
    np.testing.assert_allclose(res.worst_db, r.db.max(), atol=1e-8)
    assert res.nominal_worst_db == pytest.approx(float(r.db.max()), abs=1e-8)


def test_joint_damping_takes_the_loop(chain: Chain) -> None:
    d = Damping(joints=0.01)
    res = tolerance_analysis(chain, 0.02, 0.01, samples=3, band=BAND, unit="Omega", damping=d,
                             points=20)  # fmt: skip
    worst, _ = _loop_worst(chain, res.masses, res.lengths, res.frequencies * chain.omega0, d)
    np.testing.assert_allclose(res.worst_db, worst, atol=1e-9)


def test_result_object(chain: Chain, tmp_path) -> None:  # type: ignore[no-untyped-def]
    res = tolerance_analysis(chain, 0.02, 0.01, samples=100, band=BAND, unit="Omega",
                             threshold_db=-110)  # fmt: skip
    ds = res.to_xarray()
    assert ds["worst_db"].shape == (100,) and ds["mass"].shape == (100, 15)
    assert ds.attrs["mass_tol"] == 0.02
    path = res.save(tmp_path / "tol.nc")
    assert path.exists()
    fig = res.plot()
    assert len(fig.axes) == 2
    assert fig.axes[0].get_title().endswith(" Omega")
    hz = tolerance_analysis(chain, 0.02, 0.01, samples=3, band=(1.0, 2.0), unit="hz", points=20)
    assert hz.plot().axes[0].get_title().endswith("1-2 Hz")  # the unit as printed, not the key "hz"
    s = res.summary()
    assert s["yield"] == res.yield_fraction and len(s["most_sensitive"]) == 5
    assert s["sensitivity_method"] == "gradient"
    assert "ToleranceAnalysis(100 samples" in repr(res)
    assert pendula.ToleranceAnalysis is type(res)
    with pytest.raises(dataclass_error()):
        res.mass_tol = 1.0  # type: ignore[misc]


def dataclass_error() -> type[Exception]:
    from dataclasses import FrozenInstanceError

    return FrozenInstanceError


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"mass_tol": -0.1}, "mass_tol"),
        ({"mass_tol": 1.0}, "mass_tol"),
        ({"length_tol": 0.4, "distribution": "normal"}, "length_tol"),
        ({"distribution": "cauchy"}, "distribution"),
        ({"band": (2.6, 1.7)}, "band"),
        ({"band": (0.0, 1.0)}, "band"),
        ({"band": (1.0, float("nan"))}, "band"),
        ({"samples": 0}, "samples"),
        ({"threshold_db": float("inf")}, "threshold_db"),
        ({"unit": "furlongs"}, "unit"),
    ],
)
def test_bad_inputs(chain: Chain, kwargs: dict, name: str) -> None:  # type: ignore[type-arg]
    args = {"mass_tol": 0.02, "length_tol": 0.01, "band": BAND, "unit": "Omega", "samples": 4}
    args.update(kwargs)
    with pytest.raises(ParameterError, match=name):
        tolerance_analysis(chain, **args)
