"""Exact level gradients (adjoint of the banded solve) against central finite differences
of the exact FRF of pendula.frequency, and eigenvalue derivatives against differences of
the modes."""

from __future__ import annotations

import numpy as np
import pytest

from pendula import Chain, Damping, level_gradient
from pendula.design.problem import modes_rad_s, string_eigen

DAMPINGS = {
    "undamped": None,
    "joints+drag": Damping(joints=0.02, drag=0.05),
    "joints+drag+beta": Damping(joints=0.01, drag=0.02, beta=2e-3),
    "drag": Damping(drag=0.1),
    "alpha": Damping(alpha=0.2),
}


def _level(chain: Chain, w: np.ndarray, damping, mass) -> np.ndarray:  # type: ignore[no-untyped-def]
    r = chain.frequency_response(w, output="acceleration", masses=mass, damping=damping)
    return r.db[:, 0]


def _between_modes(chain: Chain) -> np.ndarray:
    """Frequencies far from every resonance: log midpoints of neighbouring modes, and
    one above the top mode and one below the first."""
    w = chain.modes().omega
    mids = np.sqrt(w[:-1] * w[1:])
    return np.concatenate(([0.5 * w[0]], mids, [1.7 * w[-1]]))


def _fd(chain: Chain, attr: str, i: int, w, damping, mass, h=1e-3):  # type: ignore[no-untyped-def]
    """Central differences, Richardson-extrapolated (error O(h^4))."""

    def central(step: float) -> np.ndarray:
        a = getattr(chain, attr).copy()
        a0 = a[i]
        a[i] = a0 * (1 + step)
        up = _level(chain.with_(**{attr: a}), w, damping, mass)
        a[i] = a0 * (1 - step)
        down = _level(chain.with_(**{attr: a}), w, damping, mass)
        return (up - down) / (2 * step * a0)

    return (4 * central(h / 2) - central(h)) / 3


def _rel(g, fm: np.ndarray, fl: np.ndarray) -> float:  # type: ignore[no-untyped-def]
    """Worst over frequencies of the norm-wise relative difference of the whole gradient
    (masses and lengths: a single pendulum's level does not depend on its mass)."""
    a = np.hstack((g.masses, g.lengths))
    b = np.hstack((fm, fl))
    return float(np.max(np.linalg.norm(a - b, axis=1) / np.linalg.norm(b, axis=1)))


@pytest.mark.parametrize("n", [1, 2, 5, 12])
@pytest.mark.parametrize("damping", list(DAMPINGS))
def test_graded_gradients_equal_finite_differences(n, damping, rng):  # type: ignore[no-untyped-def]
    if damping == "alpha" and n > 5:
        pytest.skip("alpha: at high modes the level hardly depends on the chain (FD loses digits)")
    d = DAMPINGS[damping]
    chain = Chain(rng.uniform(0.2, 3.0, n), rng.uniform(0.05, 0.6, n), payload=rng.uniform(1, 50))
    w = _between_modes(chain)
    if damping == "alpha":
        # above the top mode the alpha dampers (to the cart) carry the payload almost alone:
        # the level hardly depends on the chain and the difference quotients lose digits
        w = w[:-1]
    g = level_gradient(chain, w, damping=d)
    assert np.max(np.abs(g.level - _level(chain, w, d, "payload"))) < 1e-9
    fm = np.stack([_fd(chain, "masses", i, w, d, "payload") for i in range(n)], axis=1)
    fl = np.stack([_fd(chain, "lengths", i, w, d, "payload") for i in range(n)], axis=1)
    assert _rel(g, fm, fl) < 1e-6


@pytest.mark.parametrize("damping", ["undamped", "joints+drag"])
def test_gradients_of_another_mass(damping, rng):  # type: ignore[no-untyped-def]
    d = DAMPINGS[damping]
    chain = Chain(rng.uniform(0.2, 3.0, 6), rng.uniform(0.05, 0.6, 6), payload=8.0)
    w = _between_modes(chain)
    g = level_gradient(chain, w, damping=d, mass=3)
    fm = np.stack([_fd(chain, "masses", i, w, d, 3) for i in range(6)], axis=1)
    fl = np.stack([_fd(chain, "lengths", i, w, d, 3) for i in range(6)], axis=1)
    assert _rel(g, fm, fl) < 1e-6


@pytest.mark.parametrize("cell", [2, 3])
@pytest.mark.parametrize("damping", ["undamped", "joints+drag"])
def test_periodic_gradients_equal_finite_differences(cell, damping, rng):  # type: ignore[no-untyped-def]
    """Derivatives with respect to the cell's masses and lengths (each shared by every link
    it repeats on), against differences of Chain.periodic."""
    d = DAMPINGS[damping]
    cm, cl, n, pay = rng.uniform(0.2, 3.0, cell), rng.uniform(0.05, 0.5, cell), 4 * cell + 1, 30.0
    chain = Chain.periodic(n, cm, cl, payload=pay)
    w = _between_modes(chain)
    g = level_gradient(chain, w, damping=d, cell=cell)

    def fd(which: int, i: int) -> np.ndarray:
        def central(h: float) -> np.ndarray:
            out = []
            for sgn in (1, -1):
                p = [cm.copy(), cl.copy()]
                p[which][i] *= 1 + sgn * h
                out.append(_level(Chain.periodic(n, p[0], p[1], payload=pay), w, d, "payload"))
            return (out[0] - out[1]) / (2 * h * (cm, cl)[which][i])

        return (4 * central(5e-4) - central(1e-3)) / 3

    fm = np.stack([fd(0, i) for i in range(cell)], axis=1)
    fl = np.stack([fd(1, i) for i in range(cell)], axis=1)
    assert _rel(g, fm, fl) < 1e-6


def test_eigenvalue_derivatives(rng):  # type: ignore[no-untyped-def]
    n = 7
    m, ell, pay = rng.uniform(0.2, 3.0, n), rng.uniform(0.05, 0.6, n), 12.0
    ref = Chain(m, ell, payload=pay).modes().omega
    assert np.allclose(modes_rad_s(m, ell, pay, 9.81), ref, rtol=1e-10)
    for k in (0, 3, n - 1):
        lam, dm, dl = string_eigen(m, ell, pay, 9.81, k)
        assert abs(lam / ref[k] ** 2 - 1) < 1e-10
        for arr, der in ((m, dm), (ell, dl)):
            for i in range(n):
                up, down = arr.copy(), arr.copy()
                up[i] *= 1 + 1e-6
                down[i] *= 1 - 1e-6
                mm = (up, ell) if arr is m else (m, up)
                md = (down, ell) if arr is m else (m, down)
                fd = (
                    Chain(*mm, payload=pay).modes().omega[k] ** 2
                    - Chain(*md, payload=pay).modes().omega[k] ** 2
                ) / (2e-6 * arr[i])
                assert abs(der[i] - fd) <= 1e-6 * np.max(np.abs(der)) + 1e-9


def test_level_gradient_refuses_modal_damping_and_zero_frequency():  # type: ignore[no-untyped-def]
    from pendula import ParameterError

    c = Chain.uniform(3, payload=5.0)
    with pytest.raises(ParameterError, match="damping"):
        level_gradient(c, [1.0], damping=Damping(zeta=0.02))
    with pytest.raises(ParameterError, match="frequencies"):
        level_gradient(c, [0.0, 1.0])
