"""design(): every design verified by an independent FRF on a fine grid, every constraint
checked independently, a graded design never worse than a brute-force periodic grid,
infeasible specs said plainly, the catalogue and the result object."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import pendula
from _design_checks import check_within_spec, fine_worst
from pendula import Chain, DesignSpec, load_chain
from pendula.design.optimize import DesignInfeasible, design

SMALL = dict(
    band=(3.0, 8.0), payload=20.0, links=(3, 4), mass_bounds=(0.3, 10.0),
    length_bounds=(0.05, 1.0), total_length=2.0, total_mass=40.0,
    damping={"joints": 0.03, "drag": 5e-4, "payload_drag": 0.012},
)  # fmt: skip


@pytest.fixture(scope="module")
def small() -> pendula.design.result.Design:
    return design(DesignSpec(**SMALL))


@pytest.fixture(scope="module")
def small_periodic() -> pendula.design.result.Design:
    return design(DesignSpec(**(SMALL | {"form": "periodic", "cell": 2, "links": (4, 6)})))


_fine_worst = fine_worst


def _check_constraints(spec: DesignSpec, chain: Chain) -> None:
    check_within_spec(spec, chain, spec.band)  # a gap over the band
    assert chain.payload == spec.payload


@pytest.mark.parametrize("which", ["small", "small_periodic"])
def test_design_verified_on_a_fine_grid(which: str, request: pytest.FixtureRequest) -> None:
    d = request.getfixturevalue(which)
    worst, _ = _fine_worst(d.spec, d.chain)
    assert worst <= d.worst_db + 0.1
    assert worst >= d.worst_db - 0.1
    assert d.spec.band[0] <= d.worst_frequency <= d.spec.band[1]
    _check_constraints(d.spec, d.chain)
    assert all(c.holds for c in d.constraints)
    for ref in (d.single, d.uniform, d.periodic):
        assert ref is not None
        w, _ = _fine_worst(d.spec, ref.chain)
        assert abs(w - ref.worst_db) < 0.1


def test_periodic_form_is_periodic(small_periodic) -> None:  # type: ignore[no-untyped-def]
    c = small_periodic.chain
    assert np.array_equal(c.masses[2:], c.masses[:-2])
    assert np.array_equal(c.lengths[2:], c.lengths[:-2])


def test_graded_never_worse_than_a_brute_force_periodic_grid(small) -> None:  # type: ignore[no-untyped-def]
    """Every two-valued periodic chain of a grid within the same constraints, evaluated on
    its own fine grid by the exact FRF: none beats the graded design."""
    spec = small.spec
    values = np.geomspace(*spec.mass_bounds, 7)
    best = np.inf
    for n in range(spec.links[0], spec.links[1] + 1):
        for a, b in itertools.product(values, values):
            masses = np.where(np.arange(n) % 2 == 0, a, b)
            if masses.sum() + spec.payload > spec.total_mass:
                continue
            for kappa in (0.1, 0.3, 1.0, 3.0, 10.0):
                ell = np.where(np.arange(n) % 2 == 0, 1.0, kappa)
                ell = ell * spec.total_length / ell.sum()
                lo_l, hi_l = spec.length_bounds
                if ell.min() < lo_l or ell.max() > hi_l:
                    continue
                c = Chain(masses, ell, payload=spec.payload)
                if c.sturm_count(spec.band[1], unit="hz") != c.sturm_count(spec.band[0], unit="hz"):
                    continue
                best = min(best, _fine_worst(spec, c, 801)[0])
    assert np.isfinite(best)
    assert small.worst_db <= best + 0.1
    assert small.over_single_db > 0


def test_infeasible_spec_names_the_nearest_band() -> None:
    base = Chain([1.0, 1.0], [0.5, 0.5], payload=10.0)
    w2 = float(base.modes().hz[1])
    spec = DesignSpec(
        band=(0.9 * w2, 1.1 * w2), payload=10.0, links=(2, 2), mass_bounds=(1.0, 1.02),
        length_bounds=(0.5, 0.51), total_length=1.1,
    )  # fmt: skip
    with pytest.raises(DesignInfeasible) as exc:
        design(spec)
    msg = str(exc.value)
    assert "no chain within the bounds has a gap" in msg and "nearest achievable band" in msg
    lo, hi = exc.value.nearest
    hi = min(hi, 1e6)  # inf: above every mode
    ch = exc.value.chain
    assert ch.sturm_count(hi * 0.999, unit="hz") == ch.sturm_count(lo * 1.001, unit="hz")
    assert isinstance(exc.value, pendula.PendulaError)


def test_margin_keeps_every_mode_out_of_the_widened_band() -> None:
    """With a margin every natural frequency (eigenvalues of the chain, independent of the
    optimiser's eigen-derivatives) lies outside low/(1+m) .. high*(1+m); the design is
    verified on a fine grid."""
    margin = 0.1
    d = design(DesignSpec(**(SMALL | {"margin": margin})))
    f = d.chain.modes().hz
    lo, hi = SMALL["band"]  # type: ignore[misc]
    assert not np.any((f >= lo / (1 + margin)) & (f <= hi * (1 + margin)))
    _check_constraints(d.spec, d.chain)
    assert all(c.holds for c in d.constraints)
    names = [c.name for c in d.constraints]
    assert "modes inside the band widened by 10 %" in names
    worst, _ = _fine_worst(d.spec, d.chain)
    assert abs(worst - d.worst_db) <= 0.1
    assert "no mode within" in d.summary()[0]


def test_catalogue_masses_only() -> None:
    cat = [0.5, 1.0, 2.0, 5.0, 10.0]
    d = design(DesignSpec(**(SMALL | {"catalogue": cat, "links": (3, 3)})))
    assert set(d.chain.masses.tolist()) <= set(cat)
    _check_constraints(d.spec, d.chain)
    worst, _ = _fine_worst(d.spec, d.chain)
    assert abs(worst - d.worst_db) <= 0.1


def test_result_object(small, tmp_path) -> None:  # type: ignore[no-untyped-def]
    import matplotlib

    matplotlib.use("Agg")
    p = small.save(tmp_path / "d.toml")
    assert load_chain(p) == small.chain
    ds = small.to_xarray()
    assert {"design_db", "single_pendulum_db", "uniform_db", "mass", "length"} <= set(ds)
    assert ds.attrs["worst_db"] == small.worst_db
    fig = small.plot()
    assert len(fig.axes[0].lines) >= 4
    text = "\n".join(small.summary())
    assert f"{small.over_single_db:.1f} dB" in text and "binding constraints" in text
    assert small.history and small.history[0][1] == 1
    assert small.table()[0][0] == 1 and len(small.table()) == small.chain.n
    # the single pendulum has the design's length and mass
    assert small.single.chain.total_length == pytest.approx(small.chain.total_length)
    assert small.single.chain.total_mass == pytest.approx(small.chain.total_mass)


def test_seeded_design_is_reproducible(small) -> None:  # type: ignore[no-untyped-def]
    again = pendula.design_chain(DesignSpec(**SMALL), seed=0)
    assert again.chain == small.chain and again.worst_db == small.worst_db


def test_a_band_below_every_mode_is_refused_not_reported_as_a_design() -> None:
    """A mode-free band below the lowest mode is not isolation (the payload follows the
    cart, 0 dB): the spec is refused, naming where isolation starts."""
    spec = DesignSpec(**(SMALL | {"band": (0.01, 0.02)}))
    with pytest.raises(DesignInfeasible, match="isolation starts above the lowest mode") as e:
        design(spec)
    w1 = float(e.value.chain.modes(k=1).hz[0])
    assert e.value.nearest[0] == pytest.approx(w1) and w1 > 0.02


def _margin_by_modes(spec: DesignSpec, chain: Chain) -> float:
    """The relative frequency margin from the chain's own natural frequencies."""
    w = chain.modes().omega
    lo, hi = spec.band_rad_s
    below, above = w[w < lo], w[w > hi]
    assert below.size + above.size == w.size  # no mode inside the band
    r_lo = lo / below[-1] if below.size else np.inf
    r_hi = above[0] / hi if above.size else np.inf
    return float(min(r_lo, r_hi) - 1.0)


def test_margin_objective_widens_the_frequency_margin(small) -> None:  # type: ignore[no-untyped-def]
    req = small.worst_db + 6.0
    spec = DesignSpec(**(SMALL | {"required_db": req, "objective": "margin"}))
    d = design(spec)
    _check_constraints(spec, d.chain)
    fine, _ = _fine_worst(spec, d.chain)
    assert fine <= req + 1e-6  # the requirement holds on an independent grid
    assert abs(fine - d.worst_db) < 0.1
    assert d.margin == pytest.approx(_margin_by_modes(spec, d.chain), rel=1e-9)
    assert small.margin == pytest.approx(_margin_by_modes(spec, small.chain), rel=1e-9)
    # the level-optimal chain is a candidate: the margin design's margin is at least its
    assert d.margin >= small.margin - 1e-12
    assert d.margin > small.margin + 0.01, (d.margin, small.margin)
    assert d.attenuation_margin_db == pytest.approx(req - d.worst_db, abs=1e-12)
    assert any("attenuation margin" in line for line in d.summary())


def test_unreachable_requirement_is_infeasible() -> None:
    spec = DesignSpec(**(SMALL | {"required_db": -400.0, "objective": "margin"}))
    with pytest.raises(DesignInfeasible, match="required_db = -400 dB: the best reaches"):
        design(spec, starts=2)


def test_the_nearest_band_comes_from_the_global_search_too() -> None:
    """No chain of 3-6 links has 2-30 Hz free of modes: the nearest band reported covers at
    least as much of the band as the coarse grid's nearest (the grid is one of the sources),
    and the chain reported has no mode inside it (Sturm counts, independent of the search's
    eigenvalues)."""
    from pendula.design import stages
    from pendula.design.seeds import coverage

    spec = DesignSpec(
        band=(2, 30), payload=10.0, links=(3, 6), mass_bounds=(0.5, 5),
        length_bounds=(0.05, 0.5), total_length=1.5, total_mass=30,
    )  # fmt: skip
    with pytest.raises(DesignInfeasible, match="nearest achievable band") as exc:
        design(spec)
    lo, hi = exc.value.nearest
    two_pi = 2 * np.pi
    got = coverage(spec, lo * two_pi, hi * two_pi)
    g = stages.screen(spec).nearest
    assert g is not None
    # the grid is one of the sources, so never less; on this spec the search's populations
    # (fewest modes inside the band) hold a strictly nearer chain than any two-valued grid one
    assert got > coverage(spec, g[1], g[2])
    ch = exc.value.chain
    top = min(hi, 1e6)
    assert ch.sturm_count(top * (1 - 1e-9), unit="hz") == ch.sturm_count(lo * (1 + 1e-9), unit="hz")
