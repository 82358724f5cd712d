"""Recipes for the paper's Figures 2-4 (cases I-III), on the public API."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import (
    Chain,
    equivalent_poles,
    finite_gaps,
    simulate_for_dispersion,
    spectral_dispersion,
    steady_state,
)
from ..frequency.closed_forms import tf_case1, tf_case2, tf_case3
from ..plotting._common import use_headless_backend
from ..report.writer import Panel, Row
from .cases import CASE_I, PaperCase

__all__ = ["frf_panel", "field_panel", "dispersion_panel"]


def _plt() -> Any:
    use_headless_backend()
    import matplotlib.pyplot as plt

    plt.rcParams.update({"font.size": 10, "axes.titlesize": 10, "legend.fontsize": 8})
    return plt


def _closed_form(case: PaperCase, chain: Chain, s: np.ndarray) -> np.ndarray:
    if case.mu != 1.0:
        return tf_case2(s, chain.n, case.mu)
    if case.kappa != 1.0:
        return tf_case3(s, chain.n, case.kappa, equivalent_poles(chain) / chain.omega0)
    return tf_case1(s, chain.n)


def frf_panel(case: PaperCase, name: str, rho: float | None = None, points: int = 3000) -> Panel:
    """End-to-end FRF ``|phi_n l / x|`` of the actual and equivalent chains against Omega,
    with the pole distributions (Figures 2a, 2b, 3c, 4c)."""
    import xarray as xr

    plt = _plt()
    chain = case.chain(rho=rho)
    Om = np.linspace(0.005, case.omega_max, points)
    actual = chain.frequency_response(Om, unit="Omega", output="angle")
    equiv = chain.frequency_response(Om, unit="Omega", output="angle", equivalent=True)
    paper = _closed_form(case, chain, 1j * Om)
    ell = chain.reference_length
    fig, (ax, axp) = plt.subplots(1, 2, figsize=(8.5, 3.6), gridspec_kw={"width_ratios": [3.2, 1]})
    gaps = chain.band_gaps()
    for lo, hi in gaps.Omega:
        ax.axvspan(lo, hi, color="0.88", lw=0, label="lattice band gap")
    ax.plot(
        Om,
        20 * np.log10(np.abs(actual.response[:, 0]) * ell),
        color="C0",
        lw=1.3,
        label="actual chain",
    )
    ax.plot(
        Om,
        20 * np.log10(np.abs(paper) * ell),
        "--",
        color="C3",
        lw=1.1,
        label="equivalent (closed form)",
    )
    if case.field_points:
        h = np.abs(chain.frequency_response(list(case.field_points), unit="Omega").response[:, 0])
        ax.plot(case.field_points, 20 * np.log10(h * ell), "ko", ms=4)
        for j, (x, y) in enumerate(zip(case.field_points, 20 * np.log10(h * ell), strict=True)):
            ax.annotate(f"$p_{j + 1}$", (x, y), textcoords="offset points", xytext=(3, 5))
    ax.set_xlim(0, case.omega_max)
    ax.set_xlabel(r"$\Omega=\omega/\omega_0$")
    ax.set_ylabel(r"$|\phi_n\,\ell/x|$ (dB)")
    ax.set_title(f"{case.label}, n = {chain.n}, " + r"$\varrho$" + f" = {chain.rho:g}")
    ax.legend(loc="lower left")
    ax.grid(True, alpha=0.3)
    w_act = chain.modes().Omega
    w_eq = equivalent_poles(chain) / chain.omega0
    axp.plot(np.zeros_like(w_act), w_act, "x", color="C0", label="actual")
    axp.plot(np.ones_like(w_eq), w_eq, "o", mfc="none", color="C3", label="equivalent")
    axp.set_xlim(-0.7, 1.7)
    axp.set_ylim(0, case.omega_max)
    axp.set_xticks([0, 1], ["actual", "equivalent"])
    axp.set_ylabel(r"Im$(s)/\omega_0$ (poles, Re $s$ = 0)")
    fig.tight_layout()
    data = xr.Dataset(
        {
            "actual": ("Omega", actual.response[:, 0] * ell),
            "equivalent": ("Omega", equiv.response[:, 0] * ell),
            "closed_form": ("Omega", paper * ell),
            "poles_actual": ("mode", w_act),
            "poles_equivalent": ("mode", w_eq),
        },
        coords={"Omega": Om, "mode": np.arange(chain.n)},
        attrs={"n": chain.n, "rho": chain.rho, "mu": case.mu, "kappa": case.kappa},
    )
    rows = []
    dev = float(np.max(np.abs(w_act[1:] - w_eq[1:]) / w_eq[1:]))
    closed = float(np.max(np.abs(equiv.response[:, 0] / paper - 1)))
    eq = {CASE_I: "Eq. 21"}.get(case, "Eqs. 27-28" if case.mu != 1.0 else "Eq. 33")
    rows.append(
        Row(
            name,
            "equivalent system (numerical, max relative difference) equals the paper's "
            "closed-form transfer function",
            f"closed form ({eq})",
            closed,
            "max",
            reference=1e-8,
        )
    )
    if case is CASE_I:
        if chain.rho < 500:
            rows.append(
                Row(
                    name,
                    "rho = 1e2: equivalent poles deviate slightly from the actual "
                    "(max relative deviation)",
                    "slight deviation",
                    dev,
                    "min",
                    reference=1e-3,
                )
            )
        else:
            rows.append(
                Row(
                    name,
                    "rho = 1e3: agreement of actual and equivalent poles (max relative deviation)",
                    "excellent agreement",
                    dev,
                    "max",
                    reference=1e-2,
                )
            )
            theta = np.arange(chain.n) * np.pi / chain.n
            err = float(np.max(np.abs(w_act - 2 * np.sin(theta / 2))))
            rows.append(
                Row(
                    name,
                    "poles near 2 sin(theta_i / 2), theta_i = (i-1) pi / n "
                    "(max absolute deviation, Omega)",
                    "2 sin(theta_i / 2)",
                    err,
                    "max",
                    reference=0.02,
                )
            )
    else:
        ((lo, hi),) = gaps.Omega
        fg = finite_gaps(chain)
        edge_lo, edge_hi = (x / chain.omega0 for x in fg.edges[0])
        sym = "mu" if case.mu != 1 else "kappa"
        upper = float(np.sqrt(2 / case.ratio))
        rows.append(
            Row(name, "lattice gap lower bound (Omega)", "sqrt(2)", lo, "abs", np.sqrt(2), 1e-9)
        )
        rows.append(
            Row(name, "lattice gap upper bound (Omega)", f"sqrt(2 / {sym})", hi, "abs", upper, 1e-9)
        )
        rows.append(
            Row(
                name,
                "FRF gap: last pole below (Omega)",
                "sqrt(2)",
                edge_lo,
                "abs",
                np.sqrt(2),
                3e-2,
            )
        )
        rows.append(
            Row(
                name,
                "FRF gap: first pole above (Omega)",
                f"sqrt(2 / {sym})",
                edge_hi,
                "abs",
                upper,
                0.03,
            )
        )
        rows.append(
            Row(
                name,
                "agreement of actual and equivalent poles (max relative deviation)",
                "excellent agreement",
                dev,
                "max",
                reference=2e-2,
            )
        )
    return Panel(name, f"FRF and poles, {case.label}, rho = {chain.rho:g}", fig, data, rows)


def field_panel(case: PaperCase, name: str) -> Panel:
    """Steady-state fields at the four points p1-p4 (Figures 3d, 4d)."""
    import xarray as xr

    plt = _plt()
    chain = case.chain()
    gaps = chain.band_gaps().Omega
    fig, axes = plt.subplots(1, len(case.field_points), figsize=(8, 4.2), sharey=True)
    fields = []
    rows = []
    for j, (ax, Om) in enumerate(zip(axes, case.field_points, strict=True)):
        ss = steady_state(chain, Om, unit="Omega")
        fields.append(ss.angles)
        in_gap = any(lo < Om < hi for lo, hi in gaps)
        ss.plot(ax=ax, title=f"$p_{j + 1}$: $\\Omega$ = {Om:g}" + (" (gap)" if in_gap else ""))
        ratio = float(abs(ss.angles[-1] / ss.angles[0]))
        if in_gap:
            rows.append(
                Row(
                    name,
                    f"Omega = {Om:g} (gap): payload angle |phi_n / phi_1|",
                    "nearly zero",
                    ratio,
                    "max",
                    reference=1e-2,
                )
            )
        else:
            rows.append(
                Row(
                    name,
                    f"Omega = {Om:g} (pass band): payload angle |phi_n / phi_1|",
                    "the wave reaches the payload",
                    ratio,
                    "min",
                    reference=0.1,
                )
            )
        if j > 0:
            ax.set_ylabel("")
    fig.suptitle(f"steady states, {case.label}: deflected chain (in phase with the cart)")
    fig.tight_layout()
    data = xr.Dataset(
        {"angle": (("point", "mass"), np.array(fields))},
        coords={"point": list(case.field_points), "mass": np.arange(1, chain.n + 1)},
        attrs={"units": "rad/m (per cart displacement)"},
    )
    return Panel(name, f"steady-state fields, {case.label}", fig, data, rows)


def dispersion_panel(case: PaperCase, name: str, periods: float = 150.0) -> Panel:
    """Dispersion contours from the 2D FFT of a pulse response (Figures 2c, 3e, 4e), the
    response ``periods`` periods of ``omega0`` long."""
    plt = _plt()
    chain = case.chain(n=case.n_dispersion)
    sim = simulate_for_dispersion(chain, periods=periods)
    sd = spectral_dispersion(chain, sim)
    fig, ax = plt.subplots(figsize=(4.8, 4))
    sd.plot(ax=ax, omega_max=case.omega_max)
    ax.set_title(f"{case.label}, n = {chain.n}: 2D FFT", fontsize=9)
    fig.tight_layout()
    fom = sd.figure_of_merit(0.1)
    rows = [
        Row(
            name,
            "2D FFT of a pulse response: fraction of the spectral energy within +-0.1 "
            "(Omega) of the analytic branches",
            "contours follow the analytic dispersion",
            fom,
            "min",
            reference=0.6,
        )
    ]
    return Panel(name, f"dispersion contours, {case.label}", fig, sd.to_xarray(), rows)
