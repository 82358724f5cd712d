"""Recipes for the paper's Figure 5 (the experiment) and Table 1, on the public API."""

from __future__ import annotations

import numpy as np

from .. import Chain, finite_gaps, pole_evolution
from ..frequency.closed_forms import case3_lattice_springs
from ..report.writer import Panel, Row
from .cases import CASE_I, CASE_II, CASE_III, EXPERIMENT_MU, EXPERIMENT_RHO
from .experiment import PAPER_MEASURED_HZ, PAPER_SIMULATED_HZ, ExperimentModel, MeasuredFRF
from .figures import _plt

__all__ = ["pole_evolution_panel", "experiment_panel", "table1_panel"]


def pole_evolution_panel(name: str = "fig5b", rhos: int = 200) -> Panel:
    """Poles of the experiment's chain against rho (``rhos`` values from 0.5 to 1e4), and
    a close-up at rho = 16.6."""
    plt = _plt()
    base = Chain.from_ratios(19, mu=EXPERIMENT_MU, rho=1.0)
    rhos_ = np.geomspace(0.5, 1e4, rhos)
    pe = pole_evolution(base, rhos_)
    fig, (ax, axz) = plt.subplots(1, 2, figsize=(8.5, 3.8), gridspec_kw={"width_ratios": [2.2, 1]})
    pe.plot(ax=ax)
    ax.axvline(EXPERIMENT_RHO, color="C3", lw=0.8, ls=":")
    from matplotlib.lines import Line2D

    ax.legend(
        handles=[
            Line2D([], [], color="C0", lw=0.8, label="poles of the finite chain"),
            Line2D([], [], color="k", ls="--", lw=0.8, label=r"large-payload gap bounds"),
            Line2D([], [], color="C3", ls=":", lw=0.8, label=r"$\varrho$ = 16.6 (experiment)"),
        ],
        loc="center right",
        fontsize=7,
    )
    ax.set_title(r"poles of the experiment's chain (n = 19, $\mu$ = 1/3.46)")
    ax.set_ylim(0, 4)
    exp = base.with_(payload=EXPERIMENT_RHO)
    Om = exp.modes().Omega
    fg = finite_gaps(exp)
    lo, hi = (x / exp.omega0 for x in fg.edges[0])
    axz.plot(np.zeros_like(Om), Om, "x", color="C0")
    axz.axhspan(lo, hi, color="0.88", lw=0, label="gap (finite chain)")
    for j, y in enumerate(fg.predicted[0]):
        label = "large-payload bounds" if j == 0 else None
        axz.axhline(y / exp.omega0, color="k", ls="--", lw=0.8, label=label)
    axz.set_xticks([])
    axz.set_ylim(1.0, 3.4)
    axz.set_ylabel(r"$\Omega$")
    axz.set_title(r"close-up, $\varrho$ = 16.6")
    axz.legend(loc="lower right", fontsize=7)
    fig.tight_layout()
    limit = pe.Omega[-1]
    below = limit[limit < np.sqrt(2) + 1e-3].max()
    rows = [
        Row(
            name,
            "rho -> infinity: the finite chain approaches Eq. 28 (last pole below the gap "
            "at rho = 1e4, Omega)",
            "sqrt(2)",
            float(below),
            "abs",
            np.sqrt(2),
            0.01,
        ),
        Row(
            name,
            "rho = 16.6: gap of the finite chain, lower edge (Omega)",
            "-",
            lo,
            "note",
            note="the paper shows the close-up but no value; narrower than the "
            "large-payload bounds sqrt(2) .. 2.631",
        ),
        Row(name, "rho = 16.6: gap of the finite chain, upper edge (Omega)", "-", hi, "note"),
    ]
    return Panel(name, "pole evolution with the payload ratio", fig, pe.to_xarray(), rows)


def experiment_panel(
    name: str = "fig5c",
    model: ExperimentModel | None = None,
    measured: MeasuredFRF | None = None,
    points: int = 2500,
) -> Panel:
    """Transfer functions from the cart to the even masses 8..18 (accelerations), damped,
    1-40 Hz, with the paper's gap ranges marked and measured data overlaid when given."""
    plt = _plt()
    model = model or ExperimentModel()
    f = np.linspace(1.0, 40.0, points)
    frf = model.frf(f)
    gaps = model.gaps_hz()
    fig, ax = plt.subplots(figsize=(8.2, 4.2))
    fin_gap = gaps["finite_chain"]
    # the model's own gap shaded over the whole height; the paper's two ranges (its
    # simulation, its measurement) as labelled bars above the curves, not over them
    ax.axvspan(*fin_gap, color="#f4a582", alpha=0.35, lw=0, label="_model gap", zorder=0)
    for j, m in enumerate(frf.masses):
        ax.plot(f, frf.db[:, j], lw=1.1, label=f"mass {m}", color=f"C{j}")
    if measured is not None:
        ax.plot(measured.frequency, measured.db, "k.", ms=2, label=measured.label)
    db = np.asarray(frf.db, dtype=float)
    top = float(np.nanmax(db))
    # focused: down to the deepest level up to just above the model's gap (the curves'
    # roll-off far above the gap leaves the axes instead of squeezing the region of interest)
    near = f <= fin_gap[1] + 5.0
    bottom = float(np.nanmin(db[near])) - 15.0
    span = top - bottom
    ax.set_ylim(bottom, top + 0.42 * span)
    bars = (
        (fin_gap, "C3", f"this model's gap (finite chain): {fin_gap[0]:.1f}-{fin_gap[1]:.1f} Hz"),
        (PAPER_SIMULATED_HZ, "0.45", "paper's simulated gap: 13.1-24.5 Hz"),
        (PAPER_MEASURED_HZ, "0.7", "paper's measured gap: 14.7-26.5 Hz"),
    )
    trans = ax.get_xaxis_transform()
    for k, ((lo, hi), color, text) in enumerate(bars):
        y = 0.955 - 0.085 * k
        ax.add_patch(
            plt.Rectangle(
                (lo, y - 0.022), hi - lo, 0.044, transform=trans, color=color, lw=0,
                label=f"_gap bar {k}", clip_on=False,
            )
        )  # fmt: skip
        ax.text(
            lo - 0.4, y, text, transform=trans, ha="right", va="center", fontsize=7.5,
            color="0.15", label=f"_gap text {k}",
        )  # fmt: skip
    ax.set_xlim(0, 40)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(r"$|\ddot X_i/\ddot x|$ (ratio of the accelerations, dB)")
    ax.set_title(
        f"experiment model: l = {100 * model.length:.2f} cm, {model.damping_label}",
        fontsize=9,
    )
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, borderaxespad=0.0)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    lat, fin = gaps["lattice"], gaps["finite_chain"]
    ratio_paper = PAPER_SIMULATED_HZ[1] / PAPER_SIMULATED_HZ[0]
    rows = [
        Row(
            name,
            "ratio of the simulated gap edges (24.5 / 13.1) vs the large-payload bounds "
            "sqrt(2/mu) / sqrt(2) (independent of the link length)",
            ratio_paper,
            lat[1] / lat[0],
            "rel",
            tolerance=0.01,
        ),
        Row(
            name,
            "simulated gap lower edge: large-payload bound sqrt(2) omega0 at the default "
            "link length",
            PAPER_SIMULATED_HZ[0],
            lat[0],
            "abs",
            tolerance=0.05,
            fitted=True,
            unit="Hz",
            note="the default link length is chosen to put this edge at 13.1 Hz",
        ),
        Row(
            name,
            "simulated gap upper edge: large-payload bound sqrt(2/mu) omega0 at the default "
            "link length",
            PAPER_SIMULATED_HZ[1],
            lat[1],
            "abs",
            tolerance=0.25,
            fitted=True,
            unit="Hz",
            note="follows from the fitted length and the ratio row above",
        ),
        Row(
            name,
            "finite chain (exact model, rho = 16.6) gap at the default length",
            "13.1 - 24.5",
            f"{fin[0]:.1f} - {fin[1]:.1f}",
            "note",
            unit="Hz",
            note="the exact finite chain's gap is narrower and higher than the paper's range",
        ),
        Row(
            name,
            "measured gap",
            "14.7 - 26.5",
            "not modelled",
            "note",
            unit="Hz",
            note="measured data can be overlaid with --measured",
        ),
        Row(
            name,
            "damping of the simulated transfer functions",
            "moderate damping",
            model.damping_label,
            "note",
            note="local dampers (joint friction, air drag) keep the gap; modal damping "
            "(--zeta) would fill it",
        ),
    ]
    lengths = np.array([0.02, model.length, 0.10, 0.20])
    sens = model.sensitivity(lengths, [model.mass, 10 * model.mass])
    table = [
        "How the model's gap in Hz depends on the unknown parameters (rho = 16.6, mu = 1/3.46):",
        "",
        "| link length (cm) | heavy mass (kg) | large-payload gap (Hz) | finite chain gap (Hz) |",
        "| --- | --- | --- | --- |",
    ]
    for key in ("length", "mass"):
        for val, a, b, lo, hi in sens[key]:
            ell, m = (val, model.mass) if key == "length" else (model.length, val)
            table.append(f"| {100 * ell:.3g} | {m:g} | {a:.2f} - {b:.2f} | {lo:.2f} - {hi:.2f} |")
    table += ["", "Frequencies scale as 1/sqrt(l) and do not depend on the masses at fixed ratios."]
    return Panel(
        name,
        "experiment: transfer functions of the even masses",
        fig,
        frf.to_xarray(),
        rows,
        text="\n".join(table),
    )


def table1_panel(name: str = "table1") -> Panel:
    """Table 1: the equivalent lattices of cases I-III, read off the code."""
    import xarray as xr

    rows: list[Row] = []
    lines = [
        "| case | actual chain | dispersion-equivalent lattice | boundaries |",
        "| --- | --- | --- | --- |",
    ]
    cells = {}
    for case in (CASE_I, CASE_II, CASE_III):
        lat = case.chain().equivalent_lattice()
        s = lat.summary()
        cells[case.label] = s
        if case is CASE_I:
            config = "identical masses and linkages"
            detail = s["classification"]
        elif case is CASE_II:
            config = f"periodic masses m2/m1 = {case.mu:g}, uniform linkage"
            detail = (
                f"{s['classification']}: k2/k1 = {s['stiffness_ratio']:.4g}, "
                f"m2/m1 = {s['mass_ratio']:.4g}"
            )
        else:
            config = f"periodic linkage l2/l1 = {case.kappa:g}, uniform masses"
            detail = (
                f"{s['classification']}: foundation k2/k1 = {s['foundation_ratio']:.4g}, "
                f"m2/m1 = {s['mass_ratio']:.4g}, k1 = {s['cell_foundation'][0]:.4g} m w0^2"
            )
        lines.append(f"| {case.label} | {config} | {detail} | {s['boundary_conditions']} |")
    s2, s3 = cells[CASE_II.label], cells[CASE_III.label]
    c3 = case3_lattice_springs(CASE_III.kappa)
    s1 = cells[CASE_I.label]
    k1k2 = s3["cell_foundation"][0] * s3["cell_foundation"][1]
    rows += [
        Row(
            name,
            "case I: equivalent lattice and boundaries",
            "monatomic, free-free",
            f"{s1['classification']}, {s1['boundary_conditions']}",
            "check",
            holds=s1["classification"] == "monatomic lattice"
            and s1["boundary_conditions"] == "free-free",
            criterion="same classification and boundaries",
        ),
        Row(
            name,
            "case II: stiffness ratio k2/k1 = mu",
            CASE_II.mu,
            s2["stiffness_ratio"],
            "abs",
            tolerance=1e-12,
        ),
        Row(name, "case II: mass ratio m2/m1", 1.0, s2["mass_ratio"], "abs", tolerance=1e-12),
        Row(
            name,
            "case II: boundaries",
            "free-free",
            s2["boundary_conditions"],
            "check",
            holds=s2["boundary_conditions"] == "free-free",
            criterion="same boundaries",
        ),
        Row(
            name,
            "case III: foundation ratio k2/k1 = -1/kappa",
            -1 / CASE_III.kappa,
            s3["foundation_ratio"],
            "abs",
            tolerance=1e-9,
        ),
        Row(
            name,
            "case III: mass ratio m2/m1 = 1/kappa",
            1 / CASE_III.kappa,
            s3["mass_ratio"],
            "abs",
            tolerance=1e-9,
        ),
        Row(
            name,
            "case III: k1 = (2m/kappa) w0^2 (kappa - 1), in m w0^2",
            c3["k1"],
            s3["cell_foundation"][0],
            "abs",
            tolerance=1e-9,
        ),
        Row(
            name,
            "case III: product of the foundation springs k1 k2 (in (m w0^2)^2)",
            "k1 k2 < 0",
            k1k2,
            "check",
            holds=bool(k1k2 < 0),
            criterion="< 0",
        ),
        Row(
            name,
            "case III boundary conditions",
            "fixed-fixed",
            s3["boundary_conditions"],
            "note",
            note="the ends carry grounded springs k_eta, k_xi; the lattice keeps a "
            "zero-frequency mode, so it is not fixed-fixed in the usual sense",
        ),
    ]
    data = xr.Dataset(attrs={k: str(v) for k, v in cells.items()})
    return Panel(name, "Table 1: equivalent lattices", None, data, rows, text="\n".join(lines))
