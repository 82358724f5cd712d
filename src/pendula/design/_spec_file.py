"""The schema of a design spec file (strict: unknown keys and wrong types refused) and its
one-line error messages."""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from ..model.io import StrictModel

__all__ = ["SpecFile", "first_error"]


class _DampingTable(StrictModel):
    joints: float = 0.0
    drag: float = 0.0
    beta: float = 0.0
    payload_drag: float = 0.0


class _RobustTable(StrictModel):
    # the defaults are Robustness's own: a key left out is dropped (exclude_none)
    mass_tol: float
    length_tol: float
    percentile: float | None = None
    samples: int | None = None
    seed: int | None = None
    distribution: str | None = None
    passes: int | None = None


class SpecFile(StrictModel):
    name: str = ""
    description: str = ""
    band: list[float]
    unit: str = "hz"
    payload: float
    links: list[int]
    mass_bounds: list[float]
    length_bounds: list[float]
    total_length: float
    total_mass: float | None = None
    form: str = "graded"
    cell: int = 2
    damping: _DampingTable | None = None
    output: str = "acceleration"
    mass: str | int = "payload"
    catalogue: list[float] | None = None
    length_catalogue: list[float] | None = None
    g: float = 9.81
    omega0: float | None = None
    points: int = 64
    margin: float = 0.0
    required_db: float | None = None
    objective: str = "worst"
    robust: _RobustTable | None = None
    resolution: list[float] | None = None

    def model_dump(self, **kw: Any) -> dict[str, Any]:
        out = super().model_dump(**kw)
        out.pop("description", None)
        return out


_WANT = {
    "int_type": "an integer",
    "float_type": "a number",
    "list_type": "a list",
    "tuple_type": "a pair [low, high]",
    "string_type": "text",
    "model_type": "a table of keys",
    "too_short": "a pair [low, high]",
    "too_long": "a pair [low, high]",
}


def first_error(exc: ValidationError, source: str) -> str:
    e = exc.errors()[0]
    loc = [p for p in e["loc"] if isinstance(p, int) or p not in ("int", "str")]
    key = ""
    for p in loc:
        key += f"[{p}]" if isinstance(p, int) else (f".{p}" if key else str(p))
    if e["type"] == "extra_forbidden":
        return f"{source}: unknown key '{key}'"
    if e["type"] == "missing":
        return f"{source}: key '{key}' is required"
    want = _WANT.get(e["type"], e["msg"])
    got = repr(e.get("input"))
    return f"{source}: key '{key}' must be {want} (got {got[:40]})"
