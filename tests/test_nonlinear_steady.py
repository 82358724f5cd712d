"""Harmonic balance against long nonlinear time simulations that reach the steady state by
themselves (issue 24): damped chains started from rest, or from a perturbed orbit for the
coexisting branch, integrated by DOP853 (``simulate(..., nonlinear=True)``) until the
transient has decayed below 1e-8 of the response, then the last period's harmonics compared
with the balance's.

Why 1e-6 of the largest harmonic holds (three independent error sources, each far below):

- truncation: the balance keeps ``H`` harmonics; the retained top two are at most 2e-7 of
  the largest at these points (1.5e-7 at the gap chain's resonance, 3e-10 at the pendulum's
  folds: measured) and the coefficients fall geometrically with ``k``, so the dropped ones,
  and what they feed back into the kept ones, are smaller still (the resonance's 5.5e-9
  below is this);
- the transient: the simulation runs ``periods`` periods with ``max |mu|^periods < 1e-8``
  (``mu`` the Floquet multipliers of the orbit it converges to), plus a margin for the
  start's nonlinear approach, so what is left of the start's offset (at most the response's
  own size) is below 1e-8;
- the integrator: DOP853 at ``rtol = 1e-12``, ``atol = 1e-14``; the orbit contracts
  (``|mu| < 1``), so local errors do not accumulate beyond about ``rtol / (1 - |mu|)``
  (~1e-11).

The last period is sampled at ``M = 64`` instants: harmonics up to 31 are resolved without
aliasing, and the ones above are below rounding.

Measured (harmonic difference / largest harmonic, all angles; 2026-12-23):

===================================================  ======  =======
point                                                 start   agreement
===================================================  ======  =======
pendulum 0.93 w1 (below both folds, lower branch)     rest    2.1e-10
pendulum 0.95 w1 (between the folds), lower branch    rest    2.7e-10
pendulum 0.95 w1, upper branch                         +3 %    1.9e-11
pendulum 0.945 w1, upper branch                        +3 %    2.2e-11
pendulum 0.98 w1 (above the folds, upper branch)      rest    5.1e-10
pendulum 0.95 w1 middle (unstable) -> upper branch     +3 %    7.6e-13
pendulum 0.95 w1, lower branch                         +3 %    1.2e-12
gap chain Omega 0.3 (first mode)                       rest    1.8e-10
gap chain Omega 1.5 (beside the 1.565 resonance)       rest    5.5e-09
gap chain Omega 2.5 (inside the gap)                   rest    6.9e-11
gap chain Omega 4.0 (above the bands)                  rest    9.2e-11
===================================================  ======  =======
"""

from __future__ import annotations

import numpy as np
import pytest

from pendula import Chain, Damping, simulate
from pendula.nonlinear._fourier import FourierBasis
from pendula.nonlinear._setup import start
from pendula.nonlinear.continuation import trace
from pendula.nonlinear.floquet import initial_state, is_stable, multipliers
from pendula.nonlinear.newton import newton_fixed
from pendula.nonlinear.system import HBSystem
from pendula.time.excitations import Harmonic

G = 9.81
M = 64  # samples of the last period
RESIDUE = 1e-8  # what is left of the start's offset, relative


def _periods(mu_max: float, margin: float = 1.2) -> int:
    """Periods for the transient to fall below RESIDUE at the multiplier ``mu_max``, with a
    margin for the start's approach (far from the orbit the decay is not yet linear)."""
    return int(np.ceil(margin * np.log(RESIDUE) / np.log(mu_max)))


def _simulated_harmonics(chain, damping, omega, amp, y0, periods, H):
    """Angle harmonics (n, 2H + 1) of the last of ``periods`` periods of a DOP853 run of the
    full nonlinear model under ``x = A cos(omega t)``, from ``y0`` (None: rest)."""
    T = 2 * np.pi / omega
    t = np.arange(periods * M + 1) * (T / M)
    exc = Harmonic(omega / (2 * np.pi), amp, np.pi / 2)  # A sin(w t + pi/2) = A cos(w t)
    start_state = {} if y0 is None else {"phi0": y0[: chain.n], "dphi0": y0[chain.n :]}
    sim = simulate(chain, t, exc, nonlinear=True, damping=damping, rtol=1e-12, atol=1e-14,
                   **start_state)  # fmt: skip
    basis = FourierBasis.make(H, M)
    return sim.angles[-M - 1 : -1].T @ basis.E_plus.T  # theta = 0 .. 2 pi (1 - 1/M)


def _mismatch(got, phi) -> float:
    return float(np.abs(got - phi).max() / np.abs(phi).max())


# ---------------------------------------------------------------------- a pendulum's folds
PENDULUM = Chain.uniform(1, mass=1.0, length=1.0)
PENDULUM_DAMPING = Damping(drag=0.1)  # |mu| 0.90-0.93: 200-320 periods to 1e-8
W1 = np.sqrt(G)
AMP = 0.03  # m: the resonance bends into a fold pair at 0.9406 and 0.9626 w1
H_PENDULUM = 11


@pytest.fixture(scope="module")
def pendulum():
    """The HB system and a function giving the solution of one sub-branch (0 below the
    first fold, 1 between the folds, 2 after) at a frequency, with its largest multiplier."""
    s = HBSystem.from_chain(PENDULUM, PENDULUM_DAMPING, H_PENDULUM)
    w0 = 0.92 * W1
    br = trace(s, start(s, w0, AMP).z, w0, 0.99 * W1, "omega", AMP, ds_max=0.05)
    assert br.folds.size == 2
    om = np.asarray(br.omega)
    lo, hi = sorted(om[br.folds])
    assert 0.94 * W1 < lo < 0.945 * W1 and 0.96 * W1 < hi < 0.965 * W1
    edges = [0, br.folds[0] + 1, br.folds[1] + 1, om.size]

    def solution(part, ratio):
        idx = np.arange(edges[part], edges[part + 1])
        k = idx[np.argmin(np.abs(om[idx] - ratio * W1))]
        z = newton_fixed(s, br.z[k], ratio * W1, AMP).z
        mu = float(np.max(np.abs(multipliers(s, z, ratio * W1, AMP, W1))))
        return z, mu

    return s, solution


def _perturbed(s, z, omega, seed):
    """The orbit's state at t = 0, each component off by a few per cent."""
    y = initial_state(s, z, omega)
    return y * (1 + 0.03 * np.random.default_rng(seed).normal(size=y.size))


PENDULUM_POINTS = [  # (sub-branch, omega / w1, start): where the simulation goes
    pytest.param(0, 0.93, "rest", id="below-folds-rest"),
    pytest.param(0, 0.95, "rest", id="between-folds-lower-rest"),
    pytest.param(2, 0.95, "perturbed", id="between-folds-upper", marks=pytest.mark.slow),
    pytest.param(2, 0.945, "perturbed", id="near-fold-upper", marks=pytest.mark.slow),
    pytest.param(2, 0.98, "rest", id="above-folds-rest"),
]


@pytest.mark.parametrize("part, ratio, how", PENDULUM_POINTS)
def test_pendulum_steady_state_is_reached_and_matches(pendulum, part, ratio, how):
    s, solution = pendulum
    w = ratio * W1
    z, mu = solution(part, ratio)
    assert mu < 1  # a stable branch: the simulation can converge to it
    y0 = None if how == "rest" else _perturbed(s, z, w, seed=part)
    got = _simulated_harmonics(PENDULUM, PENDULUM_DAMPING, w, AMP, y0, _periods(mu), H_PENDULUM)
    assert _mismatch(got, s.split(z)[0]) < 1e-6  # measured 2e-11 .. 5e-10 (docstring)
    if 0.9406 < ratio < 0.9626:  # coexisting solutions: it went to this one, not another
        for other in {0, 1, 2} - {part}:
            assert _mismatch(got, s.split(solution(other, ratio)[0])[0]) > 0.1


@pytest.mark.slow
def test_stability_verdict_matches_where_a_perturbed_start_goes(pendulum):
    """At 0.95 w1 (three coexisting solutions): Floquet says lower and upper stable, middle
    unstable; from each orbit perturbed by 3 %, the simulation returns to the stable ones
    and leaves the middle one for a stable one, each to 1e-6 after the transient."""
    s, solution = pendulum
    w = 0.95 * W1
    sols = [solution(part, 0.95) for part in (0, 1, 2)]
    stable_mu = max(mu for _, mu in sols if mu < 1)
    verdicts = [is_stable(multipliers(s, z, w, AMP, W1)) for z, _ in sols]
    assert verdicts == [True, False, True]
    for part in (0, 1):  # the upper one perturbed: test_pendulum_steady_state_... above
        z, _ = sols[part]
        # the middle one: the kick grows by |mu| 1.09 a period (O(1) in ~40 periods), then
        # decays onto a stable branch at most at that one's rate
        periods = _periods(stable_mu) + (100 if part == 1 else 0)
        got = _simulated_harmonics(PENDULUM, PENDULUM_DAMPING, w, AMP, _perturbed(s, z, w, 7),
                                   periods, H_PENDULUM)  # fmt: skip
        miss = [_mismatch(got, s.split(zz)[0]) for zz, _ in sols]
        went = int(np.argmin(miss))
        assert (went == part) == verdicts[part]
        assert verdicts[went] and miss[went] < 1e-6  # measured 1.2e-12 / 7.6e-13


# ---------------------------------------------------------------------- a gap chain
GAP_CHAIN = Chain.from_ratios(6, mu=0.25, rho=10)  # modes at Omega 0.13 .. 1.57 | 3.18, 3.43
# drag 1 N s/m per kg: every mode decays at about 0.5 /s, so the transient takes ~40 s
# (|mu| 0.35-0.92 a period at these frequencies); the joints damp the top modes more
GAP_DAMPING = Damping(drag=1.0 * GAP_CHAIN.point_masses, joints=0.01)
H_GAP = 9


@pytest.mark.parametrize(
    "Om, amp",
    [(0.3, 0.02), (1.5, 0.01), (2.5, 0.01), (4.0, 0.005)],
    ids=["first-mode", "near-resonance", "in-gap", "above-bands"],
)
def test_gap_chain_steady_state_from_rest_matches(Om, amp):
    chain, d = GAP_CHAIN, GAP_DAMPING
    modes = chain.modes().omega / chain.omega0
    lower_edge, upper_edge = modes[3], modes[4]
    if Om == 2.5:
        assert lower_edge < Om < upper_edge  # inside the gap
    if Om == 1.5:
        assert abs(Om / lower_edge - 1) < 0.05  # within 5 % of the resonance
    s = HBSystem.from_chain(chain, d, H_GAP)
    w = Om * chain.omega0
    z = start(s, w, amp).z
    mu = float(np.max(np.abs(multipliers(s, z, w, amp, float(chain.modes().omega[-1])))))
    assert mu < 1
    got = _simulated_harmonics(chain, d, w, amp, None, _periods(mu), H_GAP)
    assert _mismatch(got, s.split(z)[0]) < 1e-6  # measured 7e-11 .. 5.5e-9 (docstring)
