"""The sweep file: a base chain, the parameters to vary, optional disorder and the metrics.

.. code-block:: toml

    name = "gap map"               # optional
    seed = 0                       # seeds Sobol/random sampling (optional)

    [base]                         # any chain-file form: ratios, pattern or explicit
    ratios = { n = 40, mu = 0.25, kappa = 1.0, rho = 1000.0 }

    [vary]                         # a grid over these axes, in this order
    mu  = { start = 0.05, stop = 1.0, num = 96 }              # linspace
    rho = { start = 1.0, stop = 1e4, num = 40, log = true }   # geomspace
    seed = [0, 1, 2, 3]            # disorder realisations (needs [disorder])
    # kappa = { sobol = 256, low = 0.2, high = 1.0 }  # samples: one "sample" dimension

    [disorder]                     # relative tolerances of every mass and length
    mass_tol = 0.02
    length_tol = 0.01
    distribution = "uniform"       # or "normal" (tolerance = standard deviation)

    [metrics]
    names = ["gap_lower", "gap_upper", "band_level_db", "lowest_mode"]
    band = [1.6, 2.4]              # in unit, for band_level_db
    unit = "Omega"                 # "Omega" (each chain's own omega0), "hz" or "rad/s"

A ``[vary]`` entry is a list of values, ``{start, stop, num, log}`` (evenly spaced, or
geometrically with ``log = true``), or ``{sobol = N, low, high, log}`` /
``{random = N, low, high, log}``: every sampled entry shares one ``sample`` dimension of
``N`` points drawn together (a scrambled Sobol sequence of ``scipy.stats.qmc``, ``N`` a
power of 2, or uniform random numbers, both seeded by ``seed``). What may vary is what the
base form has as a number: ``n, mu, kappa, rho, mass, length, g`` for ``ratios``;
``n, payload, g`` for ``pattern``; ``payload, g`` for the explicit form; and ``seed``.

Realisation ``s`` of the disorder draws ``xi`` from ``numpy.random.default_rng(s)``
(masses first, then lengths, one value per link: uniform on [-1, 1], or a standard normal
clipped at 3) and builds ``m_i (1 + mass_tol xi_i)``, ``l_i (1 + length_tol xi'_i)``, the
payload kept: the same relative perturbations at every other parameter value (common random
numbers), like :func:`pendula.tolerance_analysis` with ``samples=1, seed=s``.

Unknown keys, values of the wrong type and values out of range raise
:class:`SweepSpecError` (a :class:`~pendula.ParameterError`) naming the field.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from ..core.errors import ParameterError, PendulaError
from ..core.units import check_unit
from ..model.chain import Chain
from ..model.io import StrictModel, chain_from_dict, read_table
from ..model.rigid import RIGID_FIELDS
from .axes import MAX_CHAINS, VARIABLE, Axis, SweepSpecError, parse_axes

__all__ = ["SweepSpec", "SweepSpecError", "Axis", "load_sweep", "VARIABLE", "FORMAT"]

#: Version of the store layout and of the meaning of a spec (part of the spec hash).
FORMAT = "pendula-sweep-1"


class _Disorder(StrictModel):
    mass_tol: float = 0.0
    length_tol: float = 0.0
    distribution: str = "uniform"


class _Metrics(StrictModel):
    names: list[str]
    band: list[float] | None = None
    unit: str = "Omega"


class _File(StrictModel):
    name: str = ""
    description: str = ""
    seed: int = 0
    base: dict[str, Any]
    vary: dict[str, Any]
    disorder: _Disorder | None = None
    metrics: _Metrics


def _schema_error(exc: ValidationError, source: str) -> SweepSpecError:
    e = exc.errors()[0]
    key = ""
    for p in e["loc"]:
        if isinstance(p, str) and ("[" in p or p in ("float", "int", "str")):
            continue
        key += f"[{p}]" if isinstance(p, int) else (f".{p}" if key else str(p))
    want = {
        "int_type": "an integer",
        "float_type": "a number",
        "list_type": "a list",
        "string_type": "text",
        "bool_type": "true or false",
        "dict_type": "a table of keys",
        "model_type": "a table of keys",
    }
    if e["type"] == "extra_forbidden":
        return SweepSpecError(key, "a known key (this one is unknown)", source=source)
    if e["type"] == "missing":
        return SweepSpecError(key, "given (it is required)", source=source)
    return SweepSpecError(key, want.get(e["type"], e["msg"]), e.get("input"), source=source)


@dataclass(frozen=True)
class SweepSpec:
    """A parameter study: ``base`` chain, ``vary`` axes, ``disorder``, ``metrics``.

    Parameters
    ----------
    base : dict
        A chain file's table (``{"ratios": {...}}``, ``{"pattern": {...}}`` or
        ``{"masses": [...], "lengths": ..., "payload": ...}``).
    vary : dict
        Parameter -> list, ``{start, stop, num, log}``, ``{sobol, low, high, log}`` or
        ``{random, low, high, log}`` (see the module docstring); ``seed`` -> list of ints.
    metrics : dict
        ``names`` (registered metrics, :func:`pendula.sweep.metrics.register_metric`),
        ``band`` (for ``band_level_db``) and ``unit``.
    disorder : dict, optional
        ``mass_tol``, ``length_tol``, ``distribution``; needs a ``seed`` axis.
    seed : int
        Seed of Sobol/random sampling.

    Examples
    --------
    >>> s = SweepSpec(base={"ratios": {"n": 15, "rho": 1e3}},
    ...               vary={"mu": {"start": 0.1, "stop": 1.0, "num": 4}, "rho": [10.0, 1e3]},
    ...               metrics={"names": ["gap_upper"], "unit": "Omega"})
    >>> s.dims, s.shape, s.size
    (('mu', 'rho'), (4, 2), 8)
    >>> s.chain_at((1, 1)).masses[:2].tolist()
    [1.0, 0.4]
    >>> SweepSpec(base={"ratios": {"n": 15}}, vary={"mu": [0.5, -1.0]},
    ...           metrics={"names": ["gap_upper"]})
    Traceback (most recent call last):
    ...
    pendula.sweep.axes.SweepSpecError: vary.mu[1] must be > 0 (got -1.0)
    """

    base: dict[str, Any]
    vary: dict[str, Any]
    metrics: dict[str, Any]
    disorder: dict[str, Any] | None = None
    seed: int = 0
    name: str = ""
    source: str = field(default="", compare=False)
    axes: tuple[Axis, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        s = object.__setattr__
        src = self.source
        try:
            f = _File.model_validate(
                {"name": self.name, "seed": self.seed, "base": self.base, "vary": self.vary,
                 "disorder": self.disorder, "metrics": self.metrics}
            )  # fmt: skip
        except ValidationError as exc:
            raise _schema_error(exc, src) from None
        if f.seed < 0:
            raise SweepSpecError("seed", "an integer >= 0", f.seed, src)
        try:
            nominal = chain_from_dict(f.base, source=f"{src or 'sweep'} [base]")
        except PendulaError as exc:
            raise SweepSpecError("base", "a valid chain-file table", detail(exc), src) from None
        form = next((k for k in ("ratios", "pattern") if k in f.base), "explicit")
        s(self, "_form", form)
        s(self, "_nominal", nominal)
        # the metrics' kernels are the beaded string of point masses: a rigid-body chain
        # would be swept as its point-mass twin, so it is refused
        rigid = [k for k in RIGID_FIELDS if k in _flat_keys(f.base) or k in f.vary]
        if nominal.is_rigid or rigid:
            key = rigid[0] if rigid else "base"
            raise SweepSpecError(
                key, "absent: sweeps model point-mass chains (rigid-body links are not swept "
                "yet)", source=src,
            )  # fmt: skip
        if not f.vary:
            raise SweepSpecError("vary", "at least one parameter to vary", source=src)
        s(self, "axes", parse_axes(f.vary, form, f.seed, src))
        if self.size > MAX_CHAINS:
            raise SweepSpecError("vary", f"at most {MAX_CHAINS:.0e} chains in all", self.size, src)
        # disorder
        if f.disorder is not None:
            d = f.disorder
            if d.distribution not in ("uniform", "normal"):
                raise SweepSpecError("disorder.distribution", "'uniform' or 'normal'",
                                     d.distribution, src)  # fmt: skip
            top = 1.0 if d.distribution == "uniform" else 1.0 / 3.0
            for k in ("mass_tol", "length_tol"):
                t = getattr(d, k)
                if not (math.isfinite(t) and 0 <= t < top):
                    raise SweepSpecError(f"disorder.{k}", f"from 0 to below {top:.3g}", t, src)
            if "seed" not in self.dims:
                raise SweepSpecError("vary.seed", "a list of seeds with [disorder]", source=src)
            s(self, "disorder", d.model_dump())
        elif "seed" in self.dims:
            raise SweepSpecError("disorder", "a [disorder] table (mass_tol, length_tol) when "
                                 "vary has a seed axis", source=src)  # fmt: skip
        # metrics
        from .metrics import get_metric

        m = f.metrics
        if not m.names:
            raise SweepSpecError("metrics.names", "a list of at least one metric", [], src)
        if len(set(m.names)) != len(m.names):
            raise SweepSpecError("metrics.names", "metrics named once each", m.names, src)
        for i, nm in enumerate(m.names):
            try:
                get_metric(nm)
            except ParameterError as exc:
                raise SweepSpecError(f"metrics.names[{i}]", exc.allowed, nm, src) from None
            if nm in self.dims or nm in self.sampled:
                raise SweepSpecError(f"metrics.names[{i}]", "not also a varied parameter", nm, src)
        try:
            unit = check_unit(m.unit)
        except ParameterError:
            raise SweepSpecError("metrics.unit", "'Omega', 'hz' or 'rad/s'", m.unit, src) from None
        band = None
        if m.band is not None:
            if len(m.band) != 2 or not (
                all(math.isfinite(x) for x in m.band) and 0 < m.band[0] < m.band[1]
            ):
                raise SweepSpecError("metrics.band", "[low, high] with 0 < low < high", m.band, src)
            band = (float(m.band[0]), float(m.band[1]))
        for nm in m.names:
            if get_metric(nm).needs_band and band is None:
                raise SweepSpecError("metrics.band", f"[low, high] (in unit) for {nm}", None, src)
        s(self, "metrics", {"names": list(m.names), "band": band, "unit": unit})
        s(self, "seed", f.seed)
        s(self, "name", f.name)
        s(self, "base", dict(f.base))
        # the first and the last chains are built now: a bad combination fails here
        for point in ((0,) * len(self.shape), tuple(k - 1 for k in self.shape)):
            try:
                self.chain_at(point)
            except PendulaError as exc:
                raise SweepSpecError("vary", "values that make valid chains", detail(exc),
                                     src) from None  # fmt: skip

    # ------------------------------------------------------------------ derived
    @property
    def dims(self) -> tuple[str, ...]:
        """The dataset's dimensions, in the order of ``[vary]``."""
        return tuple(a.name for a in self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(a.size for a in self.axes)

    @property
    def size(self) -> int:
        """Number of chains."""
        return int(np.prod(self.shape, dtype=object))

    @property
    def sampled(self) -> tuple[str, ...]:
        """The sampled parameters (coordinates along ``sample``)."""
        return tuple(k for a in self.axes for k in a.params)

    @property
    def metric_names(self) -> tuple[str, ...]:
        return tuple(self.metrics["names"])

    @property
    def form(self) -> str:
        """The base chain's form: ``ratios``, ``pattern`` or ``explicit``."""
        return str(self.__dict__["_form"])

    @property
    def nominal(self) -> Chain:
        """The base chain, as written."""
        return self.__dict__["_nominal"]

    def params_at(self, index: tuple[int, ...]) -> dict[str, Any]:
        """The varied parameters' values at grid point ``index`` (one index per dim)."""
        out: dict[str, Any] = {}
        for a, i in zip(self.axes, index, strict=True):
            if a.params:
                out.update({k: float(v[i]) for k, v in a.params.items()})
            elif a.values.dtype.kind == "i":
                out[a.name] = int(a.values[i])
            else:
                out[a.name] = float(a.values[i])
        return out

    def nominal_at(self, params: dict[str, Any]) -> Chain:
        """The undisturbed chain for these parameters (``seed`` ignored)."""
        p = {k: v for k, v in params.items() if k != "seed"}
        b = self.base
        g = float(p.pop("g", b.get("g", 9.81)))
        if self.form == "ratios":
            r = {**b["ratios"], **p}
            return Chain.from_ratios(g=g, **r)
        if self.form == "pattern":
            pat = {"masses": 1.0, "lengths": 1.0, "payload": 0.0, **b["pattern"], **p}
            return Chain.periodic(pat["n"], pat["masses"], pat["lengths"], pat["payload"], g=g)
        c = self.nominal
        return Chain(c.masses, c.lengths, payload=p.get("payload", c.payload), g=g)

    def disturbed(self, nominal: Chain, seed: int) -> Chain:
        """Realisation ``seed`` of the disorder applied to ``nominal``."""
        d = self.disorder or {}
        rng = np.random.default_rng(seed)
        n = nominal.n
        if d.get("distribution", "uniform") == "uniform":
            xm = rng.uniform(-1.0, 1.0, (1, n))
            xl = rng.uniform(-1.0, 1.0, (1, n))
        else:
            xm = np.clip(rng.standard_normal((1, n)), -3.0, 3.0)
            xl = np.clip(rng.standard_normal((1, n)), -3.0, 3.0)
        m = nominal.masses * (1 + d.get("mass_tol", 0.0) * xm[0])
        ell = nominal.lengths * (1 + d.get("length_tol", 0.0) * xl[0])
        return Chain(m, ell, payload=nominal.payload, g=nominal.g)

    def chain_at(self, index: tuple[int, ...]) -> Chain:
        """The chain at grid point ``index`` (disorder applied)."""
        p = self.params_at(index)
        c = self.nominal_at(p)
        return self.disturbed(c, int(p["seed"])) if self.disorder else c

    # ------------------------------------------------------------------ identity
    def to_dict(self) -> dict[str, Any]:
        """The spec as plain values (the keys of a sweep file; sampled axes as written)."""
        out: dict[str, Any] = {"name": self.name, "seed": self.seed, "base": self.base,
                               "vary": self.vary, "metrics": dict(self.metrics)}  # fmt: skip
        if self.metrics["band"] is not None:
            out["metrics"]["band"] = list(self.metrics["band"])
        else:
            out["metrics"].pop("band")
        if self.disorder:
            out["disorder"] = dict(self.disorder)
        return out

    @property
    def hash(self) -> str:
        """SHA-256 of everything that fixes the results: the base chain, every coordinate
        value (bytes), disorder, metrics (with their units and versions) and the format;
        not the name or the description."""
        from .metrics import get_metric

        h = hashlib.sha256()
        meta = {
            "format": FORMAT,
            "base": self.base,
            "dims": self.dims,
            "disorder": self.disorder,
            "metrics": {
                "names": list(self.metric_names),
                "band": self.metrics["band"],
                "unit": self.metrics["unit"],
                "defs": [get_metric(n).identity for n in self.metric_names],
            },
        }
        h.update(json.dumps(meta, sort_keys=True, default=str).encode())
        for a in self.axes:
            h.update(a.name.encode() + b"\0" + a.values.astype("<f8").tobytes())
            for k, v in a.params.items():
                h.update(k.encode() + b"\0" + np.asarray(v, "<f8").tobytes())
        return h.hexdigest()

    # ------------------------------------------------------------------ files
    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str = "") -> SweepSpec:
        """A spec from a parsed sweep file (strict: unknown keys and wrong types refused)."""
        known = {"name", "description", "seed", "base", "vary", "disorder", "metrics"}
        for k in data:
            if k not in known:
                raise SweepSpecError(k, f"one of {', '.join(sorted(known))}", source=source)
        for k in ("base", "vary", "metrics"):
            if k not in data:
                raise SweepSpecError(f"[{k}]", "given (it is required)", source=source)
        kw = {k: data[k] for k in ("base", "vary", "metrics", "disorder", "seed", "name")
              if k in data}  # fmt: skip
        return cls(**kw, source=source)

    @classmethod
    def from_file(cls, path: str | Path) -> SweepSpec:
        """Read a sweep file (TOML, or JSON by suffix)."""
        p = Path(path)
        return cls.from_dict(read_table(p, "sweep file", SweepFileError), source=str(p))


class SweepFileError(PendulaError):
    """A sweep file is missing or not a valid TOML/JSON table."""


def detail(exc: BaseException) -> str:
    """An error's message, one line."""
    return " ".join(str(exc).split())


def load_sweep(path: str | Path) -> SweepSpec:
    """Read a sweep file; see :class:`SweepSpec` and the module docstring."""
    return SweepSpec.from_file(path)


def _flat_keys(table: dict[str, Any]) -> set[str]:
    """The keys of a chain-file table and of its ``[ratios]``/``[pattern]`` sub-table."""
    keys = set(table)
    for sub in ("ratios", "pattern"):
        if isinstance(table.get(sub), dict):
            keys |= set(table[sub])
    return keys
