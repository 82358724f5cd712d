"""Reading and writing chains as TOML or JSON files a person would write by hand.

A chain file gives the chain in one of three forms (exactly one):

.. code-block:: toml

    # 1. explicit, one entry per link (lengths may be a single number)
    masses = [1.0, 0.25, 1.0]
    lengths = 1.0
    payload = 1000.0        # kg, optional (default 0)
    g = 9.81                # optional

    # 2. a repeating pattern from the cart down
    [pattern]
    n = 15
    masses = [1.0, 0.25]
    lengths = [1.0]
    payload = 1000.0

    # 3. the paper's ratios
    [ratios]
    n = 15
    mu = 0.25
    rho = 1000.0

Unknown or misspelt keys are errors (:class:`pendula.core.errors.ChainFileError`).
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ConfigDict, ValidationError

from ..core.atomic import write_text_atomic
from ..core.errors import ChainFileError, PendulaError

if TYPE_CHECKING:  # pragma: no cover
    from .chain import Chain

__all__ = ["load_chain", "save_chain", "chain_from_dict", "chain_to_dict"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=False)


class _Pattern(_Strict):
    n: int
    masses: list[float] | float = 1.0
    lengths: list[float] | float = 1.0
    payload: float = 0.0


class _Ratios(_Strict):
    n: int
    mu: float = 1.0
    kappa: float = 1.0
    rho: float = 0.0
    mass: float = 1.0
    length: float = 1.0


class _ChainFile(_Strict):
    name: str = ""
    description: str = ""
    g: float = 9.81
    masses: list[float] | None = None
    lengths: list[float] | float | None = None
    payload: float | None = None
    pattern: _Pattern | None = None
    ratios: _Ratios | None = None


def _first_error(exc: ValidationError, source: str) -> ChainFileError:
    err = exc.errors()[0]
    loc = ".".join(str(p) for p in err["loc"])
    kind = err["type"]
    if kind == "extra_forbidden":
        msg = f"{source}: unknown key '{loc}'"
    else:
        msg = f"{source}: key '{loc}': {err['msg']}"
    return ChainFileError(msg)


def chain_from_dict(data: dict[str, Any], source: str = "chain") -> Chain:
    """Build a :class:`~pendula.Chain` from a parsed chain file."""
    from .chain import Chain

    try:
        spec = _ChainFile.model_validate(data)
    except ValidationError as exc:
        raise _first_error(exc, source) from None
    forms = [spec.masses is not None, spec.pattern is not None, spec.ratios is not None]
    if sum(forms) != 1:
        raise ChainFileError(
            f"{source}: give exactly one of 'masses' (with 'lengths'), [pattern] or [ratios]"
        )
    try:
        if spec.pattern is not None:
            p = spec.pattern
            if spec.payload is not None:
                raise ChainFileError(f"{source}: put 'payload' inside [pattern]")
            chain = Chain.periodic(p.n, p.masses, p.lengths, payload=p.payload, g=spec.g)
        elif spec.ratios is not None:
            r = spec.ratios
            chain = Chain.from_ratios(
                r.n, mu=r.mu, kappa=r.kappa, rho=r.rho, mass=r.mass, length=r.length, g=spec.g
            )
        else:
            if spec.lengths is None:
                raise ChainFileError(f"{source}: 'masses' needs 'lengths'")
            chain = Chain(spec.masses or [], spec.lengths, payload=spec.payload or 0.0, g=spec.g)
    except ChainFileError:
        raise
    except PendulaError as exc:
        raise ChainFileError(f"{source}: {exc}") from None
    return chain.with_(name=spec.name) if spec.name else chain


def chain_to_dict(chain: Chain) -> dict[str, Any]:
    """The explicit form of a chain as a dictionary of plain Python values."""
    d: dict[str, Any] = {}
    if chain.name:
        d["name"] = chain.name
    d["g"] = chain.g
    d["payload"] = chain.payload
    d["masses"] = chain.masses.tolist()
    lengths = chain.lengths
    d["lengths"] = float(lengths[0]) if (lengths == lengths[0]).all() else lengths.tolist()
    return d


def _toml_value(value: Any) -> str:
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(x) for x in value) + "]"
    return repr(float(value))


def load_chain(path: str | Path) -> Chain:
    """Read a chain from a ``.toml`` or ``.json`` file.

    Raises
    ------
    ChainFileError
        If the file is missing, is not valid TOML/JSON, or describes no valid chain.
    """
    p = Path(path)
    if not p.is_file():
        raise ChainFileError(f"chain file not found: {p}")
    text = p.read_text(encoding="utf-8")
    try:
        if p.suffix.lower() == ".json":
            data = json.loads(text)
        else:
            data = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        raise ChainFileError(f"{p}: not valid {p.suffix.lstrip('.').upper()}: {exc}") from None
    if not isinstance(data, dict):
        raise ChainFileError(f"{p}: the top level must be a table of keys")
    return chain_from_dict(data, source=str(p))


def save_chain(chain: Chain, path: str | Path) -> Path:
    """Write ``chain`` to ``path`` (TOML unless the suffix is ``.json``), atomically."""
    p = Path(path)
    d = chain_to_dict(chain)
    if p.suffix.lower() == ".json":
        text = json.dumps(d, indent=2) + "\n"
    else:
        lines = ["# pendula chain file (SI units: kg, m, m/s^2)"]
        lines += [f"{k} = {_toml_value(val)}" for k, val in d.items()]
        text = "\n".join(lines) + "\n"
    return write_text_atomic(p, text)
