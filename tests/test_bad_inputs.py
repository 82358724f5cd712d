"""The table of bad inputs: every one is refused with one clear line naming the parameter.

API: the exception type (a ``ValueError`` subclass of pendula's) and a one-line message
that names the parameter. CLI: exit code 2, one line on stderr naming the option (or the
file and key), no traceback, and no file written or changed.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from pendula import Chain, ChainFileError, Damping, ParameterError
from pendula.cli.app import _register, app
from pendula.core.atomic import atomic_path, stale_parts, write_text_atomic, write_with
from pendula.time import excitations as ex

_register()
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


# ---------------------------------------------------------------------- bad files
BAD_FILES: dict[str, bytes] = {
    "binary.toml": b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR",
    "latin1.toml": "name = 'café'\n[ratios]\nn = 3\n".encode("latin-1"),
    "nul.toml": b"[ratios]\nn = 3\n\x00\n",
    "deep.json": b"[" * 100_000,
    "deep.toml": b"a = " + b"[" * 10_000,
    "n_true.toml": b"[ratios]\nn = true\n",
    "n_float.toml": b"[ratios]\nn = 3.0\n",
    "mu_text.toml": b'[ratios]\nn = 3\nmu = "0.25"\n',
    "mass_text.toml": b'[pattern]\nn = 3\nmasses = [1.0, "2"]\n',
    "length_bool.toml": b"masses = [1.0, 2.0]\nlengths = [1.0, true]\n",
    "name_number.toml": b"name = 5\n[ratios]\nn = 2\n",
    "missing_n.toml": b"[ratios]\nmu = 2.0\n",
    "ratios_value.toml": b"ratios = 3\n",
    "nan_mass.toml": b"masses = [1.0, nan]\nlengths = 1.0\n",
    "inf_g.toml": b"g = inf\n[ratios]\nn = 2\n",
    "unknown.toml": b"colour = 'red'\n[ratios]\nn = 2\n",
    "two_forms.toml": b"masses = [1.0]\nlengths = 1.0\n[ratios]\nn = 2\n",
    "stray_payload.toml": b"payload = 3.0\n[pattern]\nn = 2\n",
    "duplicate.json": b'{"ratios": {"n": 2}, "ratios": {"n": 3}}',
    "list.json": b"[1, 2, 3]",
    "bad_syntax.toml": b"masses = [1, 2\n",
    "surrogate.json": b'{"name": "\\ud800", "ratios": {"n": 2}}',
}
MEASURED: dict[str, bytes] = {
    "nan_rows.csv": b"t,x\n0,0\n0.1,0.001\n0.2,nan\n0.3,0\n0.4,0\n0.5,0\n",
    "empty_cell.csv": b"t,x\n0,0\n0.1,\n0.2,0\n0.3,0\n0.4,0\n",
    "text_cell.csv": b"t,x\n0,0\n0.1,abc\n0.2,0\n0.3,0\n0.4,0\n",
    "ragged.csv": b"0,0\n0.1,0,7\n0.2,0\n0.3,0\n",
    "latin1.csv": "f,db\n1,caf\xe9\n".encode("latin-1"),
    "inf_db.csv": b"f_hz,db\n1,-3\n2,inf\n3,-4\n",
    "good_motion.csv": b"t,x\n0,0\n0.1,0.001\n0.2,0.002\n0.3,0.001\n0.4,0\n",
    "good_db.csv": b"# measured\nf_hz, dB\n1, -3.5\n\n2, -40\n",
}


@pytest.fixture
def files(tmp_path: Path) -> dict[str, Path]:
    """Every bad file of the tables, plus a good chain (``chain.toml``) and an input chain
    file whose suffix is a data format (``chain.nc``)."""
    out = {}
    for name, data in {**BAD_FILES, **MEASURED}.items():
        (tmp_path / name).write_bytes(data)
        out[name] = tmp_path / name
    good = (EXAMPLES / "crane.toml").read_bytes()
    for name in ("chain.toml", "chain.nc"):
        (tmp_path / name).write_bytes(good)
        out[name] = tmp_path / name
    (tmp_path / "folder.toml").mkdir()
    (tmp_path / "alias.gif").symlink_to(tmp_path / "s.png")  # one file under two names
    out["folder.toml"] = tmp_path / "folder.toml"
    return out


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


# ---------------------------------------------------------------------- CLI table
BAD = {"CH": "chain.toml"}
CLI: list[Any] = [
    # chain files
    (["modes", "missing.toml"], "chain file not found"),
    (["modes", "binary.toml"], "binary.toml: not a UTF-8 text file"),
    (["modes", "latin1.toml"], "byte 0xe9 on line 1 is not UTF-8"),
    (["modes", "deep.json"], "nested too deeply"),
    (["modes", "deep.toml"], "nested too deeply"),
    (["modes", "n_true.toml"], "key 'ratios.n' must be an integer"),
    (["modes", "mu_text.toml"], "key 'ratios.mu' must be a number"),
    (["modes", "folder.toml"], "is a folder"),
    (["bands", "unknown.toml"], "unknown key 'colour'"),
    (["analyze", "nan_mass.toml", "--out", "a"], "masses[1] must be finite"),
    (["modes", "CH", "--k", "0"], "k must be"),
    (["modes", "CH", "--plot", "x.jpeg2"], "--plot must be a file name ending in .png"),
    # frf: outputs checked first, never over an input
    (["frf", "CH", "--data", "chain.toml"], "--data must be a file name ending in .nc"),
    (["frf", "chain.nc", "--data", "chain.nc"], "--data must be a file other than the"),
    (["frf", "CH", "--png", "out.jpeg2"], "--png must be a file name ending in .png"),
    (["frf", "CH", "--png", "chain.toml"], "--png must be a file name ending in"),
    (["frf", "CH", "--png", "chain.toml/x.png"], "--png must be a path inside a folder"),
    (["analyze", "CH", "--out", "chain.toml/a"], "--out must be a path inside a folder"),
    (["frf", "CH", "--to", "1e308"], "--to must be a frequency below"),
    (["frf", "CH", "--to", "inf"], "--to must be a finite number"),
    (["frf", "CH", "--from", "nan"], "--from must be a finite number"),
    (["frf", "CH", "--from", "5", "--to", "1"], "--from/--to"),
    (["frf", "CH", "--unit", "kHz"], "unit must be"),
    (["frf", "CH", "--masses", "99"], "masses must be"),
    (["frf", "CH", "--output", "speed"], "output must be"),
    (["frf", "CH", "--points", "1"], "--points must be"),
    (["frf", "CH", "--points", "1000000000"], "--points must be"),
    (["frf", "CH", "--threshold-db", "nan"], "--threshold-db must be a finite number"),
    (["frf", "CH", "--zeta", "2"], "zeta must be"),
    (["frf", "CH", "--alpha", "nan"], "alpha must be"),
    (["frf", "CH", "--joint-damping", "-1"], "joints must be"),
    # simulate
    (["simulate", "CH", "--t-end", "nan"], "--t-end must be a finite number > 0"),
    (["simulate", "CH", "--t-end", "inf"], "--t-end must be a finite number > 0"),
    (["simulate", "CH", "--t-end", "0"], "--t-end must be a finite number > 0"),
    (["simulate", "CH", "--dt", "nan"], "--dt must be a finite number > 0"),
    (["simulate", "CH", "--dt", "5", "--t-end", "2"], "--dt must be <= --t-end"),
    (["simulate", "CH", "--dt", "1e-300"], "--t-end / --dt must be at most"),
    (["simulate", "CH", "--excitation", "kick"], "--excitation must be"),
    (["simulate", "CH", "--excitation", "csv"], "--csv must be"),
    (
        ["simulate", "CH", "--excitation", "csv", "--csv", "nan_rows.csv"],
        "--csv must be finite numbers in every cell; nan_rows.csv: line 4, column 2 is nan",
    ),
    (["simulate", "CH", "--excitation", "csv", "--csv", "empty_cell.csv"], "column 2 is empty"),
    (["simulate", "CH", "--excitation", "csv", "--csv", "latin1.csv"], "not UTF-8"),
    (["simulate", "CH", "--excitation", "csv", "--csv", "missing.csv"], "--csv must be an"),
    (["simulate", "CH", "--output", "speed"], "--output must be"),
    (["simulate", "CH", "--max-samples", "1"], "--max-samples must be"),
    (
        ["simulate", "CH", "--excitation", "csv", "--csv", "good_motion.csv"]
        + ["--data", "good_motion.csv"],
        "--data must be a file other than the command's inputs",
    ),
    (["simulate", "CH", "--animate", "a.avi"], "--animate must be a file name ending in .gif"),
    (["simulate", "CH", "--png", "s.png", "--animate", "alias.gif"], "--animate must be a file"),
    (["simulate", "CH", "--amplitude", "nan"], "--amplitude must be a finite number"),
    (["simulate", "CH", "--f0", "0"], "--f0 must be a finite number > 0"),
    (["simulate", "CH", "--phi0", "inf"], "--phi0 must be a finite number"),
    # bands, reproduce, experiment, analyze
    (["bands", "CH", "--png", "b.jpeg2"], "--png must be a file name ending in"),
    (["reproduce", "--only", ","], "--only must be names from"),
    (["reproduce", "--only", "fig2a,fig9"], "--only must be names from"),
    (["reproduce", "--zeta", "nan"], "--zeta must be a finite number"),
    (["reproduce", "--measured", "latin1.csv"], "measured must be a UTF-8 text"),
    (["reproduce", "--out", "chain.toml"], "--out must be a folder"),
    (["experiment", "--measured", "missing.csv"], "--measured must be an existing"),
    (["experiment", "--measured", "nan_rows.csv"], "line 4, column 2 is nan"),
    (["experiment", "--measured", "inf_db.csv"], "line 3, column 2 is inf"),
    (["experiment", "--length", "-1"], "--length must be a finite number > 0"),
    (["experiment", "--mass", "nan"], "--mass must be a finite number > 0"),
    (["experiment", "--png", "e.jpeg2"], "--png must be a file name ending in"),
    (["analyze", "CH", "--threshold-db", "nan"], "--threshold-db must be a finite number"),
    (["analyze", "CH", "--out", "chain.toml"], "--out must be a folder"),
]


def _snapshot(folder: Path) -> dict[str, bytes | None]:
    return {
        str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None)
        for p in folder.rglob("*")
    }


@pytest.mark.parametrize(("args", "message"), CLI, ids=[" ".join(a) for a, _ in CLI])
def test_cli_refuses_bad_input(
    args: list[str], message: str, files: dict[str, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = files["chain.toml"].parent
    monkeypatch.chdir(folder)
    before = _snapshot(folder)
    argv = [BAD.get(a, a) for a in args]
    result = CliRunner().invoke(app, argv)
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(
        result.exception
    )
    assert result.exit_code == 2, (result.exit_code, result.stderr, result.stdout)
    err = result.stderr.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("pendula: error: "), result.stderr
    assert message in err[0], err[0]
    assert _snapshot(folder) == before  # nothing written, nothing changed


@pytest.mark.parametrize(
    "args",
    [
        ["modes", "binary.toml"],
        ["simulate", "chain.toml", "--t-end", "nan"],
        ["frf", "chain.toml", "--png", "out.jpeg2"],
    ],
)
def test_cli_errors_in_a_real_process(args: list[str], files: dict[str, Path]) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "pendula", *args],
        capture_output=True,
        text=True,
        cwd=files["chain.toml"].parent,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_unknown_option_is_clicks_usage_error(files: dict[str, Path]) -> None:
    """Unknown options get Click's usage message (several lines) and exit code 2."""
    result = CliRunner().invoke(app, ["modes", str(files["chain.toml"]), "--colour"])
    assert result.exit_code == 2 and "No such option" in result.stderr


# ---------------------------------------------------------------------- output policy
def test_existing_outputs_need_force(
    files: dict[str, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = files["chain.toml"].parent
    monkeypatch.chdir(folder)
    args = ["modes", "chain.toml", "--k", "3", "--plot", "m.png"]
    runner = CliRunner()
    assert runner.invoke(app, args).exit_code == 0
    first = (folder / "m.png").read_bytes()
    r = runner.invoke(app, args)
    assert r.exit_code == 2 and "pass --force" in r.stderr
    assert (folder / "m.png").read_bytes() == first
    assert runner.invoke(app, [*args, "--force"]).exit_code == 0
    # --force never replaces an input
    r = runner.invoke(app, ["frf", "chain.nc", "--data", "chain.nc", "--force"])
    assert r.exit_code == 2 and files["chain.nc"].read_bytes() == files["chain.toml"].read_bytes()


def test_output_folder_needs_force_when_it_holds_a_report(
    files: dict[str, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = files["chain.toml"].parent
    monkeypatch.chdir(folder)
    (folder / "rep").mkdir()
    (folder / "rep" / "report.md").write_text("old")
    r = CliRunner().invoke(app, ["reproduce", "--only", "table1", "--out", "rep"])
    assert r.exit_code == 2 and "holds report.md" in r.stderr and "--force" in r.stderr
    assert (folder / "rep" / "report.md").read_text() == "old"
    r = CliRunner().invoke(app, ["reproduce", "--only", "table1", "--out", "rep", "--force"])
    assert r.exit_code == 0, r.stderr
    assert (folder / "rep" / "report.md").read_text() != "old"
    assert (folder / "rep" / "table1.nc").exists()


# ---------------------------------------------------------------------- atomic files
def test_stale_part_files_are_cleaned_on_the_next_write(tmp_path: Path) -> None:
    target = tmp_path / "out.txt"
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        capture_output=True,
        text=True,
        check=True,
    )
    dead_pid = int(dead.stdout)  # a process that has exited
    stale = tmp_path / f".out.txt.{dead_pid}.abcd1234.part"
    legacy = tmp_path / ".out.txt.k2j3h4.part"  # made by an older pendula (no pid)
    live = tmp_path / f".out.txt.{os.getpid()}.ffff0000.part"  # a live writer's
    other = tmp_path / f".other.txt.{dead_pid}.abcd1234.part"  # another target's
    for p in (stale, legacy, live, other):
        p.write_text("half")
    assert sorted(stale_parts(target)) == sorted([stale, legacy])
    write_text_atomic(target, "done")
    assert target.read_text() == "done"
    assert not stale.exists() and not legacy.exists()
    assert live.exists() and other.exists()


def test_errors_name_the_users_path_not_the_part_file(tmp_path: Path) -> None:
    target = tmp_path / "data.nc"

    def disk_full(tmp: Path) -> None:
        raise OSError(28, "No space left on device", str(tmp))

    with pytest.raises(OSError) as info:
        write_with(target, disk_full)
    assert info.value.filename == str(target) and ".part" not in str(info.value)

    def bad_value(tmp: Path) -> None:
        raise ValueError(f"cannot write {tmp}")

    with pytest.raises(ValueError, match="cannot write") as info2:
        write_with(target, bad_value)
    assert str(target) in str(info2.value) and ".part" not in str(info2.value)
    assert list(tmp_path.iterdir()) == []  # nothing left behind
    with pytest.raises(IsADirectoryError) as info3:
        with atomic_path(tmp_path):
            pass
    assert info3.value.filename == str(tmp_path)


def test_a_failed_write_through_the_cli_names_the_users_path(
    files: dict[str, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = files["chain.toml"].parent
    monkeypatch.chdir(folder)
    import pendula.core.atomic as atomic

    def refuse(target: Path) -> Path:
        raise PermissionError(13, "Permission denied", str(target.parent / ".x.part"))

    monkeypatch.setattr(atomic, "_new_part", refuse)
    r = CliRunner().invoke(app, ["modes", "chain.toml", "--k", "2", "--plot", "m.png"])
    assert r.exit_code == 2, r.stderr
    assert r.stderr.strip() == "pendula: error: Permission denied: m.png"


def test_cli_reads_a_good_csv_excitation(
    files: dict[str, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(files["chain.toml"].parent)
    args = ["simulate", "chain.toml", "--excitation", "csv", "--csv", "good_motion.csv"]
    r = CliRunner().invoke(app, [*args, "--t-end", "0.4", "--png", "s.png", "--data", "s.nc"])
    assert r.exit_code == 0, r.stderr
    import xarray as xr

    with xr.open_dataset("s.nc") as ds:
        t, x = ds["time"].values, ds["cart_position"].values
    from scipy.interpolate import CubicSpline

    # the cart follows the cubic spline through the file's rows (every row read, none lost)
    spline = CubicSpline([0.0, 0.1, 0.2, 0.3, 0.4], [0.0, 0.001, 0.002, 0.001, 0.0])
    inside = t <= 0.4
    np.testing.assert_allclose(x[inside], spline(t[inside]), rtol=0, atol=1e-15)
