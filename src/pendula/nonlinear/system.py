"""The harmonic-balance equations of a chain under a harmonic cart motion (internal core).

The cart moves as ``x(t) = A cos(omega t)``. Every unknown of
:mod:`pendula.nonlinear._residual` (angle, dynamic tension, horizontal position of each
mass) is a truncated Fourier series of ``H`` harmonics; the residuals are evaluated at ``M``
samples per period and projected back on the same harmonics (alternating frequency-time).
The unknowns are scaled to be of like size: ``phi`` in rad, ``tau / (g S_i)``, ``X /
l_ref``; so are the equations (the force rows by ``1 / (g S_i (1/m_i + 1/m_{i-1}))``, the
kinematic rows by ``1 / l_ref``).

The Jacobian is exact to rounding: the pointwise derivatives of the time-domain residuals
are in closed form (``_residual_jit.angle_tension_derivatives``), or with joint dampers
come from complex steps, all links at once, perturbing every ``(2w + 1)``-th link together
(a colouring: row ``i`` depends on links ``i - w .. i + w`` only, so the perturbed links
never share a row; the complex steps are also the closed form's test). Each block is then
``E_plus diag(dr/dq) E G`` with ``G`` the identity, ``omega D`` or ``(omega D)^2`` for a
value, a rate, an acceleration.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..model.damping import Damping
from ._banded import BandedLU, assemble
from ._fourier import FourierBasis
from ._reduced import ReducedLU, reduce_blocks
from ._residual import ChainParameters

__all__ = ["HBSystem"]

Array = NDArray[np.float64]

_H = 1e-30  # complex step: exact first derivatives (no subtraction), any size above 1e-300
#: Links whose pointwise derivatives are taken together: their arrays stay in the caches,
#: and the cost per link stays flat however long the chain.
CHUNK = 1024
#: Factorise the Jacobian with the horizontal harmonics eliminated (False: the full band).
REDUCE = True
#: The angles' and tensions' pointwise derivatives in closed form where the chain has no
#: joint dampers (False: by complex steps, as with them; the closed form's test reference).
CLOSED_FORM = True


@dataclass
class HBSystem:
    """The scaled harmonic-balance residual and its block-banded Jacobian for one chain."""

    params: ChainParameters
    basis: FourierBasis
    l_ref: float
    row_scale: Array = field(init=False)
    # the factorisation's two large temporaries (the Jacobian's blocks and the reduced
    # band), kept for the next factorisation: fresh memory is first touched at ~1-2 GB/s
    # on this VM (a page fault each 4 KB), which at 1e5 links cost a third of a Newton
    # step; held while the system lives, used by one thread at a time (the lock)
    _scratch: dict[str, Array] = field(default_factory=dict, init=False, repr=False,
                                       compare=False)  # fmt: skip
    _lock: threading.Lock = field(default_factory=threading.Lock, init=False, repr=False,
                                  compare=False)  # fmt: skip

    def __post_init__(self) -> None:
        p = self.params
        inv_above = np.concatenate(([0.0], 1.0 / p.m[:-1]))
        self.row_scale = 1.0 / (p.g * p.S * (1.0 / p.m + inv_above))

    @classmethod
    def from_chain(cls, chain: Any, damping: Damping, harmonics: int, samples: int | None = None
                   ) -> HBSystem:  # fmt: skip
        n = chain.n
        m = chain.point_masses
        params = ChainParameters(
            l=np.asarray(chain.lengths, dtype=float),
            m=m,
            S=chain.hanging_masses,
            g=float(chain.g),
            joints=damping.joint_coefficients(n) if damping.has_joints else np.zeros(n),
            drag=damping.drag_coefficients(n) if damping.has_drag else np.zeros(n),
        )
        return cls(params, FourierBasis.make(harmonics, samples), float(np.mean(chain.lengths)))

    # ------------------------------------------------------------------ sizes
    @property
    def n(self) -> int:
        return self.params.n

    @property
    def N(self) -> int:  # noqa: N802 - the harmonic-balance symbol
        return self.basis.size

    @property
    def size(self) -> int:
        """Unknowns (and equations): ``3 n (2H + 1)``."""
        return 3 * self.n * self.N

    @property
    def width(self) -> int:
        """Neighbours each link's equations reach: 2 with joint dampers, else 1."""
        return 2 if self.params.has_joints else 1

    # ------------------------------------------------------------------ conversions
    def split(self, z: Any) -> tuple[Any, Any, Any]:
        """Physical coefficients ``(phi, tau, X)``, each (n, N), of the scaled vector ``z``."""
        Z = z.reshape(self.n, 3, self.N)
        gS = (self.params.g * self.params.S)[:, None]
        return Z[:, 0], Z[:, 1] * gS, Z[:, 2] * self.l_ref

    def join(self, phi: Array, tau: Array, X: Array) -> Array:
        """The scaled vector of the physical coefficients."""
        gS = (self.params.g * self.params.S)[:, None]
        return np.stack((phi, tau / gS, X / self.l_ref), axis=1).reshape(-1)

    def cart(self, amplitude: Any) -> Any:
        """Coefficients of ``x = A cos theta``."""
        x = np.zeros(self.N, dtype=np.result_type(amplitude, float))
        x[1] = amplitude
        return x

    # ------------------------------------------------------------------ residual
    def _samples(self, z: Any, omega: Any) -> tuple[Any, ...]:
        """Samples (M, n), time-major, of ``phi, phi', phi'', tau, X'`` and the coefficients
        (n, N) of ``X`` and ``X''``, in ``z``'s and ``omega``'s common type (real or
        complex)."""
        from . import _residual_jit as jit

        dt = np.result_type(z, omega, float)
        om = dt.type(omega)
        E = self.basis.E
        phi, tau, X = self.split(z)
        ZT = np.ascontiguousarray(np.stack((phi.T, tau.T, X.T)), dtype=dt)  # (3, N, n)
        S = jit.samples(ZT, om, E)
        X = np.ascontiguousarray(X, dtype=dt)
        Xdd = jit.derivative_coefficients(jit.derivative_coefficients(X, om), om)
        return (S[0], S[1], S[2], S[3], S[4], X, Xdd)

    def _time_residual(self, samples: tuple[Any, ...], xdd: Any, kappa: Any,
                       sub: slice = slice(None)) -> tuple[Any, ...]:  # fmt: skip
        """The time residuals ``(Rn, Rd, l sin phi, f^x)``, each (M, links), of links ``sub``
        (a cut chain: its end rows see no neighbour) from their samples (the first five of
        :meth:`_samples`, restricted to ``sub``), the cart's acceleration ``xdd`` and the
        unfolding drag ``kappa``."""
        from . import _residual_jit as jit

        p = self.params
        dt = samples[0].dtype
        drag = np.asarray(p.drag[sub] + kappa * p.m[sub], dtype=dt)
        return tuple(jit.time_residual(p.l[sub], p.m[sub], (p.g * p.S)[sub], p.joints[sub],
                                       drag, *samples[:5], np.asarray(xdd, dtype=dt)))  # fmt: skip

    def residual(self, z: Any, omega: Any, amplitude: Any, kappa: Any = 0.0) -> Any:
        """The scaled residual (size :attr:`size`); complex-safe in every argument."""
        from . import _residual_jit as jit

        b = self.basis
        dt = np.result_type(z, omega, amplitude, kappa, float)
        z = np.asarray(z, dtype=dt)
        samples = self._samples(z, dt.type(omega))
        X, Xdd = samples[5], samples[6]
        xdd = -(omega**2) * amplitude * b.E[:, 1]
        Rn, Rd, Rs, fx = self._time_residual(samples, xdd, kappa)
        w = self.row_scale[:, None]
        RX = (Xdd - jit.analyse(fx, b.E_plus)) * w
        xc = self.cart(amplitude)
        mean_s = jit.analyse(Rs, b.E_plus[:1])[:, 0]
        RX[:, 0] = (X[:, 0] - np.concatenate(([xc[0]], X[:-1, 0])) + mean_s) / self.l_ref
        R = np.stack((jit.analyse(Rn, b.E_plus) * w, jit.analyse(Rd, b.E_plus) * w, RX), axis=1)
        return R.reshape(-1)

    def parameter_derivative(self, z: Array, omega: float, amplitude: float, kappa: float,
                             which: str) -> Array:  # fmt: skip
        """``dR / d(which)`` for ``which`` in omega, amplitude, kappa (complex step)."""
        args: list[Any] = [omega, amplitude, kappa]
        k = ("omega", "amplitude", "kappa").index(which)
        h = _H * max(abs(args[k]), 1.0)
        args[k] = args[k] + 1j * h
        return np.asarray(self.residual(z.astype(complex), *args).imag / h)

    # ------------------------------------------------------------------ Jacobian
    def _pointwise(self, base: list[Any], lo: int, hi: int, xdd: Any, kappa: float, nv: int,
                   colours: int, closed: bool) -> Array:  # fmt: skip
        """Pointwise derivatives ``d[i, part, var, o + w, t]`` of the time residuals (Rn,
        Rd, l sin phi, f^x) of links ``lo .. hi - 1`` with respect to variable ``var`` of
        link ``i + o``: with ``closed`` (no joint dampers) in closed form, else the angles',
        rates' and tensions' by complex steps on every ``(2w + 1)``-th link at once (the
        rows next to ``lo`` and ``hi - 1`` then see a cut chain: the caller drops them)."""
        p = self.params
        w = self.width
        nc = 2 * w + 1
        M = self.basis.samples
        sub = slice(lo, hi)
        links = np.arange(lo, hi)  # colours by the global index: the same in every chunk
        d = np.zeros((hi - lo, 4, nv, nc, M))
        # the rates, accelerations and velocities enter linearly (or as l phi'^2): their
        # derivatives in closed form; the angles' and tensions' too without joint dampers
        # (``_residual_jit.angle_tension_derivatives``), else by complex steps
        phi = base[0][:, sub].real.T
        c, sn = np.cos(phi), np.sin(phi)
        ll = p.l[sub, None]
        d[:, 0, 2, w] = -ll  # d Rn_i / d phi_i''
        if nv > 4:  # d / d V: the drag -b_j V_j / m_j on f^x_j, j = i (and i - 1 in dx_i)
            bm = ((p.drag[sub] + kappa * p.m[sub]) / p.m[sub])[:, None]
            d[:, 3, 4, w] = -bm
            d[:, 0, 4, w] = c * bm
            d[:, 1, 4, w] = sn * bm
            d[1:, 0, 4, w - 1] = -c[1:] * bm[:-1]
            d[1:, 1, 4, w - 1] = -sn[1:] * bm[:-1]
        if closed:
            from ._residual_jit import angle_tension_derivatives

            d[:, 1, 1, w] = 2.0 * ll * base[1][:, sub].T  # d Rd_i / d phi_i' = 2 l phi'
            drag = np.asarray(p.drag + kappa * p.m, dtype=float)
            angle_tension_derivatives(p.l, p.m, p.g * p.S, drag, base[0], base[3], base[4],
                                      np.asarray(xdd, dtype=float), lo, d)  # fmt: skip
            return d
        for vi in [0, 1, 3]:
            for colour in range(colours):
                pert = [np.array(s[:, sub]) for s in base]  # copies: base stays
                pert[vi][:, links % nc == colour] += 1j * _H
                res = self._time_residual(tuple(pert), xdd, kappa, sub)
                parts = np.stack(res).imag.transpose(2, 0, 1) / _H  # (links, part, M)
                for oi in range(nc):
                    rows = (links + oi - w) % nc == colour
                    d[rows, :, vi, oi] = parts[rows]
        return d

    def jacobian_blocks(self, z: Array, omega: float, amplitude: float, kappa: float = 0.0,
                        out: Array | None = None) -> Array:  # fmt: skip
        """Blocks ``(n, 2w + 1, 3N, 3N)``: block ``[i, o + w]`` is ``dR_i / dz_{i+o}`` (into
        ``out``, of that size, if given)."""
        from ._band_jit import fill_blocks

        b = self.basis
        n, N, w = self.n, self.N, self.width
        nc = 2 * w + 1
        colours = min(nc, n)  # fewer links than colours: each link its own
        p = self.params
        closed = CLOSED_FORM and not p.has_joints
        # the samples, complex where the derivatives are complex steps (joint dampers)
        base = list(self._samples(np.asarray(z, dtype=float if closed else complex),
                                  omega)[:5])  # fmt: skip
        xdd = -(omega**2) * amplitude * b.E[:, 1]
        names = ["phi", "dphi", "ddphi", "tau"]
        if np.any(p.drag) or kappa:
            names.append("V")
        kinds = np.array([{"phi": 0, "dphi": 1, "ddphi": 2, "tau": 3, "V": 4}[k] for k in names])
        if out is None:
            blocks = np.zeros((n, nc, 3, N, 3, N))
        else:
            blocks = out.reshape(n, nc, 3, N, 3, N)
            blocks.fill(0.0)
        halo = 2 * w  # row i's residuals reach links i - w .. i + w
        for a in range(0, n, CHUNK):
            e = min(a + CHUNK, n)
            lo, hi = max(a - halo, 0), min(e + halo, n)
            d = self._pointwise(base, lo, hi, xdd, kappa, len(names), colours, closed)
            d = d[a - lo : e - lo]
            # E_plus diag(d) E G for every (part, variable, offset) that is not zero, added
            # into its block (in numba: the DFT of each derivative's samples, O(N^2) a block)
            live = np.any(d != 0, axis=(0, 4))
            fill_blocks(d, live, kinds, b.harmonics, float(omega), p.g * p.S, self.row_scale,
                        self.l_ref, w, a, blocks[a:e])  # fmt: skip
        Dw = omega * b.D
        # the X rows' linear parts: X_i'' for the harmonics, X_i - X_{i-1} for the mean
        acc = (Dw @ Dw) * self.l_ref
        acc[0] = 0.0
        blocks[:, w, 2, :, 2] += self.row_scale[:, None, None] * acc
        blocks[:, w, 2, 0, 2, 0] += 1.0
        blocks[1:, w - 1, 2, 0, 2, 0] -= 1.0
        return blocks.reshape(n, nc, 3 * N, 3 * N)

    def factor(
        self, z: Array, omega: float, amplitude: float, kappa: float = 0.0,
        pin: int | None = None, sigma: float = 1.0,
    ) -> BandedLU | ReducedLU:  # fmt: skip
        """The factorised Jacobian (``sigma`` added on the diagonal at index ``pin``: see
        :mod:`pendula.nonlinear.backbone`): the horizontal harmonics eliminated link by link
        (:mod:`pendula.nonlinear._reduced`), else the full band; factorised in its own band
        storage (peak memory the band and the blocks, ~72 n B^2 bytes)."""
        n, nc, B, q = self.n, 2 * self.width + 1, 3 * self.N, 2 * self.N
        with self._lock:
            blocks = self.jacobian_blocks(z, omega, amplitude, kappa,
                                          out=self._buffer("blocks", (n, nc, B, B)))  # fmt: skip
            if pin is not None:
                blocks[pin // B, self.width, pin % B, pin % B] += sigma
            if REDUCE:
                band = self._buffer("band", (n * q, 3 * ((self.width + 1) * q - 1) + 1))
                reduced = reduce_blocks(blocks, self.width, self.N, band)
                if reduced is not None:
                    return reduced
            ab, kl = assemble(blocks, self.width)
        return BandedLU.factor(ab, kl, overwrite=True)

    def _buffer(self, name: str, shape: tuple[int, ...]) -> Array:
        """The scratch array ``name`` of ``shape`` (contents undefined), kept for reuse."""
        buf = self._scratch.get(name)
        if buf is None or buf.shape != shape:
            buf = self._scratch[name] = np.empty(shape)
        return buf
