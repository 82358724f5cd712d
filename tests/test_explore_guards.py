"""The explorer's guards (issue 22), driven from Python (no browser): chains longer than
the page shows are refused with a message in the page before any work, and a new page
reuses the views the server computed for the same settings."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from pendula import ParameterError
from pendula.explore import compute
from pendula.explore.app import Explorer
from pendula.explore.state import MAX_LINKS, MAX_UPLOAD_BYTES, Settings, declared_links


def _upload(page: Explorer, data: bytes, name: str = "big.toml") -> None:
    page.file.filename = name
    page._file_loaded(SimpleNamespace(new=data))


def test_settings_refuse_more_links_than_the_page_shows() -> None:
    with pytest.raises(ParameterError, match=rf"^n must be a chain of at most {MAX_LINKS}"):
        Settings(n=MAX_LINKS + 1).chain()
    assert Settings(n=10).chain().n == 10


def test_a_long_chain_is_a_message_in_the_page_not_a_busy_thread() -> None:
    page = Explorer()
    before = page.redraws
    page.n.value = 20_000_000
    assert page.error.visible and "at most 200000 links" in page.error.object
    assert not page._busy and page.redraws == before  # nothing computed, nothing queued


@pytest.mark.parametrize(
    "text",
    [
        "[pattern]\nn = 20000000\nmasses = [1.0]\nlengths = [1.0]\npayload = 10.0\n",
        "[ratios]\nn = 20000000\nmu = 0.25\nrho = 10.0\n",
    ],
    ids=["pattern", "ratios"],
)
def test_an_uploaded_long_chain_is_refused_before_it_is_built(text: str) -> None:
    page = Explorer()
    _upload(page, text.encode())
    assert page.error.visible and "chain file must be a chain of at most" in page.error.object
    assert page.file_chain is None  # the 2e7-link chain was never built


def test_an_upload_too_large_is_refused_before_it_is_read() -> None:
    page = Explorer()
    _upload(page, b"#" * (MAX_UPLOAD_BYTES + 1))
    assert page.error.visible and "too large for the explorer" in page.error.object
    assert "big.toml" in page.error.object


def test_declared_links() -> None:
    assert declared_links({"pattern": {"n": 7}}) == 7
    assert declared_links({"ratios": {"n": 3}}) == 3
    assert declared_links({"masses": [1.0, 2.0]}) == 2
    assert declared_links({"pattern": {"n": True}}) is None


def test_a_new_page_reuses_the_servers_views() -> None:
    compute._cache.clear()
    first = Explorer()
    assert not first.cached and first.redraws == 1
    second = Explorer()
    assert second.cached and second.redraws == 1
    assert second.views is first.views  # the same immutable result, not recomputed
    # the cached views are those computed afresh (independently) for the same settings
    fresh = compute.compute_views(Settings())
    assert fresh.gaps == second.views.gaps
    assert "(views from the server's cache)" in second.status.object


def test_the_cache_is_bounded() -> None:
    compute._cache.clear()
    for n in range(2, 2 + compute.CACHE_SIZE + 3):
        compute.cached_views(Settings(n=n))
    assert len(compute._cache) == compute.CACHE_SIZE
    _, hit = compute.cached_views(Settings(n=2))  # the oldest was dropped
    assert not hit
