"""The explorer's nonlinear steady states (harmonic balance overlay), driven from Python
(Panel widgets, no browser); the button in a real browser is in test_explore_browser.py."""

from __future__ import annotations

import asyncio

import numpy as np
import pytest

from pendula import Damping
from pendula.core.errors import ParameterError
from pendula.explore.app import Explorer
from pendula.explore.state import Settings
from pendula.explore.steady import HARMONICS, MAX_LINKS, POINTS, steady_states
from pendula.nonlinear import nonlinear_frequency_response


def press(page: Explorer) -> None:
    """The button's click handler, its task run to the end on a loop of its own."""
    job = page._steady_job()
    if job is not None:
        asyncio.run(job())


@pytest.fixture(scope="module")
def page() -> Explorer:
    p = Explorer()
    p.n.value = 15  # the paper's case II
    p.joints.value = 0.05
    return p


def test_button_overlays_the_direct_harmonic_balance(page):
    page.steady_amplitude.value = 1e-3
    press(page)
    assert not page.error.visible and not page.steady.loading
    lo, hi = page.views.band
    want = nonlinear_frequency_response(
        page.views.chain, np.linspace(lo, hi, POINTS), [1e-3], harmonics=HARMONICS,
        unit="Omega", damping=Damping(joints=0.05), stability=False,
    ).branches[0]  # fmt: skip
    data = page.fig.nl_src.data
    np.testing.assert_array_equal(data["f"], want.frequencies)
    np.testing.assert_array_equal(data["db"], np.maximum(want.total_db, -400.0))
    solid, dashed = page.fig._nl_items
    assert solid.visible and solid.label.value == "nonlinear, A = 0.001 m"
    assert not dashed.visible  # stability not computed: nothing drawn dashed
    inside = (want.frequencies >= lo) & (want.frequencies <= hi)
    worst = float(np.max(want.total_db[inside]))
    text = page.steady_caption.object
    assert f"worst {worst:.1f} dB" in text and "stability not computed" in text
    assert ("no folds" in text) == (want.folds.size == 0)
    press(page)
    assert "from the server&#x27;s cache" in page.steady_caption.object


def test_a_chain_change_clears_the_overlay(page):
    page.steady_amplitude.value = 1e-3
    press(page)
    assert len(page.fig.nl_src.data["f"]) > 0
    page.mu.value = 0.3
    assert len(page.fig.nl_src.data["f"]) == 0 and page.steady_states is None
    assert not any(item.visible for item in page.fig._nl_items)
    page.mu.value = 0.25


def test_small_amplitude_is_the_linear_response():
    # the chain's nonlinearity (sin of the swing, tensions varying with its square) changes
    # the level by O(A^2): at 1e-7 m far below 1e-6 relative, and tenfold less amplitude
    # gives a hundredfold smaller difference (a ratio of 100 within a factor of 2)
    s = Settings(n=15)
    chain = s.chain()
    errors = []
    for a in (1e-6, 1e-7):
        r = steady_states(s, a)
        lin = chain.frequency_response(r.frequencies, unit="Omega", output="acceleration")
        ratio = 10 ** (r.db / 20) / np.abs(lin.response[:, 0])
        errors.append(float(np.max(np.abs(ratio - 1))))
    assert errors[1] < 1e-6
    assert 50 < errors[0] / errors[1] < 200


def test_refusals_are_one_line():
    p = Explorer()
    p.n.value = MAX_LINKS + 1
    assert p.steady.disabled
    text = p.steady_caption.object
    assert f"at most {MAX_LINKS} links" in text and "\n" not in text
    with pytest.raises(ParameterError, match=f"n must be at most {MAX_LINKS} links"):
        steady_states(p.view_settings, 1e-3)
    p.n.value = 10
    assert not p.steady.disabled
    p.zeta.value = 0.01
    assert p.steady.disabled and "joint dampers and drag only" in p.steady_caption.object
    p.zeta.value = 0.0
    for a, message in ((None, "cart amplitude"), (100.0, "amplitudes must be")):
        p.steady_amplitude.value = a
        press(p)
        assert p.error.visible and "No steady states: " in p.error.object
        assert message in p.error.object and "\n" not in p.error.object
        assert len(p.fig.nl_src.data["f"]) == 0 and not p.steady.loading


def test_no_steady_state_is_one_line_in_the_error_box():
    # half a metre of cart motion at the low end of a 6-link chain's band: the branch from
    # rest folds back before it reaches the first frequency (NoConvergence)
    p = Explorer()
    p.n.value = 6
    p.band_lo.value, p.band_hi.value = 0.2, 1.0
    p.steady_amplitude.value = 0.5
    press(p)
    text = p.error.object
    assert p.error.visible and "No steady states: harmonic balance at cart amplitude 0.5 m" in text
    assert "\n" not in text and "Traceback" not in text
    assert "not computed" in p.steady_caption.object and not p.steady.loading


def test_unstable_parts_are_dashed():
    # the page does not compute the stability (a minute at 15 links); the figure draws what
    # a result with known stability says: stable points solid, unstable dashed
    from pendula.explore.figures import Figures
    from pendula.explore.steady import SteadyStates

    f = np.array([1.0, 1.1, 1.2, 1.15, 1.3])
    db = np.array([-10.0, -5.0, -1.0, -3.0, -20.0])
    stable = np.array([True, True, False, False, True])
    s = SteadyStates(0.01, "Omega", f, db, np.array([1.2]), True, stable, -1.0, 1.2, 3)
    fig = Figures()
    fig.set_steady(s)
    solid, dashed = fig.nl_src.data["db"], fig.nl_unstable_src.data["db"]
    np.testing.assert_array_equal(np.isnan(solid), ~stable)
    np.testing.assert_array_equal(np.isnan(dashed), stable)
    assert all(item.visible for item in fig._nl_items)
    assert fig._nl_items[1].label.value == "nonlinear, A = 0.01 m, unstable"
    fig.clear_steady()
    assert len(fig.nl_src.data["f"]) == 0 and not any(i.visible for i in fig._nl_items)


def test_a_press_keeps_another_controls_message():
    p = Explorer()
    p.n.value = 10
    p.steady_amplitude.value = None
    press(p)
    assert "No steady states" in p.error.object
    p.steady_amplitude.value = 1e-3
    p.mu.value = -1.0  # a bad value: the views (and the press's settings) stay
    press(p)
    assert p.error.visible and "Not redrawn: mu must be" in p.error.object
    assert len(p.fig.nl_src.data["f"]) > 0
    p.mu.value = 0.25  # back to the press's settings: the same views, the overlay stays
    assert not p.error.visible and len(p.fig.nl_src.data["f"]) > 0
