"""Input checks and the start of a branch, shared by the public functions (internal)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core import validate as v
from ..core.errors import ParameterError, TooLargeError
from ..model.damping import Damping, as_damping
from . import floquet
from .continuation import Branch, trace
from .newton import NoConvergence, Solved, newton_fixed
from .system import HBSystem

__all__ = ["check_chain", "check_output", "check_damping", "check_harmonics", "check_work",
           "min_tension", "start", "payload_levels", "point_levels", "OUTPUTS", "MAX_HARMONICS",
           "MAX_SECONDS", "MAX_BYTES", "peak_bytes", "check_stability", "check_samples",
           "to_db"]  # fmt: skip

Array = NDArray[np.float64]

OUTPUTS = ("acceleration", "position")
MAX_HARMONICS = 60
#: Largest estimated run time of one call, s, and memory of its banded Jacobian, bytes.
MAX_SECONDS = 3600.0
MAX_BYTES = 12e9  # half of this 24 GiB machine
# A Newton step (a Jacobian and its factorisation) costs about this per link and per B^3
# (B = 3 (2H + 1) unknowns a link): 0.36-0.43 ms a link at H = 5 (B^3 = 35937) measured on
# this 2-core machine at load 2 (bench_nonlinear_hb), rounded up; a continuation step costs
# less (its chord corrector factorises once every several steps), so this bounds it.
_SECONDS_PER_LINK_B3 = 1.2e-8


def check_chain(chain: Any) -> None:
    """A point-mass :class:`~pendula.Chain` (the harmonic balance's model), else one line."""
    from ..model.rigid import require_point_masses

    require_point_masses(chain, "harmonic balance")


def check_output(output: Any) -> str:
    if output not in OUTPUTS:
        raise ParameterError("output", "'acceleration' or 'position'", output)
    return str(output)


def check_damping(damping: Any, n: int) -> Damping:
    d = as_damping(damping)
    if d.alpha or d.beta or d.zeta:
        raise ParameterError("damping", "joint dampers and drag only (the nonlinear model's)")
    if d.has_drag:
        d.drag_coefficients(n)
    if d.has_joints:
        d.joint_coefficients(n)
    return d


def check_harmonics(harmonics: Any) -> int:
    H = v.positive_int("harmonics", harmonics)
    if H > MAX_HARMONICS:
        raise ParameterError("harmonics", f"an integer from 1 to {MAX_HARMONICS}", harmonics)
    return H


def check_stability(stability: Any, chain: Any, auto: bool = True) -> bool:
    """Whether to compute the Floquet multipliers (``None`` with ``auto``: for chains of
    at most :data:`pendula.nonlinear.floquet.MAX_LINKS` links), else one line."""
    if stability is None and auto:
        return bool(chain.n <= floquet.MAX_LINKS)
    if isinstance(stability, bool | np.bool_):
        return bool(stability)
    raise ParameterError("stability", "True, False or None" if auto else "True or False",
                         stability)  # fmt: skip


def check_samples(samples: Any, H: int) -> int | None:
    """AFT samples per period (None: the default), at least ``2H + 2``."""
    return None if samples is None else v.positive_int("samples", samples, minimum=2 * H + 2)


def to_db(x: Array) -> Array:
    """``20 log10 x`` (``-inf`` at 0, without numpy's warning)."""
    with np.errstate(divide="ignore"):
        return 20 * np.log10(np.asarray(x, dtype=float))


def peak_bytes(n: int, H: int, width: int = 1) -> float:
    """The memory a continuation's factorisation peaks at, bytes: the Jacobian's blocks
    (``n (2w + 1) B^2``) and the reduced band (``n q (3 kl + 1)``, ``q = 2N`` unknowns a
    link, ``kl = (w + 1) q - 1``), both kept as the system's scratch, beside two
    factorisations (the corrector's kept one and the new one: each its packed factors, at
    most the band, and the elimination's ``D``, ``D^-1 C``, ``B``), float64. Measured at
    n = 1e4, H = 5: 119 KB a link of resident memory against this 118 (w = 1), 172 against
    184 (w = 2)."""
    N = 2 * H + 1
    B, q, m, nc = 3 * N, 2 * N, N - 1, 2 * width + 1
    band = q * (3 * ((width + 1) * q - 1) + 1)
    factors = band + m * m + 2 * nc * m * q
    return 8.0 * n * (nc * B * B + band + 2 * factors)


def check_work(n: int, H: int, steps: float, parameter: str, remedy: str, damping: Damping
               ) -> None:  # fmt: skip
    """Refuse a call whose factorisations would need more than :data:`MAX_BYTES`
    (:func:`peak_bytes`; the Jacobian twice as wide with joint dampers in ``damping``), or
    whose ``steps`` continuation steps (at least) would take more than :data:`MAX_SECONDS`,
    by the estimate, naming ``parameter`` (the steps') or ``harmonics`` (the memory's)."""
    B = 3 * (2 * H + 1)
    mem = peak_bytes(n, H, 2 if damping.has_joints else 1)
    if mem > MAX_BYTES:
        raise TooLargeError(
            f"harmonics: {H} harmonics of a {n}-link chain need about {mem / 1e9:.3g} GB for "
            f"the Jacobian (at most {MAX_BYTES / 1e9:g} GB); use fewer harmonics or links"
        )
    sec = float(steps) * n * B**3 * _SECONDS_PER_LINK_B3
    if sec > MAX_SECONDS:
        raise TooLargeError(
            f"{parameter}: about {sec / 3600:.3g} h of work ({float(steps):.3g} continuation "
            f"steps of a {n}-link chain at {H} harmonics; at most {MAX_SECONDS / 3600:g} h "
            f"per call); {remedy}"
        )


def start(system: HBSystem, omega: float, amplitude: float) -> Solved:
    """The solution at ``(omega, A)``: Newton from rest (its first step is the linear
    response), else a continuation in amplitude from a thousandth of ``A``."""
    zero = np.zeros(system.size)
    try:
        return newton_fixed(system, zero, omega, amplitude)
    except NoConvergence:
        pass
    a0 = amplitude * 1e-3
    first = newton_fixed(system, zero, omega, a0)
    where = f"at the first frequency ({omega:g} rad/s)"
    try:
        br = trace(system, first.z, a0, amplitude, "amplitude", omega, ds_max=0.05)
    except NoConvergence:
        raise NoConvergence(f"no steady state {where}: the branch from rest, followed in "
                            "amplitude, folds back before reaching it") from None  # fmt: skip
    if np.max(np.abs(np.diff(np.sign(br.direction)))) > 0:
        raise NoConvergence(f"the branch from rest folds in amplitude {where}")
    return Solved(br.z[-1], br.iterations[-1])


def payload_levels(
    system: HBSystem, z: Array, amplitude: float, output: str
) -> tuple[NDArray[np.complex128], float, float]:
    """The payload's complex harmonics ``X_k`` (m, k = 0..H), and its fundamental and total
    levels relative to the cart's (``output`` acceleration: ``|X_1| / A`` and the RMS of
    the acceleration over the period, ``sqrt(sum k^4 |X_k|^2) / A``; position: the RMS of
    the oscillating displacement, ``sqrt(sum |X_k|^2) / A``)."""
    _, _, X = system.split(z)
    c = system.basis.complex_amplitudes(X[-1])
    k = np.arange(c.size)
    weight = k.astype(float) ** 2 if output == "acceleration" else (k > 0).astype(float)
    total = float(np.sqrt(np.sum((weight * np.abs(c)) ** 2))) / amplitude
    return c, float(np.abs(c[1])) / amplitude, total


def min_tension(system: HBSystem, z: Array) -> float:
    """The smallest rod tension over the period's samples and the links, relative to its
    static value ``g S_i`` (1 at rest; at or below 0 a real chain goes slack, where rigid
    rods would push)."""
    _, tau, _ = system.split(z)
    gS = (system.params.g * system.params.S)[:, None]
    return float(np.min(1.0 + (tau @ system.basis.E.T) / gS))


def point_levels(
    system: HBSystem, br: Branch, output: str, stability: bool, top: float
) -> tuple[NDArray[np.complex128], Array, Array, Array, NDArray[np.bool_], Array]:
    """For every point of a traced branch (each at its own frequency and cart amplitude):
    the payload's harmonics, fundamental and total levels (:func:`payload_levels`), with
    ``stability`` the largest Floquet multiplier's modulus (NaN without; ``top`` the chain's
    highest natural frequency) and whether the point is stable (all False without), and
    the smallest rod tension (:func:`min_tension`)."""
    k = len(br.z)
    harm = np.empty((k, system.basis.harmonics + 1), dtype=complex)
    fund, tot, taut = np.empty(k), np.empty(k), np.empty(k)
    mult = np.full(k, np.nan)
    for i, (z, w, a) in enumerate(zip(br.z, br.omega, br.amplitude, strict=True)):
        harm[i], fund[i], tot[i] = payload_levels(system, z, a, output)
        taut[i] = min_tension(system, z)
        if stability:
            mult[i] = float(np.max(np.abs(floquet.multipliers(system, z, w, a, top))))
    stable = (mult < 1.0 + floquet.TOL) if stability else np.zeros(k, dtype=bool)
    return harm, fund, tot, mult, stable, taut
