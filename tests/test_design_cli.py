"""``pendula design SPEC.toml``: the chain file, the figure, the data and the report; the
output policy (--force, inputs never replaced); infeasible specs exit 2 with one line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pendula
from pendula import DesignSpec, load_chain
from pendula.cli.design_cmd import DESIGN_FILES

SPEC = """
name = "small crane"
band = [3.0, 8.0]
payload = 20.0
links = [3, 3]
mass_bounds = [0.3, 10.0]
length_bounds = [0.05, 1.0]
total_length = 1.5
total_mass = 40.0

[damping]
joints = 0.03
drag = 5e-4
payload_drag = 0.012
"""


def _run(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pendula", "design", *args],
        capture_output=True, text=True, cwd=cwd,
    )  # fmt: skip


def test_design_command_writes_the_design_and_report(tmp_path: Path) -> None:
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC)
    proc = _run(
        str(spec), "--out", "out", "--seed", "1", "--mass-tol", "3%", "--samples", "200",
        cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "out"
    for name in DESIGN_FILES:
        assert (out / name).stat().st_size > 0, name
    chain = load_chain(out / "design.toml")
    s = DesignSpec.from_file(spec)
    assert chain.n == 3 and chain.payload == 20.0
    assert chain.total_length <= s.total_length * (1 + 1e-9)
    assert np.all(chain.masses >= 0.3 * (1 - 1e-9))
    report = (out / "report.md").read_text()
    for text in ("single pendulum", "uniform", "binding constraints", "| link | mass (kg)"):
        assert text in report
    # the tolerance section: 3 % on the masses (the option), 1 % on the lengths (default)
    assert "3 % on every mass, 1 % on every length (uniform, 200 chains" in report
    tol = pendula.tolerance_analysis(
        chain, 0.03, 0.01, samples=200, band=s.band, unit=s.unit, seed=1,
        damping=s.damping_for(chain.n),
    )  # fmt: skip
    med = tol.percentiles((50.0,))["worst_db"][50.0]
    assert f"| {med:.2f} |" in report
    assert "<img src='frf.png'" in (out / "report.html").read_text()
    assert "wrote" in proc.stdout
    # a second run refuses to replace the outputs unless --force
    again = _run(str(spec), "--out", "out", cwd=tmp_path)
    assert again.returncode == 2 and "--force" in again.stderr
    assert _run(str(spec), "--out", "out", "--force", cwd=tmp_path).returncode == 0


def test_infeasible_spec_exits_2_with_the_nearest_band(tmp_path: Path) -> None:
    spec = tmp_path / "spec.toml"
    text = SPEC.replace("links = [3, 3]", "links = [2, 2]")
    text = text.replace("mass_bounds = [0.3, 10.0]", "mass_bounds = [1.0, 1.01]")
    text = text.replace("length_bounds = [0.05, 1.0]", "length_bounds = [0.5, 0.505]")
    text = text.replace("band = [3.0, 8.0]", "band = [0.3, 3.0]")
    spec.write_text(text)
    proc = _run(str(spec), "--out", "out", cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "nearest achievable band" in lines[0]


@pytest.mark.parametrize(
    ("option", "value"),
    [("--length-tol", "150%"), ("--mass-tol", "1"), ("--samples", "0"), ("--mass-tol", "x")],
)
def test_bad_report_tolerances_are_refused_before_the_design(
    option: str, value: str, tmp_path: Path
) -> None:
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC)
    proc = _run(str(spec), "--out", "out", option, value, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.startswith(f"pendula: error: {option} must be"), proc.stderr
    assert not (tmp_path / "out").exists()  # nothing designed, nothing written


def test_a_chain_no_better_than_a_single_pendulum_is_said_in_the_first_line(
    tmp_path: Path,
) -> None:
    """One link of the full hook height is the single pendulum itself: the command's first
    line of output and the report's summary say that no chain beats it."""
    spec = tmp_path / "spec.toml"
    text = SPEC.replace("links = [3, 3]", "links = [1, 1]")
    text = text.replace("length_bounds = [0.05, 1.0]", "length_bounds = [0.05, 1.5]")
    spec.write_text(text)
    proc = _run(str(spec), "--out", "out", "--samples", "50", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[0].startswith("NO BETTER THAN A SINGLE PENDULUM")
    assert "NO BETTER THAN A SINGLE PENDULUM" in (tmp_path / "out" / "report.md").read_text()
