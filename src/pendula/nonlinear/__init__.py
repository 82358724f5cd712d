"""Periodic steady states of the full nonlinear chain by harmonic balance.

The chain's exact equations (large swings, rod tensions that vary with the motion, joint
dampers and drag as in :func:`pendula.simulate` with ``nonlinear=True``) are written in a
local form, with the rod tensions and the masses' horizontal positions as unknowns beside
the angles (:mod:`pendula.nonlinear._residual`): each link's equations involve its
neighbours only. Under a harmonic cart motion ``x = A cos(omega t)`` every unknown is a
Fourier series of ``H`` harmonics, the residual is evaluated at ``8 (H + 1)`` instants per
period (alternating frequency-time) and Newton's method solves the balance with a
block-banded Jacobian (:mod:`pendula.nonlinear.system`, :mod:`pendula.nonlinear._banded`):
``O(n H^3)`` per Newton step, never a dense matrix of size ``3 n (2H + 1)``.

- :func:`nonlinear_frequency_response`: branches of steady states against frequency at
  several amplitudes, by pseudo-arclength continuation through folds, with the payload's
  fundamental and total levels and the Floquet stability of each point;
- :func:`nonlinear_amplitude_response`: the branch against the cart's amplitude at one
  frequency, by continuation in the amplitude through folds;
- :func:`isolation_limit`: the largest cart amplitude with the payload below a level over
  a band;
- :func:`backbone`: free oscillations of a mode against amplitude;
- :func:`nonlinear_dispersion`, :func:`weak_bloch_dispersion`, :func:`bloch_gap_edges`:
  Bloch waves of the infinite periodic chain (one cell, Bloch closure) against amplitude,
  the weakly nonlinear shift and the gap's edges.

Checks (``tests/test_nonlinear_hb.py``, ``tests/test_nonlinear_steady.py``,
``tests/test_nonlinear_amplitude.py``): the linear FRF at small amplitude, the exact period
of a pendulum (complete elliptic integral), long nonlinear simulations that reach the steady
state from rest or a perturbed start (levels and stability), a dense harmonic balance of the
angle equations, and the amplitude continuation against the frequency continuation.
"""

from .amplitude import AmplitudeResponse, nonlinear_amplitude_response
from .backbone import Backbone, backbone
from .bloch import (
    BlochGapEdges,
    NonlinearDispersion,
    WeakBlochDispersion,
    bloch_gap_edges,
    nonlinear_dispersion,
    weak_bloch_dispersion,
)
from .isolation import IsolationLimit, isolation_limit
from .response import NonlinearBranch, NonlinearResponse, nonlinear_frequency_response

__all__ = [
    "AmplitudeResponse",
    "Backbone",
    "BlochGapEdges",
    "IsolationLimit",
    "NonlinearBranch",
    "NonlinearDispersion",
    "NonlinearResponse",
    "WeakBlochDispersion",
    "backbone",
    "bloch_gap_edges",
    "isolation_limit",
    "nonlinear_amplitude_response",
    "nonlinear_dispersion",
    "nonlinear_frequency_response",
    "weak_bloch_dispersion",
]
