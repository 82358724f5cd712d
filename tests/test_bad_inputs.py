"""The table of bad inputs of the API: every one is refused with one clear line naming the
parameter (the exception type, a ``ValueError`` subclass of pendula's, and a one-line
message that names the parameter). The command line's table: ``test_bad_inputs_cli.py``.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pendula import Chain, ChainFileError, Damping, ParameterError
from pendula.time import excitations as ex

# ---------------------------------------------------------------------- API table
C6 = Chain.from_ratios(6, mu=0.5, rho=10.0)


def _kw(**kw: Any) -> Callable[[], object]:
    return lambda: Chain(**kw)


API: list[Any] = [
    # Chain(...)
    pytest.param(_kw(masses=[1.0, -1.0], lengths=1.0), ParameterError, "masses[1]", id="masses<0"),
    pytest.param(_kw(masses=[1.0, 0.0], lengths=1.0), ParameterError, "masses[1]", id="masses=0"),
    pytest.param(_kw(masses=[1.0, np.nan], lengths=1.0), ParameterError, "masses[1]", id="m-nan"),
    pytest.param(_kw(masses=[np.inf], lengths=1.0), ParameterError, "masses[0]", id="masses-inf"),
    pytest.param(_kw(masses=[], lengths=1.0), ParameterError, "masses", id="masses-empty"),
    pytest.param(_kw(masses="abc", lengths=1.0), ParameterError, "masses", id="masses-text"),
    pytest.param(_kw(masses=["1", "2"], lengths=1.0), ParameterError, "masses", id="m-strings"),
    pytest.param(_kw(masses=[True, True], lengths=1.0), ParameterError, "masses", id="m-bools"),
    pytest.param(_kw(masses=[1.0, True], lengths=1.0), ParameterError, "masses", id="m-1-bool"),
    pytest.param(_kw(masses=[1.0, None], lengths=1.0), ParameterError, "masses", id="m-None"),
    pytest.param(_kw(masses=[[1.0, 2.0]], lengths=1.0), ParameterError, "masses", id="m-2d"),
    pytest.param(_kw(masses=[1.0, 1j], lengths=1.0), ParameterError, "masses", id="m-complex"),
    pytest.param(_kw(masses=None, lengths=1.0), ParameterError, "masses", id="masses-None"),
    pytest.param(_kw(masses=[1, [2, 3]], lengths=1.0), ParameterError, "masses", id="m-ragged"),
    pytest.param(_kw(masses=[1.0, 1.0], lengths=[1.0, 0.0]), ParameterError, "lengths[1]"),
    pytest.param(_kw(masses=[1.0, 1.0], lengths=-2.0), ParameterError, "lengths", id="lengths<0"),
    pytest.param(_kw(masses=[1.0], lengths=[1.0, 1.0]), ParameterError, "lengths", id="l-count"),
    pytest.param(_kw(masses=[1.0], lengths="1.0"), ParameterError, "lengths", id="lengths-text"),
    pytest.param(_kw(masses=[1.0], lengths=True), ParameterError, "lengths", id="lengths-bool"),
    pytest.param(_kw(masses=[1.0], lengths=1.0, payload=-1.0), ParameterError, "payload"),
    pytest.param(_kw(masses=[1.0], lengths=1.0, payload=np.nan), ParameterError, "payload"),
    pytest.param(_kw(masses=[1.0], lengths=1.0, payload="5"), ParameterError, "payload"),
    pytest.param(_kw(masses=[1.0], lengths=1.0, payload=True), ParameterError, "payload"),
    pytest.param(_kw(masses=[1.0], lengths=1.0, g=0.0), ParameterError, "g", id="g=0"),
    pytest.param(_kw(masses=[1.0], lengths=1.0, g=np.inf), ParameterError, "g", id="g=inf"),
    pytest.param(_kw(masses=[1.0], lengths=1.0, g=-9.81), ParameterError, "g", id="g<0"),
    # constructors
    pytest.param(lambda: Chain.uniform(0), ParameterError, "n", id="uniform-n=0"),
    pytest.param(lambda: Chain.uniform(-3), ParameterError, "n", id="uniform-n<0"),
    pytest.param(lambda: Chain.uniform(2.5), ParameterError, "n", id="uniform-n=2.5"),
    pytest.param(lambda: Chain.uniform("4"), ParameterError, "n", id="uniform-n-text"),
    pytest.param(lambda: Chain.uniform(True), ParameterError, "n", id="uniform-n-bool"),
    pytest.param(lambda: Chain.uniform(10**9), ParameterError, "n", id="uniform-n-huge"),
    pytest.param(lambda: Chain.uniform(3, mass=0.0), ParameterError, "mass", id="uniform-mass"),
    pytest.param(lambda: Chain.uniform(3, length=np.nan), ParameterError, "length", id="u-len"),
    pytest.param(lambda: Chain.periodic(0, [1.0]), ParameterError, "n", id="periodic-n"),
    pytest.param(lambda: Chain.periodic(3, []), ParameterError, "masses", id="periodic-masses"),
    pytest.param(lambda: Chain.periodic(3, 1.0, [1, -1]), ParameterError, "lengths[1]"),
    pytest.param(lambda: Chain.from_ratios(4, mu=0.0), ParameterError, "mu", id="ratios-mu=0"),
    pytest.param(lambda: Chain.from_ratios(4, mu=np.nan), ParameterError, "mu", id="ratios-mu"),
    pytest.param(lambda: Chain.from_ratios(4, kappa=-1), ParameterError, "kappa", id="kappa<0"),
    pytest.param(lambda: Chain.from_ratios(4, rho=-1.0), ParameterError, "rho", id="rho<0"),
    pytest.param(lambda: Chain.from_ratios(4, rho=np.inf), ParameterError, "rho", id="rho=inf"),
    pytest.param(lambda: Chain.from_ratios(4, mass="1"), ParameterError, "mass", id="ratios-m"),
    pytest.param(lambda: Chain.from_ratios(True), ParameterError, "n", id="ratios-n-bool"),
    # with_
    pytest.param(lambda: C6.with_(mass=3), ParameterError, "with_", id="with-unknown"),
    pytest.param(lambda: C6.with_(payload=-1), ParameterError, "payload", id="with-payload"),
    pytest.param(lambda: C6.with_(masses=[1, np.nan]), ParameterError, "masses[1]", id="with-m"),
    pytest.param(lambda: C6.with_(g=0), ParameterError, "g", id="with-g"),
    # frequency_response
    pytest.param(lambda: C6.frequency_response([-1.0]), ParameterError, "frequencies[0]"),
    pytest.param(lambda: C6.frequency_response([1, np.nan]), ParameterError, "frequencies[1]"),
    pytest.param(lambda: C6.frequency_response([]), ParameterError, "frequencies", id="frf-[]"),
    pytest.param(lambda: C6.frequency_response("abc"), ParameterError, "frequencies"),
    pytest.param(lambda: C6.frequency_response(["1"]), ParameterError, "frequencies"),
    pytest.param(lambda: C6.frequency_response([[1.0, 2.0]]), ParameterError, "frequencies"),
    pytest.param(lambda: C6.frequency_response([1.0], unit="kHz"), ParameterError, "unit"),
    pytest.param(lambda: C6.frequency_response([1.0], output="speed"), ParameterError, "output"),
    pytest.param(lambda: C6.frequency_response([1.0], input="jerk"), ParameterError, "input"),
    pytest.param(lambda: C6.frequency_response([1.0], masses=99), ParameterError, "masses"),
    pytest.param(lambda: C6.frequency_response([1.0], masses=0), ParameterError, "masses"),
    pytest.param(lambda: C6.frequency_response([1.0], masses="top"), ParameterError, "masses"),
    pytest.param(lambda: C6.frequency_response([1.0], damping="x"), ParameterError, "damping"),
    pytest.param(lambda: C6.frequency_response([1.0], damping={"zeta": 2}), ParameterError, "zeta"),
    pytest.param(
        lambda: C6.frequency_response([1e200]),
        ParameterError,
        "frequencies",
        id="frf-overflow",
    ),
    pytest.param(
        lambda: C6.frequency_response([1.0], damping=Damping(drag=[1.0, 2.0])),
        ParameterError,
        "drag",
        id="frf-drag-count",
    ),
    # modes and Sturm counts
    pytest.param(lambda: C6.modes(k=0), ParameterError, "k", id="modes-k=0"),
    pytest.param(lambda: C6.modes(k=-1), ParameterError, "k", id="modes-k<0"),
    pytest.param(lambda: C6.modes(k=1.5), ParameterError, "k", id="modes-k=1.5"),
    pytest.param(lambda: C6.modes(k=True), ParameterError, "k", id="modes-k-bool"),
    pytest.param(lambda: C6.modes(k="2"), ParameterError, "k", id="modes-k-text"),
    pytest.param(lambda: C6.modes(band=(2.0, 1.0)), ParameterError, "band", id="band-reversed"),
    pytest.param(lambda: C6.modes(band=(np.nan, 1.0)), ParameterError, "band", id="band-nan"),
    pytest.param(lambda: C6.modes(k=2, band=(0, 1)), ParameterError, "k and band", id="k+band"),
    pytest.param(lambda: C6.modes(band=(0, 1), unit="rpm"), ParameterError, "unit"),
    pytest.param(lambda: C6.sturm_count([-1.0]), ParameterError, "frequency", id="sturm<0"),
    pytest.param(lambda: C6.sturm_count(np.nan), ParameterError, "frequency", id="sturm-nan"),
    pytest.param(lambda: C6.sturm_count(1.0, unit="rpm"), ParameterError, "unit"),
    # band gaps on chains that have none to compute
    pytest.param(lambda: C6.with_(payload=0).band_gaps(), ParameterError, "payload"),
    pytest.param(
        lambda: Chain(np.linspace(1, 2, 600), 1.0, payload=10.0).band_gaps(),
        ParameterError,
        "chain",
        id="band-gaps-no-cell",
    ),
    # Damping
    pytest.param(lambda: Damping(alpha=-1.0), ParameterError, "alpha", id="alpha<0"),
    pytest.param(lambda: Damping(alpha="0.1"), ParameterError, "alpha", id="alpha-text"),
    pytest.param(lambda: Damping(beta=np.inf), ParameterError, "beta", id="beta-inf"),
    pytest.param(lambda: Damping(zeta=1.5), ParameterError, "zeta", id="zeta>1"),
    pytest.param(lambda: Damping(zeta=np.nan), ParameterError, "zeta", id="zeta-nan"),
    pytest.param(lambda: Damping(zeta=0.1, alpha=0.1), ParameterError, "zeta", id="zeta+alpha"),
    pytest.param(lambda: Damping(joints=[-0.1]), ParameterError, "joints", id="joints<0"),
    pytest.param(lambda: Damping(joints=np.nan), ParameterError, "joints", id="joints-nan"),
    pytest.param(lambda: Damping(drag=-1.0), ParameterError, "drag", id="drag<0"),
    pytest.param(lambda: Damping(drag=[np.nan]), ParameterError, "drag", id="drag-nan"),
    # excitations
    pytest.param(lambda: ex.Harmonic(frequency=0.0), ParameterError, "frequency", id="harm-f"),
    pytest.param(lambda: ex.ToneBurst(f0=-1.0), ParameterError, "f0", id="burst-f0"),
    pytest.param(lambda: ex.ToneBurst(f0=1.0, cycles=0), ParameterError, "cycles", id="cycles"),
    pytest.param(lambda: ex.Sweep(1.0, np.nan, 1.0), ParameterError, "f_end", id="sweep-f_end"),
    pytest.param(lambda: ex.Sweep(1.0, 2.0, 1.0, kind="cubic"), ParameterError, "kind"),
    pytest.param(lambda: ex.Pulse(f_peak=0.0), ParameterError, "f_peak", id="pulse"),
    pytest.param(lambda: ex.PointToPoint(1.0, 0.0, 1.0), ParameterError, "v_max", id="p2p-v"),
    pytest.param(lambda: ex.Sampled([0, 1, 2, 3], [0, 1, np.nan, 3]), ParameterError, "values[2]"),
    pytest.param(lambda: ex.Sampled([0, 2, 1, 3], [0, 1, 2, 3]), ParameterError, "t"),
    pytest.param(lambda: ex.Sampled([0, 1, 2, 3], [0] * 4, kind="jerk"), ParameterError, "kind"),
    pytest.param(
        lambda: ex.Harmonic(frequency=1.0, amplitude=np.nan),
        ParameterError,
        "amplitude",
        id="harm-amplitude-nan",
    ),
    pytest.param(
        lambda: ex.Harmonic(frequency=1.0, phase=np.inf),
        ParameterError,
        "phase",
        id="harm-phase-inf",
    ),
    pytest.param(
        lambda: ex.ToneBurst(f0=1.0, amplitude=np.inf),
        ParameterError,
        "amplitude",
        id="burst-amplitude-inf",
    ),
    pytest.param(
        lambda: ex.ToneBurst(f0=1.0, t0=np.nan),
        ParameterError,
        "t0",
        id="burst-t0-nan",
    ),
    pytest.param(
        lambda: ex.PointToPoint(1.0, 1.0, 1.0, t0=np.inf),
        ParameterError,
        "t0",
        id="p2p-t0-inf",
    ),
    # simulate
    pytest.param(lambda: C6.simulate([0.0, np.nan]), ParameterError, "t[1]", id="sim-t-nan"),
    pytest.param(lambda: C6.simulate([0.0, 0.1, 0.3]), ParameterError, "t", id="sim-t-uneven"),
    pytest.param(lambda: C6.simulate([0.0, 0.1], phi0=np.nan), ParameterError, "phi0"),
    pytest.param(lambda: C6.simulate([0.0, 0.1], excitation="burst"), ParameterError, "excitation"),
    pytest.param(
        lambda: C6.simulate([0.0, 0.1], nonlinear=True, method="rk4", substeps=0),
        ParameterError,
        "substeps",
        id="sim-substeps",
    ),
    pytest.param(
        lambda: C6.simulate([0.0, 0.1], method="dop853", atol=-1.0),
        ParameterError,
        "atol",
        id="sim-atol<0",
    ),
    pytest.param(
        lambda: C6.simulate([0.0, 0.1], method="dop853", rtol="x"),
        ParameterError,
        "rtol",
        id="sim-rtol-text",
    ),
    pytest.param(
        lambda: C6.simulate([0.0, 0.1], method="dop853", rtol=np.nan),
        ParameterError,
        "rtol",
        id="sim-rtol-nan",
    ),
    # saving
    pytest.param(
        lambda: C6.with_(name="a\ud800b").save(Path(tempfile.gettempdir()) / "never.toml"),
        ParameterError,
        "name",
        id="save-lone-surrogate",
    ),
]


@pytest.mark.parametrize(("call", "error", "name"), API)
def test_api_refuses_bad_input(call: Callable[[], object], error: type, name: str) -> None:
    with pytest.raises(error) as info:
        call()
    msg = str(info.value)
    assert "\n" not in msg, msg
    assert name in msg, msg
    if error is ParameterError:
        assert msg.startswith(name) and " must be " in msg, msg


# The chain files of the table: ChainFileError naming the file and (where there is one) the key
FILE_CASES = [
    ("binary.toml", "not a UTF-8 text file"),
    ("latin1.toml", "byte 0xe9 on line 1"),
    ("nul.toml", "NUL byte on line 3"),
    ("deep.json", "nested too deeply"),
    ("deep.toml", "nested too deeply"),
    ("n_true.toml", "key 'ratios.n' must be an integer"),
    ("n_float.toml", "key 'ratios.n' must be an integer"),
    ("mu_text.toml", "key 'ratios.mu' must be a number"),
    ("mass_text.toml", "key 'pattern.masses[1]' must be a number"),
    ("length_bool.toml", "key 'lengths[1]' must be a number"),
    ("name_number.toml", "key 'name' must be text"),
    ("missing_n.toml", "key 'ratios.n' is required"),
    ("ratios_value.toml", "key 'ratios' must be a table"),
    ("nan_mass.toml", "masses[1] must be finite"),
    ("inf_g.toml", "g must be a finite number"),
    ("unknown.toml", "unknown key 'colour'"),
    ("two_forms.toml", "exactly one of"),
    ("stray_payload.toml", "put 'payload' inside [pattern]"),
    ("duplicate.json", "duplicate key 'ratios'"),
    ("list.json", "top level must be a table"),
    ("bad_syntax.toml", "not valid TOML"),
    ("surrogate.json", "key 'name' must be text without unpaired surrogates"),
    ("folder.toml", "is a folder"),
    ("missing.toml", "not found"),
]


@pytest.mark.parametrize(("fname", "message"), FILE_CASES)
def test_load_chain_refuses_bad_file(files: dict[str, Path], fname: str, message: str) -> None:
    path = files.get(fname, files["chain.toml"].parent / fname)
    with pytest.raises(ChainFileError) as info:
        Chain.load(path)
    msg = str(info.value)
    assert "\n" not in msg and message in msg and str(path) in msg, msg


@pytest.mark.parametrize(
    ("fname", "message"),
    [
        ("nan_rows.csv", "line 4, column 2 is nan"),
        ("empty_cell.csv", "line 3, column 2 is empty"),
        ("text_cell.csv", "line 3, column 2 is 'abc', not a number"),
        ("ragged.csv", "line 2 has 3"),
        ("latin1.csv", "byte 0xe9 on line 2 is not UTF-8"),
        ("missing.csv", "no such file"),
    ],
)
def test_csv_readers_refuse_bad_cells(files: dict[str, Path], fname: str, message: str) -> None:
    from pendula.paper.experiment import load_measured_frf

    path = files.get(fname, files["chain.toml"].parent / fname)
    for reader, name in ((ex.Sampled.from_csv, "path"), (load_measured_frf, "measured")):
        with pytest.raises(ParameterError) as info:
            reader(path)
        msg = str(info.value)
        assert msg.startswith(name) and message in msg and str(path) in msg, msg


def test_csv_readers_accept_good_files(files: dict[str, Path]) -> None:
    from pendula.paper.experiment import load_measured_frf

    s = ex.Sampled.from_csv(files["good_motion.csv"])
    np.testing.assert_array_equal(s.t, [0, 0.1, 0.2, 0.3, 0.4])
    assert float(s.position(0.2)) == pytest.approx(0.002)
    m = load_measured_frf(files["good_db.csv"])  # comment, header, blank line, spaces
    np.testing.assert_array_equal(m.frequency, [1.0, 2.0])
    np.testing.assert_array_equal(m.db, [-3.5, -40.0])
