"""DesignSpec: construction, spec files (strict), and one-line errors naming the field."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import pendula
from pendula import DesignSpec, ParameterError
from pendula.design.spec import SpecFileError

GOOD = """
name = "crane"
band = [3.0, 8.0]
unit = "hz"
payload = 50.0
links = [4, 8]
mass_bounds = [0.2, 10.0]
length_bounds = [0.05, 0.6]
total_length = 2.0
total_mass = 80.0
form = "graded"

[damping]
joints = 0.03
drag = 5e-4
payload_drag = 0.012
"""

BASE = dict(
    band=(3.0, 8.0), payload=50.0, links=(4, 8), mass_bounds=(0.2, 10.0),
    length_bounds=(0.05, 0.6), total_length=2.0, total_mass=80.0,
)  # fmt: skip


def test_spec_file_reads_every_key(tmp_path: Path) -> None:
    p = tmp_path / "s.toml"
    p.write_text(GOOD)
    s = DesignSpec.from_file(p)
    assert s.band == (3.0, 8.0) and s.links == (4, 8) and s.payload_drag == 0.012
    d = s.damping_for(5)
    assert d.drag_coefficients(5).tolist() == [5e-4] * 4 + [5e-4 + 0.012]
    assert float(d.joint_values[0]) == 0.03
    assert DesignSpec.from_dict(s.to_dict() | {"name": "crane"}) == s


def test_robust_table_requirement_and_objective_from_a_file(tmp_path: Path) -> None:
    p = tmp_path / "s.toml"
    p.write_text("required_db = -40.0\nobjective = 'margin'\n" + GOOD)
    s = DesignSpec.from_file(p)
    assert s.required_db == -40.0 and s.objective == "margin" and s.robust is None
    assert DesignSpec.from_dict(s.to_dict() | {"name": "crane"}) == s
    p.write_text(
        GOOD + "\n[robust]\nmass_tol = 0.02\nlength_tol = 0.01\npercentile = 95\n"
        "samples = 32\nseed = 3\n"
    )
    r = DesignSpec.from_file(p).robust
    assert r == pendula.Robustness(0.02, 0.01, percentile=95.0, samples=32, seed=3)
    t = DesignSpec.from_file(p)
    assert DesignSpec.from_dict(t.to_dict() | {"name": "crane"}) == t


def test_margin_widens_the_band(tmp_path: Path) -> None:
    p = tmp_path / "s.toml"
    p.write_text("margin = 0.1\n" + GOOD)
    s = DesignSpec.from_file(p)
    assert s.margin == 0.1
    lo, hi = s.guard_band
    assert lo * 1.1 == pytest.approx(3.0, rel=1e-15) and hi == pytest.approx(8.8, rel=1e-15)
    glo, ghi = s.guard_rad_s
    assert glo == pytest.approx(2 * 3.141592653589793 * 3.0 / 1.1, rel=1e-14)
    assert ghi == pytest.approx(2 * 3.141592653589793 * 8.8, rel=1e-14)
    assert DesignSpec.from_dict(s.to_dict() | {"name": "crane"}) == s
    assert DesignSpec(**BASE).margin == 0.0 and DesignSpec(**BASE).guard_band == (3.0, 8.0)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"band": (8.0, 3.0)}, "band"),
        ({"band": (0.0, 3.0)}, "band[0]"),
        ({"mass_bounds": (-1.0, 2.0)}, "mass_bounds[0]"),
        ({"length_bounds": (0.1, -0.6)}, "length_bounds[1]"),
        ({"mass_bounds": (3.0, 2.0)}, "mass_bounds"),
        ({"total_length": 0.1}, "total_length"),
        ({"total_mass": 50.5}, "total_mass"),
        ({"links": (5, 3)}, "links"),
        ({"links": (0, 3)}, "links[0]"),
        ({"form": "random"}, "form"),
        ({"form": "periodic", "cell": 5}, "cell"),
        ({"output": "angle"}, "output"),
        ({"mass": 9}, "mass"),
        ({"unit": "Omega"}, "omega0"),
        ({"unit": "furlong"}, "unit"),
        ({"catalogue": [20.0, 30.0]}, "catalogue"),
        ({"length_catalogue": [2.0, 3.0]}, "length_catalogue"),
        ({"length_catalogue": [0.0, 0.5]}, "length_catalogue[0]"),
        ({"damping": {"zeta": 0.02}}, "damping"),
        ({"damping": {"joints": [0.1, 0.2]}}, "damping"),
        ({"payload": -1.0}, "payload"),
        ({"margin": -0.05}, "margin"),
        ({"margin": 1.5}, "margin"),
        ({"objective": "best"}, "objective"),
        ({"objective": "margin"}, "required_db"),
        ({"required_db": float("nan")}, "required_db"),
        ({"robust": {"mass_tol": 0.0, "length_tol": 0.0}}, "robust.mass_tol, robust.length_tol"),
        ({"robust": {"mass_tol": 0.02, "length_tol": 0.01, "percentile": 20}}, "robust.percentile"),
        ({"robust": "yes"}, "robust"),
        (
            {
                "robust": {"mass_tol": 0.02, "length_tol": 0.01},
                "objective": "margin",
                "required_db": -40.0,
            },
            "objective",
        ),
    ],
)
def test_bad_specs_name_the_field(change: dict, field: str) -> None:  # type: ignore[type-arg]
    with pytest.raises(ParameterError) as exc:
        DesignSpec(**(BASE | change))
    assert str(exc.value).startswith(field + " ") and "\n" not in str(exc.value)


BAD_FILES = {
    "unknown key": ("colour = 'red'\n", "unknown key 'colour'"),
    "unknown damping key": ("[damping]\nzeta = 0.1\n", "unknown key 'damping.zeta'"),
    "reversed band": ("band = [8.0, 3.0]\n", "band must be"),
    "negative bound": ("mass_bounds = [-0.2, 10.0]\n", "mass_bounds[0] must be"),
    "short total length": ("total_length = 0.1\n", "total_length must be"),
    "text number": ("payload = '50'\n", "key 'payload' must be a number"),
    "bool links": ("links = [true, 8]\n", "key 'links[0]' must be an integer"),
    "negative margin": ("margin = -0.1\n", "margin must be"),
    "text margin": ("margin = '5%'\n", "key 'margin' must be a number"),
    "unknown robust key": (
        "[robust]\nmass_tol = 0.02\nlength_tol = 0.01\nsigma = 2\n",
        "unknown key 'robust.sigma'",
    ),
    "robust without tolerances": (
        "[robust]\npercentile = 90\n",
        "key 'robust.mass_tol' is required",
    ),
    "margin without requirement": ("objective = 'margin'\n", "required_db"),
}


def _with(line: str) -> str:
    key = line.split("=")[0].strip().strip("[]")
    kept = [ln for ln in GOOD.splitlines() if not ln.startswith(key + " ")]
    if line.startswith("[robust]"):
        return "\n".join(kept) + "\n" + line
    if line.startswith("[damping]"):
        kept = kept[: kept.index("[damping]")]
    return line + "\n".join(kept) + "\n"


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_bad_spec_files(case: str, tmp_path: Path) -> None:
    line, message = BAD_FILES[case]
    p = tmp_path / "s.toml"
    p.write_text(_with(line) if not line.startswith("[") else GOOD.split("[damping]")[0] + line)
    with pytest.raises(SpecFileError) as exc:
        DesignSpec.from_file(p)
    assert message in str(exc.value) and str(p) in str(exc.value)


@pytest.mark.parametrize("case", ["unknown key", "reversed band", "short total length"])
def test_bad_spec_on_the_command_line(case: str, tmp_path: Path) -> None:
    line, message = BAD_FILES[case]
    p = tmp_path / "s.toml"
    p.write_text(_with(line))
    proc = subprocess.run(
        [sys.executable, "-m", "pendula", "design", str(p), "--out", str(tmp_path / "o")],
        capture_output=True, text=True, cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 2
    err = proc.stderr.strip().splitlines()
    assert len(err) == 1 and message in err[0]
    assert not (tmp_path / "o").exists()


def test_missing_and_folder_spec_files(tmp_path: Path) -> None:
    with pytest.raises(SpecFileError, match="not found"):
        DesignSpec.from_file(tmp_path / "nope.toml")
    with pytest.raises(SpecFileError, match="folder"):
        DesignSpec.from_file(tmp_path)
    (tmp_path / "bad.toml").write_text("band = [")
    with pytest.raises(SpecFileError, match="not valid TOML"):
        DesignSpec.from_file(tmp_path / "bad.toml")


def test_a_deeply_nested_spec_file_is_one_line(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """Spec files are read like chain files (pendula.model.io.read_table): nesting that would
    overflow the parser's stack is a clear error, not a RecursionError."""
    p = tmp_path / "deep.toml"
    p.write_text("a = " + "[" * 10_000)
    with pytest.raises(SpecFileError, match="nested too deeply"):
        DesignSpec.from_file(p)


@pytest.mark.parametrize(
    "extra",
    [
        {},
        {"name": 'a "quoted" crane', "margin": 0.1, "catalogue": [0.5, 1.0, 2.0]},
        {"length_catalogue": [0.1, 0.25, 0.5]},
        {"form": "periodic", "cell": 2, "mass": 2, "required_db": -40.0, "resolution": (1e-3, 1e-3),
         "robust": {"mass_tol": 0.02, "length_tol": 0.01}, "unit": "rad/s",
         "band": (20.0, 50.0)},
    ],
)  # fmt: skip
def test_spec_as_toml_reads_back_to_the_same_spec(extra: dict, tmp_path: Path) -> None:  # type: ignore[type-arg]
    """The report's spec section is a spec file: written and read back, the same spec."""
    base = dict(
        band=(3.0, 8.0), payload=20.0, links=(3, 5), mass_bounds=(0.3, 10.0),
        length_bounds=(0.05, 1.0), total_length=2.0, total_mass=40.0,
        damping={"joints": 0.03, "drag": 5e-4, "payload_drag": 0.012},
    )  # fmt: skip
    spec = DesignSpec(**(base | extra))
    p = tmp_path / "s.toml"
    p.write_text(spec.to_toml())
    assert DesignSpec.from_file(p) == spec
