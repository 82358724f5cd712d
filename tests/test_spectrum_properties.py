"""Property-based tests of the spectrum (Hypothesis): random chains with masses 1e+-6,
lengths 1e+-3 and payloads up to 1e15 against exact arithmetic, Sturm counts against
``modes()``, ``modes(k)`` a prefix of ``modes()``, and the scaling invariances.

Each property runs with a fixed seed (``derandomize``) and a modest number of examples;
``PENDULA_SLOW=1`` runs the ``slow`` profile with thousands of examples each.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pendula import Chain
from test_spectrum_reference import check_shapes, reference_omega

SLOW = bool(os.environ.get("PENDULA_SLOW"))
_COMMON: dict[str, Any] = {
    "derandomize": True,
    "deadline": None,
    "suppress_health_check": [HealthCheck.too_slow],
    "database": None,
}
CI = settings(max_examples=40, **_COMMON)
THOUSANDS = settings(max_examples=2000, **_COMMON)
slow = pytest.mark.skipif(not SLOW, reason="the thousands-of-examples profile: PENDULA_SLOW=1")


@st.composite
def chains(draw: Any, max_n: int = 10) -> Chain:
    n = draw(st.integers(1, max_n))
    exps = st.floats(-6, 6, allow_nan=False)
    masses = [10 ** draw(exps) for _ in range(n)]
    lengths = [10 ** draw(st.floats(-3, 3, allow_nan=False)) for _ in range(n)]
    payload = draw(st.one_of(st.just(0.0), st.floats(-6, 15).map(lambda e: 10**e)))
    g = draw(st.one_of(st.just(9.81), st.floats(-1, 2).map(lambda e: 10**e)))
    return Chain(masses, lengths, payload=payload, g=g)


def _both(prop: Callable[..., None], *strategies: Any) -> tuple[Any, Any]:
    """The property as a CI test and as a ``slow`` test with thousands of examples."""
    fast = CI(given(*strategies)(prop))
    many = slow(pytest.mark.slow(THOUSANDS(given(*strategies)(prop))))
    return fast, many


# ---------------------------------------------------------------- against exact arithmetic


def _against_reference(chain: Chain) -> None:
    ref = reference_omega(chain)
    w = chain.modes().omega
    assert np.all(w > 0)
    assert np.max(np.abs(w / ref - 1)) <= 1e-12


test_every_frequency_to_1e12, test_every_frequency_to_1e12_slow = _both(
    _against_reference, chains()
)


def _sturm_consistent(chain: Chain) -> None:
    w = chain.modes().omega
    n = chain.n
    # between neighbours (geometric means: the spectrum spans decades) and around each
    gaps = w[1:] / w[:-1] - 1
    mids = np.sqrt(w[:-1] * w[1:])[gaps > 1e-10]
    expect = np.arange(1, n)[gaps > 1e-10]
    if mids.size:
        np.testing.assert_array_equal(chain.sturm_count(mids), expect)
    # around each mode that is not within 1e-10 of a neighbour
    apart = np.ones(n, dtype=bool)
    apart[1:] &= gaps > 1e-10
    apart[:-1] &= gaps > 1e-10
    j = np.flatnonzero(apart)
    if j.size:
        np.testing.assert_array_equal(chain.sturm_count(w[j] * (1 - 1e-13)), j)
        np.testing.assert_array_equal(chain.sturm_count(w[j] * (1 + 1e-13)), j + 1)
    assert chain.sturm_count(float(w[0]) / 2) == 0
    assert chain.sturm_count(2 * float(w[-1])) == n


test_sturm_counts_agree_with_modes, test_sturm_counts_agree_with_modes_slow = _both(
    _sturm_consistent, chains()
)


def _prefix(chain: Chain, k: int) -> None:
    full = chain.modes().omega
    k = min(k, chain.n)
    part = chain.modes(k=k)
    np.testing.assert_allclose(part.omega, full[:k], rtol=1e-14, atol=0)
    np.testing.assert_array_equal(part.index, np.arange(k))
    if k >= 2 and full[k - 1] / full[k - 2] - 1 < 1e-10:
        return  # no band edge between modes k-1 and k
    lo = float(np.sqrt(full[k - 2] * full[k - 1])) if k >= 2 else 0.0
    band = chain.modes(band=(lo, float(full[-1]) * (1 + 1e-12)))
    np.testing.assert_array_equal(band.index, np.arange(k - 1, chain.n))
    np.testing.assert_allclose(band.omega, full[k - 1 :], rtol=1e-14, atol=0)


test_modes_k_is_a_prefix, test_modes_k_is_a_prefix_slow = _both(
    _prefix, chains(), st.integers(1, 10)
)

# ---------------------------------------------------------------- scaling invariances

factors = st.floats(-3, 3, allow_nan=False).map(lambda e: 10**e)


def _scaling(chain: Chain, a: float) -> None:
    w = chain.modes().omega
    heavier = chain.with_(masses=chain.masses * a, payload=chain.payload * a)
    np.testing.assert_allclose(heavier.modes().omega, w, rtol=1e-12)
    # lengths x a and g x a: same frequencies
    longer = chain.with_(lengths=chain.lengths * a, g=chain.g * a)
    np.testing.assert_allclose(longer.modes().omega, w, rtol=1e-12)
    # g x a: frequencies x sqrt(a)
    np.testing.assert_allclose(chain.with_(g=chain.g * a).modes().omega, w * np.sqrt(a), rtol=1e-12)


test_scaling_invariances, test_scaling_invariances_slow = _both(_scaling, chains(), factors)

# ---------------------------------------------------------------- mode shapes


def _shapes(chain: Chain) -> None:
    check_shapes(chain, rtol=1e-12)


test_shapes_against_exact_vectors, test_shapes_against_exact_vectors_slow = _both(
    _shapes, chains(max_n=8)
)
