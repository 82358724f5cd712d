"""The table of bad inputs of the command line: exit code 2, one line on stderr naming the
option (or the file and key), no traceback, and no file written or changed; the output
policy and atomic files.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from pendula.cli.app import _register, app
from pendula.core.atomic import atomic_path, stale_parts, write_text_atomic, write_with

_register()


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
