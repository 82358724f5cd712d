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

Rigid-body links (:mod:`pendula.model.rigid`) take the optional keys ``link_masses``,
``link_centers``, ``link_inertias`` and ``bob_inertias`` (a number or one per link; inside
``[pattern]`` a pattern that repeats like the masses):

.. code-block:: toml

    masses = [0.1, 0.03]
    lengths = 0.05
    link_masses = 0.002       # kg, each link's own mass
    bob_inertias = [4e-6, 7e-7]

Unknown or misspelt keys are errors (:class:`pendula.core.errors.ChainFileError`), and so
are values of the wrong type: numbers are strict (``n = true`` or ``mu = "0.25"`` are
refused, not converted), every error names the key. Files are UTF-8 text.

:func:`save_chain` writes the explicit form; its TOML is valid for any name (quotes,
backslashes, control characters and characters outside the Basic Multilingual Plane are
escaped or written as UTF-8), so that ``load_chain(save_chain(c, p)) == c`` always.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ConfigDict, ValidationError

from ..core.atomic import write_text_atomic
from ..core.errors import ChainFileError, ParameterError, PendulaError
from ..core.validate import MAX_TEXT_BYTES, decode_text

if TYPE_CHECKING:  # pragma: no cover
    from .chain import Chain

__all__ = [
    "load_chain",
    "save_chain",
    "chain_from_dict",
    "chain_to_dict",
    "toml_string",
    "read_table",
    "StrictModel",
]


class StrictModel(BaseModel):
    """Base of pendula's file schemas: unknown keys refused, and no conversion of text to
    numbers, of booleans to integers or of 3.0 to 3."""

    model_config = ConfigDict(extra="forbid", strict=True)


class _Rigid(StrictModel):
    link_masses: list[float] | float | None = None
    link_centers: list[float] | float | None = None
    link_inertias: list[float] | float | None = None
    bob_inertias: list[float] | float | None = None

    def rigid(self) -> dict[str, Any]:
        keys = ("link_masses", "link_centers", "link_inertias", "bob_inertias")
        return {k: getattr(self, k) for k in keys if getattr(self, k) is not None}


class _Pattern(_Rigid):
    n: int
    masses: list[float] | float = 1.0
    lengths: list[float] | float = 1.0
    payload: float = 0.0


class _Ratios(StrictModel):
    n: int
    mu: float = 1.0
    kappa: float = 1.0
    rho: float = 0.0
    mass: float = 1.0
    length: float = 1.0


class _ChainFile(_Rigid):
    name: str = ""
    description: str = ""
    g: float = 9.81
    masses: list[float] | None = None
    lengths: list[float] | float | None = None
    payload: float | None = None
    pattern: _Pattern | None = None
    ratios: _Ratios | None = None


_EXPECTED = {
    "int_type": "an integer",
    "float_type": "a number",
    "list_type": "a list",
    "string_type": "text",
    "model_type": "a table of keys",
    "model_attributes_type": "a table of keys",
    "dict_type": "a table of keys",
}


def _key(parts: list[Any]) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def _brief(value: Any) -> str:
    text = repr(value)
    return text if len(text) < 40 else text[:37] + "..."


def _first_error(exc: ValidationError, source: str) -> ChainFileError:
    errors = exc.errors()

    def clean(loc: tuple[Any, ...]) -> list[Any]:
        # drop pydantic's union tags ('list[float]', 'float') from the location
        return [p for p in loc if isinstance(p, int) or ("[" not in p and p != "float")]

    first = errors[0]
    field = [p for p in clean(first["loc"]) if not isinstance(p, int)]
    if first["type"] == "extra_forbidden":
        return ChainFileError(f"{source}: unknown key '{_key(clean(first['loc']))}'")
    if first["type"] == "missing":
        return ChainFileError(f"{source}: key '{_key(field)}' is required")
    group = [e for e in errors if [p for p in clean(e["loc"]) if not isinstance(p, int)] == field]
    element = [e for e in group if any(isinstance(p, int) for p in clean(e["loc"]))]
    if element:  # a bad entry of a list: name it
        e = element[0]
        want = _EXPECTED.get(e["type"], e["msg"])
        key = _key(clean(e["loc"]))
    else:
        kinds = {e["type"] for e in group}
        if kinds >= {"list_type", "float_type"}:
            want = "a number or a list of numbers"
        elif "list_type" in kinds:
            want = "a list of numbers"
        else:
            want = _EXPECTED.get(first["type"], first["msg"])
        key, e = _key(field), first
    return ChainFileError(f"{source}: key '{key}' must be {want} (got {_brief(e['input'])})")


def _has_lone_surrogate(text: str) -> bool:
    return any(0xD800 <= ord(ch) <= 0xDFFF for ch in text)


def chain_from_dict(data: dict[str, Any], source: str = "chain") -> Chain:
    """Build a :class:`~pendula.Chain` from a parsed chain file."""
    from .chain import Chain

    try:
        spec = _ChainFile.model_validate(data)
    except ValidationError as exc:
        raise _first_error(exc, source) from None
    if _has_lone_surrogate(spec.name):
        raise ChainFileError(f"{source}: key 'name' must be text without unpaired surrogates")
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
            if spec.lengths is not None:
                raise ChainFileError(f"{source}: put 'lengths' inside [pattern]")
            if spec.rigid():
                key = next(iter(spec.rigid()))
                raise ChainFileError(f"{source}: put '{key}' inside [pattern]")
            chain = Chain.periodic(
                p.n, p.masses, p.lengths, payload=p.payload, g=spec.g, **p.rigid()
            )
        elif spec.ratios is not None:
            r = spec.ratios
            if spec.payload is not None or spec.lengths is not None:
                raise ChainFileError(f"{source}: [ratios] takes no 'payload' or 'lengths' key")
            chain = Chain.from_ratios(
                r.n, mu=r.mu, kappa=r.kappa, rho=r.rho, mass=r.mass, length=r.length, g=spec.g
            )
            if spec.rigid():
                chain = chain.with_(**spec.rigid())
        else:
            if spec.lengths is None:
                raise ChainFileError(f"{source}: 'masses' needs 'lengths'")
            chain = Chain(
                spec.masses or [],
                spec.lengths,
                payload=spec.payload or 0.0,
                g=spec.g,
                **spec.rigid(),
            )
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
    from .rigid import RIGID_FIELDS

    for key, (default, _) in RIGID_FIELDS.items():
        arr = getattr(chain, key)
        if (arr == default).all():
            continue  # point-mass files stay as they were
        d[key] = float(arr[0]) if (arr == arr[0]).all() else arr.tolist()
    return d


_TOML_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f"}
_TOML_ESCAPES["\r"] = "\\r"


def toml_string(text: str) -> str:
    """``text`` as a TOML basic string (quoted), valid for any text without unpaired
    surrogates: quotes, backslashes and control characters are escaped, everything else
    (accents, emoji, any plane) is written as is, in UTF-8.

    >>> toml_string('a "b"\\n\\u00e9\\U0001F600')
    '"a \\\\"b\\\\"\\\\n\u00e9\U0001f600"'
    """
    if _has_lone_surrogate(text):
        raise ParameterError("name", "text without unpaired surrogates (U+D800..U+DFFF)", text)
    out = []
    for ch in text:
        code = ord(ch)
        if ch in _TOML_ESCAPES:
            out.append(_TOML_ESCAPES[ch])
        elif code < 0x20 or code == 0x7F:
            out.append(f"\\u{code:04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _toml_value(value: Any) -> str:
    if isinstance(value, str):
        return toml_string(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(x) for x in value) + "]"
    return repr(float(value))


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, val in pairs:
        if k in out:
            raise ValueError(f"duplicate key '{k}'")
        out[k] = val
    return out


def load_chain(path: str | Path) -> Chain:
    """Read a chain from a ``.toml`` or ``.json`` file.

    Raises
    ------
    ChainFileError
        If the file is missing, is not UTF-8 text, is not valid TOML/JSON, or describes no
        valid chain; the message names the file and the key.
    """
    p = Path(path)
    return chain_from_dict(read_table(p, "chain file", ChainFileError), source=str(p))


def read_table(path: str | Path, what: str, error: type[PendulaError]) -> dict[str, Any]:
    """The top-level table of a TOML (or, by its suffix, JSON) file of ``what`` (e.g.
    "chain file"), or ``error`` with one line naming the file: missing, a folder, too
    large, not UTF-8, not valid TOML/JSON (duplicate JSON keys included), nested too deeply,
    or not a table."""
    p = Path(path)
    if not p.is_file():
        raise error(f"{what} {'is a folder' if p.is_dir() else 'not found'}: {p}")
    if p.stat().st_size > MAX_TEXT_BYTES:
        raise error(f"{p}: too large for a {what} (over {MAX_TEXT_BYTES} bytes)")
    text, problem = decode_text(p.read_bytes())
    if text is None:
        raise error(f"{p}: not a UTF-8 text file: {problem}")
    kind = "JSON" if p.suffix.lower() == ".json" else "TOML"
    try:
        if kind == "JSON":
            data = json.loads(text, object_pairs_hook=_no_duplicates)
        else:
            data = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, ValueError) as exc:  # JSONDecodeError is a ValueError
        raise error(f"{p}: not valid {kind}: {exc}") from None
    except RecursionError:
        raise error(f"{p}: not a {what}: nested too deeply") from None
    if not isinstance(data, dict):
        raise error(f"{p}: the top level must be a table of keys")
    return data


def save_chain(chain: Chain, path: str | Path) -> Path:
    """Write ``chain`` to ``path`` (TOML unless the suffix is ``.json``), atomically.

    Raises ``ParameterError`` if the name has unpaired surrogates (no UTF-8 file can hold
    them).
    """
    p = Path(path)
    d = chain_to_dict(chain)
    if _has_lone_surrogate(chain.name):
        raise ParameterError(
            "name", "text without unpaired surrogates (U+D800..U+DFFF)", chain.name
        )
    if p.suffix.lower() == ".json":
        text = json.dumps(d, indent=2, ensure_ascii=False) + "\n"
    else:
        lines = ["# pendula chain file (SI units: kg, m, m/s^2)"]
        lines += [f"{k} = {_toml_value(val)}" for k, val in d.items()]
        text = "\n".join(lines) + "\n"
    return write_text_atomic(p, text)
