"""The :class:`Chain`: an immutable, validated chain of pendulums hanging from a cart.

Conventions (see also ``PHYSICS.md`` in the project's shared notes):

* link ``i`` (``i = 1`` at the cart, ``n`` at the bottom) is massless and rigid, of length
  ``lengths[i-1]``, and carries a point mass ``masses[i-1]`` at its lower end;
* the payload is a point mass added to the last mass;
* ``S_k`` (:attr:`Chain.hanging_masses`) is the mass hanging below joint ``k``, payload
  included, and ``g S_k`` is the tension of link ``k`` at rest;
* the paper's normalisation uses the first link's mass and length:
  ``rho = payload / masses[0]`` and ``omega0 = sqrt(rho g / lengths[0])``;
* optionally (rigid-body links, :mod:`pendula.model.rigid`) each link has its own mass,
  centre of mass and moment of inertia, and each bob a moment of inertia about its centre;
  the bob is fixed to the lower end of its link and turns with it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ..core.units import check_memory
from .rigid import RIGID_FIELDS, rigid_field

if TYPE_CHECKING:  # pragma: no cover - imports for type checkers only
    from ..frequency.frf import FrequencyResponse
    from ..frequency.poles import PoleZeroMap
    from ..lattice.bands import BandGaps
    from ..lattice.equivalent import EquivalentLattice
    from ..spectrum.modes import Modes
    from ..time.excitations import Excitation
    from ..time.simulate import Simulation
    from .damping import Damping
    from .linear import LinearModel

__all__ = ["Chain"]

#: Largest number of links a chain may have. The O(n) analyses of a chain (Sturm counts, its
#: lowest modes, band gaps, the response of a few masses) peak at about 100 bytes per link
#: (measured), so about 2 GiB at this size, within :data:`pendula.core.units.MEMORY_LIMIT_BYTES`
#: (4 GiB); results that grow with n times the frequencies are checked against that limit.
MAX_LINKS = 20_000_000


#: The squared frequency scales ``g S_k / (l_k m_j)`` of a chain must lie within
#: ``[1 / SCALE_LIMIT, SCALE_LIMIT]`` rad^2/s^2: the eigenvalue solvers square them (LAPACK's
#: bisection pivots and :mod:`pendula.spectrum.eigvals` use ``e^2``), and a square of a number
#: above 1e154 overflows a float.
SCALE_LIMIT = 1e150


def _check_scale(
    m: NDArray[np.float64], ell: NDArray[np.float64], payload: float, g: float
) -> None:
    """Refuse masses, lengths, payload and g whose squared frequencies overflow."""
    with np.errstate(all="ignore"):
        pm = m.copy()
        pm[-1] += payload
        hang = np.cumsum(pm[::-1])[::-1]
        k = g * hang / ell
        for worst in (k / m, k[1:] / m[:-1]):
            out = ~((worst <= SCALE_LIMIT) & (worst >= 1 / SCALE_LIMIT))
            if out.any():
                break
    if out.any():
        bad = float(worst[out][0])
        raise ParameterError(
            "masses, lengths, payload, g",
            f"values whose squared frequencies g S_k / (l_k m_k) lie within "
            f"1e-150..1e150 rad^2/s^2 (got {bad:.3g}; the eigenvalue solvers square them)",
        )


def _check_rigid_scale(c: Chain) -> None:
    """Refuse rigid-body fields whose bodies' squared frequencies ``g m s / I`` (or
    inertias, which the generalised eigenproblem's Cholesky factor squares) overflow."""
    with np.errstate(all="ignore"):
        hang = c.hanging_masses
        r, cc, ell = c.link_masses, c.link_centers, c.lengths
        inertia = c.link_inertias + c.bob_inertias + (r * cc * cc + hang) * ell * ell
        w2 = c.g * (r * cc + hang) * ell / inertia
        out = ~((w2 <= SCALE_LIMIT) & (w2 >= 1 / SCALE_LIMIT) & (inertia <= SCALE_LIMIT))
    if out.any():
        i = int(np.flatnonzero(out)[0])
        raise ParameterError(
            "link_masses, link_inertias, bob_inertias",
            "values whose bodies' inertias about their joints stay <= 1e150 kg m^2 and whose "
            "squared frequencies g (m s)_k / I_k lie within 1e-150..1e150 rad^2/s^2 "
            f"(link {i + 1}: I = {float(inertia[i]):.3g} kg m^2, {float(w2[i]):.3g} rad^2/s^2; "
            "the eigenvalue solvers square them)",
        )


def _frozen(a: NDArray[np.float64]) -> NDArray[np.float64]:
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


@dataclasses.dataclass(frozen=True, eq=False, repr=False)
class Chain:
    """A chain of ``n`` pendulums hanging from a cart, in SI units.

    Parameters
    ----------
    masses : array_like of float, shape (n,)
        Mass carried at the lower end of each link, kg, from the cart down. Each > 0.
    lengths : array_like of float, shape (n,)
        Length of each link, m. Each > 0. A scalar is broadcast to every link.
    payload : float, default 0
        Payload mass added to the last mass, kg (>= 0).
    g : float, default 9.81
        Gravitational acceleration, m/s^2 (> 0).
    name : str, optional
        A label carried into results and files.
    link_masses : array_like of float, default 0
        Mass of each link itself, kg (>= 0); a scalar is broadcast.
    link_centers : array_like of float, default 0.5
        Each link's centre of mass as a fraction of its length from its upper joint
        (in [0, 1]; 0.5 for a uniform rod).
    link_inertias : array_like of float, default 0
        Each link's moment of inertia about its centre of mass, kg m^2 (>= 0; a uniform rod
        of mass ``r`` and length ``l`` has ``r l^2 / 12``).
    bob_inertias : array_like of float, default 0
        Each bob's moment of inertia about its own centre, kg m^2 (>= 0; a solid sphere of
        mass ``m`` and radius ``a`` has ``2 m a^2 / 5``). The bob turns with its link.

    With all four at their defaults the chain is the paper's point-mass chain
    (:attr:`is_rigid` False) and every analysis takes the point-mass path unchanged; see
    :mod:`pendula.model.rigid` for the rigid-body model.

    Examples
    --------
    >>> from pendula import Chain
    >>> c = Chain(masses=[1.0, 0.5, 1.0], lengths=0.2, payload=10.0)
    >>> c.n, c.rho
    (3, 10.0)
    >>> [float(s) for s in c.hanging_masses]
    [12.5, 11.5, 11.0]
    >>> c2 = c.with_(payload=20.0)
    >>> c2.payload, c.payload
    (20.0, 10.0)
    """

    masses: NDArray[np.float64]
    lengths: NDArray[np.float64]
    payload: float = 0.0
    g: float = 9.81
    name: str = ""
    link_masses: NDArray[np.float64] = dataclasses.field(default_factory=lambda: np.zeros(0))
    link_centers: NDArray[np.float64] = dataclasses.field(default_factory=lambda: np.zeros(0))
    link_inertias: NDArray[np.float64] = dataclasses.field(default_factory=lambda: np.zeros(0))
    bob_inertias: NDArray[np.float64] = dataclasses.field(default_factory=lambda: np.zeros(0))

    def __init__(
        self,
        masses: ArrayLike,
        lengths: ArrayLike,
        payload: float = 0.0,
        g: float = 9.81,
        name: str = "",
        *,
        link_masses: ArrayLike = 0.0,
        link_centers: ArrayLike = 0.5,
        link_inertias: ArrayLike = 0.0,
        bob_inertias: ArrayLike = 0.0,
    ) -> None:
        m = v.positive_array("masses", masses)
        if m.size > MAX_LINKS:
            raise ParameterError("n (number of links)", f"<= {MAX_LINKS}", m.size)
        if np.ndim(lengths) == 0:
            ell = np.full(m.size, v.positive_scalar("lengths", lengths))
        else:
            ell = v.positive_array("lengths", lengths)
            if ell.size != m.size:
                raise ParameterError(
                    "lengths",
                    f"of the same length as masses ({m.size})",
                    detail=f"got {ell.size} lengths",
                )
        object.__setattr__(self, "masses", _frozen(m))
        object.__setattr__(self, "lengths", _frozen(ell))
        object.__setattr__(self, "payload", v.nonnegative_scalar("payload", payload))
        object.__setattr__(self, "g", v.positive_scalar("g", g))
        object.__setattr__(self, "name", str(name))
        given = {
            "link_masses": link_masses,
            "link_centers": link_centers,
            "link_inertias": link_inertias,
            "bob_inertias": bob_inertias,
        }
        for key, val in given.items():
            object.__setattr__(self, key, rigid_field(key, val, m.size))

    # ------------------------------------------------------------------ constructors
    @classmethod
    def uniform(
        cls, n: int, mass: float = 1.0, length: float = 1.0, payload: float = 0.0, g: float = 9.81
    ) -> Chain:
        """A uniform chain (the paper's case I): ``n`` equal masses on equal links.

        >>> Chain.uniform(4, mass=0.1, length=0.05, payload=1.0).rho
        10.0
        """
        n = v.positive_int("n", n)
        if n > MAX_LINKS:
            raise ParameterError("n", f"an integer from 1 to {MAX_LINKS}", n)
        mass = v.positive_scalar("mass", mass)
        length = v.positive_scalar("length", length)
        check_memory(16.0 * n, f"a chain of {n} links")
        return cls(np.full(n, mass), np.full(n, length), payload=payload, g=g)

    @classmethod
    def periodic(
        cls,
        n: int,
        masses: Sequence[float] | float = 1.0,
        lengths: Sequence[float] | float = 1.0,
        payload: float = 0.0,
        g: float = 9.81,
        **rigid: Any,
    ) -> Chain:
        """A chain whose masses and lengths repeat a pattern from the cart down.

        The pattern may have any period; ``masses`` and ``lengths`` are repeated (and the
        last repetition truncated) to fill ``n`` links. Case II of the paper is
        ``masses=[m, mu*m]``, case III is ``lengths=[l, kappa*l]``. The rigid-body fields
        (``link_masses=``, ...) may be given as patterns too.

        >>> c = Chain.periodic(5, masses=[1.0, 0.25], payload=1000.0)
        >>> c.masses.tolist()
        [1.0, 0.25, 1.0, 0.25, 1.0]
        """
        n = v.positive_int("n", n)
        if n > MAX_LINKS:
            raise ParameterError("n", f"an integer from 1 to {MAX_LINKS}", n)
        pm = v.positive_array("masses", masses)
        pl = v.positive_array("lengths", lengths)
        check_memory(16.0 * n, f"a chain of {n} links")
        reps_m = -(-n // pm.size)
        reps_l = -(-n // pl.size)
        unknown = set(rigid) - set(RIGID_FIELDS)
        if unknown:
            raise ParameterError("keyword", f"one of {sorted(RIGID_FIELDS)}", sorted(unknown)[0])
        kw: dict[str, Any] = {}
        for key, val in rigid.items():
            if np.ndim(val) == 0:
                kw[key] = val
            else:
                pat = v.finite_array(key, val)
                kw[key] = np.tile(pat, -(-n // max(pat.size, 1)))[:n] if pat.size else pat
        return cls(np.tile(pm, reps_m)[:n], np.tile(pl, reps_l)[:n], payload=payload, g=g, **kw)

    @classmethod
    def from_ratios(
        cls,
        n: int,
        mu: float = 1.0,
        kappa: float = 1.0,
        rho: float = 0.0,
        mass: float = 1.0,
        length: float = 1.0,
        g: float = 9.81,
    ) -> Chain:
        """The paper's non-dimensional chains: masses ``m, mu m``, lengths ``l, kappa l``.

        ``payload = rho * mass``. ``mu = kappa = 1`` is case I, ``kappa = 1`` case II and
        ``mu = 1`` case III.

        >>> c = Chain.from_ratios(15, mu=0.25, rho=1e3)
        >>> c.payload, c.masses[:3].tolist()
        (1000.0, [1.0, 0.25, 1.0])
        """
        mu = v.positive_scalar("mu", mu)
        kappa = v.positive_scalar("kappa", kappa)
        rho = v.nonnegative_scalar("rho", rho)
        mass = v.positive_scalar("mass", mass)
        length = v.positive_scalar("length", length)
        return cls.periodic(n, [mass, mu * mass], [length, kappa * length], payload=rho * mass, g=g)

    def with_(self, **changes: Any) -> Chain:
        """A copy with some parameters changed (``masses``, ``lengths``, ``payload``, ``g``,
        ``name`` and the rigid-body fields); the original is unchanged. Rigid-body fields
        given per link must match the new number of links."""
        allowed = {"masses", "lengths", "payload", "g", "name", *RIGID_FIELDS}
        unknown = set(changes) - allowed
        if unknown:
            raise ParameterError("with_() keyword", f"one of {sorted(allowed)}", sorted(unknown)[0])
        kw: dict[str, Any] = {
            "masses": self.masses,
            "lengths": self.lengths,
            "payload": self.payload,
            "g": self.g,
            "name": self.name,
        }
        for key in RIGID_FIELDS:
            arr = getattr(self, key)
            kw[key] = float(arr[0]) if arr.strides == (0,) else arr
        kw.update(changes)
        return Chain(**kw)

    # ------------------------------------------------------------------ derived quantities
    @property
    def is_rigid(self) -> bool:
        """True when any link has mass or inertia, or any bob inertia (the rigid-body model
        of :mod:`pendula.model.rigid`); False for the paper's point-mass chain."""
        cached = self.__dict__.get("_is_rigid")
        if cached is None:

            def positive(a: NDArray[np.float64]) -> bool:
                # a scalar broadcast (the default) is checked without an O(n) temporary
                return bool(a[0] > 0) if a.strides == (0,) else bool(np.any(a > 0))

            cached = any(positive(getattr(self, k)) for k in RIGID_FIELDS if k != "link_centers")
            object.__setattr__(self, "_is_rigid", cached)
        return bool(cached)

    @property
    def n(self) -> int:
        """Number of links (and masses)."""
        return int(self.masses.size)

    @property
    def point_masses(self) -> NDArray[np.float64]:
        """Masses of the beads, kg, with the payload added to the last one."""
        m = self.masses.copy()
        m[-1] += self.payload
        return m

    @property
    def hanging_masses(self) -> NDArray[np.float64]:
        """``S_k``: mass hanging below joint ``k`` (payload included), kg."""
        return np.cumsum(self.point_masses[::-1])[::-1]

    @property
    def tensions(self) -> NDArray[np.float64]:
        """Static tension of each link, ``g S_k``, N."""
        return self.g * self.hanging_masses

    @property
    def total_length(self) -> float:
        """Length from the cart to the payload, m."""
        return float(self.lengths.sum())

    @property
    def total_mass(self) -> float:
        """Mass of the chain and payload, kg."""
        return float(self.masses.sum() + self.payload)

    @property
    def reference_mass(self) -> float:
        """``m`` of the paper's normalisation: the first link's mass, kg."""
        return float(self.masses[0])

    @property
    def reference_length(self) -> float:
        """``l`` of the paper's normalisation: the first link's length, m."""
        return float(self.lengths[0])

    @property
    def rho(self) -> float:
        """Payload ratio ``rho = payload / m``."""
        return self.payload / self.reference_mass

    @property
    def omega0(self) -> float:
        """The paper's reference frequency ``sqrt(rho g / l)``, rad/s.

        With no payload (``rho = 0``) the paper's definition vanishes; pendula then uses
        ``sqrt(g / l)`` (as if ``rho = 1``) so that non-dimensional views stay defined.
        """
        rho = self.rho if self.payload > 0 else 1.0
        return float(np.sqrt(rho * self.g / self.reference_length))

    # ------------------------------------------------------------------ comparisons
    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Chain):
            return NotImplemented
        return (
            np.array_equal(self.masses, other.masses)
            and np.array_equal(self.lengths, other.lengths)
            and self.payload == other.payload
            and self.g == other.g
            and all(np.array_equal(getattr(self, k), getattr(other, k)) for k in RIGID_FIELDS)
        )

    def __hash__(self) -> int:
        base = (self.masses.tobytes(), self.lengths.tobytes(), self.payload, self.g)
        if not self.is_rigid:
            return hash(base)
        rigid = tuple(np.ascontiguousarray(getattr(self, k)).tobytes() for k in RIGID_FIELDS)
        return hash(base + rigid)

    def __repr__(self) -> str:
        def short(a: NDArray[np.float64]) -> str:
            if a.size <= 4:
                return "[" + ", ".join(f"{x:g}" for x in a) + "]"
            return "[" + ", ".join(f"{x:g}" for x in a[:3]) + f", ... ({a.size})]"

        label = f"{self.name!r}, " if self.name else ""
        rigid = ""
        for key, (default, _) in RIGID_FIELDS.items():
            arr = getattr(self, key)
            if np.any(arr != default):
                rigid += f", {key}={arr[0]:g}" if arr.strides == (0,) else f", {key}={short(arr)}"
        return (
            f"Chain({label}n={self.n}, masses={short(self.masses)}, "
            f"lengths={short(self.lengths)}, payload={self.payload:g}, g={self.g:g}{rigid})"
        )

    # ------------------------------------------------------------------ files
    def to_dict(self) -> dict[str, Any]:
        """A plain dictionary (lists of floats) describing the chain."""
        from .io import chain_to_dict

        return chain_to_dict(self)

    def save(self, path: str | Path) -> Path:
        """Write the chain to a TOML or JSON file (by extension), atomically."""
        from .io import save_chain

        return save_chain(self, path)

    @classmethod
    def load(cls, path: str | Path) -> Chain:
        """Read a chain from a TOML or JSON file (see :func:`pendula.model.io.load_chain`)."""
        from .io import load_chain

        return load_chain(path)

    # ------------------------------------------------------------------ analyses
    def linear(self) -> LinearModel:
        """The exact linear model (tridiagonal structure); see :class:`pendula.LinearModel`.

        Built once per chain (the chain is immutable) and shared by its analyses."""
        model = self.__dict__.get("_linear")
        if model is None:
            from .linear import LinearModel

            # every analysis starts here: refuse a chain whose numbers overflow them
            _check_scale(self.masses, self.lengths, self.payload, self.g)
            if self.is_rigid:
                _check_rigid_scale(self)

            model = LinearModel(self)
            object.__setattr__(self, "_linear", model)
        return model

    def modes(
        self,
        k: int | None = None,
        band: tuple[float, float] | None = None,
        unit: str = "rad/s",
        shapes: bool = False,
    ) -> Modes:
        """Natural frequencies (and mode shapes); see :func:`pendula.compute_modes`."""
        from ..spectrum.modes import compute_modes

        return compute_modes(self, k=k, band=band, unit=unit, shapes=shapes)

    def sturm_count(self, frequency: ArrayLike, unit: str = "rad/s") -> int | NDArray[np.int64]:
        """Number of natural frequencies below ``frequency``, in O(n) per frequency; see
        :func:`pendula.sturm_count`."""
        from ..spectrum.sturm import sturm_count

        return sturm_count(self, frequency, unit=unit)

    def frequency_response(
        self,
        frequencies: ArrayLike,
        unit: str = "rad/s",
        output: str = "angle",
        masses: Any = "payload",
        input: str = "displacement",  # noqa: A002 - the natural name
        damping: Damping | dict[str, Any] | None = None,
        equivalent: bool = False,
        progress: Callable[[int, int], None] | None = None,
    ) -> FrequencyResponse:
        """Frequency response to the cart's motion; see :func:`pendula.frequency_response`."""
        from ..frequency.frf import frequency_response

        return frequency_response(
            self,
            frequencies,
            unit=unit,
            output=output,
            masses=masses,
            input=input,
            damping=damping,
            equivalent=equivalent,
            progress=progress,
        )

    def transfer_function_poles(self, damping: Damping | None = None) -> PoleZeroMap:
        """Poles (and end-to-end zeros) in the s plane; see :func:`pendula.pole_zero_map`."""
        from ..frequency.poles import pole_zero_map

        return pole_zero_map(self, damping=damping)

    def equivalent_lattice(self, exact: bool = False) -> EquivalentLattice:
        """The paper's equivalent spring-mass lattice; see :func:`pendula.equivalent_lattice`."""
        from ..lattice.equivalent import equivalent_lattice

        return equivalent_lattice(self, exact=exact)

    def band_gaps(self) -> BandGaps:
        """Band gaps of the large-payload lattice; see :func:`pendula.band_gaps`."""
        from ..lattice.bands import band_gaps

        return band_gaps(self)

    def simulate(
        self,
        t: ArrayLike,
        excitation: Excitation | None = None,
        nonlinear: bool = False,
        damping: Damping | dict[str, Any] | None = None,
        phi0: ArrayLike | float = 0.0,
        dphi0: ArrayLike | float = 0.0,
        method: str | None = None,
        rtol: float = 1e-9,
        atol: float = 1e-12,
        substeps: int | None = None,
        phase_error: float = 1e-3,
        progress: Callable[[int, int], None] | None = None,
    ) -> Simulation:
        """Time-domain simulation driven by the cart's motion; see :func:`pendula.simulate`."""
        from ..time.simulate import simulate

        return simulate(
            self,
            t,
            excitation,
            nonlinear=nonlinear,
            damping=damping,
            phi0=phi0,
            dphi0=dphi0,
            method=method,
            rtol=rtol,
            atol=atol,
            substeps=substeps,
            phase_error=phase_error,
            progress=progress,
        )

    def _repr_html_(self) -> str:
        """The chain as a compact HTML table (notebooks)."""
        from ..core.html import chain_html

        return chain_html(self)
