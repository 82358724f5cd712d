"""The experiment re-examined with rigid-body links and bobs (not in the paper).

The paper's apparatus (Section 4): nineteen linkages "constructed from quarter-inch
polycarbonate plates and a set of 3D-printed PLA plastic sections", the lumped masses "one
bearing, machine screw fasteners, and -- in the case of Linkage 1 -- brass cylinders", a
payload fixed to the last mass. It gives no dimensions, so this module states assumed
hardware values and varies them:

* **plates**: each link a uniform plate (centre of mass at mid-link) of mass ``r =
  link_fraction x`` the heavy linkage's mass, ``plate_length`` x the pin spacing long and
  ``plate_width`` x it wide, moment of inertia ``r (L^2 + w^2) / 12``. A 60 x 20 mm plate of
  6.35 mm polycarbonate (1200 kg/m^3) weighs 9 g: ``link_fraction = 0.1`` for a 0.1 kg
  heavy linkage; the range shown is 0 to 0.25 (the light linkage's mass is 0.289 of the
  heavy one's).
* **bobs**: point masses, solid steel spheres (7850 kg/m^3, ``2 m a^2 / 5``) or brass
  cylinders as long as their diameter, turning about their axis (8500 kg/m^3, ``m a^2 / 2``)
  of the bob's mass; the payload the same shape of its own mass (``payload_inertia``).
* **reading of the paper's masses**: ``"linkage"`` (default): the mass ratio 1/3.46 and
  rho = 16.6 are of whole linkages (plate included), so each bob is the linkage's mass less
  its plate; ``"lumped"``: they are of the lumped masses, and the plates come on top.

What is fitted and what is predicted: the link length (4.81 cm) is *fitted*, in the
point-mass model, to put the large-payload edge ``sqrt(2) omega0`` at the paper's simulated
13.1 Hz (:mod:`pendula.paper.experiment`), and it is kept; everything else here is a
*prediction* of the rigid-body model at the stated hardware values. Rigid-body terms enter
only through ratios (``r / m``, ``J / (m l^2)``, ``B / (m l^2)``), so the frequencies scale
as ``1 / sqrt(l)`` as before, except that the bobs' inertia ratio also depends on their
absolute size (``a ~ (m / density)^(1/3)``, heavy linkage 0.1 kg by default).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import Chain, ParameterError
from .experiment import PAPER_MEASURED_HZ, PAPER_SIMULATED_HZ, ExperimentModel

__all__ = ["RigidHardware", "rigid_gaps_hz", "rigid_study", "DENSITY"]

#: Densities used for the bobs and plates, kg/m^3.
DENSITY = {"steel": 7850.0, "brass": 8500.0, "polycarbonate": 1200.0}
BOBS = ("point", "sphere", "cylinder")
READINGS = ("linkage", "lumped")


def bob_inertia(mass: Any, shape: str) -> Any:
    """Moment of inertia (kg m^2) of a bob of ``mass`` (kg) about its centre, turning in the
    plane: ``"point"`` 0, ``"sphere"`` (steel) ``2 m a^2 / 5``, ``"cylinder"`` (brass,
    length = diameter, about its axis) ``m a^2 / 2``.

    >>> round(float(bob_inertia(0.1, "sphere")) * 1e6, 3)   # a = 14.5 mm
    8.396
    """
    m = np.asarray(mass, dtype=float)
    if shape == "point":
        return np.zeros_like(m)
    if shape == "sphere":
        a = (3 * m / (4 * np.pi * DENSITY["steel"])) ** (1 / 3)
        return 0.4 * m * a**2
    if shape == "cylinder":
        a = (m / (2 * np.pi * DENSITY["brass"])) ** (1 / 3)
        return 0.5 * m * a**2
    raise ParameterError("bobs", f"one of {', '.join(BOBS)}", shape)


@dataclass(frozen=True)
class RigidHardware:
    """Assumed hardware of the paper's chain (module docstring); the defaults are the
    physical estimate: 9-10 g polycarbonate plates on 0.1 kg heavy linkages, steel bobs."""

    link_fraction: float = 0.1
    plate_length: float = 1.25
    plate_width: float = 0.4
    bobs: str = "sphere"
    payload_inertia: bool = True
    reading: str = "linkage"

    def chain(self, model: ExperimentModel | None = None) -> Chain:
        """The experiment's chain with these links and bobs."""
        model = model or ExperimentModel()
        if self.reading not in READINGS:
            raise ParameterError("reading", f"one of {', '.join(READINGS)}", self.reading)
        base = model.chain()
        ell = float(model.length)
        r = self.link_fraction * model.mass
        bob = base.masses - r if self.reading == "linkage" else base.masses.copy()
        if (bob <= 0).any():
            raise ParameterError(
                "link_fraction",
                f"below {base.masses.min() / model.mass:.3g} (the light linkage's share) with "
                "reading='linkage'",
                self.link_fraction,
            )
        J = r * ((self.plate_length * ell) ** 2 + (self.plate_width * ell) ** 2) / 12
        B = np.asarray(bob_inertia(bob, self.bobs), dtype=float)
        if self.payload_inertia:
            B[-1] += float(bob_inertia(base.payload, self.bobs))
        return Chain(
            bob, ell, payload=base.payload, g=base.g, name="experiment, rigid-body links",
            link_masses=r, link_centers=0.5, link_inertias=J, bob_inertias=B,
        )  # fmt: skip

    @property
    def label(self) -> str:
        return f"{self.reading} masses, {self.bobs} bobs, plates {self.link_fraction:g} m"


def rigid_gaps_hz(chain: Chain) -> dict[str, tuple[float, float]]:
    """``"lattice"`` (large-payload Bloch edges) and ``"finite_chain"`` (the poles around
    it at the chain's own payload) gap edges in Hz, as
    :meth:`pendula.paper.experiment.ExperimentModel.gaps_hz`.

    >>> g = rigid_gaps_hz(RigidHardware().chain())
    >>> [round(x, 1) for x in g["lattice"]], [round(x, 1) for x in g["finite_chain"]]
    ([13.0, 23.9], [16.4, 26.8])
    """
    from .. import finite_gaps

    fg = finite_gaps(chain)
    tpi = 2 * np.pi
    lat, fin = fg.predicted[0], fg.edges[0]
    return {
        "lattice": (lat[0] / tpi, lat[1] / tpi),
        "finite_chain": (fin[0] / tpi, fin[1] / tpi),
    }


def rigid_study(
    model: ExperimentModel | None = None,
    fractions: Any = None,
    variants: tuple[tuple[str, str], ...] = (
        ("linkage", "point"),
        ("linkage", "sphere"),
        ("linkage", "cylinder"),
        ("lumped", "sphere"),
    ),
) -> dict[Any, Any]:
    """Gap edges (Hz) against the plate's mass fraction for each ``(reading, bobs)``
    variant: ``{"fractions": f, "point_mass": {...}, (reading, bobs): {"lattice": (k, 2),
    "finite_chain": (k, 2)}}``; NaN where a variant has no valid chain."""
    model = model or ExperimentModel()
    f = np.linspace(0.0, 0.25, 11) if fractions is None else np.asarray(fractions, dtype=float)
    out: dict[Any, Any] = {"fractions": f, "point_mass": model.gaps_hz()}
    for reading, bobs in variants:
        lat = np.full((f.size, 2), np.nan)
        fin = np.full((f.size, 2), np.nan)
        for i, x in enumerate(f):
            hw = RigidHardware(link_fraction=float(x), bobs=bobs, reading=reading)
            try:
                c = hw.chain(model)
            except ParameterError:
                continue
            if not c.is_rigid:  # no plates and point bobs: the point-mass model itself
                g = model.gaps_hz()
            else:
                g = rigid_gaps_hz(c)
            lat[i], fin[i] = g["lattice"], g["finite_chain"]
        out[(reading, bobs)] = {"lattice": lat, "finite_chain": fin}
    return out


def shifts_summary(study: dict[Any, Any]) -> dict[str, tuple[float, float]]:
    """The range of each edge's relative shift (%) from the point-mass model over every
    variant and fraction: ``{"lattice low": (min, max), ...}``."""
    pm = study["point_mass"]
    out: dict[str, tuple[float, float]] = {}
    for kind in ("lattice", "finite_chain"):
        for j, edge in enumerate(("low", "high")):
            vals = np.concatenate([v[kind][:, j] for k, v in study.items() if isinstance(k, tuple)])
            rel = 100 * (vals / pm[kind][j] - 1)
            out[f"{kind} {edge}"] = (float(np.nanmin(rel)), float(np.nanmax(rel)))
    return out


MEASURED_SHIFT = tuple(
    100 * (m / s - 1) for m, s in zip(PAPER_MEASURED_HZ, PAPER_SIMULATED_HZ, strict=True)
)


def rigid_panel(name: str = "fig5r", model: ExperimentModel | None = None) -> Any:
    """The report's section: gap edges of the experiment's chain against the plates' mass
    for each bob shape and reading of the paper's masses, beside the paper's simulated and
    measured gaps, and the edges' ratio (independent of the fitted link length)."""
    import xarray as xr

    from ..report.writer import Panel, Row
    from .figures import _plt

    model = model or ExperimentModel()
    study = rigid_study(model)
    f = study["fractions"]
    pm = study["point_mass"]
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(11.5, 3.9))
    styles = {"point": "-", "sphere": "--", "cylinder": ":"}
    keys = [k for k in study if isinstance(k, tuple)]
    for ax, kind, title in (
        (axes[0], "lattice", "large-payload lattice (Bloch) edges"),
        (axes[1], "finite_chain", r"finite chain ($\varrho$ = 16.6) edges"),
    ):
        ax.axhspan(*PAPER_SIMULATED_HZ, color="0.9", lw=0, label="paper: simulated gap")
        for y in PAPER_MEASURED_HZ:
            ax.axhline(y, color="0.4", ls="-.", lw=0.9)
        for key in keys:
            color = "C0" if key[0] == "linkage" else "C3"
            e = study[key][kind]
            lab = f"{key[0]} masses, {key[1]} bobs"
            ax.plot(f, e[:, 0], styles[key[1]], color=color, lw=1.2, label=lab)
            ax.plot(f, e[:, 1], styles[key[1]], color=color, lw=1.2)
        ax.plot([0, 0], pm[kind], "ko", ms=4, label="point-mass model")
        ax.set_xlabel("plate mass / heavy linkage mass")
        ax.set_ylabel("gap edge (Hz)")
        ax.set_title(title, fontsize=9)
        ax.grid(True, alpha=0.3)
    axes[0].plot([], [], color="0.4", ls="-.", lw=0.9, label="paper: measured edges")
    axes[0].legend(fontsize=6.5, loc="center left")
    ax = axes[2]
    for key in keys:
        color = "C0" if key[0] == "linkage" else "C3"
        for kind, marker in (("lattice", ""), ("finite_chain", ".")):
            e = study[key][kind]
            ax.plot(f, e[:, 1] / e[:, 0], styles[key[1]], marker=marker, ms=3, color=color, lw=1)
    meas = PAPER_MEASURED_HZ[1] / PAPER_MEASURED_HZ[0]
    sim = PAPER_SIMULATED_HZ[1] / PAPER_SIMULATED_HZ[0]
    ax.axhline(meas, color="0.4", ls="-.", lw=0.9, label=f"paper: measured {meas:.3f}")
    ax.axhline(sim, color="0.6", lw=2, alpha=0.5, label=f"paper: simulated {sim:.3f}")
    ax.set_xlabel("plate mass / heavy linkage mass")
    ax.set_ylabel("upper / lower edge")
    ax.set_title("edge ratio (no fitted length); lines: lattice, dots: finite", fontsize=9)
    ax.legend(fontsize=6.5)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    hw = RigidHardware()
    best = rigid_gaps_hz(hw.chain(model))
    sh = shifts_summary(study)
    lat, fin = best["lattice"], best["finite_chain"]

    def pct(a: float, b: float) -> str:
        return f"{100 * (a / b - 1):+.1f} %"

    rows = [
        Row(
            name,
            "rigid-body model at the physical estimate (9-10 g plates, steel bobs and "
            "payload, masses read as whole linkages): large-payload gap",
            "13.1 - 24.5",
            f"{lat[0]:.2f} - {lat[1]:.2f}",
            "note",
            unit="Hz",
            note=f"point-mass {pm['lattice'][0]:.2f} - {pm['lattice'][1]:.2f} Hz: "
            f"{pct(lat[0], pm['lattice'][0])}, {pct(lat[1], pm['lattice'][1])}; predicted "
            "at the length fitted in fig5c",
        ),
        Row(
            name,
            "the same: finite-chain gap (rho = 16.6)",
            "-",
            f"{fin[0]:.2f} - {fin[1]:.2f}",
            "note",
            unit="Hz",
            note=f"point-mass {pm['finite_chain'][0]:.2f} - {pm['finite_chain'][1]:.2f} Hz",
        ),
        Row(
            name,
            "range of the edge shifts over every variant (plates 0-0.25 of the heavy "
            "linkage, point/steel/brass bobs, both readings): lattice low, high",
            "-",
            "{:+.1f}..{:+.1f} %, {:+.1f}..{:+.1f} %".format(
                *sh["lattice low"], *sh["lattice high"]
            ),
            "note",
            note="finite chain: {:+.1f}..{:+.1f} %, {:+.1f}..{:+.1f} %".format(
                *sh["finite_chain low"], *sh["finite_chain high"]
            ),
        ),
        Row(
            name,
            "measured edges above the simulated ones (what a model change would have to explain)",
            "14.7 - 26.5 measured, 13.1 - 24.5 simulated",
            f"{MEASURED_SHIFT[0]:+.1f} %, {MEASURED_SHIFT[1]:+.1f} %",
            "note",
            note="no variant raises the lower edge by 12 %: rigid-body effects alone "
            "do not bring the gap to 14.7-26.5 Hz at the fitted length",
        ),
        Row(
            name,
            "edge ratio upper/lower (independent of the fitted length): lattice at the "
            "physical estimate",
            "26.5 / 14.7 (measured)",
            f"{lat[1] / lat[0]:.3f}",
            "note",
            note=f"measured {meas:.3f}; point-mass lattice "
            f"{pm['lattice'][1] / pm['lattice'][0]:.3f}; finite "
            f"chain {fin[1] / fin[0]:.3f} (point-mass "
            f"{pm['finite_chain'][1] / pm['finite_chain'][0]:.3f})",
        ),
    ]
    data = xr.Dataset(
        {
            f"{kind}_{r}_{b}": (("fraction", "edge"), study[(r, b)][kind], {"units": "Hz"})
            for (r, b) in keys
            for kind in ("lattice", "finite_chain")
        },
        coords={"fraction": ("fraction", f, {"long_name": "plate / heavy linkage mass"}),
                "edge": ["low", "high"]},
        attrs={"fitted": "link length (fig5c)", "predicted": "every edge here"},
    )  # fmt: skip
    text = "\n".join(
        [
            "Assumed hardware (the paper gives materials, not dimensions): plates of "
            f"{hw.plate_length:g} x {hw.plate_width:g} pin spacings, uniform, centre of mass "
            "at mid-link, J = r (L^2 + w^2) / 12; bobs point masses, steel spheres "
            "(2 m a^2 / 5) or brass cylinders (m a^2 / 2) of the bob's mass; the payload "
            "(1.66 kg) a steel sphere fixed to the last bob; heavy linkage 0.1 kg.",
            "",
            "Fitted: the link length 4.81 cm (fig5c, point-mass lattice edge at 13.1 Hz). "
            "Predicted: every edge on this page. The rigid-body model is exact (tridiagonal "
            "M in the joints' coordinates, verified against a sympy Lagrangian).",
            "",
            f"Result: at the physical estimate the large-payload gap is {lat[0]:.2f}-"
            f"{lat[1]:.2f} Hz ({pct(lat[0], pm['lattice'][0])}, "
            f"{pct(lat[1], pm['lattice'][1])} from the point-mass {pm['lattice'][0]:.2f}-"
            f"{pm['lattice'][1]:.2f} Hz) and the finite chain's {fin[0]:.2f}-{fin[1]:.2f} Hz "
            f"(point-mass {pm['finite_chain'][0]:.2f}-{pm['finite_chain'][1]:.2f} Hz). Over "
            "every variant the lattice's lower edge moves by {:+.1f}..{:+.1f} % and its upper "
            "edge by {:+.1f}..{:+.1f} % (finite chain: {:+.1f}..{:+.1f} %, {:+.1f}..{:+.1f} %)"
            "; the measured edges lie {:+.1f} % and {:+.1f} % above the simulated ones. So "
            "rigid-body effects at physical values do not bring the model's gap to the "
            "measured 14.7-26.5 Hz: no variant raises the lower edge by more than {:.0f} %. "
            "The edge ratio, which needs no fitted length, is {:.3f} for the lattice at the "
            "estimate (point masses {:.3f}; measured {:.3f}).".format(
                *sh["lattice low"], *sh["lattice high"], *sh["finite_chain low"],
                *sh["finite_chain high"], *MEASURED_SHIFT,
                np.ceil(max(sh["lattice low"][1], sh["finite_chain low"][1])),
                lat[1] / lat[0], pm["lattice"][1] / pm["lattice"][0], meas,
            ),
        ]
    )  # fmt: skip
    return Panel(name, "experiment re-examined: rigid-body links and bobs", fig, data, rows, text)
