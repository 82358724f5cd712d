"""pendula: dynamics, band gaps and isolation design of chains of pendulums.

A cart carries a chain of links and masses ending in a payload: point masses on massless
links, as in the paper, or rigid links with mass and inertia. pendula builds the exact linear
model (tridiagonal structure, O(n) analyses), natural frequencies, frequency responses, the
paper's equivalent lattice and its band gaps, linear and nonlinear simulations (planar and
3D), nonlinear steady states by harmonic balance, chains designed for a band, parameter
sweeps on Dask, and a browser explorer.

The package is layered; each layer imports only from the layers above it in this list:

========================  ==========================================================
``pendula.core``          errors, units, validation, atomic files, the result base
``pendula.model``         :class:`Chain`, its exact linear model, damping, chain files
``pendula.spectrum``      natural frequencies, Sturm counts, the eigenvalue solver
``pendula.lattice``       the equivalent lattice, Bloch bands, gaps of finite chains
``pendula.frequency``     frequency responses, poles and zeros, fields, closed forms
``pendula.time``          excitations, simulation (rigid-body, 3D spherical), 2D FFT
``pendula.nonlinear``     nonlinear steady states: harmonic balance, continuation
``pendula.motion``        command shapers and sway-free moves of the cart
``pendula.design``        chains designed for a band, tolerances, disorder
``pendula.sweep``         parameter studies on Dask, resumable, results in Zarr
``pendula.plotting``      matplotlib figures of the results
``pendula.report``        Markdown/HTML reports, ``analyze``
``pendula.paper``         the paper's figures and table, on this public API
``pendula.explore``       the browser explorer (Panel/Bokeh), on this public API
``pendula.cli``           the ``pendula`` command
========================  ==========================================================

Everything a user needs is importable from ``pendula`` itself; heavier parts load on first
use, so ``import pendula`` imports none of matplotlib, xarray, numba, dask, zarr,
pinocchio, panel and bokeh.

>>> import pendula
>>> chain = pendula.Chain.from_ratios(15, mu=0.25, rho=1e3)
>>> [round(float(x), 3) for x in chain.modes().Omega[7:9]]
[1.409, 2.838]
"""

from __future__ import annotations

from importlib import import_module
from importlib.metadata import PackageNotFoundError, version
from typing import Any

from .core.errors import ChainFileError, ParameterError, PendulaError, TooLargeError
from .model.chain import Chain

try:
    __version__ = version("pendula")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"

# name -> (module, attribute); attribute None means the module itself.
_LAZY: dict[str, tuple[str, str | None]] = {
    # model
    "LinearModel": ("model.linear", "LinearModel"),
    "Damping": ("model.damping", "Damping"),
    "load_chain": ("model.io", "load_chain"),
    "save_chain": ("model.io", "save_chain"),
    # spectrum
    "Modes": ("spectrum.modes", "Modes"),
    "compute_modes": ("spectrum.modes", "compute_modes"),
    "sturm_count": ("spectrum.sturm", "sturm_count"),
    # lattice
    "EquivalentLattice": ("lattice.equivalent", "EquivalentLattice"),
    "equivalent_lattice": ("lattice.equivalent", "equivalent_lattice"),
    "BandGaps": ("lattice.bands", "BandGaps"),
    "band_gaps": ("lattice.bands", "band_gaps"),
    "Dispersion": ("lattice.bands", "Dispersion"),
    "dispersion": ("lattice.bands", "dispersion"),
    "ComplexBands": ("lattice.bands", "ComplexBands"),
    "complex_bands": ("lattice.bands", "complex_bands"),
    "FiniteGaps": ("lattice.maps", "FiniteGaps"),
    "finite_gaps": ("lattice.maps", "finite_gaps"),
    "GapMap": ("lattice.maps", "GapMap"),
    "gap_map": ("lattice.maps", "gap_map"),
    "PoleEvolution": ("lattice.maps", "PoleEvolution"),
    "pole_evolution": ("lattice.maps", "pole_evolution"),
    # frequency
    "FrequencyResponse": ("frequency.frf", "FrequencyResponse"),
    "frequency_response": ("frequency.frf", "frequency_response"),
    "PoleZeroMap": ("frequency.poles", "PoleZeroMap"),
    "pole_zero_map": ("frequency.poles", "pole_zero_map"),
    "equivalent_poles": ("frequency.poles", "equivalent_poles"),
    "SteadyState": ("frequency.fields", "SteadyState"),
    "steady_state": ("frequency.fields", "steady_state"),
    "to_control": ("frequency.export", "to_control"),
    "to_scipy": ("frequency.export", "to_scipy"),
    "closed_forms": ("frequency.closed_forms", None),
    # time
    "Simulation": ("time.simulate", "Simulation"),
    "simulate": ("time.simulate", "simulate"),
    "RigidBodies": ("time.bodies", "RigidBodies"),
    "RigidSimulation": ("time.rigid", "RigidSimulation"),
    "simulate_rigid": ("time.rigid", "simulate_rigid"),
    "SphericalSimulation": ("time.spherical", "SphericalSimulation"),
    "simulate_spherical": ("time.spherical", "simulate_spherical"),
    "SpectralDispersion": ("time.fft2d", "SpectralDispersion"),
    "spectral_dispersion": ("time.fft2d", "spectral_dispersion"),
    "simulate_for_dispersion": ("time.fft2d", "simulate_for_dispersion"),
    "excitations": ("time.excitations", None),
    "Excitation": ("time.excitations", "Excitation"),
    "Rest": ("time.excitations", "Rest"),
    "Harmonic": ("time.excitations", "Harmonic"),
    "ToneBurst": ("time.excitations", "ToneBurst"),
    "Sweep": ("time.excitations", "Sweep"),
    "Pulse": ("time.excitations", "Pulse"),
    "PointToPoint": ("time.excitations", "PointToPoint"),
    "Sampled": ("time.excitations", "Sampled"),
    # nonlinear steady states (harmonic balance)
    "NonlinearResponse": ("nonlinear.response", "NonlinearResponse"),
    "nonlinear_frequency_response": ("nonlinear.response", "nonlinear_frequency_response"),
    "AmplitudeResponse": ("nonlinear.amplitude", "AmplitudeResponse"),
    "nonlinear_amplitude_response": ("nonlinear.amplitude", "nonlinear_amplitude_response"),
    "IsolationLimit": ("nonlinear.isolation", "IsolationLimit"),
    "isolation_limit": ("nonlinear.isolation", "isolation_limit"),
    "Backbone": ("nonlinear.backbone", "Backbone"),
    "backbone": ("nonlinear.backbone", "backbone"),
    "NonlinearDispersion": ("nonlinear.bloch", "NonlinearDispersion"),
    "nonlinear_dispersion": ("nonlinear.bloch", "nonlinear_dispersion"),
    "WeakBlochDispersion": ("nonlinear.bloch", "WeakBlochDispersion"),
    "weak_bloch_dispersion": ("nonlinear.bloch", "weak_bloch_dispersion"),
    "BlochGapEdges": ("nonlinear.bloch", "BlochGapEdges"),
    "bloch_gap_edges": ("nonlinear.bloch", "bloch_gap_edges"),
    # design
    "design": ("design", None),
    "design_chain": ("design.optimize", "design"),
    "DesignSpec": ("design.spec", "DesignSpec"),
    "Design": ("design.result", "Design"),
    "DesignInfeasible": ("design.optimize", "DesignInfeasible"),
    "Robustness": ("design.robustness", "Robustness"),
    "level_gradient": ("design.gradients", "level_gradient"),
    "ParetoFront": ("design.pareto", "ParetoFront"),
    "pareto_front": ("design.pareto", "pareto_front"),
    # design: tolerances and disorder
    "ToleranceAnalysis": ("design.analysis.tolerance", "ToleranceAnalysis"),
    "tolerance_analysis": ("design.analysis.tolerance", "tolerance_analysis"),
    "LyapunovSpectrum": ("design.analysis.disorder", "LyapunovSpectrum"),
    "lyapunov_exponent": ("design.analysis.disorder", "lyapunov_exponent"),
    "disorder_lyapunov": ("design.analysis.disorder", "disorder_lyapunov"),
    "weak_disorder_lyapunov": ("design.analysis.disorder", "weak_disorder_lyapunov"),
    "DisorderGapMap": ("design.analysis.disorder", "DisorderGapMap"),
    "disorder_gap_map": ("design.analysis.disorder", "disorder_gap_map"),
    "random_chain": ("design.analysis.disorder", "random_chain"),
    # sweep: parameter studies on Dask
    "SweepSpec": ("sweep.spec", "SweepSpec"),
    "load_sweep": ("sweep.spec", "load_sweep"),
    "run_sweep": ("sweep.run", "run_sweep"),
    "open_sweep": ("sweep.run", "open_sweep"),
    "verify_sweep": ("sweep.run", "verify_sweep"),
    "register_metric": ("sweep.metrics", "register_metric"),
    # motion
    "motion": ("motion", None),
    "Shaper": ("motion.shapers", "Shaper"),
    "ShapedExcitation": ("motion.shaped", "ShapedExcitation"),
    "MoveResult": ("motion.move", "MoveResult"),
    "plan_moves": ("motion.move", "plan_moves"),
    "minimum_time_move": ("motion.optimal", "minimum_time_move"),
    "residual_sway": ("motion.residual", "residual_sway"),
    # reports
    "analyze": ("report.analyze", "analyze"),
    # helpers
    "units": ("core.units", None),
}

__all__ = [
    "Chain",
    "PendulaError",
    "ParameterError",
    "ChainFileError",
    "TooLargeError",
    *_LAZY,
    "__version__",
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        mod_name, attr = _LAZY[name]
        mod = import_module(f".{mod_name}", __name__)
        value = mod if attr is None else getattr(mod, attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'pendula' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
