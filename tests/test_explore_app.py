"""The explorer's page driven from Python (Panel widgets, no browser), and the command's
refusals; the page in a real browser is tests/test_explore_browser.py."""

from __future__ import annotations

import re
from types import SimpleNamespace

import numpy as np
import pytest
from typer.testing import CliRunner

from pendula import Chain, load_chain
from pendula.cli.app import _register, app
from pendula.explore.app import Explorer
from pendula.explore.motion import burst_animation


@pytest.fixture(scope="module")
def page() -> Explorer:
    return Explorer()


def shown_edges(page: Explorer) -> list[tuple[float, float]]:
    text = re.search(r'pe-gap-edges-value">([^<]*)<', page.edges.object).group(1)
    return [tuple(float(x) for x in g.split(" - ")) for g in text.split("; ")]  # type: ignore[misc]


def test_moving_mu_redraws_the_gap_edges(page):
    for mu in (0.3, 0.6, 0.25):
        before = page.redraws
        page.mu.value = mu
        assert page.redraws == before + 1 and not page.error.visible
        want = Chain.from_ratios(40, mu=mu, rho=1e3).band_gaps().Omega
        assert shown_edges(page) == [(round(lo, 4), round(hi, 4)) for lo, hi in want]
        assert page.fig.freq.end == pytest.approx(page.views.view[1])


def test_bad_value_shows_the_message_and_keeps_the_views(page):
    before, views = page.redraws, page.views
    page.mu.value = -1.0
    assert page.error.visible and "mu must be a finite number &gt; 0" in page.error.object
    assert page.redraws == before and page.views is views
    page.mu.value = 0.25
    assert not page.error.visible and page.redraws == before + 1


def test_tap_on_the_response_picks_the_deflected_chain(page):
    page._tapped(SimpleNamespace(x=1.0))
    assert page.pick_input.value == 1.0
    assert "Omega = <b>1.0000</b>" in page.shape_caption.object
    assert page.fig.pick.location == 1.0
    x = page.fig.shape_src.data["x"]
    assert len(x) == 41 and x[0] == pytest.approx(1 / page.shape.scale)


def test_unit_switch_keeps_the_band_in_physical_frequency(page):
    w0 = page.views.omega0
    lo, hi = page.band_lo.value, page.band_hi.value
    page.unit.value = "hz"
    assert page.band_lo.value == pytest.approx(lo * w0 / (2 * np.pi), rel=1e-6)
    assert page.band_hi.value == pytest.approx(hi * w0 / (2 * np.pi), rel=1e-6)
    want = Chain.from_ratios(40, mu=0.25, rho=1e3).band_gaps().hz
    assert shown_edges(page) == [(round(a, 4), round(b, 4)) for a, b in want]
    page.unit.value = "Omega"
    assert page.band_lo.value == pytest.approx(lo, rel=1e-6)


def test_uploaded_chain_file_and_the_saved_one(tmp_path):
    p = Explorer()
    p.file.filename = "mine.toml"
    p.file.value = b"[pattern]\nn = 9\nmasses = [1.0, 0.2, 0.2]\nlengths = 0.1\npayload = 50.0\n"
    want = Chain.periodic(9, [1.0, 0.2, 0.2], 0.1, payload=50.0)
    assert p.source.value == "file" and p.views.chain == want
    (tmp_path / "saved.toml").write_bytes(p._chain_bytes().getvalue())
    assert load_chain(tmp_path / "saved.toml") == want
    p.file.value = b"[ratios]\nn = true\n"
    assert p.error.visible and "mine.toml: key" in p.error.object
    assert p.views.chain == want


def test_command_refuses_bad_arguments(tmp_path):
    _register()
    runner = CliRunner()
    res = runner.invoke(app, ["explore", "--port", "70000", "--no-browser"])
    assert res.exit_code == 2 and "--port must be a port number" in res.output
    bad = tmp_path / "bad.toml"
    bad.write_text("masses = [1.0]\n")
    res = runner.invoke(app, ["explore", str(bad), "--no-browser"])
    assert res.exit_code == 2 and "'masses' needs 'lengths'" in res.output


def test_page_from_a_chain_file_and_the_animation_player():
    chain = Chain.periodic(8, [1.0, 0.3], [0.2, 0.1], payload=20.0)
    p = Explorer(chain)
    assert p.source.value == "file" and p.views.chain == chain
    assert not p.mu.visible and not p.n.visible
    p.source.value = "pattern"
    assert p.cell_masses.visible and not p.mu.visible and p.views.chain.n == 40
    p.source.value = "file"
    anim = burst_animation(chain, 1.5, frames=12)
    p._show_animation(anim)
    assert p.player.end == 11 and not p.player.disabled
    assert "linear run" in p.anim_caption.object and "12 frames" in p.anim_caption.object
    p.player.value = 7
    assert list(p.fig.frame_src.data["x"]) == list(anim.x[7])
    assert list(p.fig.frame_src.data["y"]) == list(anim.y[7])
