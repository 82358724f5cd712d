"""The explorer's settings, views, shapes and files, without a browser.

Each view is checked against something the explorer does not compute itself: the diatomic
lattice's closed forms (gap edges, the largest attenuation per cell), dense matrices built
here from the model's definition (natural frequencies, the payload's response, damped
poles), the nonlinear model at small amplitude, and the files read back.
"""

from __future__ import annotations

import io
import zipfile

import numpy as np
import pytest
import scipy.linalg as sla

import pendula
from pendula import Chain, Damping, ParameterError
from pendula.explore import LIMITS, Settings, compute_views, gap_edges_text, parse_list
from pendula.explore import compute as compute_mod
from pendula.explore.export import chain_file, data_zip, figures_zip, frf_csv
from pendula.explore.motion import burst_animation, deflection
from pendula.explore.tables import gap_edges_html, summary_html


def dense(chain: Chain) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, K, f of the angle equations, from their definition (PHYSICS.md)."""
    ell, S = chain.lengths, chain.hanging_masses
    n = chain.n
    idx = np.maximum.outer(np.arange(n), np.arange(n))
    M = np.outer(ell, ell) * S[idx]
    return M, np.diag(chain.g * ell * S), ell * S


def dense_payload_ratio(chain: Chain, omega: float, C: np.ndarray | None = None) -> complex:
    """X_n'' / x'': (K + i w C - w^2 M) phi = -w^2 f X, u = cumsum(l phi), ratio 1 - u_n / X."""
    M, K, f = dense(chain)
    C = np.zeros_like(M) if C is None else C
    phi = np.linalg.solve(K + 1j * omega * C - omega**2 * M, -(omega**2) * f)
    return complex(1.0 - np.sum(chain.lengths * phi))


# ---------------------------------------------------------------------- settings
def test_ratio_settings_build_the_papers_chain():
    s = Settings(n=21, mu=0.3, kappa=0.7, log10_rho=2.5, mass=0.2, length=0.05)
    want = Chain.from_ratios(21, mu=0.3, kappa=0.7, rho=10**2.5, mass=0.2, length=0.05)
    assert s.chain() == want


def test_pattern_settings_repeat_the_cell_in_si_units():
    s = Settings(source="pattern", n=7, mass=2.0, length=0.5, cell_masses="1, 0.5 0.25",
                 cell_lengths="1,2", log10_rho=1.0)  # fmt: skip
    c = s.chain()
    assert c.masses.tolist() == [2.0, 1.0, 0.5, 2.0, 1.0, 0.5, 2.0]
    assert c.lengths.tolist() == [0.5, 1.0, 0.5, 1.0, 0.5, 1.0, 0.5]
    assert c.payload == pytest.approx(20.0)


def test_file_settings_use_the_loaded_chain():
    chain = Chain([1.0, 2.0, 3.0], [0.1, 0.2, 0.3], payload=5.0)
    assert Settings(source="file", file_chain=chain).chain() is chain
    with pytest.raises(ParameterError, match="chain file"):
        Settings(source="file").chain()


@pytest.mark.parametrize(
    ("changes", "name"),
    [
        ({"mu": -1.0}, "mu"),
        ({"mu": None}, "mu"),
        ({"kappa": 0.0}, "kappa"),
        ({"n": 0}, "n"),
        ({"n": None}, "n"),
        ({"log10_rho": 20.0}, "rho"),
        ({"length": -2.0}, "length"),
        ({"source": "pattern", "cell_masses": "1, abc"}, "cell masses"),
        ({"source": "pattern", "cell_lengths": ""}, "cell lengths"),
        ({"zeta": 0.02, "joints": 0.1}, "zeta"),
        ({"drag": -1.0}, "drag"),
        ({"band": (2.0, 1.0)}, "band high"),
        ({"band": (None, 1.0)}, "band low"),
        ({"threshold_db": 5.0}, "isolation threshold"),
        ({"unit": "rpm"}, "unit"),
        ({"source": "nowhere"}, "chain source"),
    ],
)
def test_bad_control_values_raise_the_librarys_message(changes, name):
    with pytest.raises(ParameterError) as err:
        compute_views(Settings(**changes))
    assert str(err.value).startswith(name)


def test_parse_list():
    assert parse_list("x", " 1,2  3.5 ") == [1.0, 2.0, 3.5]
    for bad in ("", "0", "nan", "inf", "1,-1", "one"):
        with pytest.raises(ParameterError, match="^x must be"):
            parse_list("x", bad)


# ---------------------------------------------------------------------- views
@pytest.mark.parametrize("mu", [0.1, 0.25, 0.5, 0.8])
def test_gaps_and_attenuation_follow_the_diatomic_closed_forms(mu):
    v = compute_views(Settings(n=30, mu=mu, log10_rho=3.0))
    # case II: gap sqrt(2) .. sqrt(2 / mu); with beta = pi + i alpha the dispersion gives
    # cosh^2(alpha / 2) = mu Omega^2 (2 (1 + 1/mu) - Omega^2) / 4, largest at
    # Omega^2 = 1 + 1/mu: alpha_max = 2 acosh((1 + mu) / (2 sqrt(mu)))
    assert np.array(v.gaps) == pytest.approx(np.array([[np.sqrt(2), np.sqrt(2 / mu)]]), rel=1e-12)
    alpha = 2 * np.arccosh((1 + mu) / (2 * np.sqrt(mu)))
    assert v.attenuation == pytest.approx([alpha], rel=2e-3)
    assert gap_edges_text(v) == f"{np.sqrt(2):.4f} - {np.sqrt(2 / mu):.4f}"


def test_length_ratio_gap_in_hz():
    kappa, ell = 0.2, 0.05
    v = compute_views(Settings(n=15, mu=1.0, kappa=kappa, length=ell, unit="hz", band=(5, 9)))
    w0 = np.sqrt(1e3 * 9.81 / ell)
    want = np.array([[np.sqrt(2), np.sqrt(2 / kappa)]]) * w0 / (2 * np.pi)
    assert np.array(v.gaps) == pytest.approx(want, rel=1e-12)
    assert v.frf.unit == "hz" and v.view[1] >= 9


def test_natural_frequencies_and_response_against_dense_matrices(case2):
    v = compute_views(Settings(n=15, mu=0.25, log10_rho=3.0))
    M, K, _ = dense(case2)
    w = np.sqrt(sla.eigh(K, M, eigvals_only=True))
    in_view = w[(w >= v.view[0] * case2.omega0) & (w <= v.view[1] * case2.omega0)]
    assert v.natural == pytest.approx(in_view / case2.omega0, rel=1e-9)
    assert v.mode_count == in_view.size == 15
    for k in (10, 200, 500):
        om = v.frf.frequencies[k] * case2.omega0
        got = v.frf.response[k, 0]
        assert got == pytest.approx(dense_payload_ratio(case2, om), rel=1e-7, abs=1e-12)
    # the band of interest (1.5 .. 2.5, inside the gap): no mode, its worst level
    f = v.frf.frequencies
    inside = f[(f >= 1.5) & (f <= 2.5)]
    worst = max(20 * np.log10(abs(dense_payload_ratio(case2, x * case2.omega0))) for x in inside)
    assert v.band_modes == 0 and v.band_worst_db == pytest.approx(worst, abs=1e-6)


def test_isolation_band_is_mode_free_and_inside_the_gap(case2):
    v = compute_views(Settings(n=15, mu=0.25, log10_rho=3.0, threshold_db=-60))
    M, K, _ = dense(case2)
    w = np.sqrt(sla.eigh(K, M, eigvals_only=True)) / case2.omega0
    assert len(v.isolation) == 1
    b = v.isolation[0]
    assert b.kind == "bragg" and b.worst_db <= -60
    # inside this finite chain's own gap (its dense poles 7 and 8), not the lattice's sqrt(2),
    # sqrt(8) (the upper edge lies 8.6e-3 beyond sqrt(8), which +-0.02 spanned at 0.43)
    assert w[7] < b.low < b.high < w[8]
    assert not np.any((w > b.low) & (w < b.high))


def test_damped_poles_against_the_dense_state_space():
    c = Chain.from_ratios(6, mu=0.5, rho=50.0)
    v = compute_views(Settings(n=6, mu=0.5, log10_rho=np.log10(50.0), joints=0.3))
    M, K, _ = dense(c)
    # joint dampers: R = 1/2 sum c (phi_i' - phi_{i-1}')^2 with phi_0' = 0
    C = 0.3 * (np.diag([2.0] * 5 + [1.0]) - np.eye(6, k=1) - np.eye(6, k=-1))
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    want = np.sort_complex(sla.eigvals(A))
    assert np.sort_complex(v.poles.poles) == pytest.approx(want, rel=1e-8)
    om = 1.3 * c.omega0
    k = int(np.argmin(np.abs(v.frf.frequencies - 1.3)))
    om = v.frf.frequencies[k] * c.omega0
    assert v.frf.response[k, 0] == pytest.approx(dense_payload_ratio(c, om, C), rel=1e-7)


def test_long_chains_leave_out_what_is_not_O_n(monkeypatch):
    monkeypatch.setitem(LIMITS, "modes", 10)
    monkeypatch.setitem(LIMITS, "poles", 10)
    monkeypatch.setitem(LIMITS, "isolation", 10)
    v = compute_views(Settings(n=40))
    assert v.natural is None and v.poles is None and v.isolation is None
    assert len(v.notes) == 3 and v.mode_count == 40
    html = summary_html(v)
    assert "drawn for n &lt;= 10" in html and "pe-isolation" not in html


def test_chain_without_a_repeating_cell_has_no_band_diagram(monkeypatch):
    monkeypatch.setattr(compute_mod, "dispersion", _refuse)
    v = compute_views(Settings(n=12))
    assert v.dispersion is None and v.gaps == [] and gap_edges_text(v) == "none"
    assert "no band diagram" in v.notes[0]


def _refuse(chain, nbeta):  # type: ignore[no-untyped-def]
    raise ParameterError("chain", "periodic with a short cell")


def test_tables_escape_text():
    c = Chain.from_ratios(8, mu=0.5, rho=100.0).with_(name="<b>&x</b>")
    v = compute_views(Settings(source="file", file_chain=c))
    html = summary_html(v)
    assert "&lt;b&gt;&amp;x&lt;/b&gt;" in html and "<b>&x" not in html
    assert gap_edges_text(v) in gap_edges_html(v)


# ---------------------------------------------------------------------- shapes
def test_deflection_is_the_steady_state_payload_ratio(case2):
    for Om in (0.7, 2.2):
        d = deflection(case2, Om)
        ratio = dense_payload_ratio(case2, Om * case2.omega0)
        assert d.payload_db == pytest.approx(20 * np.log10(abs(ratio)), abs=1e-6)
        assert d.x.size == d.y.size == 16 and d.y[-1] == pytest.approx(-15.0)
        assert np.max(np.abs(d.x)) == pytest.approx(1.0)
    long = deflection(Chain.from_ratios(5000, mu=0.25, rho=1e3), 1.0, max_points=300)
    assert long.x.size == 301 and long.y[-1] == pytest.approx(-5000.0)


def test_burst_animation_linear_and_nonlinear_agree_at_small_amplitude():
    c = Chain.from_ratios(6, mu=0.25, rho=100.0)
    lin = burst_animation(c, 1.0, cycles=3, amplitude=1e-5, frames=40)
    non = burst_animation(c, 1.0, cycles=3, amplitude=1e-5, frames=40, nonlinear=True)
    assert lin.x.shape == (40, 7) and not lin.nonlinear and non.nonlinear
    assert lin.frequency_hz == pytest.approx(c.omega0 / (2 * np.pi))
    swing = np.max(np.abs(lin.payload))
    assert swing > 1e-8  # a real motion (measured 2.1e-7), for the comparison below
    assert np.max(np.abs(non.payload - lin.payload)) < 1e-3 * swing
    with pytest.raises(ParameterError, match="^n must be"):
        burst_animation(Chain.from_ratios(3000, rho=10.0), 1.0)


# ---------------------------------------------------------------------- files
def test_saved_files_read_back(tmp_path):
    v = compute_views(Settings(n=12, mu=0.4))
    (tmp_path / "c.toml").write_bytes(chain_file(v))
    assert pendula.load_chain(tmp_path / "c.toml") == Chain.from_ratios(12, mu=0.4, rho=1e3)
    z = zipfile.ZipFile(io.BytesIO(data_zip(v, deflection(v.chain, 2.0))))
    assert sorted(z.namelist()) == sorted(
        ["frf.nc", "frf.csv", "bands.nc", "poles.nc", "deflection.csv", "chain.toml"]
    )
    import xarray as xr

    (tmp_path / "frf.nc").write_bytes(z.read("frf.nc"))
    with xr.open_dataset(tmp_path / "frf.nc") as ds:
        assert ds.sizes["frequency"] == v.frf.frequencies.size
    csv = frf_csv(v).decode().splitlines()
    assert len(csv) == v.frf.frequencies.size + 1
    figs = zipfile.ZipFile(io.BytesIO(figures_zip(v)))
    assert sorted(figs.namelist()) == ["bands.png", "frf.png", "poles.png"]
    assert all(figs.read(n).startswith(b"\x89PNG") for n in figs.namelist())


def test_damping_settings():
    assert Settings(zeta=0.02).damping() == Damping(zeta=0.02)
    assert Settings().damping().is_zero
