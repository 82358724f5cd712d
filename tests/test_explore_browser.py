"""``pendula explore`` in a real browser: Playwright driving Debian's Chromium.

The test starts ``pendula explore --no-browser`` on a free port, reads the gap edges the
page shows, moves the mu slider and checks the new edges against
``Chain.from_ratios(...).band_gaps()`` to the shown precision, enters a bad value and
checks the message, clicks the frequency response and checks that the deflected chain
follows, saves the chain file through the page and reads it back, runs the tone-burst
animation, presses the steady-states button (harmonic balance) and measures the redraw
time (from the control change to the updated page) for n = 40, 1000 and 10^5.
Screenshots go to ``artifacts/screenshots/``, the timings to
``artifacts/explore_timings.json`` (no speed is asserted).
"""

from __future__ import annotations

import json
import os
import re
import statistics
import subprocess
import sys
import threading
import time
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from pendula import Chain, load_chain
from pendula.explore.compute import FRF_POINTS

CHROMIUM = Path("/usr/bin/chromium")
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update",
        "--disable-sync"]  # fmt: skip
ROOT = Path(__file__).resolve().parents[1]
ARTIFACTS = ROOT / "artifacts"
SHOTS = ARTIFACTS / "screenshots"

# CI (CI=true, as .ci/run runs) installs Chromium: there a missing browser is a failure,
# elsewhere these tests are skipped with the reason in pytest's summary.
_REQUIRED = os.environ.get("CI", "").lower() == "true"
pytestmark = pytest.mark.skipif(
    not CHROMIUM.exists() and not _REQUIRED,
    reason="Debian's Chromium is not installed at /usr/bin/chromium (apt-get install chromium)",
)


@pytest.fixture(scope="module")
def url(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    from pendula.explore.server import free_port

    cmd = [sys.executable, "-m", "pendula", "explore", "--no-browser", "--port", str(free_port())]
    proc = subprocess.Popen(
        cmd, cwd=tmp_path_factory.mktemp("explore"), stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, text=True, env=dict(os.environ),
    )  # fmt: skip
    found: list[str] = []
    lines: list[str] = []

    def read() -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            lines.append(line)
            m = re.search(r"pendula explore: serving (http://127\.0\.0\.1:\d+/)", line)
            if m:
                found.append(m.group(1))

    threading.Thread(target=read, daemon=True).start()
    deadline = time.monotonic() + 180
    while not found and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    try:
        assert found, f"the server did not start: {''.join(lines)}"
        yield found[0]
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:  # pragma: no cover
            proc.kill()
            proc.wait(timeout=20)
        if proc.stdout is not None:
            proc.stdout.close()


@pytest.fixture(scope="module")
def context(url: str) -> Iterator[Any]:
    """One browser for the module."""
    from playwright.sync_api import sync_playwright

    SHOTS.mkdir(parents=True, exist_ok=True)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        ctx = browser.new_context(viewport={"width": 1500, "height": 1150}, accept_downloads=True)
        yield ctx
        ctx.close()
        browser.close()


@pytest.fixture
def page(context: Any, url: str) -> Iterator[Any]:
    """A new page (a new session of the explorer, in its default state) for each test, so
    that no test depends on what another did to the page, in any order."""
    pg = context.new_page()
    pg.set_default_timeout(60_000)
    pg.goto(url)
    pg.locator(".pe-redraws").wait_for()
    yield pg
    pg.close()


def redraws(page: Any) -> int:
    return int(page.locator(".pe-redraws").get_attribute("data-count"))


def wait_redraw(page: Any, count: int) -> None:
    """Wait (each animation frame) until the page shows redraw number ``count``."""
    status = page.locator(".pe-status").element_handle()
    page.wait_for_function(
        "([el, k]) => (el.shadowRoot || el).textContent.includes('redraw ' + k + ':')",
        arg=[status, count], polling="raf",
    )  # fmt: skip


def shown_edges(page: Any) -> list[tuple[float, float]]:
    text = page.locator(".pe-gap-edges-value").inner_text()
    return [tuple(float(x) for x in g.split(" - ")) for g in text.split("; ")]  # type: ignore[misc]


def rounded(chain: Chain) -> list[tuple[float, float]]:
    return [(round(lo, 4), round(hi, 4)) for lo, hi in chain.band_gaps().Omega]


def mu_box(page: Any) -> Any:
    return page.locator(".pe-mu input").first


def set_box(page: Any, box: Any, text: str) -> None:
    box.fill(text)
    box.press("Enter")


def test_moving_mu_redraws_the_gap_edges(page):
    assert shown_edges(page) == rounded(Chain.from_ratios(40, mu=0.25, rho=1e3))
    page.screenshot(path=str(SHOTS / "explore-start.png"), full_page=True)
    k = redraws(page)
    handle = page.locator(".pe-mu .noUi-handle").first
    handle.focus()
    for step in range(1, 6):  # five steps of the slider, each one redraw
        handle.press("ArrowRight")
        wait_redraw(page, k + step)
    mu = float(mu_box(page).input_value())
    assert mu == pytest.approx(0.30)
    want = rounded(Chain.from_ratios(40, mu=mu, rho=1e3))
    assert shown_edges(page) == want != rounded(Chain.from_ratios(40, mu=0.25, rho=1e3))
    page.screenshot(path=str(SHOTS / "explore-mu-0.30.png"), full_page=True)


def test_bad_value_shows_a_message(page):
    error = page.locator(".pe-error")
    assert not error.is_visible()
    k = redraws(page)
    set_box(page, mu_box(page), "-1")
    error.wait_for(state="visible")
    assert "mu must be a finite number > 0 (got -1" in page.locator(".pe-error-text").inner_text()
    page.screenshot(path=str(SHOTS / "explore-error.png"), full_page=True)
    assert redraws(page) == k
    set_box(page, mu_box(page), "0.25")
    wait_redraw(page, k + 1)
    error.wait_for(state="hidden")
    assert shown_edges(page) == rounded(Chain.from_ratios(40, mu=0.25, rho=1e3))


def test_click_on_the_response_moves_the_deflected_chain(page):
    caption = page.locator(".pe-deflected-caption")
    before = page.locator(".pe-deflected-text").inner_text()
    box = page.locator(".pe-frf .bk-events").first.bounding_box()
    # a point 30 % of the way across the figure (left of the gap: a pass band)
    page.mouse.click(box["x"] + box["width"] * 0.3, box["y"] + box["height"] * 0.5)
    page.wait_for_function(
        "([el, old]) => (el.shadowRoot || el).textContent.indexOf(old) < 0",
        arg=[caption.element_handle(), before.strip()], polling="raf",
    )  # fmt: skip
    after = page.locator(".pe-deflected-text").inner_text()
    picked = float(re.search(r"Omega = ([\d.]+)", after).group(1))
    old = float(re.search(r"Omega = ([\d.]+)", before).group(1))
    assert picked != old and 0.3 < picked < 1.4  # the pass band below the gap
    assert float(page.locator(".pe-pick input").first.input_value()) == pytest.approx(
        picked, abs=1e-4
    )
    page.locator(".pe-deflected").screenshot(path=str(SHOTS / "explore-deflected.png"))


def test_save_the_chain_file_through_the_page(page, tmp_path):
    with page.expect_download() as info:
        page.locator(".pe-save-chain button").click()
    path = tmp_path / "saved.toml"
    info.value.save_as(path)
    assert info.value.suggested_filename == "chain.toml"
    assert load_chain(path) == Chain.from_ratios(40, mu=0.25, rho=1e3)
    with page.expect_download() as info:
        page.locator(".pe-save-data button").click()
    info.value.save_as(tmp_path / "data.zip")
    with zipfile.ZipFile(tmp_path / "data.zip") as z:
        assert {"frf.nc", "frf.csv", "bands.nc", "chain.toml"} <= set(z.namelist())
        rows = z.read("frf.csv").decode().splitlines()
    assert rows[0].startswith("frequency,mass,magnitude_db") and len(rows) == FRF_POINTS + 1


def test_tone_burst_animation(page):
    page.locator(".pe-burst button").click()
    caption = page.locator(".pe-animation-caption")
    page.wait_for_function(
        "el => (el.shadowRoot || el).textContent.includes('frames')",
        arg=caption.element_handle(), polling=200,
    )  # fmt: skip
    text = page.locator(".pe-animation-text").inner_text()
    assert re.search(r"linear run, burst at [\d.]+ Hz, 150 frames", text), text
    page.screenshot(path=str(SHOTS / "explore-burst.png"), full_page=True)


ARM_TIMER = """([input, status, k]) => {
    // time from the Enter key in `input` to the next frame painted after the page shows
    // redraw number k (the status line changes in the same message as the figures' data)
    const root = status.shadowRoot || status;
    window.__redraw = new Promise(resolve => {
        let t0 = null;
        input.addEventListener("keydown", e => {
            if (e.key === "Enter") t0 = performance.now();
        }, {capture: true, once: true});
        const seen = new MutationObserver(() => {
            if (t0 !== null && root.textContent.includes("redraw " + k + ":")) {
                seen.disconnect();
                requestAnimationFrame(() => resolve(performance.now() - t0));
            }
        });
        seen.observe(root, {subtree: true, childList: true, characterData: true});
    });
}"""


def test_redraw_times_in_the_browser(page):
    """Redraw time, measured in the browser, from the control change (Enter in the mu box)
    to the first frame painted after the update; n = 40, 1000 and 10^5."""
    timings: dict[str, Any] = {}
    n_box = page.locator(".pe-n input").first
    status = page.locator(".pe-status").element_handle()
    for n in (40, 1000, 100_000):
        if int(n_box.input_value()) != n:
            k = redraws(page)
            set_box(page, n_box, str(n))
            wait_redraw(page, k + 1)
        samples = []
        for _ in range(5):
            k = redraws(page)
            box = mu_box(page)
            mu = 0.25 if float(box.input_value()) == 0.3 else 0.3
            box.fill(str(mu))
            page.evaluate(ARM_TIMER, [box.element_handle(), status, k + 1])
            box.press("Enter")
            samples.append(float(page.evaluate("() => window.__redraw")))
        want = rounded(Chain.from_ratios(n, mu=mu, rho=1e3))
        assert shown_edges(page) == want
        text = page.locator(".pe-status-text").inner_text()
        assert f"{n} links" in text
        timings[str(n)] = {
            "median_ms": round(statistics.median(samples), 1),
            "samples_ms": [round(s, 1) for s in samples],
            "server_ms_last": float(re.search(r"computed in (\d+) ms", text).group(1)),
        }
        page.screenshot(path=str(SHOTS / f"explore-n{n}.png"), full_page=True)
    ARTIFACTS.mkdir(exist_ok=True)
    (ARTIFACTS / "explore_timings.json").write_text(json.dumps(timings, indent=2) + "\n")
    print("redraw times (ms, in the browser):", json.dumps(timings))


def test_steady_states_button(page):
    """The harmonic-balance overlay at n = 15 (case II) and at the cap: click, wait for
    the caption; a longer chain disables the button and says why. The time from the click
    to the caption is printed (not asserted)."""
    from pendula.explore.steady import MAX_LINKS

    n_box = page.locator(".pe-n input").first
    caption = page.locator(".pe-steady-caption")
    times = {}
    for n in (15, MAX_LINKS):
        k = redraws(page)
        set_box(page, n_box, str(n))
        wait_redraw(page, k + 1)
        t0 = time.perf_counter()
        page.locator(".pe-steady button").click()
        page.wait_for_function(
            "el => (el.shadowRoot || el).textContent.includes('worst')",
            arg=caption.element_handle(), polling="raf",
        )  # fmt: skip
        times[n] = round(time.perf_counter() - t0, 2)
        text = page.locator(".pe-steady-text").inner_text()
        assert re.search(r"nonlinear, A = 0\.001 m: worst -?[\d.]+ dB at Omega = [\d.]+", text)
        assert not page.locator(".pe-error").is_visible()
        page.screenshot(path=str(SHOTS / f"explore-steady-n{n}.png"), full_page=True)
    k = redraws(page)
    set_box(page, n_box, str(MAX_LINKS + 1))
    wait_redraw(page, k + 1)
    assert page.locator(".pe-steady button").is_disabled()
    assert f"at most {MAX_LINKS} links" in page.locator(".pe-steady-text").inner_text()
    print("steady states, click to caption (s):", times)
