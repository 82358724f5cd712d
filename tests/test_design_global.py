"""The global design search: its kernels against the exact FRF and Sturm counts of
:class:`pendula.Chain`, its stages one by one, its level on two specs of issue 21 against
the single pendulum and a chain found by an outside search (scipy's differential
evolution, ``benchmarks/bench_design.py``), and the honest first line when no chain beats
the single pendulum."""

from __future__ import annotations

import numpy as np
import pytest

from _design_checks import check_within_spec, fine_worst
from pendula import Chain, DesignSpec
from pendula.core.errors import ParameterError
from pendula.design import stages
from pendula.design.optimize import design
from pendula.design.search import INFEASIBLE, evolve, feasible_counts, genotype

#: Issue 21's crane: 3-8 Hz, 100 kg load, at most 60 kg of chain, 0.5-15 kg, 5-60 cm, 2 m.
CRANE = DesignSpec(
    band=(3.0, 8.0), payload=100.0, links=(1, 20), mass_bounds=(0.5, 15.0),
    length_bounds=(0.05, 0.6), total_length=2.0, total_mass=160.0,
)  # fmt: skip
#: A light tether: a 5 kg parcel on at most 3 kg of chain, a band of 3:1.
TETHER = DesignSpec(
    band=(3.0, 9.0), payload=5.0, links=(1, 20), mass_bounds=(0.05, 2.5),
    length_bounds=(0.05, 1.0), total_length=1.5, total_mass=8.0,
)  # fmt: skip
#: The crane's chain found by scipy's differential_evolution per number of links and an
#: SLSQP polish (benchmarks/bench_design.py, about two minutes), values rounded.
DE_CRANE = Chain(
    [0.5, 0.5, 0.5, 3.3354, 15.0, 15.0, 0.5, 0.5, 0.5],
    [0.05, 0.6, 0.2335, 0.05, 0.05, 0.05, 0.05, 0.6, 0.3165], payload=100.0,
)  # fmt: skip


def _fine_worst(spec: DesignSpec, chain: Chain, points: int = 8001) -> float:
    return fine_worst(spec, chain, points)[0]


def _single(spec: DesignSpec) -> float:
    """The single pendulum of the hook height (its level does not depend on its mass)."""
    return _fine_worst(spec, Chain([1.0], [spec.total_length], payload=spec.payload))


def _holds(spec: DesignSpec, chain: Chain) -> None:
    check_within_spec(spec, chain, spec.guard_band)


@pytest.mark.parametrize("form", ["graded", "periodic"])
@pytest.mark.parametrize("catalogue", [None, (0.5, 1.0, 2.0, 4.0)])
def test_kernel_scores_are_the_exact_undamped_worst_level(form: str, catalogue) -> None:  # type: ignore[no-untyped-def]
    """Random genotypes decode into chains within every bound and total, and each score is
    the worst undamped level of the exact FRF on a fine grid that includes the band's
    edges (mode-free: the maximum is at an edge, PHYSICS.md), or infeasible exactly when
    Sturm counts of the Chain put a mode inside the band widened by the margin."""
    spec = DesignSpec(
        band=(3.0, 8.0), payload=20.0, links=(5, 5), mass_bounds=(0.3, 6.0),
        length_bounds=(0.05, 0.8), total_length=2.0, total_mass=32.0, margin=0.05,
        form=form, cell=2, catalogue=catalogue,
    )  # fmt: skip
    g = genotype(spec, 5)
    U = np.random.default_rng(3).random((4000, g.dim))
    scores = g.score(U)
    M, L = g.chains(U)
    rows = list(range(60)) + list(np.flatnonzero(scores < INFEASIBLE)[:8])
    feasible = 0
    for i in rows:
        ch = Chain(M[i], L[i], payload=spec.payload)
        lo, hi = spec.guard_band
        inside = ch.sturm_count(hi, unit="hz") - ch.sturm_count(lo, unit="hz")
        if form == "periodic":
            assert np.array_equal(M[i][2:], M[i][:-2]) and np.array_equal(L[i][2:], L[i][:-2])
        if catalogue is not None:
            assert set(M[i].tolist()) <= set(catalogue)
        assert np.all(M[i] >= 0.3 - 1e-12) and np.all(M[i] <= 6.0 + 1e-12)
        assert np.all(L[i] >= 0.05 - 1e-12) and np.all(L[i] <= 0.8 + 1e-12)
        assert M[i].sum() + spec.payload <= 32.0 + 1e-9
        # the lengths use the fill of the hook height (the bounds allow it here)
        fill = min(1.0, 0.5 + 0.6 * U[i, -1])
        assert L[i].sum() == pytest.approx(2.0 * fill, rel=1e-8)
        if inside:
            assert scores[i] == INFEASIBLE + 10 * inside
        else:
            feasible += 1
            assert scores[i] == pytest.approx(_fine_worst(spec, ch, 2001), abs=1e-7)
    assert feasible >= 8  # the comparison with the FRF was exercised


def test_population_search_is_reproducible_and_improves_on_its_screen() -> None:
    g = genotype(CRANE, 6)
    a = evolve(g, np.random.default_rng(1), 4000)
    b = evolve(g, np.random.default_rng(1), 4000)
    assert np.array_equal(a.U, b.U) and np.array_equal(a.scores, b.scores)
    assert a.evaluations <= 4000 and a.generations > 0
    screen_only = evolve(g, np.random.default_rng(1), 1)  # the Sobol screen alone
    assert a.best <= screen_only.best
    assert list(a.scores) == sorted(a.scores)


def test_stages_one_by_one_give_the_design() -> None:
    spec = DesignSpec(
        band=(3.0, 8.0), payload=20.0, links=(2, 4), mass_bounds=(0.3, 10.0),
        length_bounds=(0.05, 1.0), total_length=2.0, total_mass=40.0,
        damping={"joints": 0.03, "drag": 5e-4},
    )  # fmt: skip
    grid = stages.screen(spec)
    pops = stages.global_search(spec, np.random.default_rng(0), evaluations=6000)
    assert [p.geno.n for p in pops] == feasible_counts(spec) == [2, 3, 4]
    starts = stages.polish_starts(pops, 3)
    assert 1 <= len(starts) <= 3 and starts == sorted(starts, key=lambda t: t[0])
    polished, _ = stages.polish(spec, [(n, m, ell) for _, n, m, ell in starts], [])
    scored = stages.verify(spec, polished)
    assert scored and [t[0] for t in scored] == sorted(t[0] for t in scored)
    d = design(spec, evaluations=6000, starts=3)
    assert d.worst_db <= scored[0][0] + 1e-9  # the design also has the grid's candidates
    periodic, uniform, single = stages.compare(spec, d.chain, grid)
    assert single.worst_db == pytest.approx(d.single.worst_db)
    assert d.search is not None and d.search.link_counts == (2, 3, 4)
    assert d.search.evaluations <= 6000 and d.search.polished == 3


@pytest.mark.parametrize("spec", [CRANE, TETHER], ids=["crane", "tether"])
def test_global_design_beats_the_single_pendulum_by_8_db(spec: DesignSpec) -> None:
    """Issue 21's requirement: on the crane (and a tether like the issue's) the default
    design beats the single pendulum of the same hook height by at least 8 dB, its level
    confirmed on an independent linear grid of the exact FRF (undamped: the maximum is at
    a band edge, which that grid contains, hence the tight 0.02 dB)."""
    d = design(spec, seed=0)
    _holds(spec, d.chain)
    fine = _fine_worst(spec, d.chain)
    assert fine == pytest.approx(d.worst_db, abs=0.02)
    assert _single(spec) - fine >= 8.0
    assert d.beats_single and d.over_single_db >= 8.0
    assert d.search is not None and d.search.link_counts == tuple(range(1, 21))


def test_crane_design_is_as_good_as_an_outside_search() -> None:
    """Within 0.3 dB (issue 21's target) of the chain scipy's differential evolution finds
    in minutes, both evaluated here by the exact FRF on the same fine grid."""
    d = design(CRANE, seed=0)
    _holds(CRANE, DE_CRANE)
    assert _fine_worst(CRANE, d.chain) <= _fine_worst(CRANE, DE_CRANE) + 0.3


def test_no_chain_better_than_a_single_pendulum_is_said_first() -> None:
    """With one link the best chain is a single pendulum: it cannot beat itself, and the
    summary says so in its first line instead of presenting it as a design."""
    spec = DesignSpec(
        band=(3.0, 8.0), payload=20.0, links=(1, 1), mass_bounds=(0.3, 10.0),
        length_bounds=(0.05, 2.0), total_length=2.0, total_mass=40.0,
    )  # fmt: skip
    d = design(spec)
    assert not d.beats_single
    assert d.summary()[0].startswith("NO BETTER THAN A SINGLE PENDULUM")
    assert repr(d).startswith("NOT BETTER THAN A SINGLE PENDULUM")
    assert "band 3-8 Hz" in d.summary()[1]  # the unit as printed


def test_bad_search_arguments_name_the_parameter() -> None:
    spec = DesignSpec(
        band=(3.0, 8.0), payload=20.0, links=(2, 2), mass_bounds=(0.3, 10.0),
        length_bounds=(0.05, 1.0), total_length=2.0,
    )  # fmt: skip
    with pytest.raises(ParameterError, match="^search "):
        design(spec, search="everywhere")
    with pytest.raises(ParameterError, match="^budget "):
        design(spec, budget=-1.0)
    with pytest.raises(ParameterError, match="^evaluations "):
        design(spec, evaluations=0)


def test_resolution_rounds_the_design_and_verifies_the_rounded_chain() -> None:
    """Masses to 1 g, lengths to 1 mm: the design's parts are multiples of the steps,
    within every bound and total, and its level is the rounded chain's own (independent
    grid); rounding 1 g and 1 mm moves the level by little (the unrounded one is kept)."""
    spec = DesignSpec(
        band=(3.0, 8.0), payload=20.0, links=(3, 4), mass_bounds=(0.3, 10.0),
        length_bounds=(0.05, 1.0), total_length=2.0, total_mass=40.0,
        damping={"joints": 0.03, "drag": 5e-4}, resolution=(0.001, 0.001),
    )  # fmt: skip
    d = design(spec, evaluations=20000)
    c = d.chain
    for x, step in ((c.masses, 1e-3), (c.lengths, 1e-3)):
        np.testing.assert_allclose(x / step, np.round(x / step), rtol=0, atol=1e-6)
    _holds(spec, c)
    assert _fine_worst(spec, c) == pytest.approx(d.worst_db, abs=0.1)
    assert d.unrounded_db is not None and abs(d.worst_db - d.unrounded_db) < 1.0
    assert any(line.startswith("rounded to 1 g and 1 mm") for line in d.summary())


def test_bad_resolution_names_the_field() -> None:
    base = dict(
        band=(3.0, 8.0), payload=20.0, links=(3, 4), mass_bounds=(0.31, 0.35),
        length_bounds=(0.05, 1.0), total_length=2.0,
    )  # fmt: skip
    with pytest.raises(ParameterError, match=r"^resolution\[0\] must be a step with a multiple"):
        DesignSpec(**base, resolution=(0.1, 0.001))  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"^resolution\[1\] must be"):
        DesignSpec(**base, resolution=(0.001, -1.0))  # type: ignore[arg-type]


def test_a_graded_chain_lists_each_gap_once() -> None:
    """A graded chain (one cell of 8 links) has several lattice gaps between the same two
    natural frequencies; the tolerance analysis lists each gap of the chain once, its edges
    two consecutive natural frequencies (the chain's own modes, independently)."""
    c = Chain(
        [0.2003, 3.5289, 7.9997, 1.3532, 2.2763, 7.9985, 0.2013, 0.2005],
        [0.05, 0.5566, 0.05, 0.05, 0.6207, 0.05, 0.05, 0.5727], payload=20.0,
    )  # fmt: skip
    from pendula import tolerance_analysis
    from pendula.lattice.maps import finite_gaps

    assert len(set(finite_gaps(c).edges)) < len(finite_gaps(c).edges)  # the duplicates exist
    res = tolerance_analysis(c, 0.01, 0.01, samples=20, band=(3.0, 8.0), unit="hz", seed=0)
    gaps = [tuple(g) for g in res.nominal_gaps]
    assert len(gaps) == len(set(gaps)) >= 2
    f = c.modes().hz
    for lo, hi in gaps:
        i = int(np.argmin(np.abs(f - lo)))
        assert f[i] == pytest.approx(lo, rel=1e-9) and f[i + 1] == pytest.approx(hi, rel=1e-9)


def test_a_reference_chain_with_a_mode_in_the_band_reads_mode_in_band() -> None:
    """Undamped, a chain with a natural frequency inside the band has no finite worst level:
    the comparison says "mode in band" (counted by the Chain's own Sturm counts), not the
    grid's value; a mode-free chain gives its level."""
    spec = DesignSpec(
        band=(3.0, 8.0), payload=20.0, links=(1, 6), mass_bounds=(0.2, 10.0),
        length_bounds=(0.05, 2.0), total_length=2.0,
    )  # fmt: skip
    uni = Chain.uniform(5, mass=4.0, length=0.4, payload=20.0)
    single = Chain([4.0], [2.0], payload=20.0)
    inside = uni.sturm_count(8.0, unit="hz") - uni.sturm_count(3.0, unit="hz")
    assert inside > 0 and single.sturm_count(8.0, unit="hz") == single.sturm_count(3.0, unit="hz")
    cu = stages._compare(spec, uni, "uniform")
    cs = stages._compare(spec, single, "single")
    assert cu.modes_in_band == inside and cu.level_text().startswith("mode in band")
    assert cs.modes_in_band == 0 and cs.level_text() == f"{cs.worst_db:.2f} dB"
    assert "no mode in the band" in cu.adds_text(-50.0)


def test_length_catalogue_decodes_onto_it_within_the_hook_height() -> None:
    """With a length catalogue every decoded length is one of its entries and the chain is
    never longer than the hook height (the longest steps down the catalogue); the scores are
    still the exact worst level (fine-grid FRF) or infeasible by Sturm counts."""
    lcat = (0.1, 0.2, 0.35, 0.6)
    spec = DesignSpec(
        band=(3.0, 8.0), payload=20.0, links=(4, 4), mass_bounds=(0.3, 6.0),
        length_bounds=(0.05, 0.8), total_length=1.2, total_mass=32.0, length_catalogue=lcat,
    )  # fmt: skip
    g = genotype(spec, 4)
    U = np.random.default_rng(5).random((3000, g.dim))
    scores = g.score(U)
    M, L = g.chains(U)
    assert np.all(np.isin(L, lcat))
    assert np.all(L.sum(axis=1) <= 1.2 * (1 + 1e-12))
    ok = np.flatnonzero(scores < INFEASIBLE)[:6]
    assert ok.size
    for i in ok:
        ch = Chain(M[i], L[i], payload=spec.payload)
        assert scores[i] == pytest.approx(_fine_worst(spec, ch, 2001), abs=1e-7)


def test_both_catalogues_find_the_exhaustive_optimum() -> None:
    """Masses and lengths both from catalogues: the problem is finite, so every chain of 2-3
    links is enumerated (undamped, mode-free: the worst level over the band is at one of its
    edges, PHYSICS.md; Sturm counts for the modes inside) and the design must be that
    optimum: never better (it is within the same constraints) and not worse than 0.01 dB
    (the fine verification grid refines the maximum at the edges)."""
    import itertools

    mcat, lcat = (0.5, 2.0, 6.0), (0.15, 0.3, 0.6)
    spec = DesignSpec(
        band=(3.0, 8.0), payload=20.0, links=(2, 3), mass_bounds=(0.3, 6.0),
        length_bounds=(0.1, 0.8), total_length=1.2, total_mass=30.0, catalogue=mcat,
        length_catalogue=lcat,
    )  # fmt: skip
    lo, hi = spec.band
    best = np.inf
    for n in (2, 3):
        for m in itertools.product(mcat, repeat=n):
            if sum(m) + spec.payload > 30.0 * (1 + 1e-12):
                continue
            for ell in itertools.product(lcat, repeat=n):
                if sum(ell) > 1.2 * (1 + 1e-12):
                    continue
                ch = Chain(list(m), list(ell), payload=spec.payload)
                if ch.sturm_count(hi, unit="hz") != ch.sturm_count(lo, unit="hz"):
                    continue
                r = ch.frequency_response([lo, hi], unit="hz", output="acceleration",
                                          masses="payload")  # fmt: skip
                best = min(best, float(np.max(r.db[:, 0])))
    d = design(spec)
    assert set(d.chain.masses.tolist()) <= set(mcat)
    assert set(d.chain.lengths.tolist()) <= set(lcat)
    assert best - 1e-9 <= d.worst_db <= best + 0.01
