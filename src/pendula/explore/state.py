"""The explorer's settings: what the page's controls say, checked, as a chain and a damping.

:class:`Settings` holds the raw values of the controls (no browser, no Panel). Its methods
build the :class:`~pendula.Chain` and the :class:`~pendula.Damping` through pendula's
public constructors, so a bad value raises the same :class:`~pendula.ParameterError` (with
the same message) as the library; the page shows that message.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..core.errors import ParameterError
from ..model.chain import Chain
from ..model.damping import Damping

__all__ = [
    "require_point_chain",
    "Settings",
    "parse_list",
    "SOURCES",
    "UNITS",
    "MAX_LINKS",
    "MAX_UPLOAD_BYTES",
    "check_size",
    "declared_links",
]

#: Where the chain comes from: the paper's ratios, a repeating cell, or a chain file.
SOURCES = ("ratios", "pattern", "file")
#: Frequency units of the page's views and band of interest.
UNITS = ("Omega", "hz")
#: Longest chain the explorer shows. Its views cost about 25 us per link (measured: 0.28 s
#: at 1e4 links, 2.6 s at 1e5, 7.5 s at 3e5, in a worker thread), so 2e5 links keep a
#: redraw within seconds; the library and the commands take longer chains.
MAX_LINKS = 200_000
#: Largest chain file the page accepts: an explicit chain of MAX_LINKS links with
#: 17 significant digits per mass and length is about 8 MB of TOML.
MAX_UPLOAD_BYTES = 10_000_000


def parse_list(name: str, text: str | None) -> list[float]:
    """Comma- or space-separated numbers, each > 0 and finite.

    >>> parse_list("cell masses", "1, 0.25  0.5")
    [1.0, 0.25, 0.5]
    >>> parse_list("cell masses", "1, -2")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    pendula.core.errors.ParameterError: cell masses must be numbers > 0, ... (got '-2')
    """
    items = [t for t in (text or "").replace(",", " ").split() if t]
    if not items:
        raise ParameterError(name, "one or more numbers > 0, separated by commas", text)
    out = []
    for t in items:
        try:
            x = float(t)
        except ValueError:
            x = math.nan
        if not (math.isfinite(x) and x > 0):
            raise ParameterError(name, "numbers > 0, separated by commas", t)
        out.append(x)
    return out


def _given(name: str, value: float | None) -> float:
    """``value``, or an error naming the control when its box is empty."""
    if value is None:
        raise ParameterError(name, "a number (the box is empty)")
    return value


def _number(name: str, value: Any, allowed: str, ok: Any) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, allowed, value) from None
    if not (math.isfinite(x) and ok(x)):
        raise ParameterError(name, allowed, value)
    return x


@dataclass(frozen=True)
class Settings:
    """The values of the explorer's controls.

    Parameters
    ----------
    source : {"ratios", "pattern", "file"}
        ``"ratios"``: :meth:`Chain.from_ratios` (masses ``m, mu m``, lengths ``l, kappa l``);
        ``"pattern"``: a repeating cell of masses (times ``mass``) and lengths (times
        ``length``); ``"file"``: ``file_chain`` as loaded.
    n : int
        Number of links (ratios and pattern).
    mu, kappa : float
        The paper's mass and length ratios.
    log10_rho : float
        ``log10`` of the payload ratio ``rho = payload / mass`` (the page's log slider).
    mass, length : float
        The first link's mass (kg) and length (m).
    cell_masses, cell_lengths : str
        The cell pattern (numbers times ``mass`` and ``length``).
    file_chain : Chain, optional
        The chain of a loaded file (``source="file"``).
    joints, drag, zeta : float
        Joint dampers (N m s/rad), air drag per mass (N s/m) and a modal damping ratio.
    unit : {"Omega", "hz"}
        Unit of the views and of the band of interest.
    band : (float, float)
        The band of interest, in ``unit``.
    threshold_db : float
        Level below which a mode-free band in a gap counts as isolated.

    Examples
    --------
    >>> s = Settings(n=15, mu=0.25, log10_rho=3.0)
    >>> s.chain() == Chain.from_ratios(15, mu=0.25, rho=1e3)
    True
    >>> Settings(mu=-1).chain()
    Traceback (most recent call last):
    ...
    pendula.core.errors.ParameterError: mu must be a finite number > 0 (got -1)
    """

    source: str = "ratios"
    n: int | None = 40
    mu: float | None = 0.25
    kappa: float | None = 1.0
    log10_rho: float | None = 3.0
    mass: float | None = 1.0
    length: float | None = 1.0
    cell_masses: str | None = "1, 0.25"
    cell_lengths: str | None = "1"
    file_chain: Chain | None = None
    joints: float | None = 0.0
    drag: float | None = 0.0
    zeta: float | None = 0.0
    unit: str = "Omega"
    band: tuple[float | None, float | None] = (1.5, 2.5)
    threshold_db: float | None = -40.0

    def with_(self, **changes: Any) -> Settings:
        """A copy with some values changed."""
        return replace(self, **changes)

    @property
    def rho(self) -> float:
        """The payload ratio ``10 ** log10_rho``."""
        x = _number("rho (log10)", self.log10_rho, "a number from -3 to 12", lambda v: True)
        if not -3 <= x <= 12:
            raise ParameterError("rho (log10)", "a number from -3 to 12", self.log10_rho)
        return float(10.0**x)

    def chain(self) -> Chain:
        """The chain the controls describe (raises :class:`~pendula.ParameterError`)."""
        if self.source not in SOURCES:
            raise ParameterError("chain source", f"one of {', '.join(SOURCES)}", self.source)
        if self.source == "file":
            if self.file_chain is None:
                raise ParameterError("chain file", "loaded first (choose a .toml or .json file)")
            require_point_chain(self.file_chain)
            check_size(self.file_chain.n, "chain file")
            return self.file_chain
        n = self.n
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise ParameterError("n", "a whole number of links >= 1", n)
        check_size(int(n), "n")
        if self.source == "ratios":
            return Chain.from_ratios(
                int(n),
                mu=_given("mu", self.mu),
                kappa=_given("kappa", self.kappa),
                rho=self.rho,
                mass=_given("mass", self.mass),
                length=_given("length", self.length),
            )
        mass = _number("mass", self.mass, "> 0 and finite (kg)", lambda v: v > 0)
        length = _number("length", self.length, "> 0 and finite (m)", lambda v: v > 0)
        cm = [mass * x for x in parse_list("cell masses", self.cell_masses)]
        cl = [length * x for x in parse_list("cell lengths", self.cell_lengths)]
        return Chain.periodic(int(n), cm, cl, payload=self.rho * mass)

    def damping(self) -> Damping:
        """The damping the controls describe (raises :class:`~pendula.ParameterError`).

        >>> Settings(joints=0.1, drag=0.5).damping() == Damping(joints=0.1, drag=0.5)
        True
        """
        return Damping(
            joints=_given("joint dampers", self.joints),
            drag=_given("air drag", self.drag),
            zeta=_given("modal damping ratio", self.zeta),
        )

    def band_interval(self) -> tuple[float, float]:
        """The band of interest ``(low, high)`` in ``unit``, checked."""
        if self.unit not in UNITS:
            raise ParameterError("unit", "Omega or hz", self.unit)
        lo = _number("band low", self.band[0], "a number > 0", lambda v: v > 0)
        hi = _number("band high", self.band[1], "a number > band low", lambda v: v > lo)
        return lo, hi

    def threshold(self) -> float:
        """The isolation threshold in dB, checked (< 0)."""
        return _number("isolation threshold", self.threshold_db, "a level < 0 dB", lambda v: v < 0)


def declared_links(data: Any) -> int | None:
    """The number of links a parsed chain file declares (``[pattern] n``, ``[ratios] n``
    or the length of ``masses``), read before any chain is built; None if it says none."""
    if not isinstance(data, dict):
        return None
    for table in ("pattern", "ratios"):
        t = data.get(table)
        if isinstance(t, dict) and isinstance(t.get("n"), int) and not isinstance(t["n"], bool):
            return int(t["n"])
    masses = data.get("masses")
    return len(masses) if isinstance(masses, list) else None


def check_size(n: int, name: str) -> None:
    """Refuse a chain longer than :data:`MAX_LINKS` links (the page's message)."""
    if n > MAX_LINKS:
        raise ParameterError(
            name, f"a chain of at most {MAX_LINKS} links in the explorer (its views take "
            "about 25 us per link; pendula modes, frf and bands take longer chains)",
            detail=f"got {n} links",
        )  # fmt: skip


def require_point_chain(chain: Chain) -> None:
    """Refuse a chain with rigid-body links: the explorer's poles, animation and lattice
    model point masses only (an error naming the chain file, not a page that fails)."""
    if chain.is_rigid:
        raise ParameterError(
            "chain file", "a point-mass chain: the explorer does not show rigid-body links "
            "(link_masses, link_inertias, bob_inertias) yet; pendula modes, frf and bands do",
        )  # fmt: skip
