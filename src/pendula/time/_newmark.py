"""The linear integrator: average-acceleration Newmark in the beaded-string offsets, with the
inner step chosen for a stated phase error (internal; see :func:`pendula.simulate`).

Accuracy. For an undamped mode of frequency ``w`` the scheme (the trapezoidal rule) is
exactly energy-conserving and advances the phase by ``2 arctan(w h / 2)`` per step instead
of ``w h``: the period is stretched by ``(w h / 2) / arctan(w h / 2) - 1 ~ (w h)^2 / 12``,
and over a run of ``T`` seconds the phase lags by ``T w^3 h^2 / 12`` rad. The forced
response at a frequency ``w`` is off by the same relative ``(w h)^2 / 12``, without
accumulating. The step ``h`` is chosen so that both stay below ``phase_error`` at the
highest frequency that matters:

* the free modes: the highest natural frequency ``w_m`` below the excitation's band edge
  ``w_e`` (2 pi :meth:`Excitation.max_frequency` at the level ``phase_error``: the modes
  above it are driven at less than ``phase_error`` of the peak, so even a full phase error
  there stays within the bound), found by a Sturm count; the chain's top frequency
  ``w_top`` when ``w_e`` is above it or when the chain starts away from rest (``phi0`` or
  ``dphi0`` nonzero: the initial state excites every mode);
* the forced response at ``min(w_e, w_top)``.

``h = min(sqrt(12 phase_error / (w_m^3 T)), sqrt(12 phase_error) / min(w_e, w_top))``, and
the output spacing is split into ``ceil(dt / h)`` substeps. A run that would take more than
:data:`MAX_WORK` link-steps is refused with the numbers and the remedies. For a move from
rest (a continuous velocity) the cart's acceleration at each inner node is its mean over the
step around it (:func:`step_mean_acceleration`), so that jumps between nodes keep the scheme
second order; other motions are sampled at the nodes.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core.errors import TooLargeError
from ..model.damping import Damping
from ..model.linear import offsets_to_angles, to_banded
from .excitations import Excitation

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = [
    "MAX_WORK",
    "top_frequency",
    "highest_mode_below",
    "phase_lag",
    "newmark_substeps",
    "newmark",
    "string_damping",
    "step_mean_acceleration",
]

Array = NDArray[np.float64]

#: Largest number of link-steps (inner steps times links) the Newmark integrator takes
#: before refusing (about 20 ns each: a minute or two of computing).
MAX_WORK: float = 5e9

#: Inner steps per block: the excitation is evaluated one block at a time.
_BLOCK = 1 << 17


def _eigenfrequency(chain: Chain, index: int) -> float:
    from ..spectrum.eigvals import eigenvalues_by_index

    d, e = chain.linear().symmetric_tridiagonal
    lam = eigenvalues_by_index(d, e, [index])
    return float(np.sqrt(max(float(lam[0]), 0.0)))


def top_frequency(chain: Chain) -> float:
    """The chain's highest natural frequency, rad/s (O(n): one eigenvalue by index)."""
    return _eigenfrequency(chain, chain.n - 1)


def highest_mode_below(chain: Chain, omega: float) -> float:
    """The highest natural frequency below ``omega`` (0 if none), rad/s: a Sturm count and
    one eigenvalue by index, O(n)."""
    k = int(np.atleast_1d(chain.sturm_count([omega]))[0])
    return _eigenfrequency(chain, k - 1) if k > 0 else 0.0


def phase_lag(omega: float, h: float, span: float) -> float:
    """Newmark's accumulated phase lag, rad, of a free mode at ``omega`` over ``span`` s."""
    wh = omega * h
    return float((wh - 2 * np.arctan(wh / 2)) * span / h) if h > 0 else 0.0  # ~ T w^3 h^2/12


def newmark_substeps(
    chain: Chain,
    exc: Excitation,
    dt: float,
    nt: int,
    free: bool,
    phase_error: float,
    substeps: int | None,
) -> tuple[int, dict[str, Any]]:
    """Substeps per output interval and a description of the accuracy (``info``)."""
    span = dt * (nt - 1)
    w_top = top_frequency(chain)
    w_exc = 2 * np.pi * exc.max_frequency(level=phase_error)
    w_forced = min(w_exc, w_top)
    if free or w_exc >= w_top:
        w_mode = w_top
    else:
        w_mode = highest_mode_below(chain, w_exc)
    limits = [dt]
    if w_mode > 0:
        limits.append(np.sqrt(12 * phase_error / (w_mode**3 * span)))
    if w_forced > 0:
        limits.append(np.sqrt(12 * phase_error) / w_forced)
    if substeps is None:
        sub = max(1, int(np.ceil(dt / min(limits) * (1 - 1e-12))))
    else:
        sub = substeps
    work = float(sub) * (nt - 1) * chain.n
    if work > MAX_WORK:
        need = sub * (nt - 1)
        core = (
            f"simulate: a phase error below {phase_error:g} rad at {w_mode:.4g} rad/s over "
            f"{span:.4g} s needs Newmark steps of {dt / sub:.3g} s, {need:.3g} steps for "
            f"{chain.n} links ({work:.3g} link-steps, above {MAX_WORK:.0e})"
        )
        err = TooLargeError(
            f"{core}; allow a larger phase_error, give substeps explicitly, shorten the run, "
            'excite a narrower band, or use method="dop853"'
        )
        err.core = core
        raise err
    h = dt / sub
    info = {
        "substeps": sub,
        "step": h,
        "omega_resolved": w_mode,
        "omega_forced": w_forced,
        "omega_top": w_top,
        "omega_excitation": w_exc,
        "phase_error": max(phase_lag(w_mode, h, span), (w_forced * h) ** 2 / 12),
    }
    return sub, info


def string_damping(chain: Chain, d: Damping) -> tuple[Any, Any, Array]:
    """``K_u``, the damping ``C_u`` of the offsets (Rayleigh, joints and drag, sparse) and
    the drag coefficients (the forcing ``c x'``)."""
    from scipy.sparse import diags

    lin = chain.linear()
    n = chain.n
    o = lin.string_stiffness_offdiagonal
    Ku = diags([o, lin.string_stiffness_diagonal, o], [-1, 0, 1], format="csr")
    cdrag = d.drag_coefficients(n) if d.has_drag else np.zeros(n)
    C = (d.alpha * diags([chain.point_masses], [0]) + d.beta * Ku + diags([cdrag], [0])).tocsr()
    if d.has_joints:
        cd, co = d.phi_damping_tridiagonal(chain)
        Cphi = diags([co, cd, co], [-1, 0, 1], format="csr")
        # phi = L^-1 u with L^-1 = diag(1/l) (I - shift): phi_i = (u_i - u_{i-1}) / l_i
        Binv = diags([1 / chain.lengths], [0]) @ diags([np.ones(n), -np.ones(n - 1)], [0, -1])
        C = C + (Binv.T @ Cphi @ Binv)
    return Ku, C.tocsr(), cdrag


def newmark(
    chain: Chain,
    t: Array,
    exc: Excitation,
    d: Damping,
    phi0: Array,
    dphi0: Array,
    sub: int,
    progress: Callable[[int, int], None] | None,
) -> tuple[Array, Array]:
    """Angles and angular velocities on ``t`` with ``sub`` Newmark steps per interval."""
    from scipy.linalg import cholesky_banded

    from ._newmark_jit import newmark_block

    n = chain.n
    m = chain.point_masses
    Ku, C, cdrag = string_damping(chain, d)
    dt = float(t[1] - t[0])
    h = dt / sub
    bw = 2 if d.has_joints else 1
    Meff = (h * h / 4) * Ku + (h / 2) * C + _diag(m, n)
    factor = np.ascontiguousarray(cholesky_banded(to_banded(Meff, bw, 0), lower=True))
    Kb = np.ascontiguousarray(to_banded(Ku, bw, 0))
    Cb = np.ascontiguousarray(to_banded(C, bw, 0))
    _, v0, a0 = exc._pva(t[:1])
    u = np.cumsum(chain.lengths * phi0)
    vel = np.cumsum(chain.lengths * dphi0)
    a = (m * a0[0] + cdrag * v0[0] - C @ vel - Ku @ u) / m
    U = np.empty((t.size, n))
    V = np.empty((t.size, n))
    U[0], V[0] = u, vel
    per = max(1, _BLOCK // sub)  # outputs per block
    k = 1
    while k < t.size:
        nb = min(per, t.size - k)
        j = np.arange(nb * sub + 1)
        inner = t[0] + dt * ((k - 1) + j / sub)
        _, xd, _ = exc._pva(inner)
        xdd = step_mean_acceleration(exc, inner, h)
        newmark_block(
            u, vel, a, m, Kb, Cb, factor, cdrag, xdd, xd, h, sub, U[k : k + nb], V[k : k + nb]
        )
        k += nb
        if progress:
            progress(k - 1, t.size - 1)
    return offsets_to_angles(U, chain.lengths), offsets_to_angles(V, chain.lengths)


def step_mean_acceleration(exc: Excitation, times: Array, h: float) -> Array:
    """The cart's acceleration at ``times`` as its mean over ``[t - h/2, t + h/2]``,
    ``(v(t + h/2) - v(t - h/2)) / h``.

    The trapezoidal rule then receives every velocity change of the cart exactly (the
    boxes tile the run), wherever a jump of the acceleration falls inside a step: sampled
    at the nodes instead, a jump between them moves an impulse of up to ``h |jump| / 2``
    by a step, a first-order error (4.5e-4 to 2.5e-3 of the unshaped residual of shaped and
    minimum-time moves, measured). For a smooth acceleration the mean differs from the
    sample by ``h^2 a'' / 24``, the order of the scheme's own error. Only for a motion whose
    velocity is continuous (:attr:`Excitation.continuous_velocity`: moves from rest); a
    motion cut off at its ends (a sweep, a record) has velocity jumps there, which the mean
    would turn into impulses of the whole jump, so its acceleration is sampled.
    """
    if not getattr(exc, "continuous_velocity", False):
        return np.asarray(exc._pva(times)[2], dtype=float)
    _, lo, _ = exc._pva(times - h / 2)
    _, hi, _ = exc._pva(times + h / 2)
    return np.asarray((hi - lo) / h, dtype=float)


def _diag(values: Array, n: int) -> Any:
    from scipy.sparse import diags

    return diags([values], [0], shape=(n, n))
