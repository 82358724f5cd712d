"""``pendula tolerance``: the numbers equal the API's, the files follow the output policy, bad
options give one line and exit code 2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from pendula import load_chain, tolerance_analysis
from pendula.cli.app import _register, app
from pendula.cli.tolerance_cmd import parse_band, parse_fraction

_register()
runner = CliRunner()
CRANE = Path(__file__).resolve().parents[1] / "examples" / "crane.toml"


def run(*args: str):  # type: ignore[no-untyped-def]
    return runner.invoke(app, list(args))


def test_json_equals_the_api(tmp_path: Path) -> None:
    png = tmp_path / "t.png"
    r = run("tolerance", str(CRANE), "--mass-tol", "2%", "--length-tol", "0.01", "--band",
            "12:19", "--unit", "hz", "--samples", "300", "--seed", "5", "--threshold-db", "-80.5",
            "--png", str(png), "--json")  # fmt: skip
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    api = tolerance_analysis(load_chain(CRANE), 0.02, 0.01, samples=300, band=(12, 19),
                             unit="hz", seed=5, threshold_db=-80.5)  # fmt: skip
    assert data["yield"] == api.yield_fraction and 0 < data["yield"] < 1
    assert data["percentiles"]["worst_db"]["50"] == pytest.approx(api.percentiles()["worst_db"][50])
    assert data["percentiles"]["gap1_lower"]["5"] == pytest.approx(
        api.percentiles()["gap1_lower"][5]
    )
    assert png.stat().st_size > 1000 and data["png"] == str(png)


def test_text_output_and_default_figure(tmp_path: Path) -> None:
    import os

    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        args = ["tolerance", str(CRANE), "--mass-tol", "1%", "--band", "12:19", "--samples", "50"]
        r = run(*args, "--threshold-db", "-60")
        assert r.exit_code == 0, r.output
        assert "yield at -60 dB: 1.0000" in r.stdout and "worst_db" in r.stdout
        assert (tmp_path / "tolerance.png").exists()
        again = run(*args)
        assert again.exit_code == 2 and "--force" in again.output
        assert run(*args, "--force").exit_code == 0
    finally:
        os.chdir(cwd)


@pytest.mark.parametrize(
    ("extra", "word"),
    [
        (["--mass-tol", "2x"], "--mass-tol"),
        (["--mass-tol", "-1%"], "--mass-tol"),
        (["--length-tol", "nan"], "--length-tol"),
        (["--band", "8:3"], "--band"),
        (["--band", "3"], "--band"),
        (["--samples", "0"], "--samples"),
        (["--threshold-db", "inf"], "--threshold-db"),
        (["--distribution", "cauchy"], "distribution"),
        (["--mass-tol", "100%"], "mass_tol"),
        (["--png", "t.txt"], "--png"),
    ],
)
def test_bad_options(extra: list[str], word: str, tmp_path: Path) -> None:
    args = ["tolerance", str(CRANE), "--band", "12:19", "--samples", "5", "--json"]
    if "--band" in extra:
        args = args[:2] + args[4:]
    r = run(*args, *extra)
    assert r.exit_code == 2, r.output
    lines = [x for x in r.output.splitlines() if x.strip()]
    assert len(lines) == 1 and word in lines[0]


def test_missing_band() -> None:
    r = run("tolerance", str(CRANE), "--mass-tol", "1%", "--json")
    assert r.exit_code == 2 and "--band" in r.output


def test_parsers() -> None:
    assert parse_fraction("x", "2.5%") == 0.025
    assert parse_band("0.5:1e1") == (0.5, 10.0)
