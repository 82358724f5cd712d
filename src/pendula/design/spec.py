"""The design specification: the band to isolate and the constraints a chain must meet.

A spec file (TOML) uses the same names as :class:`DesignSpec`:

.. code-block:: toml

    band = [3.0, 8.0]          # the band to isolate, in `unit`
    unit = "hz"                # "hz", "rad/s" or "Omega" (then give omega0, rad/s)
    payload = 50.0             # kg, the load at the bottom
    links = [4, 8]             # number of links, from .. to
    mass_bounds = [0.2, 10.0]  # kg, each mass
    length_bounds = [0.05, 0.6]  # m, each link
    total_length = 2.0         # m, at most (the hook height)
    total_mass = 80.0          # kg, at most, payload included
    form = "graded"            # or "periodic" (with cell = p)
    catalogue = [0.5, 1, 2, 5] # kg, optional: the masses one can buy
    length_catalogue = [0.1, 0.2, 0.25, 0.5]  # m, optional: the link lengths one can buy
    margin = 0.05              # relative: no mode within low/1.05 .. high*1.05
    required_db = -40.0        # optional: the level the output must stay under in the band
    objective = "worst"        # or "margin": the widest mode-free margin at required_db

    resolution = [0.001, 0.001] # optional: masses to 1 g, lengths to 1 mm (buildable)

    [robust]                   # optional: minimise a percentile over the parts' tolerances
    mass_tol = 0.02            # relative (half-width, or sigma for "normal")
    length_tol = 0.01
    percentile = 90.0          # of the worst in-band level over `samples` perturbed chains
    samples = 64

    [damping]                  # local damping (keeps the gap); all optional
    joints = 0.03              # N m s/rad at every joint
    drag = 5e-4                # N s/m on every mass
    payload_drag = 0.012       # N s/m added on the payload

Unknown keys, values of the wrong type and inconsistent values are errors whose one-line
message names the field.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydantic import ValidationError

from ..core import validate as v
from ..core.errors import ParameterError, PendulaError
from ..core.units import check_unit, from_rad_s, to_rad_s, unit_name
from ..model.damping import Damping
from ..model.io import read_table
from ._spec_file import SpecFile, first_error

__all__ = ["DesignSpec", "SpecFileError", "FORMS", "OUTPUTS", "OBJECTIVES"]

FORMS = ("graded", "periodic")
OUTPUTS = ("acceleration",)
OBJECTIVES = ("worst", "margin")
#: Most links a design may have (the optimiser's cost grows as n per evaluation).
MAX_DESIGN_LINKS = 200


class SpecFileError(PendulaError):
    """A design spec file is missing, malformed or has unknown or bad keys."""


def _pair(
    name: str, value: Any, positive: bool = True, strict: bool = False
) -> tuple[float, float]:
    if isinstance(value, str) or not hasattr(value, "__len__") or len(value) != 2:
        raise ParameterError(name, "a pair (low, high)", value)
    lo = v.real_scalar(f"{name}[0]", value[0], "a finite number")
    hi = v.real_scalar(f"{name}[1]", value[1], "a finite number")
    for i, x in enumerate((lo, hi)):
        if not np.isfinite(x) or (positive and x <= 0):
            raise ParameterError(f"{name}[{i}]", "a finite number > 0", x)
    if not (lo < hi if strict else lo <= hi):
        raise ParameterError(name, f"(low, high) with low {'<' if strict else '<='} high", (lo, hi))
    return lo, hi


def _toml(value: Any) -> str:
    """One TOML value: text quoted, booleans, integers, floats (``repr``), arrays."""
    from ..model.io import toml_string

    if isinstance(value, str):
        return toml_string(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml(x) for x in value) + "]"
    return repr(float(value))


@dataclass(frozen=True)
class DesignSpec:
    """What a designed chain must do and the constraints it must meet (SI units).

    Parameters
    ----------
    band : (low, high)
        The band of cart vibration to isolate, in ``unit``; ``low < high``.
    unit : {"hz", "rad/s", "Omega"}
        Unit of ``band`` (and of the design's reported frequencies). ``"Omega"`` needs
        ``omega0`` (rad/s).
    payload : float
        The load at the bottom, kg (> 0).
    links : (n_min, n_max)
        Number of links allowed.
    mass_bounds, length_bounds : (lo, hi)
        Bounds on each mass (kg) and each link length (m).
    total_length : float
        Largest cart-to-payload length, m (the hook height).
    total_mass : float, optional
        Largest mass of the chain *and payload*, kg (default: no limit).
    form : {"graded", "periodic"}
        Every mass and length free, or a repeating cell of ``cell`` links.
    cell : int
        Links per cell for ``form="periodic"`` (default 2).
    damping : Damping or dict, optional
        Joint dampers (N m s/rad, one value for every joint), drag (N s/m, one value for
        every mass) and ``beta``; a dict may also hold ``payload_drag``.
    payload_drag : float
        Drag added on the last mass (the payload), N s/m.
    output : "acceleration"
        The mass's horizontal acceleration over the cart's (its position per unit cart
        displacement).
    mass : "payload" or int
        Which mass (1 = top; at most ``links[0]``).
    catalogue : sequence of float, optional
        The masses available (kg); the design then uses only these.
    length_catalogue : sequence of float, optional
        The link lengths available (m), e.g. stock rods or chain segments; the design then
        uses only these (values outside ``length_bounds`` are dropped).
    g : float
        Gravity, m/s^2.
    omega0 : float, optional
        Reference frequency (rad/s) of ``unit="Omega"``.
    points : int
        Frequencies of the optimiser's grid over the band.
    margin : float
        Relative frequency margin (default 0, at most 1): every natural frequency stays
        outside the band widened to ``low / (1 + margin) .. high * (1 + margin)``
        (:attr:`guard_band`), so that the parts' tolerances do not move a mode into it.
    required_db : float, optional
        The level (dB) the output must stay under over the band. The design then reports
        its attenuation margin ``required_db - worst_db``, the design report's tolerance
        yield counts the chains meeting it, and ``objective="margin"`` needs it.
    objective : {"worst", "margin"}
        ``"worst"`` (default) minimises the worst level over the band. ``"margin"`` keeps the
        worst level at most ``required_db`` and maximises the relative frequency margin
        ``m``: no natural frequency within ``low / (1 + m) .. high * (1 + m)`` (at least the
        spec's ``margin``), the chain most tolerant of a shift of the band or of its own
        modes.
    robust : Robustness or dict, optional
        Minimise a percentile of the worst level over perturbed parts instead of the nominal
        worst level (:class:`pendula.Robustness`; a spec file's ``[robust]`` table).
    resolution : (mass step, length step), optional
        kg and m: the design is rounded to multiples of these (inside the bounds and
        totals; a catalogue's masses and lengths are kept) and the rounded chain is verified
        like any design. Without it, values within 1e-9 of a bound are the bound.

    Examples
    --------
    >>> s = DesignSpec(band=(3, 8), payload=50, links=(4, 6), mass_bounds=(0.2, 10),
    ...                length_bounds=(0.05, 0.6), total_length=2.0, total_mass=80)
    >>> s.band_rad_s
    (18.84955592153876, 50.26548245743669)
    >>> DesignSpec(band=(8, 3), payload=50, links=(4, 6), mass_bounds=(0.2, 10),
    ...            length_bounds=(0.05, 0.6), total_length=2.0)
    Traceback (most recent call last):
    ...
    pendula.core.errors.ParameterError: band must be (low, high) with low < high (got (8.0, 3.0))
    """

    band: tuple[float, float]
    payload: float
    links: tuple[int, int]
    mass_bounds: tuple[float, float]
    length_bounds: tuple[float, float]
    total_length: float
    total_mass: float | None = None
    unit: str = "hz"
    form: str = "graded"
    cell: int = 2
    damping: Any = None
    payload_drag: float = 0.0
    output: str = "acceleration"
    mass: Any = "payload"
    catalogue: Any = None
    length_catalogue: Any = None
    g: float = 9.81
    omega0: float | None = None
    points: int = 64
    name: str = ""
    margin: float = 0.0
    required_db: float | None = None
    objective: str = "worst"
    robust: Any = None
    resolution: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        s = object.__setattr__
        s(self, "unit", check_unit(self.unit))
        if self.unit == "Omega":
            if self.omega0 is None:
                raise ParameterError("omega0", "a frequency in rad/s (> 0) with unit='Omega'")
            s(self, "omega0", v.positive_scalar("omega0", self.omega0))
        band = _pair("band", self.band, positive=True, strict=True)
        s(self, "band", band)
        s(self, "payload", v.positive_scalar("payload", self.payload))
        if isinstance(self.links, str) or not hasattr(self.links, "__len__"):
            raise ParameterError("links", "a pair (n_min, n_max) of integers", self.links)
        if len(self.links) != 2:
            raise ParameterError("links", "a pair (n_min, n_max) of integers", self.links)
        lo_n = v.positive_int("links[0]", self.links[0])
        hi_n = v.positive_int("links[1]", self.links[1])
        if lo_n > hi_n or hi_n > MAX_DESIGN_LINKS:
            raise ParameterError(
                "links", f"(n_min, n_max) with 1 <= n_min <= n_max <= {MAX_DESIGN_LINKS}",
                (lo_n, hi_n),
            )  # fmt: skip
        s(self, "links", (lo_n, hi_n))
        mb = _pair("mass_bounds", self.mass_bounds)
        lb = _pair("length_bounds", self.length_bounds)
        s(self, "mass_bounds", mb)
        s(self, "length_bounds", lb)
        s(self, "total_length", v.positive_scalar("total_length", self.total_length))
        if self.total_length < lo_n * lb[0] * (1 - 1e-12):
            raise ParameterError(
                "total_length",
                f">= n_min * length_bounds[0] = {lo_n * lb[0]:g} m (the shortest chain allowed)",
                self.total_length,
            )
        if self.total_mass is not None:
            tm = v.positive_scalar("total_mass", self.total_mass)
            least = self.payload + lo_n * mb[0]
            if tm < least * (1 - 1e-12):
                raise ParameterError(
                    "total_mass",
                    f">= payload + n_min * mass_bounds[0] = {least:g} kg (the lightest chain)",
                    tm,
                )
            s(self, "total_mass", tm)
        if self.form not in FORMS:
            raise ParameterError("form", "'graded' or 'periodic'", self.form)
        s(self, "cell", v.positive_int("cell", self.cell))
        if self.form == "periodic" and self.cell > lo_n:
            raise ParameterError(
                "cell", f"at most links[0] = {lo_n} for a periodic chain", self.cell
            )
        if self.output not in OUTPUTS:
            raise ParameterError(
                "output", "'acceleration' (the mass's over the cart's)", self.output
            )
        if isinstance(self.mass, str):
            if self.mass.strip().lower() != "payload":
                raise ParameterError("mass", "'payload' or a mass number", self.mass)
            s(self, "mass", "payload")
        else:
            mnum = v.positive_int("mass", self.mass)
            if mnum > lo_n:
                raise ParameterError("mass", f"'payload' or a number from 1 to {lo_n}", mnum)
            s(self, "mass", mnum)
        s(self, "payload_drag", v.nonnegative_scalar("payload_drag", self.payload_drag))
        d = self.damping
        if isinstance(d, dict):
            d = dict(d)
            if "payload_drag" in d:
                s(self, "payload_drag", v.nonnegative_scalar("payload_drag", d.pop("payload_drag")))
            allowed = {"joints", "drag", "beta"}
            bad = set(d) - allowed
            if bad:
                raise ParameterError(
                    "damping", "keys joints, drag, beta, payload_drag", sorted(bad)[0]
                )
            d = Damping(**d)
        if d is None:
            d = Damping()
        if not isinstance(d, Damping):
            raise ParameterError("damping", "a Damping, a dict or None", d)
        if d.zeta or d.alpha:
            raise ParameterError(
                "damping",
                "joint dampers, drag and beta (local models; alpha and modal damping "
                "couple every mass to the cart and fill the gap)",
            )
        if d.joint_values.size != 1 or d.drag_values.size != 1:
            raise ParameterError("damping", "one joints value and one drag value for every link")
        s(self, "damping", d)
        if self.catalogue is not None:
            cat = np.unique(v.positive_array("catalogue", self.catalogue))
            inside = cat[(cat >= mb[0]) & (cat <= mb[1])]
            if inside.size == 0:
                raise ParameterError("catalogue", f"masses within mass_bounds {mb}", cat.tolist())
            s(self, "catalogue", tuple(float(x) for x in inside))
        if self.length_catalogue is not None:
            cat = np.unique(v.positive_array("length_catalogue", self.length_catalogue))
            inside = cat[(cat >= lb[0]) & (cat <= lb[1])]
            if inside.size == 0:
                raise ParameterError(
                    "length_catalogue", f"lengths within length_bounds {lb}", cat.tolist()
                )
            if lo_n * inside[0] > self.total_length * (1 + 1e-12):
                raise ParameterError(
                    "length_catalogue",
                    f"a length of at most total_length / n_min = {self.total_length / lo_n:g} m",
                    inside.tolist(),
                )  # fmt: skip
            s(self, "length_catalogue", tuple(float(x) for x in inside))
        s(self, "g", v.positive_scalar("g", self.g))
        from ..model.chain import SCALE_LIMIT

        with np.errstate(all="ignore"):  # the stiffest and the softest chain allowed
            top = self.g * (self.payload + hi_n * mb[1]) / (lb[0] * mb[0])
            bottom = self.g * self.payload / (lb[1] * mb[1])
        with np.errstate(all="ignore"):
            w_lo, w_hi = self.band_rad_s
        if not (w_hi * w_hi <= SCALE_LIMIT and w_lo * w_lo >= 1 / SCALE_LIMIT):
            lo_u, hi_u = from_rad_s(
                np.sqrt([1 / SCALE_LIMIT, SCALE_LIMIT]), self.unit, self.omega_ref
            )
            raise ParameterError(
                "band", f"within {lo_u:.3g}..{hi_u:.3g} {unit_name(self.unit)} (squared "
                "frequencies within 1e-150..1e150 rad^2/s^2: the solvers square them)", band,
            )  # fmt: skip
        if not top <= SCALE_LIMIT or (self.payload > 0 and not bottom >= 1 / SCALE_LIMIT):
            raise ParameterError(
                "payload", "a mass whose chains' squared frequencies g S_k / (l_k m_k) lie "
                "within 1e-150..1e150 rad^2/s^2 (the eigenvalue solvers square them)",
                self.payload,
            )  # fmt: skip
        pts = v.positive_int("points", self.points)
        if not 8 <= pts <= 4096:
            raise ParameterError("points", "an integer from 8 to 4096", pts)
        s(self, "points", pts)
        s(self, "name", str(self.name))
        if self.required_db is not None:
            s(self, "required_db", v.finite_scalar("required_db", self.required_db))
        if self.objective not in OBJECTIVES:
            raise ParameterError("objective", "'worst' or 'margin'", self.objective)
        if self.objective == "margin" and self.required_db is None:
            raise ParameterError(
                "required_db", "a level in dB (the requirement) with objective='margin'", None
            )
        if self.robust is not None:
            from .robustness import Robustness

            if self.objective == "margin":
                raise ParameterError("objective", "'worst' for a robust design", self.objective)

            if isinstance(self.robust, dict):
                try:
                    s(self, "robust", Robustness(**self.robust))
                except ParameterError as exc:
                    keys = ", ".join(f"robust.{k.strip()}" for k in exc.name.split(","))
                    raise exc.renamed(keys) from None
            elif not isinstance(self.robust, Robustness):
                raise ParameterError("robust", "a Robustness or a table of its fields", self.robust)
        if self.resolution is not None:
            r = self.resolution
            if isinstance(r, str) or not hasattr(r, "__len__") or len(r) != 2:
                raise ParameterError("resolution", "a pair (mass step kg, length step m)", r)
            res = (v.positive_scalar("resolution[0]", r[0]),
                   v.positive_scalar("resolution[1]", r[1]))  # fmt: skip
            for i, (step, (lo, hi)) in enumerate(zip(res, (mb, lb), strict=True)):
                if np.ceil(lo / step - 1e-9) > np.floor(hi / step + 1e-9):
                    raise ParameterError(
                        f"resolution[{i}]", f"a step with a multiple inside [{lo:g}, {hi:g}]", step
                    )  # fmt: skip
            s(self, "resolution", res)
        mg = v.nonnegative_scalar("margin", self.margin)
        if mg > 1.0:
            raise ParameterError("margin", "a relative margin from 0 to 1 (e.g. 0.05)", mg)
        s(self, "margin", mg)

    # ------------------------------------------------------------------ derived
    @property
    def omega_ref(self) -> float:
        """The ``omega0`` used to convert ``unit`` (1 when the unit is not Omega)."""
        return float(self.omega0) if self.omega0 is not None else 1.0

    @property
    def unit_label(self) -> str:
        """The unit as printed: "Hz", "rad/s" or "Omega"."""
        return unit_name(self.unit)

    @property
    def band_rad_s(self) -> tuple[float, float]:
        """The band in rad/s."""
        lo, hi = to_rad_s(np.array(self.band), self.unit, self.omega_ref)
        return float(lo), float(hi)

    @property
    def guard_rad_s(self) -> tuple[float, float]:
        """The band widened by the margin, rad/s: no natural frequency may lie in it."""
        lo, hi = self.band_rad_s
        return lo / (1.0 + self.margin), hi * (1.0 + self.margin)

    @property
    def guard_band(self) -> tuple[float, float]:
        """The band widened by the margin, in the spec's unit.

        >>> DesignSpec(band=(3, 8), payload=20, links=(4, 6), mass_bounds=(0.2, 10),
        ...            length_bounds=(0.05, 0.6), total_length=2.0, margin=0.1).guard_band
        (2.727272727272727, 8.8)
        """
        lo, hi = self.band
        return lo / (1.0 + self.margin), hi * (1.0 + self.margin)

    def to_unit(self, omega: Any) -> Any:
        """Frequencies in rad/s converted to the spec's unit."""
        return from_rad_s(omega, self.unit, self.omega_ref)

    def grid(self, points: int | None = None) -> NDArray[np.float64]:
        """The optimiser's frequencies (rad/s): log-spaced over the band, edges included."""
        lo, hi = self.band_rad_s
        return np.geomspace(lo, hi, points or self.points)

    def damping_for(self, n: int) -> Damping:
        """The damping model of a chain of ``n`` links (payload drag on the last mass)."""
        d = self.damping
        drag = np.full(n, float(d.drag_values[0]))
        drag[-1] += self.payload_drag
        return Damping(joints=float(d.joint_values[0]), drag=drag, beta=d.beta)

    def mass_index(self, n: int) -> int:
        """0-based index of the output mass in a chain of ``n`` links."""
        return n - 1 if self.mass == "payload" else int(self.mass) - 1

    def to_dict(self) -> dict[str, Any]:
        """The spec as plain values (the keys of a spec file)."""
        d = self.damping
        out: dict[str, Any] = {
            "band": list(self.band), "unit": self.unit, "payload": self.payload,
            "links": list(self.links), "mass_bounds": list(self.mass_bounds),
            "length_bounds": list(self.length_bounds), "total_length": self.total_length,
        }  # fmt: skip
        if self.total_mass is not None:
            out["total_mass"] = self.total_mass
        out["form"] = self.form
        if self.form == "periodic":
            out["cell"] = self.cell
        if self.catalogue is not None:
            out["catalogue"] = list(self.catalogue)
        if self.length_catalogue is not None:
            out["length_catalogue"] = list(self.length_catalogue)
        out["mass"] = self.mass
        if self.margin:
            out["margin"] = self.margin
        if self.required_db is not None:
            out["required_db"] = self.required_db
        if self.objective != "worst":
            out["objective"] = self.objective
        if self.resolution is not None:
            out["resolution"] = list(self.resolution)
        out["g"] = self.g
        if self.omega0 is not None:
            out["omega0"] = self.omega0
        out["damping"] = {
            "joints": float(d.joint_values[0]),
            "drag": float(d.drag_values[0]),
            "beta": d.beta,
            "payload_drag": self.payload_drag,
        }
        r = self.robust
        if r is not None:
            out["robust"] = {
                "mass_tol": r.mass_tol, "length_tol": r.length_tol, "percentile": r.percentile,
                "samples": r.samples, "seed": r.seed, "distribution": r.distribution,
                "passes": r.passes,
            }  # fmt: skip
        return out

    def to_toml(self) -> str:
        """The spec as a spec file (TOML) that :meth:`from_file` reads back to an equal spec.

        >>> s = DesignSpec(band=(3, 8), payload=50, links=(4, 6), mass_bounds=(0.2, 10),
        ...                length_bounds=(0.05, 0.6), total_length=2.0, name="a crane")
        >>> import tomllib
        >>> DesignSpec.from_dict(tomllib.loads(s.to_toml())) == s
        True
        """
        d = self.to_dict()
        if self.name:
            d = {"name": self.name, **d}
        tables = {k: d.pop(k) for k in ("damping", "robust") if k in d}
        lines = [f"{k} = {_toml(val)}" for k, val in d.items()]
        for name, table in tables.items():
            lines += ["", f"[{name}]"] + [f"{k} = {_toml(val)}" for k, val in table.items()]
        return "\n".join(lines) + "\n"

    # ------------------------------------------------------------------ files
    @classmethod
    def from_file(cls, path: str | Path) -> DesignSpec:
        """Read a spec from a TOML file (see the module docstring); raises
        :class:`SpecFileError` naming the file and the key."""
        p = Path(path)
        data = read_table(p, "spec file", SpecFileError)
        return cls.from_dict(data, source=str(p))

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str = "spec") -> DesignSpec:
        """Build a spec from parsed TOML (strict: unknown keys and wrong types refused)."""
        try:
            f = SpecFile.model_validate(data)
        except ValidationError as exc:
            raise SpecFileError(first_error(exc, source)) from None
        kw = f.model_dump(exclude_none=True)
        damping = kw.pop("damping", None)
        try:
            return cls(**kw, damping=damping)
        except ParameterError as exc:
            raise SpecFileError(f"{source}: {exc}") from None
