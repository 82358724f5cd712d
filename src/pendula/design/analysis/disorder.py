"""Disorder physics: Lyapunov exponents and localisation lengths of random chains.

In the large-payload (uniform-tension) limit the chain is the beaded string of masses
``m_i`` and springs ``k_i = g m_t / l_i`` (PHYSICS.md). Bead ``i`` obeys
``k_{i+1} (u_{i+1} - u_i) - k_i (u_i - u_{i-1}) = -w^2 m_i u_i``, a two-term recursion whose
transfer matrices are multiplied from the cart down, O(n) per frequency, renormalised as
they grow (compiled, parallel over frequencies). The growth rate of ``|(u_i, u_{i-1})|`` per
link is the Lyapunov exponent ``gamma`` (nepers per link; Furstenberg's theorem makes it the
same for almost every realisation of a long random chain); ``1 / gamma`` is the
localisation length in links.

For a periodic chain ``gamma`` is the complex band structure's attenuation per cell over the
links per cell (:func:`pendula.complex_bands`): zero in the pass bands, positive in the gaps.
Disorder makes ``gamma`` positive in the pass bands too (every mode localised: a long
disordered chain isolates even there) and, by smearing the band edges, lowers the
attenuation near the edges of the gap: :func:`disorder_gap_map` shows both against the
disorder strength, with the gap edges of finite random chains.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...core import validate as v
from ...core.errors import ParameterError
from ...core.results import Result
from ...core.units import check_memory, check_unit, to_rad_s
from ...model.rigid import require_point_masses
from ._mc_kernels import lyapunov_string

if TYPE_CHECKING:  # pragma: no cover
    from ...model.chain import Chain

__all__ = [
    "LyapunovSpectrum",
    "lyapunov_exponent",
    "disorder_lyapunov",
    "weak_disorder_lyapunov",
    "DisorderGapMap",
    "disorder_gap_map",
    "random_chain",
]


@dataclass(frozen=True, repr=False)
class LyapunovSpectrum(Result):
    """Lyapunov exponent per link against frequency.

    Attributes
    ----------
    frequencies, unit, omega
        The frequencies (in ``unit`` and rad/s).
    gamma : ndarray
        Lyapunov exponent, nepers per link.
    periodic_gamma : ndarray or None
        The periodic (undisordered) chain's attenuation per cell over its links per cell.
    perturbative : ndarray or None
        The weak-disorder prediction (:func:`weak_disorder_lyapunov`) where it applies.
    links : int
        Links in the product; ``mean_length`` their mean length, m.
    """

    frequencies: NDArray[np.float64]
    unit: str
    omega: NDArray[np.float64]
    gamma: NDArray[np.float64]
    links: int
    mean_length: float
    omega0: float
    periodic_gamma: NDArray[np.float64] | None = None
    perturbative: NDArray[np.float64] | None = None
    label: str = ""

    @property
    def localisation_links(self) -> NDArray[np.float64]:
        """Localisation length ``1 / gamma``, links (inf where ``gamma = 0``)."""
        with np.errstate(divide="ignore"):
            return np.asarray(1.0 / np.abs(self.gamma))

    @property
    def localisation_length(self) -> NDArray[np.float64]:
        """Localisation length in metres (links times the mean link length)."""
        return self.localisation_links * self.mean_length

    def isolation_db(self, links: int) -> NDArray[np.float64]:
        """Typical attenuation of ``links`` links, dB (<= 0): ``-8.686 links gamma``."""
        return -20.0 / np.log(10.0) * links * self.gamma

    def __repr__(self) -> str:
        return (
            f"LyapunovSpectrum({self.label or 'chain'}, {self.links} links, "
            f"{self.frequencies.size} frequencies {self.frequencies[0]:.4g}.."
            f"{self.frequencies[-1]:.4g} {self.unit})"
        )

    def to_xarray(self) -> Any:
        import xarray as xr

        data = {
            "gamma": ("frequency", self.gamma, {"units": "Np/link"}),
            "localisation_links": ("frequency", self.localisation_links, {"units": "links"}),
            "omega": ("frequency", self.omega, {"units": "rad/s"}),
        }
        if self.periodic_gamma is not None:
            data["periodic_gamma"] = ("frequency", self.periodic_gamma, {"units": "Np/link"})
        if self.perturbative is not None:
            data["perturbative"] = ("frequency", self.perturbative, {"units": "Np/link"})
        return xr.Dataset(
            data,
            coords={"frequency": ("frequency", self.frequencies, {"units": self.unit})},
            attrs={"links": self.links, "omega0": self.omega0, "label": self.label},
        )

    def plot(self, ax: Any = None) -> Any:
        from ...plotting.tolerance import plot_lyapunov

        return plot_lyapunov(self, ax=ax)


def _string(chain: Chain) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    if chain.payload <= 0:
        raise ParameterError("payload", "> 0 (the large-payload, uniform-tension string)", 0.0)
    return chain.g * chain.payload / chain.lengths, chain.masses


def _periodic_gamma(chain: Chain, w: NDArray[np.float64]) -> NDArray[np.float64] | None:
    from ...lattice.bands import MAX_CELL, complex_bands
    from ...lattice.equivalent import detect_period

    p = detect_period(chain.masses, chain.lengths)
    if p > MAX_CELL:
        return None
    return np.asarray(complex_bands(chain, w).alpha / p)


def lyapunov_exponent(
    chain: Chain, frequencies: ArrayLike, unit: str = "rad/s", discard: float = 0.5
) -> LyapunovSpectrum:
    """Lyapunov exponent per link of ``chain``'s transfer-matrix product (large-payload
    string), at each frequency.

    The growth is measured after the first ``discard`` fraction of the links (the transient
    towards the growing solution). For a periodic chain the result equals
    :func:`pendula.complex_bands`' attenuation per cell over the links per cell.

    >>> from pendula import Chain
    >>> ls = lyapunov_exponent(Chain.from_ratios(4000, mu=0.25, rho=1e3), [1.0, 2.0], "Omega")
    >>> [round(float(g), 3) for g in ls.gamma]   # complex_bands: 0 and 1.317 per cell of 2
    [0.0, 0.658]
    """
    require_point_masses(chain, "lyapunov_exponent")
    unit = check_unit(unit)
    f = v.frequencies("frequencies", frequencies)
    discard = float(discard)
    if not 0 <= discard < 1:
        raise ParameterError("discard", "a fraction from 0 to below 1", discard)
    if chain.n < 4:
        raise ParameterError("chain", "at least 4 links for a transfer-matrix product", chain.n)
    w = to_rad_s(f, unit, chain.omega0)
    k, m = _string(chain)
    gamma = lyapunov_string(k, m, w, discard)
    return LyapunovSpectrum(
        frequencies=f, unit=unit, omega=w, gamma=np.maximum(gamma, 0.0), links=chain.n,
        mean_length=float(chain.lengths.mean()), omega0=chain.omega0,
        periodic_gamma=_periodic_gamma(chain, w), label=chain.name,
    )  # fmt: skip


def random_chain(
    chain: Chain,
    links: int,
    mass_disorder: float = 0.0,
    length_disorder: float = 0.0,
    distribution: str = "uniform",
    seed: int = 0,
) -> Chain:
    """A chain of ``links`` links repeating ``chain``'s pattern (its smallest repeating cell,
    or the whole chain if it has none, tiled) with every mass and length multiplied by
    ``1 + d xi``: ``xi`` uniform on [-1, 1] or a standard normal truncated at 3 sigma; the
    payload is kept."""
    require_point_masses(chain, "random_chain")
    from ...model.chain import Chain as _Chain
    from .tolerance import DISTRIBUTIONS

    if distribution not in DISTRIBUTIONS:
        raise ParameterError("distribution", "'uniform' or 'normal'", distribution)
    links = v.positive_int("links", links, minimum=4)
    top = 1.0 if distribution == "uniform" else 1 / 3
    for name, d in (("mass_disorder", mass_disorder), ("length_disorder", length_disorder)):
        if not 0 <= v.nonnegative_scalar(name, d) < top:
            raise ParameterError(name, f"a relative strength from 0 to below {top:.3g}", d)
    check_memory(48.0 * links, f"a random chain of {links} links")
    from ...lattice.equivalent import detect_period

    rng = np.random.default_rng(seed)
    p = detect_period(chain.masses, chain.lengths)
    reps = -(-links // p)
    m = np.tile(chain.masses[:p], reps)[:links]
    ell = np.tile(chain.lengths[:p], reps)[:links]

    def xi() -> NDArray[np.float64]:
        if distribution == "uniform":
            return rng.uniform(-1.0, 1.0, links)
        return np.clip(rng.standard_normal(links), -3.0, 3.0)

    if mass_disorder:
        m = m * (1 + mass_disorder * xi())
    if length_disorder:
        ell = ell * (1 + length_disorder * xi())
    return _Chain(m, ell, payload=chain.payload, g=chain.g, name="random chain")


def _variance(strength: float, distribution: str) -> float:
    if distribution == "uniform":
        return strength**2 / 3.0
    from scipy.stats import truncnorm

    return float(strength**2 * truncnorm.var(-3.0, 3.0))


def weak_disorder_lyapunov(
    omega: ArrayLike, mass: float, spring: float, variance: float
) -> NDArray[np.float64]:
    r"""Weak-disorder Lyapunov exponent (Np per link) of a uniform string of springs ``k``
    and random masses ``m (1 + eps_i)``, ``<eps> = 0``, ``<eps^2> = variance``:

    .. math:: \gamma(\omega) = \frac{\sigma^2 \omega^2}{2 (4k/m - \omega^2)}
              \quad (0 < \omega < 2\sqrt{k/m}), \qquad 0 \text{ above}.

    Derivation: dividing bead ``i``'s equation ``k (u_{i+1} + u_{i-1} - 2 u_i) =
    -w^2 m (1 + eps_i) u_i`` by ``k`` gives the Anderson model
    ``u_{i+1} + u_{i-1} + V_i u_i = E u_i`` with ``E = 2 - w^2 m / k = 2 cos q`` and
    ``V_i = eps_i w^2 m / k``. Its second-order (Born) result, ``gamma = <V^2> / (8 sin^2
    q) = <V^2> / (2 (4 - E^2))`` [Thouless 1979], with ``4 - E^2 = (w^2 m/k)(4 - w^2 m/k)``
    gives the formula; at low frequency it is ``sigma^2 m w^2 / (8 k)``, the result of
    Matsuda & Ishii (1970). It holds for ``gamma << q`` away from the band edge and misses
    the band-centre anomaly at ``w^2 = 2 k / m`` (a few per cent; Kappus & Wegner 1981).

    References: H. Matsuda and K. Ishii, Prog. Theor. Phys. Suppl. 45, 56 (1970);
    K. Ishii, Prog. Theor. Phys. Suppl. 53, 77 (1973); D. J. Thouless, in *Ill-Condensed
    Matter* (Les Houches 1978), North-Holland (1979); M. Kappus and F. Wegner, Z. Phys. B
    45, 15 (1981).

    >>> round(float(weak_disorder_lyapunov(1.0, 1.0, 1.0, 0.03)[0]), 6)   # 0.03 / 6
    0.005
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    w2 = w * w
    top = 4.0 * float(spring) / float(mass)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = float(variance) * w2 / (2.0 * (top - w2))
    return np.asarray(np.where(w2 < top, out, np.nan))


def disorder_lyapunov(
    chain: Chain,
    frequencies: ArrayLike,
    unit: str = "rad/s",
    mass_disorder: float = 0.0,
    length_disorder: float = 0.0,
    distribution: str = "uniform",
    links: int = 100_000,
    seed: int = 0,
) -> LyapunovSpectrum:
    """Lyapunov exponent of a long random chain built on ``chain``'s pattern
    (:func:`random_chain`), beside the periodic chain's attenuation per link and, for a
    uniform chain with mass disorder only, the weak-disorder theory.

    >>> from pendula import Chain
    >>> ls = disorder_lyapunov(Chain.uniform(2, payload=1e3), [0.5, 2.5], "Omega",
    ...                        mass_disorder=0.3, links=200_000)
    >>> bool(ls.gamma[0] > 0), float(ls.periodic_gamma[0])   # localised in the pass band
    (True, 0.0)
    """
    require_point_masses(chain, "disorder_lyapunov")
    unit = check_unit(unit)
    f = v.frequencies("frequencies", frequencies)
    rc = random_chain(chain, links, mass_disorder, length_disorder, distribution, seed)
    w = to_rad_s(f, unit, chain.omega0)
    k, m = _string(rc)
    gamma = np.maximum(lyapunov_string(k, m, w, 0.1), 0.0)
    pert = None
    uniform = np.ptp(chain.masses) == 0 and np.ptp(chain.lengths) == 0
    if uniform and length_disorder == 0 and mass_disorder > 0:
        kk = chain.g * chain.payload / float(chain.lengths[0])
        var = _variance(mass_disorder, distribution)
        pert = weak_disorder_lyapunov(w, float(chain.masses[0]), kk, var)
    label = f"{distribution} disorder: masses {mass_disorder:g}, lengths {length_disorder:g}"
    return LyapunovSpectrum(
        frequencies=f, unit=unit, omega=w, gamma=gamma, links=rc.n,
        mean_length=float(rc.lengths.mean()), omega0=chain.omega0,
        periodic_gamma=_periodic_gamma(chain, w), perturbative=pert, label=label,
    )  # fmt: skip


@dataclass(frozen=True, repr=False)
class DisorderGapMap(Result):
    """Lyapunov exponent against disorder strength (rows) and frequency (columns), with the
    median gap edges (in ``unit``) of finite random chains of the nominal length."""

    kind: str
    strengths: NDArray[np.float64]
    frequencies: NDArray[np.float64]
    unit: str
    gamma: NDArray[np.float64]
    edge_lower: NDArray[np.float64]
    edge_upper: NDArray[np.float64]
    periodic_gamma: NDArray[np.float64] | None
    omega0: float

    def to_xarray(self) -> Any:
        import xarray as xr

        return xr.Dataset(
            {
                "gamma": (("strength", "frequency"), self.gamma, {"units": "Np/link"}),
                "edge_lower": (("strength", "gap"), self.edge_lower, {"units": self.unit}),
                "edge_upper": (("strength", "gap"), self.edge_upper, {"units": self.unit}),
            },
            coords={
                "strength": self.strengths,
                "frequency": ("frequency", self.frequencies, {"units": self.unit}),
                "gap": np.arange(1, self.edge_lower.shape[1] + 1),
            },
            attrs={"kind": self.kind, "omega0": self.omega0},
        )

    def plot(self, ax: Any = None) -> Any:
        from ...plotting.tolerance import plot_disorder_gap_map

        return plot_disorder_gap_map(self, ax=ax)


def disorder_gap_map(
    chain: Chain,
    strengths: ArrayLike,
    frequencies: ArrayLike,
    unit: str = "Omega",
    kind: str = "mass",
    distribution: str = "uniform",
    links: int = 100_000,
    samples: int = 200,
    seed: int = 0,
) -> DisorderGapMap:
    """The gap against disorder strength: the Lyapunov exponent of a long random chain at
    every strength and frequency, and the median edges of the gaps of ``samples`` finite
    random chains as long as ``chain`` (:func:`pendula.tolerance_analysis`).

    ``kind``: ``"mass"``, ``"length"`` or ``"both"`` (the same relative strength on both).
    """
    require_point_masses(chain, "disorder_gap_map")
    from .tolerance import tolerance_analysis

    if kind not in ("mass", "length", "both"):
        raise ParameterError("kind", "'mass', 'length' or 'both'", kind)
    s = v.finite_array("strengths", strengths)
    f = v.frequencies("frequencies", frequencies)
    gam = np.empty((s.size, f.size))
    lows, highs = [], []
    band = (float(max(f.min(), 1e-9)), float(f.max() if f.max() > f.min() else f.min() * 2))
    for i, d in enumerate(s):
        md = d if kind in ("mass", "both") else 0.0
        ld = d if kind in ("length", "both") else 0.0
        gam[i] = disorder_lyapunov(chain, f, unit, md, ld, distribution, links, seed + i).gamma
        ta = tolerance_analysis(chain, md, ld, distribution, samples, band, unit, seed + i,
                                points=2)  # fmt: skip
        lows.append(np.median(ta.gap_lower, axis=0))
        highs.append(np.median(ta.gap_upper, axis=0))
    w = to_rad_s(f, check_unit(unit), chain.omega0)
    return DisorderGapMap(
        kind=kind, strengths=s, frequencies=f, unit=check_unit(unit), gamma=gam,
        edge_lower=np.asarray(lows), edge_upper=np.asarray(highs),
        periodic_gamma=_periodic_gamma(chain, w), omega0=chain.omega0,
    )  # fmt: skip
