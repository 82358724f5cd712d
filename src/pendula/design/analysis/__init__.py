"""The robustness of a given chain (below the design of one): Monte Carlo tolerance analysis
of its parts in compiled O(n) kernels, the gap edges of many samples, sensitivities, and the
physics of disorder (Lyapunov exponents of random chains).

>>> from pendula.design.analysis import tolerance_analysis   # also pendula.tolerance_analysis
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

__all__ = [
    "ToleranceAnalysis", "tolerance_analysis", "LyapunovSpectrum", "lyapunov_exponent",
    "disorder_lyapunov", "weak_disorder_lyapunov", "DisorderGapMap", "disorder_gap_map",
    "random_chain",
]  # fmt: skip

_LAZY = {
    "ToleranceAnalysis": "tolerance_result",
    "tolerance_analysis": "tolerance",
    **{
        name: "disorder"
        for name in (
            "LyapunovSpectrum", "lyapunov_exponent", "disorder_lyapunov",
            "weak_disorder_lyapunov", "DisorderGapMap", "disorder_gap_map", "random_chain",
        )
    },
}  # fmt: skip


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module 'pendula.design.analysis' has no attribute {name!r}")
