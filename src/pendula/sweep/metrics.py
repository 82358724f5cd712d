"""Named metrics of a sweep, with units, and the registry a user extends.

Built in (frequencies in the sweep's ``unit``; ``Omega`` is each chain's own
``omega0 = sqrt(rho g / l)``, the *nominal* chain's under disorder, so that a band means the
same cart vibration in every realisation):

``gap_lower``, ``gap_upper``
    The first gap of :meth:`pendula.Chain.band_gaps` (the large-payload lattice's Bloch
    gaps); NaN where there is none (also where the chain has no repeating cell of at most
    :data:`pendula.lattice.bands.MAX_CELL` links). A disordered chain has no Bloch lattice:
    its ``gap_lower``/``gap_upper`` are its natural frequencies with the mode numbers of the
    nominal chain's poles around its first finite gap (:func:`pendula.finite_gaps`, as
    :func:`pendula.tolerance_analysis` follows them), NaN where the nominal chain has none.
``band_level_db``
    The worst (highest) undamped payload acceleration level over the band, dB (payload
    acceleration per cart acceleration); ``inf`` when a natural frequency lies inside the
    band. The payload's transfer function has poles only (no zeros), so on a mode-free band
    ``log |H|`` is convex in ``omega^2`` and the worst level is at one of the band's ends:
    both ends are evaluated exactly (the elimination of :func:`pendula.frequency_response`),
    with the Sturm counts there giving the modes inside.
``lowest_mode``
    The first natural frequency: bisection on Sturm counts of the beaded string, to the
    last bit of the bracket (agrees with :func:`pendula.compute_modes` to 4e-13 at
    n = 10^5, 1e-14 at n = 1000).

The built-ins work on a whole chunk at once (compiled kernels over chains of equal ``n``).
A user metric is a function of one chain (or, with ``batch=True``, of a
:class:`ChainBatch`):

>>> from pendula.sweep.metrics import register_metric
>>> @register_metric("top_tension", unit="N")
... def top_tension(chain, ctx):
...     return float(chain.tensions[0])
>>> get_metric("top_tension").unit
'N'
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core.errors import ParameterError
from ..core.units import from_rad_s, to_rad_s

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = [
    "Metric",
    "MetricContext",
    "ChainBatch",
    "register_metric",
    "get_metric",
    "metric_names",
    "evaluate",
    "FREQUENCY",
]

#: The unit of a metric given in the sweep's frequency unit.
FREQUENCY = "frequency"
#: Most chain-links a compiled kernel call holds at once (memory: ~8 bytes x 4 arrays).
BATCH_LINKS = 2**21


@dataclass(frozen=True)
class MetricContext:
    """What a metric needs besides the chain: the sweep's frequency ``unit``, its ``band``
    (in ``unit``, or None) and, for a single chain, the ``omega0`` that ``Omega`` uses."""

    unit: str
    band: tuple[float, float] | None
    omega0: float = 1.0

    def to_unit(self, omega: Any) -> Any:
        """Frequencies in rad/s in the sweep's unit."""
        return from_rad_s(omega, self.unit, self.omega0)

    def band_rad_s(self) -> tuple[float, float]:
        if self.band is None:
            raise ParameterError("metrics.band", "[low, high] for this metric")
        lo, hi = to_rad_s(np.array(self.band), self.unit, self.omega0)
        return float(lo), float(hi)


@dataclass
class ChainBatch:
    """The chains of one chunk: ``chains`` (disorder applied), their ``nominal`` chains and
    the ``omega0`` of each (the nominal chain's) for unit conversions."""

    chains: list[Chain]
    nominal: list[Chain]
    disordered: bool
    omega0: NDArray[np.float64] = field(init=False)
    cache: dict[str, Any] = field(default_factory=dict, init=False)

    def __post_init__(self) -> None:
        self.omega0 = np.array([c.omega0 for c in self.nominal])

    def __len__(self) -> int:
        return len(self.chains)

    def groups(self) -> list[tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]]:
        """``(indices, springs, beads)`` of the chains grouped by ``n`` (and split to at
        most :data:`BATCH_LINKS` links): the beaded strings' ``k_i = g S_i / l_i`` and
        ``m_i`` (payload in the last), shape (chains, n)."""
        if "groups" not in self.cache:
            ns = np.array([c.n for c in self.chains])
            out = []
            for n in np.unique(ns):
                idx = np.flatnonzero(ns == n)
                step = max(1, BATCH_LINKS // int(n))
                for s in range(0, idx.size, step):
                    part = idx[s : s + step]
                    beads = np.stack([self.chains[i].point_masses for i in part])
                    lengths = np.stack([self.chains[i].lengths for i in part])
                    g = np.array([self.chains[i].g for i in part])[:, None]
                    springs = g * np.cumsum(beads[:, ::-1], axis=1)[:, ::-1] / lengths
                    out.append((part, springs, beads))
            self.cache["groups"] = out
        return self.cache["groups"]

    def to_unit(self, omega: NDArray[np.float64], unit: str) -> NDArray[np.float64]:
        """Frequencies (rad/s, one per chain) in ``unit``."""
        if unit == "Omega":
            return np.asarray(omega / self.omega0)
        return np.asarray(from_rad_s(omega, unit, 1.0))


@dataclass(frozen=True)
class Metric:
    """A registered metric: ``fn(chain, ctx) -> float`` (or ``fn(batch, ctx) -> array``
    with ``batch=True``), its ``unit`` (``"frequency"``: the sweep's unit) and whether it
    needs the sweep's ``band``."""

    name: str
    unit: str
    fn: Callable[..., Any]
    batch: bool = False
    needs_band: bool = False
    description: str = ""
    version: str = "1"

    @property
    def identity(self) -> dict[str, str]:
        """What the spec hash records of this metric."""
        fn = self.fn
        where = f"{getattr(fn, '__module__', '')}.{getattr(fn, '__qualname__', repr(fn))}"
        return {"name": self.name, "unit": self.unit, "version": self.version, "fn": where}

    def unit_in(self, unit: str) -> str:
        """The metric's unit for a sweep in frequency ``unit``."""
        return unit if self.unit == FREQUENCY else self.unit

    def compute(self, batch: ChainBatch, ctx: MetricContext) -> NDArray[np.float64]:
        if self.batch:
            out = np.asarray(self.fn(batch, ctx), dtype=float)
        else:
            out = np.empty(len(batch))
            for i, c in enumerate(batch.chains):
                ci = MetricContext(ctx.unit, ctx.band, float(batch.omega0[i]))
                out[i] = float(self.fn(c, ci))
        if out.shape != (len(batch),):
            raise ParameterError(
                f"metric {self.name}", f"one value per chain ({len(batch)})", out.shape
            )
        return out


_REGISTRY: dict[str, Metric] = {}


def register_metric(
    name: str,
    unit: str,
    *,
    batch: bool = False,
    needs_band: bool = False,
    description: str = "",
    version: str = "1",
    replace: bool = False,
) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Register ``fn`` as the metric ``name`` (a decorator); ``unit`` is its unit
    (``"frequency"`` for the sweep's frequency unit). The function gets a chain and a
    :class:`MetricContext` and returns a float (``batch=True``: a :class:`ChainBatch` and
    returns one value per chain). Workers receive the function itself with each task, so
    it need not be importable on the cluster (it must be picklable by cloudpickle)."""
    if not isinstance(name, str) or not name.isidentifier():
        raise ParameterError("name", "a Python identifier", name)
    if name in _REGISTRY and not replace:
        raise ParameterError("name", "a metric not yet registered (or replace=True)", name)

    def register(fn: Callable[..., Any]) -> Callable[..., Any]:
        _REGISTRY[name] = Metric(name, str(unit), fn, batch, needs_band, description, version)
        return fn

    return register


def get_metric(name: str) -> Metric:
    """The registered metric ``name``."""
    m = _REGISTRY.get(name)
    if m is None:
        raise ParameterError("metric", f"one of {', '.join(sorted(_REGISTRY))}", name)
    return m


def metric_names() -> list[str]:
    """Names of every registered metric."""
    return sorted(_REGISTRY)


def evaluate(
    metrics: list[Metric], batch: ChainBatch, ctx: MetricContext
) -> dict[str, NDArray[np.float64]]:
    """Every metric of every chain of ``batch``."""
    return {m.name: m.compute(batch, ctx) for m in metrics}


# ---------------------------------------------------------------------- built-ins
def _first_gap(chain: Chain) -> tuple[float, float]:
    from ..lattice.bands import MAX_CELL, band_gaps
    from ..lattice.equivalent import detect_period

    if detect_period(chain.masses, chain.lengths) > MAX_CELL:
        return np.nan, np.nan
    gaps = band_gaps(chain)
    return (float(gaps[0][0]), float(gaps[0][1])) if len(gaps) else (np.nan, np.nan)


def _gaps(batch: ChainBatch, ctx: MetricContext) -> tuple[NDArray[np.float64], ...]:
    if "gaps" in batch.cache:
        return batch.cache["gaps"]
    lo = np.full(len(batch), np.nan)
    hi = np.full(len(batch), np.nan)
    if not batch.disordered:
        for i, c in enumerate(batch.chains):
            lo[i], hi[i] = _first_gap(c)
    else:
        from ..design.analysis._gaps import nominal_gap_indices
        from ..design.analysis._mc_kernels import eigenvalue_by_index

        memo: dict[Chain, tuple[int, int] | None] = {}
        which = []
        for c in batch.nominal:
            if c not in memo:
                idx = nominal_gap_indices(c)
                memo[c] = (idx[0][0], idx[0][1]) if idx else None
            which.append(memo[c])
        for part, springs, beads in batch.groups():
            keys = {which[i] for i in part if which[i] is not None}
            for key in keys:
                assert key is not None
                sel = np.array([which[i] == key for i in part])
                lo[part[sel]] = eigenvalue_by_index(springs[sel], beads[sel], key[0])
                hi[part[sel]] = eigenvalue_by_index(springs[sel], beads[sel], key[1])
    out = (batch.to_unit(lo, ctx.unit), batch.to_unit(hi, ctx.unit))
    batch.cache["gaps"] = out
    return out


@register_metric("gap_lower", FREQUENCY, batch=True, description="lower edge of the first gap")
def _gap_lower(batch: ChainBatch, ctx: MetricContext) -> NDArray[np.float64]:
    return _gaps(batch, ctx)[0]


@register_metric("gap_upper", FREQUENCY, batch=True, description="upper edge of the first gap")
def _gap_upper(batch: ChainBatch, ctx: MetricContext) -> NDArray[np.float64]:
    return _gaps(batch, ctx)[1]


@register_metric(
    "band_level_db", "dB", batch=True, needs_band=True,
    description="worst undamped payload acceleration over the band (per cart acceleration)",
)  # fmt: skip
def _band_level_db(batch: ChainBatch, ctx: MetricContext) -> NDArray[np.float64]:
    from ..design.analysis._mc_kernels import payload_levels

    assert ctx.band is not None
    out = np.empty(len(batch))
    for part, springs, beads in batch.groups():
        if ctx.unit == "Omega":
            # the level depends on omega^2 m / k only: scale each chain's springs by its
            # omega0^2 and evaluate all at the band's Omega
            k = springs / (batch.omega0[part] ** 2)[:, None]
            w = np.array(ctx.band)
        else:
            k = springs
            w = to_rad_s(np.array(ctx.band), ctx.unit, 1.0)
        db, counts = payload_levels(k, beads, None, w)
        worst = np.max(db, axis=1)
        out[part] = np.where(counts[:, 1] > counts[:, 0], np.inf, worst)
    return out


@register_metric("lowest_mode", FREQUENCY, batch=True, description="first natural frequency")
def _lowest_mode(batch: ChainBatch, ctx: MetricContext) -> NDArray[np.float64]:
    from ..design.analysis._mc_kernels import eigenvalue_by_index

    w = np.empty(len(batch))
    for part, springs, beads in batch.groups():
        w[part] = eigenvalue_by_index(springs, beads, 0)
    return batch.to_unit(w, ctx.unit)
