"""Sweeps without a cluster: the spec, the metrics against a serial loop over Chain objects,
the store (resume, refusal of another spec). The Dask runs are in test_sweep_dask.py."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pendula import Chain, ParameterError, finite_gaps
from pendula.sweep import (
    SweepSpec,
    SweepSpecError,
    SweepStoreError,
    load_sweep,
    open_sweep,
    run_sweep,
)
from pendula.sweep.store import LOG_NAME, block_shape, read_log

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
N = 12
BAND = (1.6, 2.4)


def grid_spec(**over):
    d = {
        "base": {"ratios": {"n": N, "mu": 0.25, "rho": 1e3}},
        "vary": {
            "mu": {"start": 0.1, "stop": 1.0, "num": 7},
            "rho": {"start": 10.0, "stop": 1e4, "num": 4, "log": True},
        },  # fmt: skip
        "metrics": {
            "names": ["gap_lower", "gap_upper", "band_level_db", "lowest_mode"],
            "band": list(BAND),
            "unit": "Omega",
        },  # fmt: skip
    }
    d.update(over)
    return SweepSpec.from_dict(d)


def disorder_spec():
    return grid_spec(
        vary={"mu": [0.25, 0.5], "rho": [100.0, 1e3], "seed": [0, 1, 2]},
        disorder={"mass_tol": 0.05, "length_tol": 0.02},
    )


# ---------------------------------------------------------------------- serial reference
def serial_chain(mu, rho, seed=None, mass_tol=0.0, length_tol=0.0):
    nominal = Chain.from_ratios(N, mu=mu, rho=rho)
    if seed is None:
        return nominal, nominal
    rng = np.random.default_rng(seed)
    xm = rng.uniform(-1, 1, N)
    xl = rng.uniform(-1, 1, N)
    c = Chain(nominal.masses * (1 + mass_tol * xm), nominal.lengths * (1 + length_tol * xl),
              payload=nominal.payload)  # fmt: skip
    return c, nominal


def serial_metrics(chain, nominal, disordered):
    """The metrics from the Chain API: band_gaps, a dense frequency response over the band
    and compute_modes (not the sweep's kernels)."""
    w0 = nominal.omega0
    if not disordered:
        gaps = chain.band_gaps().Omega
        lo, hi = gaps[0] if gaps else (np.nan, np.nan)
    else:
        edges = [e for e in finite_gaps(nominal).edges if np.all(np.isfinite(e))]
        lo = hi = np.nan
        if edges:
            a, b = edges[0]
            ia = nominal.sturm_count(a * (1 + 1e-9)) - 1
            ib = nominal.sturm_count(b * (1 - 1e-9))
            om = chain.modes().omega
            lo, hi = om[ia] / w0, om[ib] / w0
    f = np.linspace(BAND[0], BAND[1], 401)
    frf = chain.frequency_response(f * w0, unit="rad/s", output="acceleration")
    inside = chain.sturm_count(BAND[1] * w0) - chain.sturm_count(BAND[0] * w0)
    level = np.inf if inside else float(np.max(frf.db))
    lowest = chain.modes(k=1).omega[0] / w0
    return {"gap_lower": lo, "gap_upper": hi, "band_level_db": level, "lowest_mode": lowest}


def check_against_serial(ds, spec):
    dis = spec.disorder or {}
    for point in np.ndindex(*spec.shape):
        p = spec.params_at(point)
        c, nom = serial_chain(p["mu"], p["rho"], p.get("seed"), dis.get("mass_tol", 0.0),
                              dis.get("length_tol", 0.0))  # fmt: skip
        ref = serial_metrics(c, nom, bool(dis))
        got = {k: float(ds[k].values[point]) for k in ref}
        for k in ("gap_lower", "gap_upper"):
            if np.isnan(ref[k]):
                assert np.isnan(got[k]), (k, p)
            else:
                assert got[k] == pytest.approx(ref[k], rel=1e-12), (k, p)
        assert got["lowest_mode"] == pytest.approx(ref["lowest_mode"], rel=1e-12), p
        if np.isinf(ref["band_level_db"]):
            assert got["band_level_db"] == np.inf, p
        else:  # the grid never exceeds the ends (convexity) and holds them
            assert got["band_level_db"] == pytest.approx(ref["band_level_db"], abs=1e-9), p


@pytest.fixture(scope="module")
def inline_store(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "grid.zarr"
    run_sweep(grid_spec(), out, scheduler="inline", chunk_size=5, log=None)
    return out


def test_grid_sweep_equals_a_serial_loop_over_chains(inline_store):
    spec = grid_spec()
    ds = open_sweep(inline_store).load()
    assert ds.sizes == {"mu": 7, "rho": 4}
    np.testing.assert_array_equal(ds.mu.values, np.linspace(0.1, 1.0, 7))
    np.testing.assert_array_equal(ds.rho.values, np.geomspace(10.0, 1e4, 4))
    assert ds.gap_upper.attrs["units"] == "Omega" and ds.band_level_db.attrs["units"] == "dB"
    check_against_serial(ds, spec)
    # independent closed forms: the large-payload gap sqrt(2) .. sqrt(2 / mu); mu = 1 none
    np.testing.assert_allclose(ds.gap_upper.values[:-1, 0], np.sqrt(2 / ds.mu.values[:-1]),
                               rtol=1e-12)  # fmt: skip
    assert np.all(np.isnan(ds.gap_upper.values[-1]))
    # a mode inside the band somewhere and a finite level elsewhere: both cases seen
    assert np.isinf(ds.band_level_db.values).any() and np.isfinite(ds.band_level_db.values).any()


def test_disordered_sweep_equals_a_serial_loop(tmp_path):
    spec = disorder_spec()
    out = tmp_path / "d.zarr"
    run_sweep(spec, out, scheduler="inline", chunk_size=4, log=None)
    ds = open_sweep(out).load()
    assert ds.sizes == {"mu": 2, "rho": 2, "seed": 3}
    check_against_serial(ds, spec)
    # realisations differ; the same seed perturbs every (mu, rho) by the same xi
    low = ds.lowest_mode.values
    assert np.all(np.ptp(low, axis=2) > 0)


def test_sobol_samples(tmp_path):
    from scipy.stats import qmc

    spec = grid_spec(vary={"mu": {"sobol": 16, "low": 0.1, "high": 0.9},
                           "rho": {"sobol": 16, "low": 10.0, "high": 1e4, "log": True}},
                     seed=7)  # fmt: skip
    assert spec.dims == ("sample",) and spec.sampled == ("mu", "rho")
    u = qmc.Sobol(2, scramble=True, rng=np.random.default_rng(7)).random(16)
    out = tmp_path / "s.zarr"
    run_sweep(spec, out, scheduler="inline", chunk_size=6, log=None)
    ds = open_sweep(out).load()
    np.testing.assert_allclose(ds.mu.values, 0.1 + 0.8 * u[:, 0], rtol=1e-15)
    np.testing.assert_allclose(ds.rho.values, 10.0 * 1e3 ** u[:, 1], rtol=1e-13)
    for i in range(16):
        c = Chain.from_ratios(N, mu=float(ds.mu[i]), rho=float(ds.rho[i]))
        assert float(ds.gap_upper[i]) == pytest.approx(c.band_gaps().Omega[0][1], rel=1e-12)
    from pendula.plotting.sweep import plot_sweep

    fig = plot_sweep(ds, "mu", "rho", "gap_upper")  # sampled: coloured points
    (points,) = fig.axes[0].collections
    np.testing.assert_array_equal(points.get_array(), ds.gap_upper.values)
    assert fig.axes[0].get_yscale() == "linear"  # samples are not a geometric grid


def test_user_metric_and_other_units(tmp_path):
    from pendula.sweep.metrics import register_metric

    @register_metric("payload_over_total", unit="1", replace=True)
    def ratio(chain, ctx):
        return chain.payload / chain.total_mass

    spec = SweepSpec(
        base={"pattern": {"n": 6, "masses": [1.0, 0.5], "lengths": [0.2]}},
        vary={"payload": [1.0, 10.0, 100.0]},
        metrics={"names": ["payload_over_total", "lowest_mode"], "unit": "hz"},
    )
    out = tmp_path / "u.zarr"
    run_sweep(spec, out, scheduler="inline", log=None)
    ds = open_sweep(out).load()
    assert ds.payload_over_total.attrs["units"] == "1" and ds.lowest_mode.attrs["units"] == "hz"
    for i, pay in enumerate([1.0, 10.0, 100.0]):
        c = Chain.periodic(6, [1.0, 0.5], [0.2], payload=pay)
        assert float(ds.payload_over_total[i]) == pay / (4.5 + pay)
        assert float(ds.lowest_mode[i]) == pytest.approx(c.modes(k=1).hz[0], rel=1e-12)


def test_resume_computes_only_the_missing_chunks_and_equals_one_run(tmp_path, inline_store,
                                                                    monkeypatch):  # fmt: skip
    import pendula.sweep.store as store_mod

    monkeypatch.setattr(store_mod, "COMMIT_EVERY", 0.0)  # log each chunk as it is written
    spec = grid_spec()
    out = tmp_path / "r.zarr"

    def stop(done, total):
        if done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, out, scheduler="inline", chunk_size=5, progress=stop, log=None)
    first = {e["chunk"] for e in read_log(out)}
    assert len(first) == 3
    r = run_sweep(spec, out, scheduler="inline", log=None)  # the store keeps its chunks
    assert (r.skipped, r.computed, r.chunks) == (3, 4, 7)
    log = [e["chunk"] for e in read_log(out)]
    assert sorted(log) == list(range(7)) and len(set(log)) == len(log)
    a, b = open_sweep(out).load(), open_sweep(inline_store).load()
    for v in spec.metric_names:
        assert a[v].values.tobytes() == b[v].values.tobytes()
    assert a.attrs == b.attrs
    assert run_sweep(spec, out, scheduler="inline", log=None).computed == 0


def test_a_store_of_another_spec_is_refused(tmp_path, inline_store):
    other = grid_spec(vary={"mu": [0.3, 0.5], "rho": [10.0]})
    with pytest.raises(SweepStoreError, match="another sweep"):
        run_sweep(other, inline_store, scheduler="inline", log=None)
    with pytest.raises(ParameterError, match="chunk_size"):
        run_sweep(grid_spec(), inline_store, scheduler="inline", chunk_size=9, log=None)
    # a different metric band is another spec too
    with pytest.raises(SweepStoreError):
        run_sweep(grid_spec(metrics={"names": ["band_level_db"], "band": [1.0, 2.0]}),
                  inline_store, scheduler="inline", log=None)  # fmt: skip
    copy = tmp_path / "copy.zarr"
    run_sweep(grid_spec(), copy, scheduler="inline", chunk_size=5, log=None)
    r = run_sweep(other, copy, scheduler="inline", overwrite=True, log=None)
    assert r.computed == r.chunks and open_sweep(copy).sizes == {"mu": 2, "rho": 1}
    # never removes what is not a sweep store
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "thesis.tex").write_text("keep")
    for ow in (False, True):
        with pytest.raises(SweepStoreError, match="not a pendula sweep store"):
            run_sweep(other, folder, scheduler="inline", overwrite=ow, log=None)
    assert (folder / "thesis.tex").read_text() == "keep"


def test_spec_hash_depends_on_what_fixes_the_results():
    a = grid_spec()
    assert a.hash == grid_spec().hash
    assert a.hash == grid_spec(name="renamed").hash
    assert a.hash != grid_spec(vary={"mu": {"start": 0.1, "stop": 1.0, "num": 8},
                                     "rho": [10.0]}).hash  # fmt: skip
    assert a.hash != grid_spec(base={"ratios": {"n": N + 1, "rho": 1e3}}).hash


BAD = [
    ({"vary": {"mu": [0.5, -1.0]}}, "vary.mu[1]"),
    ({"vary": {"mu": ["a"]}}, "vary.mu[0]"),
    ({"vary": {"mu": {"start": 0.1, "stop": 1, "num": 0}}}, "vary.mu.num"),
    ({"vary": {"mu": {"start": 0.1, "stop": 1, "num": 3, "step": 1}}}, "vary.mu.step"),
    ({"vary": {"rho": {"start": 0.0, "stop": 1, "num": 3, "log": True}}}, "vary.rho"),
    ({"vary": {"mu": {"sobol": 10, "low": 0.1, "high": 1.0}}}, "vary.mu.sobol"),
    (
        {
            "vary": {
                "mu": {"sobol": 8, "low": 0.1, "high": 1.0},
                "rho": {"random": 8, "low": 1.0, "high": 2.0},
            }
        },
        "vary.mu",
    ),  # fmt: skip
    ({"vary": {"payload": [1.0]}}, "vary.payload"),
    ({"vary": {"n": [10, 12.5]}}, "vary.n[1]"),
    ({"vary": {"mu": [0.5, 0.5]}}, "vary.mu"),
    ({"vary": {"mu": []}}, "vary.mu"),
    ({"vary": {}}, "vary"),
    ({"vary": {"seed": [0, 1]}}, "disorder"),
    ({"vary": {"mu": [0.5]}, "disorder": {"mass_tol": 0.1}}, "vary.seed"),
    ({"vary": {"seed": [0]}, "disorder": {"mass_tol": 1.5}}, "disorder.mass_tol"),
    ({"vary": {"seed": [0]}, "disorder": {"distribution": "cauchy"}}, "disorder.distribution"),
    ({"metrics": {"names": ["gap_width"]}}, "metrics.names[0]"),
    ({"metrics": {"names": ["band_level_db"]}}, "metrics.band"),
    ({"metrics": {"names": ["lowest_mode"], "band": [2.0, 1.0]}}, "metrics.band"),
    ({"metrics": {"names": ["lowest_mode"], "unit": "rpm"}}, "metrics.unit"),
    ({"metrics": {"names": []}}, "metrics.names"),
    ({"metrics": {"names": ["lowest_mode"], "colour": "red"}}, "metrics.colour"),
    ({"base": {"ratios": {"n": 0}}}, "base"),
    ({"base": {"ratios": {"n": 10}, "pattern": {"n": 4}}}, "base"),
    ({"seed": 1.5}, "seed"),
    ({"seed": -1}, "seed"),
    ({"seed": float("nan")}, "seed"),
    ({"seed": "x"}, "seed"),
    # rigid-body links would be swept as their point-mass twin: refused
    ({"base": {"ratios": {"n": 10, "rho": 1e3}, "link_masses": 0.1}}, "link_masses"),
    ({"base": {"pattern": {"n": 4, "bob_inertias": [1e-4, 0.0]}}}, "bob_inertias"),
    ({"vary": {"link_inertias": [0.0, 1e-3]}}, "link_inertias"),
]


@pytest.mark.parametrize(("change", "field"), BAD, ids=[f for _, f in BAD])
def test_bad_spec_values_name_the_field(change, field):
    with pytest.raises(ParameterError) as info:
        grid_spec(**change)
    assert info.value.name == field
    assert str(info.value).startswith(field)


def test_sweep_file_and_errors_naming_the_file(tmp_path):
    spec = load_sweep(EXAMPLES / "gap_sweep.toml")
    assert spec.metric_names == ("gap_lower", "gap_upper", "band_level_db", "lowest_mode")
    bad = tmp_path / "bad.toml"
    bad.write_text('[base]\nratios = { n = 10 }\n[vary]\nmu = [0.1, "x"]\n'
                   '[metrics]\nnames = ["gap_upper"]\n')  # fmt: skip
    with pytest.raises(SweepSpecError, match=r"bad.toml: vary.mu\[1\] must be a finite number"):
        load_sweep(bad)
    bad.write_text("[base]\nratios = { n = 10 }\n[vary]\nmu = [0.1]\n[metric]\nnames = []\n")
    with pytest.raises(SweepSpecError, match="bad.toml: metric"):
        load_sweep(bad)


def test_block_shape_covers_the_grid_once():
    for shape, size in [((96, 40, 4), 512), ((7, 4), 5), ((3,), 100), ((5, 5, 5), 1)]:
        b = block_shape(shape, size)
        assert int(np.prod(b)) <= max(size, 1)
        from pendula.sweep.store import Blocks

        blocks = Blocks(shape, b)
        seen = np.zeros(shape, int)
        for c in range(blocks.count):
            seen[blocks.slices(c)] += 1
        assert np.all(seen == 1)


def test_store_records_the_spec(inline_store):
    ds = open_sweep(inline_store)
    assert ds.attrs["pendula_sweep_hash"] == grid_spec().hash
    assert SweepSpec.from_dict(json.loads(ds.attrs["pendula_sweep_spec"])).hash == grid_spec().hash
    assert (inline_store / LOG_NAME).is_file()


def test_cli_plot_and_errors(tmp_path, inline_store):
    from typer.testing import CliRunner

    from pendula.cli.app import _register, app

    _register()
    runner = CliRunner()
    png = tmp_path / "map.png"
    args = ["sweep", "plot", str(inline_store), "--x", "mu", "--y", "rho", "--var", "gap_upper"]
    r = runner.invoke(app, [*args, "--png", str(png)])
    assert r.exit_code == 0, r.output
    assert png.stat().st_size > 0
    # one dimension: the metric against it (the other reduced), the values as stored
    import xarray as xr

    line = tmp_path / "line.png"
    r = runner.invoke(app, [*args[:5], "--var", "gap_upper", "--reduce", "max",
                            "--png", str(line)])  # fmt: skip
    assert r.exit_code == 0, r.output
    ds = xr.open_zarr(inline_store)
    from pendula.plotting.sweep import plot_sweep

    fig = plot_sweep(ds, "mu", None, "gap_upper", reduce="max")
    (curve,) = fig.axes[0].lines[:1]
    expect = ds["gap_upper"].max(dim=[d for d in ds["gap_upper"].dims if d != "mu"])
    keep = np.isfinite(expect.values)
    np.testing.assert_array_equal(curve.get_ydata(), expect.values[keep])
    r = runner.invoke(app, [*args[:-1], "gap_width", "--png", str(tmp_path / "x.png")])
    assert r.exit_code == 2 and "--var must be one of" in r.output
    bad = tmp_path / "bad.toml"
    bad.write_text('[base]\nratios = { n = 10 }\n[vary]\nmu = [0.1, -2.0]\n'
                   '[metrics]\nnames = ["gap_upper"]\n')  # fmt: skip
    for cmd in (["sweep"], ["sweep", "run"]):  # the spelling and the subcommand
        r = runner.invoke(app, [*cmd, str(bad), "--out", str(tmp_path / "o.zarr")])
        assert r.exit_code == 2, r.output
        assert "pendula: error:" in r.output and "vary.mu[1] must be > 0" in r.output
    assert not (tmp_path / "o.zarr").exists()
    r = runner.invoke(app, ["sweep", str(EXAMPLES / "gap_sweep.toml"), "--out",
                            str(inline_store)])  # fmt: skip
    assert r.exit_code == 2 and "holds another sweep" in r.output
