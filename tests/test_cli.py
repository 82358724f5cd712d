"""The command line as a user runs it: outputs, files and one-line errors (exit code 2)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from pendula.cli.app import _register, app

_register()
runner = CliRunner()
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(*args: str):  # type: ignore[no-untyped-def]
    return runner.invoke(app, list(args))


SRC = str(Path(__file__).resolve().parents[1] / "src")


def pendula(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """Run ``python -m pendula`` of this checkout (not an installed copy) in a subprocess."""
    import os

    env = dict(os.environ)
    env["PYTHONPATH"] = SRC + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run(
        [sys.executable, "-m", "pendula", *args], capture_output=True, text=True, cwd=cwd, env=env
    )


def test_version() -> None:
    r = run("--version")
    assert r.exit_code == 0 and r.stdout.startswith("pendula ")


def test_modes_json() -> None:
    r = run("modes", str(EXAMPLES / "case2.toml"), "--json")
    assert r.exit_code == 0
    data = json.loads(r.stdout)
    om = [m["Omega"] for m in data["modes"]]
    # the published 3-decimal values, against the computed ones rounded the same way
    # (1.408913, 2.838082: 4e-4 from a rounding boundary; the JSON keeps full precision)
    assert [round(om[7], 3), round(om[8], 3)] == [1.409, 2.838]


def test_frf_writes_files(tmp_path) -> None:  # type: ignore[no-untyped-def]
    png, nc = tmp_path / "f.png", tmp_path / "f.nc"
    r = run(
        "frf",
        str(EXAMPLES / "crane.toml"),
        "--from",
        "0.5",
        "--to",
        "30",
        "--points",
        "200",
        "--png",
        str(png),
        "--data",
        str(nc),
        "--json",
    )
    assert r.exit_code == 0, r.output
    assert png.stat().st_size > 1000 and nc.stat().st_size > 1000
    assert json.loads(r.stdout)["isolation_bands"]


def test_bands_json(tmp_path) -> None:  # type: ignore[no-untyped-def]
    r = run("bands", str(EXAMPLES / "case2.toml"), "--png", str(tmp_path / "b.png"), "--json")
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert data["lattice_gaps"][0]["low_Omega"] == pytest.approx(2**0.5)
    assert data["lattice"]["classification"].startswith("diatomic")


def test_simulate_and_animate(tmp_path) -> None:  # type: ignore[no-untyped-def]
    r = run(
        "simulate",
        str(EXAMPLES / "crane.toml"),
        "--excitation",
        "burst",
        "--f0",
        "2.2",
        "--cycles",
        "5",
        "--t-end",
        "4",
        "--png",
        str(tmp_path / "s.png"),
        "--data",
        str(tmp_path / "s.nc"),
        "--animate",
        str(tmp_path / "s.gif"),
    )
    assert r.exit_code == 0, r.output
    assert (tmp_path / "s.gif").exists() and (tmp_path / "s.nc").exists()


def test_analyze(tmp_path) -> None:  # type: ignore[no-untyped-def]
    r = run("analyze", str(EXAMPLES / "crane.toml"), "--out", str(tmp_path / "a"))
    assert r.exit_code == 0, r.output
    assert (tmp_path / "a" / "report.md").exists() and (tmp_path / "a" / "frf.png").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["modes", "missing.toml"], "chain file not found"),
        (["frf", "EX", "--unit", "kHz"], "unit must be"),
        (["frf", "EX", "--masses", "99"], "masses must be"),
        (["frf", "EX", "--output", "speed"], "output must be"),
        (["simulate", "EX", "--output", "speed"], "--output must be"),
        (["frf", "EX", "--drag", "fast"], "--drag must be"),
        (["reproduce", "--only", ","], "--only must be"),
        (["reproduce", "--measured", "missing.csv"], "--measured must be"),
        (["frf", "EX", "--from", "5", "--to", "1"], "--from/--to"),
        (["simulate", "EX", "--excitation", "kick"], "--excitation must be"),
        (["reproduce", "--only", "fig9"], "--only must be"),
        (["experiment", "--measured", "missing.csv"], "measured must be"),
    ],
)
def test_errors_are_one_line_with_exit_code_2(args: list[str], message: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    args = [str(EXAMPLES / "crane.toml") if a == "EX" else a for a in args]
    proc = pendula(*args, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    err = proc.stderr.strip().splitlines()
    assert len(err) == 1 and message in err[0] and "Traceback" not in proc.stderr


def test_bad_chain_file_is_one_line(tmp_path) -> None:  # type: ignore[no-untyped-def]
    p = tmp_path / "bad.toml"
    p.write_text("[ratios]\nn = 3\nmuu = 2\n")
    proc = pendula("modes", str(p))
    assert proc.returncode == 2 and "unknown key 'ratios.muu'" in proc.stderr


# ---------------------------------------------------------------- issue 10, section 5


def test_modes_json_numbers_modes_from_one() -> None:
    r = run("modes", str(EXAMPLES / "case2.toml"), "--json")
    data = json.loads(r.stdout)
    assert [m["mode"] for m in data["modes"]] == list(range(1, len(data["modes"]) + 1))


def test_frf_defaults_are_the_apis(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import inspect

    from pendula import frequency_response

    r = run(
        "frf",
        str(EXAMPLES / "case2.toml"),
        "--points",
        "50",
        "--png",
        str(tmp_path / "f.png"),
        "--data",
        str(tmp_path / "f.nc"),
        "--json",
    )
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    sig = inspect.signature(frequency_response).parameters
    assert data["output"] == sig["output"].default
    assert data["input"] == sig["input"].default
    assert data["masses"] == [15]  # "payload"


def test_frf_output_masses_input(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import xarray as xr

    from pendula import Chain

    nc = tmp_path / "f.nc"
    r = run(
        "frf",
        str(EXAMPLES / "case2.toml"),
        "--output",
        "position",
        "--masses",
        "2,15",
        "--input",
        "acceleration",
        "--unit",
        "Omega",
        "--from",
        "0.5",
        "--to",
        "3",
        "--points",
        "20",
        "--png",
        str(tmp_path / "f.png"),
        "--data",
        str(nc),
    )
    assert r.exit_code == 0, r.output
    ds = xr.open_dataset(nc, engine="scipy")
    got = ds["response_real"].values + 1j * ds["response_imag"].values
    ds.close()
    chain = Chain.load(EXAMPLES / "case2.toml")
    Om = np.linspace(0.5, 3, 20)
    # X = x - u per unit cart acceleration A: x = -A / w^2, u from the offset output
    u = chain.frequency_response(
        Om, unit="Omega", output="offset", masses=[2, 15], input="acceleration"
    ).response
    w2 = (Om * chain.omega0)[:, None] ** 2
    # the reference cancels in the gap: allow its round-off, eps-level of the 1/w^2 term
    np.testing.assert_allclose(got, -1 / w2 - u, rtol=1e-9, atol=1e-15 / w2.min())


def test_bad_figure_format_refused_before_any_file(tmp_path) -> None:  # type: ignore[no-untyped-def]
    nc = tmp_path / "f.nc"
    proc = pendula(
        "frf", str(EXAMPLES / "crane.toml"), "--png", str(tmp_path / "f.jpeg2"), "--data", str(nc)
    )
    assert proc.returncode == 2 and "--png must be a file name ending in" in proc.stderr
    assert not nc.exists() and proc.stdout == ""


def test_output_over_an_input_refused(tmp_path) -> None:  # type: ignore[no-untyped-def]
    chain = tmp_path / "c.toml"
    chain.write_bytes((EXAMPLES / "crane.toml").read_bytes())
    before = chain.read_bytes()
    r = run("bands", str(chain), "--png", str(tmp_path / "c.toml"))
    assert r.exit_code == 2
    r = run("frf", str(chain), "--data", str(chain), "--png", str(tmp_path / "x.png"))
    assert r.exit_code == 2 and chain.read_bytes() == before


def test_bands_json_writes_no_figure_unless_asked(tmp_path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.chdir(tmp_path)
    r = run("bands", str(EXAMPLES / "case2.toml"), "--json")
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["png"] is None and not (tmp_path / "bands.png").exists()
    r = run("bands", str(EXAMPLES / "case2.toml"), "--json", "--png", "b.png", "--unit", "hz")
    assert json.loads(r.stdout)["png"] == "b.png" and (tmp_path / "b.png").stat().st_size > 1000
    r = run("bands", str(EXAMPLES / "case2.toml"))
    assert r.exit_code == 0 and (tmp_path / "bands.png").exists() and "wrote bands.png" in r.stdout


def test_bands_prints_roundoff_as_zero() -> None:
    # case II's foundation springs cancel exactly; round-off (~1e-16) must print as 0
    r = run("bands", str(EXAMPLES / "case2.toml"), "--json")
    lat = json.loads(r.stdout)["lattice"]
    assert lat["cell_foundation"] == [0.0, 0.0] and lat["boundary_springs"] == [0.0, 0.0]
    r = run("bands", str(EXAMPLES / "case2.toml"), "--png", "/dev/null.png")
    assert "e-16" not in r.stdout and "e-17" not in r.stdout


def test_simulate_writes_a_small_file(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import xarray as xr

    common = [
        "simulate",
        str(EXAMPLES / "case2.toml"),
        "--excitation",
        "burst",
        "--f0",
        "2.2",
        "--unit",
        "Omega",
        "--t-end",
        "30",
        "--png",
        str(tmp_path / "s.png"),
    ]
    small, full = tmp_path / "small.nc", tmp_path / "full.nc"
    r = run(*common, "--data", str(small))
    assert r.exit_code == 0, r.output
    r = run(*common, "--data", str(full), "--masses", "all", "--max-samples", "0", "--force")
    assert r.exit_code == 0, r.output
    a = xr.open_dataset(small, engine="scipy").load()
    b = xr.open_dataset(full, engine="scipy").load()
    assert a.sizes["time"] <= 2000 < b.sizes["time"]
    assert a["mass"].values.tolist() == [15] and b.sizes["mass"] == 15
    stride = int(a.attrs["decimated_every"])
    np.testing.assert_array_equal(a["time"].values, b["time"].values[::stride])
    np.testing.assert_array_equal(a["angle"].values[:, 0], b["angle"].sel(mass=15).values[::stride])


def test_drag_option_parses_into_damping() -> None:
    from pendula.cli._options import make_damping
    from pendula.core.errors import ParameterError

    assert make_damping(0.1, 0, 0, 0, "0.05").drag_coefficients(3).tolist() == [0.05] * 3
    assert make_damping(0, 0, 0, 0, "0.1,0.2,0.3").drag_coefficients(3).tolist() == [
        0.1,
        0.2,
        0.3,
    ]
    d = make_damping(0.1, 0, 0, 0, "0.05")
    assert d.has_joints and d.has_drag
    with pytest.raises(ParameterError, match="--drag"):
        make_damping(0, 0, 0, 0, "fast")


@pytest.mark.parametrize("command", ["frf", "simulate"])
def test_drag_is_used_or_refused(command: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """Until an analysis supports drag, --drag is refused with a clear message; once it
    does, the result differs from the undamped one."""
    ext = {"frf": [], "simulate": ["--t-end", "2"]}[command]
    args = [command, str(EXAMPLES / "crane.toml"), *ext, "--png", str(tmp_path / "p.png")]
    r0 = run(*args, "--data", str(tmp_path / "a.nc"))
    r1 = run(*args, "--data", str(tmp_path / "b.nc"), "--drag", "0.5", "--force")
    assert r0.exit_code == 0, r0.output
    if r1.exit_code == 2:
        assert "drag damping is not supported by" in r1.output
        assert not (tmp_path / "b.nc").exists()
    else:
        assert r1.exit_code == 0
        assert (tmp_path / "a.nc").read_bytes() != (tmp_path / "b.nc").read_bytes()


def test_experiment_checks_measured_before_any_work(tmp_path) -> None:  # type: ignore[no-untyped-def]
    proc = pendula("experiment", "--measured", "missing.csv", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stdout == ""
    assert not (tmp_path / "experiment.png").exists()


def test_analyze_report_reads_cleanly(tmp_path) -> None:  # type: ignore[no-untyped-def]
    r = run("analyze", str(EXAMPLES / "case2.toml"), "--out", str(tmp_path / "a"))
    assert r.exit_code == 0, r.output
    md = (tmp_path / "a" / "report.md").read_text()
    for bad in ("0 of 0", "np.float64", "{'", "e-16", "e-17"):
        assert bad not in md, bad
    assert "cell foundation springs / (m w0^2): 0, 0" in md


def test_help_is_not_hard_wrapped_and_flags_show_no_type() -> None:
    from pendula.cli.app import app as the_app

    for cmd in the_app.registered_commands:
        for para in (cmd.help or "").split("\n\n"):
            assert "\n" not in para, cmd.name
    r = run("frf", "--help")
    assert "<bool>" not in r.stdout and "--json" in r.stdout
    assert r.stdout.splitlines()[0].strip().startswith("Usage:")
    assert "<bool>" not in run("--help").stdout


def test_output_starts_with_content(tmp_path) -> None:  # type: ignore[no-untyped-def]
    proc = pendula("frf", str(EXAMPLES / "crane.toml"), "--points", "50", cwd=tmp_path)
    assert proc.returncode == 0 and proc.stdout.splitlines()[0].strip()
    assert all(len(line) for line in proc.stdout.splitlines())  # no hard wrapping at 80


@pytest.mark.parametrize("command", ["experiment", "reproduce"])
def test_measured_format_in_help(command: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """The help's format description is the one the reader accepts: write a file of each
    documented kind and read it back."""
    from pendula.cli.paper_cmds import MEASURED_FORMAT
    from pendula.paper.experiment import load_measured_frf

    text = " ".join(run(command, "--help").stdout.replace("│", " ").split())
    assert "frequency_hz, real, imag" in text and "frequency_hz, magnitude_db" in text
    assert "Measured FRF CSV" in MEASURED_FORMAT
    f = np.array([1.0, 2.0, 3.0])
    h = np.array([0.5, 0.1, 2.0])
    files = {
        "lin.csv": "frequency_hz,magnitude\n"
        + "".join(f"{a},{b}\n" for a, b in zip(f, h, strict=True)),
        "db.csv": "frequency_hz,magnitude_db\n"
        + "".join(f"{a},{20 * np.log10(b)}\n" for a, b in zip(f, h, strict=True)),
        "cplx.csv": "".join(f"{a},{b},0\n" for a, b in zip(f, h, strict=True)),
    }
    for name, body in files.items():
        p = tmp_path / name
        p.write_text(body)
        np.testing.assert_allclose(load_measured_frf(p).db, 20 * np.log10(h), err_msg=name)
