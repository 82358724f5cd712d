"""The command line as a user runs it: outputs, files and one-line errors (exit code 2)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from pendula.cli.app import _register, app

_register()
runner = CliRunner()
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(*args: str):  # type: ignore[no-untyped-def]
    return runner.invoke(app, list(args))


def test_version() -> None:
    r = run("--version")
    assert r.exit_code == 0 and r.stdout.startswith("pendula ")


def test_modes_json() -> None:
    r = run("modes", str(EXAMPLES / "case2.toml"), "--json")
    assert r.exit_code == 0
    data = json.loads(r.stdout)
    om = [m["Omega"] for m in data["modes"]]
    assert om[7] == pytest.approx(1.409, abs=6e-4) and om[8] == pytest.approx(2.838, abs=6e-4)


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
        (["frf", "EX", "--output", "99"], "masses must be"),
        (["frf", "EX", "--from", "5", "--to", "1"], "--from/--to"),
        (["simulate", "EX", "--excitation", "kick"], "--excitation must be"),
        (["reproduce", "--only", "fig9"], "--only must be"),
        (["experiment", "--measured", "missing.csv"], "measured must be"),
    ],
)
def test_errors_are_one_line_with_exit_code_2(args: list[str], message: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    args = [str(EXAMPLES / "crane.toml") if a == "EX" else a for a in args]
    proc = subprocess.run(
        [sys.executable, "-m", "pendula", *args], capture_output=True, text=True, cwd=tmp_path
    )
    assert proc.returncode == 2, proc.stderr
    err = proc.stderr.strip().splitlines()
    assert len(err) == 1 and message in err[0] and "Traceback" not in proc.stderr


def test_bad_chain_file_is_one_line(tmp_path) -> None:  # type: ignore[no-untyped-def]
    p = tmp_path / "bad.toml"
    p.write_text("[ratios]\nn = 3\nmuu = 2\n")
    proc = subprocess.run(
        [sys.executable, "-m", "pendula", "modes", str(p)], capture_output=True, text=True
    )
    assert proc.returncode == 2 and "unknown key 'ratios.muu'" in proc.stderr
