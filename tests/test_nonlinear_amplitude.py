"""Continuation in the cart's amplitude at a fixed frequency (nonlinear_amplitude_response)
against the linear FRF and the frequency continuation, and the isolation limit's fold rule."""

from __future__ import annotations

import numpy as np
import pytest

import pendula
from pendula import Chain, Damping, ParameterError
from pendula.nonlinear import (
    isolation_limit,
    nonlinear_amplitude_response,
    nonlinear_frequency_response,
)
from pendula.nonlinear._setup import start
from pendula.nonlinear.continuation import trace
from pendula.nonlinear.newton import newton_fixed
from pendula.nonlinear.system import HBSystem

G = 9.81
PENDULUM = Chain.uniform(1, mass=1.0, length=1.0)
DRAG = Damping(drag=0.1)
W1 = np.sqrt(G)


@pytest.mark.parametrize("Om", [0.5, 2.5, 4.0], ids=["band", "gap", "above"])
def test_small_amplitude_equals_the_linear_frf(Om):
    chain = Chain.from_ratios(4, mu=0.25, rho=10)
    d = Damping(joints=0.05, drag=0.02)
    r = nonlinear_amplitude_response(chain, Om, [1e-9, 1e-8], harmonics=3, unit="Omega",
                                     damping=d)  # fmt: skip
    lin = chain.frequency_response([Om * chain.omega0], output="acceleration", damping=d)
    # angles <= 1e-7 rad: the nonlinear terms are ~1e-14 of the linear ones
    assert np.max(np.abs(r.fundamental / abs(lin.response[0, 0]) - 1)) < 1e-9
    assert np.max(np.abs(r.total / r.fundamental - 1)) < 1e-9  # no higher harmonics yet
    assert r.folds.size == 0 and r.stable.all() and r.amplitudes[-1] == 1e-8


@pytest.fixture(scope="module")
def amplitude_branch():
    """The pendulum at 0.95 w1 (inside the fold pair of its 3 cm frequency response) from
    1 mm to 5 cm of cart motion: up the lower branch, back along the middle, up the upper."""
    return nonlinear_amplitude_response(PENDULUM, 0.95 * W1, np.linspace(1e-3, 0.05, 50),
                                        harmonics=11, damping=DRAG)  # fmt: skip


def test_amplitude_branch_folds_where_the_frequency_response_has_three_solutions(
    amplitude_branch,
):
    r = amplitude_branch
    assert r.folds.size == 2
    a_up, a_down = r.fold_amplitudes
    assert a_down < 0.03 < a_up  # 3 cm is between the folds: three solutions there
    # the stability changes at the folds (a multiplier crosses +1 there): the unstable
    # points are one run between them, each end within a step of its fold (a fold is the
    # point where the amplitude peaks; the exact turning point lies within a step of it)
    u = np.flatnonzero(~r.stable)
    assert u.size and np.all(np.diff(u) == 1)
    assert r.folds[0] <= u[0] <= r.folds[0] + 1 and r.folds[1] - 1 <= u[-1] <= r.folds[1]
    # the frequency continuation at 3 cm: its fold pair brackets 0.95 w1
    s = HBSystem.from_chain(PENDULUM, DRAG, 11)
    w = 0.95 * W1
    w_lo = 0.92 * W1
    fb = trace(s, start(s, w_lo, 0.03).z, w_lo, 0.99 * W1, "omega", 0.03, ds_max=0.05)
    om = np.asarray(fb.omega)
    assert fb.folds.size == 2 and om[fb.folds[1]] < w < om[fb.folds[0]]
    # the amplitude branch crosses 3 cm three times, the frequency branch 0.95 w1 three
    # times: each crossing's nearest point, polished by Newton at (0.95 w1, 3 cm), is the
    # same solution from both continuations, in the same order (lower, middle, upper)
    a = r.amplitudes
    cross = np.flatnonzero((a[:-1] - 0.03) * (a[1:] - 0.03) <= 0)
    assert cross.size == 3
    via_amp = [newton_fixed(s, r.states[k if abs(a[k] - 0.03) < abs(a[k + 1] - 0.03) else k + 1],
                            w, 0.03).z for k in cross]  # fmt: skip
    fcross = np.flatnonzero((om[:-1] - w) * (om[1:] - w) <= 0)
    assert fcross.size == 3
    via_freq = [newton_fixed(s, fb.z[k if abs(om[k] - w) < abs(om[k + 1] - w) else k + 1],
                             w, 0.03).z for k in fcross]  # fmt: skip
    for za, zf in zip(via_amp, via_freq, strict=True):
        # both polished to Newton's ~1e-12: the same root, so 1e-9 is rounding with margin
        assert np.abs(za - zf).max() < 1e-9 * np.abs(zf).max()
    scale = max(np.abs(z).max() for z in via_amp)
    pairs = ((0, 1), (1, 2), (0, 2))
    assert min(np.abs(via_amp[i] - via_amp[j]).max() for i, j in pairs) > 0.1 * scale


def test_amplitude_and_frequency_responses_meet_on_the_lower_branch():
    """Both public continuations ending exactly at (0.95 w1, 3 cm) (the amplitude one from
    1 mm, the frequency one from 0.92 w1) arrive on the lower solution there: the payload's
    harmonics agree to Newton's convergence."""
    w = 0.95 * W1
    ra = nonlinear_amplitude_response(PENDULUM, w, [1e-3, 0.03], harmonics=11, damping=DRAG,
                                      stability=False)  # fmt: skip
    rf = nonlinear_frequency_response(PENDULUM, [0.92 * W1, w], [0.03], harmonics=11,
                                      damping=DRAG, stability=False).branches[0]  # fmt: skip
    assert ra.amplitudes[-1] == 0.03 and rf.omega[-1] == w
    ca, cf = ra.harmonics_payload[-1], rf.harmonics[-1]
    assert np.abs(ca - cf).max() < 1e-9 * np.abs(cf).max()
    assert ra.folds.size == 0 and rf.folds.size == 0  # below both folds on either path


def test_public_api_exports_and_plots(amplitude_branch, tmp_path):
    r = amplitude_branch
    assert pendula.nonlinear_amplitude_response is nonlinear_amplitude_response
    assert pendula.AmplitudeResponse is type(r)
    assert "2 folds" in repr(r) and "hz" not in repr(r)
    ds = r.to_xarray()
    assert ds.sizes["point"] == r.amplitudes.size and ds.sizes["harmonic"] == 12
    assert int(ds["fold"].sum()) == 2 and ds.attrs["frequency"] == pytest.approx(0.95 * W1)
    fig = r.plot()
    fig.savefig(tmp_path / "amp.png")
    assert (tmp_path / "amp.png").stat().st_size > 1000
    assert r.states.shape == (r.amplitudes.size, HBSystem.from_chain(PENDULUM, DRAG, 11).size)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"frequency": 0.0}, "frequency"),
        ({"frequency": float("nan")}, "frequency"),
        ({"amplitudes": [0.01]}, "amplitudes"),
        ({"amplitudes": [0.02, 0.01]}, "amplitudes"),
        ({"amplitudes": [-0.01, 0.01]}, "amplitudes"),
        ({"amplitudes": [0.01, 2.0]}, "amplitudes"),
        ({"harmonics": 0}, "harmonics"),
        ({"harmonics": 61}, "harmonics"),
        ({"unit": "furlongs"}, "unit"),
        ({"output": "angle"}, "output"),
        ({"stability": "yes"}, "stability"),
        ({"damping": {"alpha": 0.1}}, "damping"),
        ({"samples": 3}, "samples"),
    ],
)
def test_bad_inputs_name_the_parameter(kwargs, name):
    args = {"frequency": 3.0, "amplitudes": [1e-3, 1e-2], **kwargs}
    with pytest.raises(ParameterError, match=name):
        nonlinear_amplitude_response(PENDULUM, **args)
    with pytest.raises(ParameterError, match="chain"):
        nonlinear_amplitude_response("crane", 3.0, [1e-3, 1e-2])


@pytest.mark.slow
def test_isolation_limit_fails_at_the_first_fold_in_the_band():
    """Over a band holding the pendulum's bent resonance the level never reaches +60 dB,
    so only the fold decides: below the limit the frequency response crosses the band with
    no fold, above it (the failing amplitude) it folds where the limit says."""
    band = (0.9 * W1, 0.99 * W1)
    kw = {"harmonics": 7, "damping": DRAG, "start": 5e-3, "stop": 0.03, "points": 20}
    lim = isolation_limit(PENDULUM, band, 60.0, rtol=0.05, **kw)
    assert lim.failed and 5e-3 < lim.amplitude < lim.failure_amplitude < 0.03
    k = int(np.flatnonzero(lim.tried == lim.failure_amplitude)[0])
    assert lim.folded[k] and not lim.folded[lim.tried == lim.amplitude].any()
    assert np.all(lim.worst_db < 60.0) and lim.failed_at_fold
    grid = np.linspace(*band, 21)
    below, above = nonlinear_frequency_response(
        PENDULUM, grid, [lim.amplitude, lim.failure_amplitude], harmonics=7, damping=DRAG,
        stability=False,
    ).branches  # fmt: skip
    assert below.folds.size == 0 and above.folds.size > 0
    # the same continuation (steps bounded by the grid's spacing, as the limit's points)
    assert lim.failure_frequency == pytest.approx(above.fold_frequencies[0], rel=1e-9)
    # the old rule: the S-shaped branch's every solution counts, all below +60 dB
    incl = isolation_limit(PENDULUM, band, 60.0, rtol=0.5, folds="include", **kw)
    assert not incl.failed and incl.amplitude == 0.03 and incl.folded[-1]
    with pytest.raises(ParameterError, match="folds"):
        isolation_limit(PENDULUM, band, 60.0, folds="jump")


def test_cli_at_traces_in_amplitude(tmp_path):
    """``pendula nonlinear --at F`` is the amplitude response at F over the range of
    --amplitudes: the pendulum at 0.95 w1 (0.4736 Hz here) folds twice between 1 mm and
    5 cm, at the API's fold amplitudes; bad --at values are one line naming it."""
    import json

    from typer.testing import CliRunner

    from pendula.cli.app import _register, app

    _register()
    chain_file = tmp_path / "p.toml"
    chain_file.write_text("[pattern]\nn = 1\nmasses = [1.0]\nlengths = [1.0]\n")
    f = float(0.95 * W1 / (2 * np.pi))
    args = ["nonlinear", str(chain_file), "--unit", "hz", "--drag", "0.1", "--harmonics", "7",
            "--amplitudes", "1mm,5cm", "--png", str(tmp_path / "a.png"),
            "--data", str(tmp_path / "a.nc")]  # fmt: skip
    res = CliRunner().invoke(app, [*args, "--at", repr(f), "--json"])
    assert res.exit_code == 0, res.output
    row = json.loads(res.output)["amplitude_response"]
    api = nonlinear_amplitude_response(PENDULUM, f, [1e-3, 0.05], harmonics=7, unit="hz",
                                       damping=DRAG)  # fmt: skip
    assert row["folds_m"] == pytest.approx(api.fold_amplitudes.tolist(), rel=1e-12)
    assert len(row["folds_m"]) == 2 and row["unstable_points"] > 0
    assert (tmp_path / "a.png").stat().st_size > 0 and (tmp_path / "a.nc").stat().st_size > 0
    for bad, extra in (("0", []), ("-1", []), (repr(f), ["--threshold-db", "20"])):
        r = CliRunner().invoke(app, [*args, "--at", bad, "--force", *extra])
        assert r.exit_code == 2 and "--at" in r.output, r.output
    r = CliRunner().invoke(app, [*args[:-4], "--amplitudes", "1mm", "--png",
                                 str(tmp_path / "b.png"), "--data", str(tmp_path / "b.nc"),
                                 "--at", "0.46"])  # fmt: skip
    assert r.exit_code == 2 and "--amplitudes" in r.output, r.output


@pytest.mark.slow
def test_crane_isolation_limit_is_where_the_upper_edge_fold_enters_the_band():
    """docs/nonlinear.md: the crane example over 12-18 Hz (drag 0.02 m_i) keeps -20 dB up
    to 7.2 mm (7.198-7.218 mm at 5 harmonics, bisected to 0.5 %); the level is not what
    fails (it stays below -90 dB), a fold entering at the band's top is; at the fold the
    time-domain monodromy has a multiplier crossing +1 (a saddle-node, not an artefact of
    the continuation)."""
    from pathlib import Path

    from pendula import load_chain
    from pendula.core.units import to_rad_s
    from pendula.nonlinear.floquet import multipliers

    crane = load_chain(Path(__file__).parents[1] / "examples" / "crane.toml")
    d = Damping(drag=0.02 * crane.point_masses)
    lim = isolation_limit(crane, (12.0, 18.0), -20.0, unit="hz", harmonics=5, damping=d,
                          start=6e-3, stop=8e-3, rtol=0.01)  # fmt: skip
    assert lim.failed and lim.amplitude < 7.218e-3 and lim.failure_amplitude > 7.198e-3
    assert lim.failure_frequency > 17.9 and lim.failed_at_fold  # it comes in from above
    assert "(a fold)" in repr(lim)
    ok = lim.tried <= lim.amplitude
    assert not lim.folded[ok].any() and lim.folded[lim.tried >= lim.failure_amplitude].all()
    assert np.all(lim.worst_db[ok] < -90)
    s = HBSystem.from_chain(crane, d, 5)
    w_lo, w_hi = (float(x) for x in to_rad_s([12.0, 18.0], "hz", crane.omega0))
    a = 7.6e-3  # the fold at 17.8 Hz
    br = trace(s, start(s, w_lo, a).z, w_lo, w_hi, "omega", a, ds_max=1 / 40, max_steps=150,
               strict=False)  # fmt: skip
    k = int(br.folds[0])
    top = float(crane.modes().omega[-1])
    before, after = (float(np.max(np.abs(multipliers(s, br.z[i], br.omega[i], a, top))))
                     for i in (k - 1, k + 2))  # fmt: skip
    # the drag leaves |mu| = exp(-0.01 T) ~ 0.9995 on the stable side; past the fold one
    # multiplier is real and beyond 1 (measured 1.21 two steps on)
    assert before < 1 < after


@pytest.mark.slow
def test_isolation_limit_with_stability_fails_on_the_unstable_middle_branch():
    """With every solution counted (``folds="include"``) the pendulum's S-shaped branch
    stays below +60 dB up to 3 cm; counting stability it fails where the branch first
    turns unstable: the middle branch between a saddle-node pair of folds, whose
    multiplier passes +1 at each fold. So it fails exactly where the branch starts folding
    (the fold rule's bracket) and just past the first fold along the branch; the Floquet
    verdict itself is checked against DOP853 in test_nonlinear_steady."""
    band = (0.9 * W1, 0.99 * W1)
    kw = {"harmonics": 7, "damping": DRAG, "start": 5e-3, "stop": 0.03, "points": 20}
    folds = isolation_limit(PENDULUM, band, 60.0, rtol=0.05, **kw)
    stab = isolation_limit(PENDULUM, band, 60.0, rtol=0.05, folds="include", stability=True,
                           **kw)  # fmt: skip
    assert stab.failed and stab.failed_unstable and not stab.failed_at_fold
    assert stab.failure_cause == "unstable" and folds.failure_cause == "fold"
    assert np.all(stab.worst_db[np.isfinite(stab.worst_db)] < 60.0)
    # the same bisection from the same start: the same bracket
    assert stab.amplitude == folds.amplitude and stab.failure_amplitude == folds.failure_amplitude
    k = int(np.flatnonzero(stab.tried == stab.failure_amplitude)[0])
    assert (
        stab.folded[k]
        and stab.unstable[k]
        and not stab.unstable[stab.tried == stab.amplitude].any()
    )
    # the first unstable point is the one after the first fold along the branch
    br = nonlinear_frequency_response(
        PENDULUM,
        np.linspace(*band, 21),
        [stab.failure_amplitude],
        harmonics=7,
        damping=DRAG,
        stability=True,
    ).branches[0]
    i = int(np.flatnonzero(~br.stable)[0])
    assert br.folds[0] <= i <= br.folds[0] + 1
    assert stab.failure_frequency == pytest.approx(br.frequencies[i], rel=1e-9)
    ds = stab.to_xarray()  # by amplitude
    assert ds["cause"].values.tolist() == stab.cause[np.argsort(stab.tried)].tolist()
    assert "(unstable)" in repr(stab)
    with pytest.raises(ParameterError, match="stability"):
        isolation_limit(PENDULUM, band, 60.0, stability="yes")
