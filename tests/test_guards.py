"""Guards on the design, tolerance, motion, spherical and model surfaces (issue 22): every
runaway request is refused before the work with one line naming the parameter, every bad
value is one line (not a traceback), and the values once accepted silently are refused.
The command line's cases: ``test_bad_inputs_cli.py``-style, at the end of this file."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

import pendula as p
from pendula import Chain, Damping, ParameterError, TooLargeError
from pendula.cli.app import _register, app
from pendula.motion import Shaper, plan_moves

_register()

C6 = Chain.from_ratios(6, mu=0.5, rho=10.0)
C3 = Chain(masses=[10.0, 5.0, 5.0], lengths=[2.0, 1.0, 1.0], payload=100.0)
T11 = np.linspace(0.0, 1.0, 11)


def _tol(**kw: Any) -> Callable[[], object]:
    return lambda: p.tolerance_analysis(C6, 0.01, 0.01, samples=8, band=(1.0, 2.0), **kw)


GUARDS: list[Any] = [
    # runaway work and memory: refused before it starts
    pytest.param(
        lambda: p.Robustness(0.01, 0.01, passes=10**9), ParameterError, "passes", id="passes"
    ),
    pytest.param(
        lambda: Shaper.for_chain(Chain.uniform(24), "zv", modes=range(24)),
        TooLargeError,
        "modes: the convolved shaper would have up to 1.68e+07 impulses",
        id="for_chain-24",
    ),  # fmt: skip
    pytest.param(
        lambda: (
            Shaper.zvd(1.0, derivatives=20)
            .convolve(Shaper.zvd(1.37, derivatives=20))
            .convolve(Shaper.zvd(1.91, derivatives=20))
            .convolve(Shaper.zvd(2.73, derivatives=20))
        ),
        TooLargeError,
        "convolve",
        id="convolve",
    ),  # fmt: skip
    pytest.param(
        lambda: Shaper.simultaneous(np.arange(1.0, 101.0), grid=100),
        ParameterError,
        "grid",
        id="simultaneous-grid",
    ),  # fmt: skip
    pytest.param(
        lambda: Shaper.simultaneous(np.arange(1.0, 2001.0), grid=5000),
        TooLargeError,
        "omegas, grid",
        id="simultaneous-lp",
    ),  # fmt: skip
    pytest.param(lambda: plan_moves(C6, 1.0, 0.5, 0.5, steps=10**7), ParameterError, "steps"),
    pytest.param(
        lambda: p.simulate_spherical(C6, T11, dalpha0=1e6), ParameterError, "dalpha0", id="sph-a"
    ),
    pytest.param(
        lambda: p.simulate_spherical(C6, np.linspace(0, 10, 11), dbeta0=1e4),
        ParameterError,
        "dbeta0",
        id="sph-b",
    ),  # fmt: skip
    # tracebacks where one line is due
    pytest.param(_tol(seed=-1), ParameterError, "seed", id="tol-seed-neg"),
    pytest.param(_tol(seed=np.nan), ParameterError, "seed", id="tol-seed-nan"),
    pytest.param(_tol(seed="x"), ParameterError, "seed", id="tol-seed-text"),
    pytest.param(lambda: p.Robustness(0.01, 0.01, seed=-1), ParameterError, "seed", id="r-seed"),
    pytest.param(lambda: p.Robustness(0.01, 0.01, seed=np.nan), ParameterError, "seed"),
    pytest.param(lambda: p.Robustness(0.01, 0.01, seed="x"), ParameterError, "seed"),
    pytest.param(lambda: C6.modes(band="ab"), ParameterError, "band", id="band-text"),
    pytest.param(lambda: C6.modes(band=(1,)), ParameterError, "band", id="band-one"),
    pytest.param(lambda: C6.modes(band=5), ParameterError, "band", id="band-number"),
    pytest.param(lambda: Chain([1.0], "abc"), ParameterError, "lengths", id="lengths-text"),
    pytest.param(lambda: Damping(joints="x"), ParameterError, "joints", id="joints-text"),
    pytest.param(lambda: Damping(drag="x"), ParameterError, "drag", id="drag-text"),
    pytest.param(lambda: C6.modes().plot(unit="kHz"), ParameterError, "unit", id="plot-unit"),
    pytest.param(
        lambda: Chain([1e308, 1e308], 1).modes(),
        ParameterError,
        "masses, lengths, payload, g",
        id="chain-1e308",
    ),  # fmt: skip
    pytest.param(lambda: Shaper.for_chain(C6, modes="a"), ParameterError, "modes", id="modes-a"),
    pytest.param(lambda: Shaper.for_chain(C6, modes=[0.5]), ParameterError, "modes"),
    pytest.param(lambda: Shaper.for_chain(C6, modes=[9]), ParameterError, "modes", id="modes-9"),
    pytest.param(lambda: p.RigidBodies.of(-1), ParameterError, "n", id="bodies-neg"),
    pytest.param(
        lambda: p.tolerance_analysis("crane", 0.01, 0.01, band=(1, 2)),
        ParameterError,
        "chain",
        id="tolerance-text",
    ),
    pytest.param(
        lambda: p.tolerance_analysis("crane"), ParameterError, "chain", id="tolerance-bare"
    ),  # fmt: skip
    pytest.param(
        lambda: Chain([1.0, 1.0], 1.0, payload=1.0, bob_inertias=1e300).frequency_response(
            np.linspace(0.1, 5, 20)
        ),
        ParameterError,
        "bob_inertias",
        id="frf-bob-1e300",
    ),  # fmt: skip
    pytest.param(
        lambda: Chain([1.0, 1.0], 1.0, payload=1.0, bob_inertias=1e300).band_gaps(),
        ParameterError,
        "bob_inertias",
        id="gaps-bob-1e300",
    ),  # fmt: skip
    # accepted silently before
    pytest.param(lambda: p.RigidBodies.of(0), ParameterError, "n", id="bodies-0"),
    pytest.param(lambda: p.RigidBodies.of(1.5), ParameterError, "n", id="bodies-1.5"),
    pytest.param(lambda: Shaper.zv(1e-300), ParameterError, "omega", id="zv-1e-300"),
    pytest.param(lambda: Shaper.zvd(1e300), ParameterError, "omega", id="zvd-1e300"),
    pytest.param(lambda: Shaper.zvd(1.0, derivatives=3000), ParameterError, "derivatives"),
    pytest.param(
        lambda: C6.frequency_response(np.linspace(0.1, 5, 50)).isolation_bands(np.nan),
        ParameterError,
        "threshold_db",
        id="isolation-nan",
    ),  # fmt: skip
]


@pytest.mark.parametrize(("call", "error", "name"), GUARDS)
def test_refused_in_one_line_naming_the_parameter(
    call: Callable[[], object], error: type[Exception], name: str
) -> None:
    with pytest.raises(error) as info:
        call()
    msg = str(info.value)
    assert "\n" not in msg and name in msg, msg


def test_design_seeds_are_refused_before_the_search() -> None:
    spec = p.DesignSpec(band=(3, 8), payload=20, links=(3, 3), mass_bounds=(0.5, 8),
                        length_bounds=(0.1, 1.0), total_length=1.5)  # fmt: skip
    for bad in (-1, np.nan, "x", 2**63):
        with pytest.raises(ParameterError, match="^seed must be an integer from 0"):
            p.design_chain(spec, seed=bad)


def test_a_spec_table_names_its_key() -> None:
    base = dict(band=(3, 8), payload=20, links=(3, 3), mass_bounds=(0.5, 8),
                length_bounds=(0.1, 1.0), total_length=1.5)  # fmt: skip
    for key, bad in (("seed", -1), ("passes", 10**9)):
        with pytest.raises(ParameterError, match=f"^robust.{key} must be"):
            p.DesignSpec(**base, robust={"mass_tol": 0.02, "length_tol": 0.01, key: bad})
    with pytest.raises(ParameterError, match="^payload must be"):
        p.DesignSpec(**{**base, "payload": 1e308})
    for band in ((3, 1e308), (1e-300, 2e-300)):
        with pytest.raises(ParameterError, match="^band must be within"):
            p.DesignSpec(**{**base, "band": band})


def test_the_scale_check_leaves_ordinary_and_wide_chains_alone() -> None:
    # the bound is on g S / (l m): chains a thousand-fold apart in every part stay far inside
    c = Chain([1e-3, 1e3, 1.0], [1e-3, 1e3, 1.0], payload=1e6, g=1e3)
    w = c.modes().omega
    assert np.all(np.isfinite(w)) and np.all(w > 0)
    # a chain outside it is still a chain (saved, loaded); its analyses refuse it
    big = Chain([1e308, 1e308], 1)
    assert big.n == 2


# ---------------------------------------------------------------------- correct results
def test_a_simultaneous_shaper_over_100_modes_cancels_each() -> None:
    # before: the convolved upper bound had 2**100 impulses (a raw MemoryError)
    w = np.arange(1.0, 101.0)
    s = Shaper.simultaneous(w)
    # residual vibration (the closed-form sum of the impulses) at every designed mode; the
    # linear program's equality rows are scaled to 1, and HiGHS meets them to ~1e-9
    assert float(np.max(s.residual_vibration(w))) < 1e-6
    assert np.all(s.amplitudes >= 0) and abs(s.amplitudes.sum() - 1) < 1e-12


def test_for_chain_passes_simultaneous_on() -> None:
    s = Shaper.for_chain(C3, "zv", modes=[0, 1, 2], simultaneous=True)
    assert s.kind.startswith("simultaneous")
    conv = Shaper.for_chain(C3, "zv", modes=[0, 1, 2])
    assert s.duration <= conv.duration * 1.001 * (1 + 1e-9)


def _exact_sway(chain: Chain, mv: Any, t: np.ndarray) -> np.ndarray:
    """The payload's offset after the move from the exact modal sum (undamped)."""
    from pendula.motion.residual import _forced_masses, acceleration_transform

    md = chain.modes(shapes=True)
    w = np.asarray(md.omega)
    z = (md.offsets @ _forced_masses(chain)) * acceleration_transform(mv, 1j * w) / w
    return np.asarray(md.offsets[:, -1] @ np.imag(z[:, None] * np.exp(1j * np.outer(w, t))))


def test_compare_moves_simulates_moves_with_jumps_to_the_stated_accuracy() -> None:
    from pendula.motion.shaped import support

    r = plan_moves(C3, 2.0, 0.5, 0.5, shapers=("zv", "zvd"))
    unshaped = float(r.payload_residual[list(r.names).index("unshaped")])
    for i, mv in enumerate(r.excitations.values()):
        after = r.t >= support(mv)[1]
        exact = _exact_sway(C3, mv, r.t[after])
        # the stated accuracy (compare_moves' docstring): 1e-8..3e-6 of the unshaped
        # residual; bounded at 3e-5 of it (10x). Sampled at the nodes (the old scheme), the
        # jumps between steps gave 3.2e-4..4.5e-4 of it: this bound catches that.
        err = np.abs(r.sway[i][after] - exact).max()
        assert err <= 3e-5 * unshaped, (r.names[i], err)
        # the residual it reports is the peak on the same samples
        assert abs(r.residual_simulated[i] - np.abs(exact).max()) <= err


def test_jumps_between_steps_no_longer_make_the_scheme_first_order() -> None:
    # the minimum-time move's acceleration jumps between Newmark steps; with the step mean
    # of the acceleration the scheme stays second order: doubling the substeps divides the
    # error by about 4 (first order: by 2). 3 separates the two.
    r = plan_moves(C3, 2.0, 0.5, 0.5, shapers=())
    mv = r.excitations["optimal"]
    t = np.linspace(0.0, float(r.t[-1]), 801)
    errs = []
    for sub in (2, 4):
        sim = C3.simulate(t, mv, substeps=sub)
        errs.append(np.abs(sim.offsets[:, -1] - _payload_exact_all(C3, mv, t)).max())
    assert errs[0] / errs[1] > 3.0, errs


@pytest.mark.parametrize("kind", ["sweep", "acceleration record"])
def test_motions_cut_off_at_their_ends_are_not_given_impulses(kind: str) -> None:
    # a sweep (and a record) stops with the cart still moving: its velocity jumps to 0 there.
    # The step mean of the acceleration, (v(t+h/2) - v(t-h/2))/h, would turn that jump into
    # an impulse of the whole jump (an error of the order of the response itself: 0.47 and
    # 0.11 of the peak angle here); the acceleration is sampled instead, and Newmark then
    # follows DOP853 (which integrates the acceleration as given) to O(h): measured 1.7e-4
    # and 1.1e-4 of the peak at 64 substeps, bounded at 1e-2 (over 10x).
    from pendula.time.excitations import Sweep
    from pendula.time.sampled import Sampled

    ch = Chain([1.0, 1.0], [0.5, 0.5], payload=2.0)
    t = np.linspace(0.0, 6.0, 1201)
    if kind == "sweep":
        exc: Any = Sweep(f_start=0.5, f_end=3.0, duration=2.9, amplitude=0.05)  # v(T) = 0.84
    else:
        tr = np.linspace(0.0, 3.0, 301)
        exc = Sampled(tr, 2.0 * np.sin(2 * np.pi * 1.3 * tr), kind="acceleration")
    ref = ch.simulate(t, exc, method="dop853", rtol=1e-12, atol=1e-14)
    sim = ch.simulate(t, exc, substeps=64)
    peak = np.abs(ref.angles).max()
    assert np.abs(sim.angles - ref.angles).max() <= 1e-2 * peak


def _payload_exact_all(chain: Chain, mv: Any, t: np.ndarray) -> np.ndarray:
    """The payload's offset at every ``t`` (during the move too), by the modal convolution
    of the piecewise-constant acceleration (exact per piece)."""
    md = chain.modes(shapes=True)
    w = np.asarray(md.omega)
    from pendula.motion.residual import _forced_masses

    gam = md.offsets @ _forced_masses(chain)  # q_k'' + w^2 q_k = gam_k a(t)
    a = np.asarray(mv.accelerations)
    edges = np.linspace(0.0, mv.duration, a.size + 1)
    q = np.zeros((w.size, t.size))
    for j, aj in enumerate(a):  # a_j on [e0, e1): q += gam a_j (cos w(t-e1) - cos w(t-e0))/w^2
        e0, e1 = edges[j], edges[j + 1]
        lo = np.clip(t - e0, 0.0, None)
        hi = np.clip(t - e1, 0.0, None)
        q += (
            gam[:, None]
            * aj
            * (np.cos(np.outer(w, hi)) - np.cos(np.outer(w, lo)))
            / w[:, None] ** 2
        )
    return np.asarray(md.offsets[:, -1] @ q)


# ---------------------------------------------------------------------- command line
def _snapshot(folder: Path) -> dict[str, bytes | None]:
    return {
        str(q.relative_to(folder)): (q.read_bytes() if q.is_file() else None)
        for q in folder.rglob("*")
    }


SPEC = """band = [3.0, 8.0]
unit = "hz"
payload = 20.0
links = [3, 3]
mass_bounds = [0.2, 8.0]
length_bounds = [0.05, 0.8]
total_length = 2.0
"""
ROBUST = "\n[robust]\nmass_tol = 0.02\nlength_tol = 0.01\n"
CHAIN = 'name = "c"\n[pattern]\nn = 12\nmasses = [2.0, 0.5]\nlengths = [0.25]\npayload = 100.0\n'

CLI: list[Any] = [
    (["design", "spec.toml", "--seed", "-1", "--out", "o"], "--seed must be an integer from 0"),
    (["design", "robust_seed.toml", "--out", "o"], "robust.seed must be an integer from 0"),
    (["design", "passes.toml", "--out", "o"], "robust.passes must be an integer from 1 to 20"),
    (["design", "payload.toml", "--out", "o"], "payload must be"),
    (["design", "band.toml", "--out", "o"], "band must be within"),
    (["design", "spec.toml", "--samples", "1000000000", "--out", "o"], "--samples must be at"),
    (
        ["tolerance", "chain.toml", "--mass-tol", "1%", "--band", "1:2", "--seed", "-1"],
        "--seed must be an integer from 0",
    ),
    (
        ["move", "chain.toml", "--distance", "1000", "--no-optimal", "--shaper", "none"],
        "shorten the move (a smaller --distance, or a larger --v-max / --a-max)",
    ),
]


@pytest.mark.parametrize(("args", "message"), CLI, ids=[" ".join(a) for a, _ in CLI])
def test_cli_refuses_in_one_line_and_writes_nothing(
    args: list[str], message: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "spec.toml").write_text(SPEC)
    (tmp_path / "robust_seed.toml").write_text(SPEC + ROBUST + "seed = -1\n")
    (tmp_path / "passes.toml").write_text(SPEC + ROBUST + "passes = 1000000000\n")
    (tmp_path / "payload.toml").write_text(SPEC.replace("payload = 20.0", "payload = 1e308"))
    (tmp_path / "band.toml").write_text(SPEC.replace("[3.0, 8.0]", "[3.0, 1e308]"))
    (tmp_path / "chain.toml").write_text(CHAIN)
    monkeypatch.chdir(tmp_path)
    before = _snapshot(tmp_path)
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2, (result.exit_code, result.stderr, result.stdout)
    err = result.stderr.strip().splitlines()
    # one line: no RuntimeWarning lines either (band = [3, 1e308] printed 26 before)
    assert len(err) == 1 and err[0].startswith("pendula: error: "), result.stderr
    assert message in err[0], err[0]
    assert "phase_error" not in err[0] and "substeps" not in err[0]  # the API's remedies
    assert _snapshot(tmp_path) == before


def test_an_empty_folder_is_a_good_output_folder(tmp_path: Path) -> None:
    from pendula.cli._util import output_folder

    (tmp_path / "empty").mkdir()
    assert output_folder(tmp_path / "empty", "--out", False, ["design.toml"]) == tmp_path / "empty"


def test_errors_inside_a_temporary_name_the_users_path(tmp_path: Path) -> None:
    import subprocess

    from pendula.core.atomic import write_with

    target = tmp_path / "movie.mp4"

    def ffmpeg_failed(tmp: Path) -> None:  # a command line naming the temporary file
        raise subprocess.CalledProcessError(1, ["ffmpeg", "-f", "mp4", str(tmp)])

    with pytest.raises(subprocess.CalledProcessError) as info:
        write_with(target, ffmpeg_failed)
    assert str(target) in str(info.value) and ".part" not in str(info.value)

    def inside(tmp: Path) -> None:  # a path inside a temporary folder
        raise OSError(28, "No space left on device", str(tmp / "gap" / "0.0"))

    with pytest.raises(OSError) as info2:
        write_with(target, inside)
    assert info2.value.filename == str(target / "gap" / "0.0")
    assert list(tmp_path.iterdir()) == []


def test_a_store_that_cannot_be_created_names_the_users_path(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from pendula.sweep import store
    from pendula.sweep.spec import SweepSpec

    spec = SweepSpec(base={"ratios": {"n": 4, "mu": 0.25, "rho": 10.0}},
                     vary={"mu": [0.1, 0.2]}, metrics={"names": ["gap_upper"]})  # fmt: skip

    def refuse(root: Path, *a: Any, **k: Any) -> str:
        raise ValueError(f"cannot read {root / 'gap_upper'}")

    monkeypatch.setattr(store, "_separator", refuse)
    target = tmp_path / "s.zarr"
    with pytest.raises(ValueError) as info:
        store.create_store(target, spec, 1)
    assert str(target / "gap_upper") in str(info.value) and ".part" not in str(info.value)
    assert list(tmp_path.iterdir()) == []
