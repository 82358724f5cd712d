"""Shared fixtures: the paper's chains and random chains."""

from __future__ import annotations

import numpy as np
import pytest

from pendula import Chain


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20191119)


@pytest.fixture
def case1() -> Chain:
    return Chain.from_ratios(10, rho=1e3)


@pytest.fixture
def case2() -> Chain:
    return Chain.from_ratios(15, mu=0.25, rho=1e3)


@pytest.fixture
def case3() -> Chain:
    return Chain.from_ratios(15, kappa=0.2, rho=1e3)


@pytest.fixture
def experiment() -> Chain:
    return Chain.from_ratios(19, mu=1 / 3.46, rho=16.6)


def random_chain(rng: np.random.Generator, n: int, payload: float | None = None) -> Chain:
    """A chain with random masses, lengths and payload (all different)."""
    masses = rng.uniform(0.3, 2.0, n)
    lengths = rng.uniform(0.2, 1.5, n)
    pay = rng.uniform(0.5, 5.0) if payload is None else payload
    return Chain(masses, lengths, payload=pay, g=9.81)


@pytest.fixture
def make_random_chain(rng: np.random.Generator):  # type: ignore[no-untyped-def]
    def make(n: int, payload: float | None = None) -> Chain:
        return random_chain(rng, n, payload)

    return make
