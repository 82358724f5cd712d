"""Robust design: the percentile of the worst level over fixed perturbations, checked by an
independent tolerance analysis (compiled kernels or a loop over the exact FRF) on the same
samples (common random numbers)."""

from __future__ import annotations

import numpy as np
import pytest

from pendula import Chain, DesignSpec, ParameterError, tolerance_analysis
from pendula.design.optimize import design
from pendula.design.robust import Robustness, percentile_db

# the gantry crane of examples/gantry_design.toml with drag only and no margin: its nominal
# design puts a mode just above the band, where light damping lets it ring once the parts'
# tolerances move it in
SPEC = dict(
    band=(3.0, 8.0), payload=20.0, links=(4, 10), mass_bounds=(0.2, 8.0),
    length_bounds=(0.05, 0.8), total_length=2.0, total_mass=50.0,
    damping={"drag": 5e-4, "payload_drag": 0.012},
)  # fmt: skip
ROBUST = Robustness(mass_tol=0.02, length_tol=0.01, percentile=90, samples=64, seed=0)


@pytest.fixture(scope="module")
def pair() -> tuple:  # type: ignore[type-arg]
    spec = DesignSpec(**SPEC)
    return spec, design(spec), design(spec, robust=ROBUST)


def _pct(spec: DesignSpec, chain: Chain) -> tuple[float, np.ndarray]:
    """The 90th percentile by tolerance_analysis (compiled kernels, drag)."""
    t = tolerance_analysis(
        chain, ROBUST.mass_tol, ROBUST.length_tol, samples=ROBUST.samples, band=spec.band,
        unit=spec.unit, seed=ROBUST.seed, damping=spec.damping_for(chain.n), points=801,
    )  # fmt: skip
    return float(np.quantile(t.worst_db, 0.9, method="inverted_cdf")), t.masses


def test_robust_percentile_no_worse_than_the_nominal_design(pair) -> None:  # type: ignore[no-untyped-def]
    spec, nominal, robust = pair
    p_rob, masses = _pct(spec, robust.chain)
    p_nom, _ = _pct(spec, nominal.chain)
    assert p_rob <= p_nom + 0.05
    # the optimiser's own numbers agree with the independent analysis on the same samples
    assert robust.percentile_db == pytest.approx(p_rob, abs=0.05)
    # the nominal design's percentile, as the robust run reports it, is the same quantity on
    # the same grid and samples as percentile_db of the nominal chain: equal to round-off (the
    # independent 801-point analysis above resolves a ringing mode's peak differently, so it
    # is compared only through the robust design's advantage, not to a tolerance)
    assert robust.nominal_percentile_db == pytest.approx(
        percentile_db(spec, ROBUST, nominal.chain), rel=1e-12, abs=1e-9
    )
    assert p_rob < p_nom
    m, _ = ROBUST.perturb(robust.chain.masses, robust.chain.lengths)
    np.testing.assert_array_equal(m, masses)
    assert percentile_db(spec, ROBUST, robust.chain) == robust.percentile_db
    # on fresh samples (another seed) the robust design keeps its advantage (measured
    # 22 dB on 1000 samples: -55.0 against -32.9 dB)
    fresh = Robustness(ROBUST.mass_tol, ROBUST.length_tol, 90, samples=500, seed=7)
    assert percentile_db(spec, fresh, robust.chain) < percentile_db(spec, fresh, nominal.chain) - 6
    # still a design of the spec: every constraint holds
    assert all(c.holds for c in robust.constraints)
    assert any("robust: 90th percentile" in line for line in robust.summary())


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"mass_tol": -0.1}, "mass_tol"),
        ({"mass_tol": 0.0, "length_tol": 0.0}, "mass_tol, length_tol"),
        ({"percentile": 30}, "percentile"),
        ({"samples": 2}, "samples"),
        ({"distribution": "cauchy"}, "distribution"),
    ],
)
def test_bad_robustness(kwargs: dict, name: str) -> None:  # type: ignore[type-arg]
    args = {"mass_tol": 0.02, "length_tol": 0.01} | kwargs
    with pytest.raises(ParameterError) as exc:
        Robustness(**args)
    assert str(exc.value).startswith(name + " ")


def test_a_spec_file_robust_table_is_the_robust_design(pair, tmp_path) -> None:  # type: ignore[no-untyped-def]
    spec, _, robust = pair
    text = "\n".join(
        f"{k} = {list(v) if isinstance(v, tuple) else v!r}".replace("'", '"')
        for k, v in SPEC.items() if k != "damping"
    )  # fmt: skip
    text += "\n[damping]\ndrag = 5e-4\npayload_drag = 0.012\n"
    text += "[robust]\nmass_tol = 0.02\nlength_tol = 0.01\npercentile = 90\nsamples = 64\n"
    p = tmp_path / "robust.toml"
    p.write_text(text)
    from_file = DesignSpec.from_file(p)
    assert from_file.robust == ROBUST
    d = design(from_file)
    assert d.robust == ROBUST
    np.testing.assert_array_equal(d.chain.masses, robust.chain.masses)
    np.testing.assert_array_equal(d.chain.lengths, robust.chain.lengths)
    assert d.percentile_db == robust.percentile_db
