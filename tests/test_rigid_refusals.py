"""Parts that model point masses only refuse a rigid-body chain with one clear line, on the
command line too, instead of analysing its point-mass twin."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from pendula import Chain, ParameterError
from pendula.explore.state import Settings


@pytest.fixture()
def rigid_file(tmp_path: Path) -> Path:
    c = Chain.uniform(4, mass=0.2, length=0.3, payload=1.0).with_(link_masses=0.05)
    return c.save(tmp_path / "rigid.toml")


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "pendula", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=120)  # fmt: skip


def test_the_explorer_refuses_a_rigid_chain(rigid_file: Path) -> None:
    from pendula import load_chain

    s = Settings(source="file", file_chain=load_chain(rigid_file))
    with pytest.raises(ParameterError, match="^chain file must be a point-mass chain"):
        s.chain()
    proc = _cli("explore", str(rigid_file), "--no-browser", cwd=rigid_file.parent)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "rigid-body links" in proc.stderr


def test_a_linear_simulation_names_the_nonlinear_option(rigid_file: Path) -> None:
    proc = _cli("simulate", str(rigid_file), "--t-end", "1", cwd=rigid_file.parent)
    assert proc.returncode == 2 and "--nonlinear" in proc.stderr
    ok = _cli("simulate", str(rigid_file), "--nonlinear", "--t-end", "1", "--data", "r.nc",
              cwd=rigid_file.parent)  # fmt: skip
    assert ok.returncode == 0, ok.stderr
    assert "RigidSimulation" in ok.stdout
