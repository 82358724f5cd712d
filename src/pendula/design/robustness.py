"""What a robust design minimises (:class:`Robustness`): a percentile of the worst in-band
level over Monte Carlo perturbations of the parts."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from numpy.typing import NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ..model.chain import Chain
from .analysis._samples import DISTRIBUTIONS, draw_samples

__all__ = ["Robustness"]

Arr = NDArray[Any]
#: Most robust passes: a bound on the work (each pass is one more SLSQP solve over the
#: tail's samples, seconds to minutes), ten times the default of 2.
MAX_PASSES = 20


@dataclass(frozen=True)
class Robustness:
    """What a robust design minimises: the ``percentile`` of the worst in-band level over
    ``samples`` chains whose parts deviate by ``mass_tol``, ``length_tol`` (relative;
    ``distribution`` as in :func:`pendula.tolerance_analysis`, drawn with ``seed``).

    >>> Robustness(0.02, 0.01).percentile
    90.0
    """

    mass_tol: float
    length_tol: float
    percentile: float = 90.0
    samples: int = 64
    seed: int = 0
    distribution: str = "uniform"
    passes: int = 2

    def __post_init__(self) -> None:
        s = object.__setattr__
        if self.distribution not in DISTRIBUTIONS:
            raise ParameterError("distribution", "'uniform' or 'normal'", self.distribution)
        top = 1.0 if self.distribution == "uniform" else 1.0 / 3.0
        for name in ("mass_tol", "length_tol"):
            t = v.nonnegative_scalar(name, getattr(self, name))
            if t >= top:
                raise ParameterError(name, f"a relative tolerance from 0 to below {top:.3g}", t)
            s(self, name, t)
        if self.mass_tol == 0 and self.length_tol == 0:
            raise ParameterError("mass_tol, length_tol", "a tolerance > 0 for a robust design")
        p = v.real_scalar("percentile", self.percentile, "a number from 50 to 100")
        if not 50.0 <= p <= 100.0:
            raise ParameterError("percentile", "a number from 50 to 100", p)
        s(self, "percentile", p)
        smp = v.positive_int("samples", self.samples)
        if not 8 <= smp <= 4096:
            raise ParameterError("samples", "an integer from 8 to 4096", smp)
        s(self, "samples", smp)
        s(self, "seed", v.seed("seed", self.seed))
        passes = v.positive_int("passes", self.passes)
        if passes > MAX_PASSES:
            # each pass is one SLSQP solve over the tail's samples: seconds each
            raise ParameterError("passes", f"an integer from 1 to {MAX_PASSES}", passes)
        s(self, "passes", passes)

    def perturb(self, masses: Arr, lengths: Arr) -> tuple[Arr, Arr]:
        """The ``samples`` perturbed chains ``(masses, lengths)`` (samples, n) of one chain."""
        ch = Chain(masses, lengths, payload=1.0)
        m, ell, _, _ = draw_samples(
            ch, self.mass_tol, self.length_tol, self.distribution, self.samples, self.seed
        )
        return m, ell
