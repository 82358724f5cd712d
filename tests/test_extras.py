"""A feature used without its extra says, in one line, which extra to install: from the API
as an ImportError, from the command line as ``pendula: error: ...`` with exit code 2, before
anything is written."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

import pendula
from pendula.cli.app import _register, app
from pendula.core.extras import EXTRAS, MissingExtraError, require_extra

_register()

SWEEP = """name = "tiny"
[base]
ratios = { n = 4, mu = 0.25, rho = 1000.0 }
[vary]
mu = { start = 0.2, stop = 0.5, num = 2 }
[metrics]
names = ["lowest_mode"]
"""


def _hide(monkeypatch: pytest.MonkeyPatch, extra: str) -> None:
    """Make the extra's modules unimportable (a None entry in sys.modules blocks import)."""
    for m in EXTRAS[extra]:
        monkeypatch.setitem(sys.modules, m, None)


def test_require_extra_passes_when_installed() -> None:
    require_extra("sweep", "pendula sweep", ("numpy", "scipy"))


@pytest.mark.parametrize("extra", sorted(EXTRAS))
def test_a_missing_extra_is_named(monkeypatch: pytest.MonkeyPatch, extra: str) -> None:
    _hide(monkeypatch, extra)
    with pytest.raises(ImportError) as exc:
        require_extra(extra, f"pendula {extra}")
    assert isinstance(exc.value, MissingExtraError)
    assert str(exc.value) == (
        f'pendula {extra} needs the {extra} extra: pip install "pendula[{extra}]"'
    )


def test_the_api_names_the_sweep_extra(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    _hide(monkeypatch, "sweep")
    spec = tmp_path / "s.toml"
    spec.write_text(SWEEP)
    with pytest.raises(ImportError, match=r'needs the sweep extra: pip install "pendula\[sweep\]"'):
        pendula.run_sweep(pendula.load_sweep(spec), tmp_path / "out.zarr", log=None)
    assert not (tmp_path / "out.zarr").exists()
    with pytest.raises(ImportError, match="sweep extra"):
        pendula.open_sweep(tmp_path / "out.zarr")


def test_the_api_names_the_control_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    _hide(monkeypatch, "control")
    with pytest.raises(ImportError, match=r'pip install "pendula\[control\]"'):
        pendula.to_control(pendula.Chain.from_ratios(3, mu=0.5, rho=10.0))


def test_the_cli_names_the_sweep_extra(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    _hide(monkeypatch, "sweep")
    spec = tmp_path / "s.toml"
    spec.write_text(SWEEP)
    out = tmp_path / "out.zarr"
    res = CliRunner().invoke(app, ["sweep", "run", str(spec), "--out", str(out)])
    assert res.exit_code == 2
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert lines == [
        'pendula: error: pendula sweep needs the sweep extra: pip install "pendula[sweep]"'
    ]
    assert not out.exists()


def test_the_cli_names_the_explore_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    _hide(monkeypatch, "explore")
    res = CliRunner().invoke(app, ["explore", "--no-browser"])
    assert res.exit_code == 2
    assert res.stderr.strip() == (
        'pendula: error: pendula explore needs the explore extra: pip install "pendula[explore]"'
    )
