"""The experiment re-examined with rigid-body links (paper.experiment_rigid), and rigid
chain files through the command line."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pendula import Chain, ParameterError
from pendula.lattice.rigid import diatomic_edges, rigid_cell
from pendula.paper.experiment import ExperimentModel
from pendula.paper.experiment_rigid import RigidHardware, bob_inertia, rigid_gaps_hz, rigid_study

SRC = str(Path(__file__).resolve().parents[1] / "src")


def test_hardware_chain_states_its_values() -> None:
    model = ExperimentModel()
    hw = RigidHardware(link_fraction=0.1, bobs="sphere", reading="linkage")
    c = hw.chain(model)
    base = model.chain()
    r = 0.1 * model.mass
    assert np.allclose(c.masses + r, base.masses, rtol=1e-15)  # whole linkages kept
    assert c.payload == base.payload and np.array_equal(c.lengths, base.lengths)
    ell = model.length
    assert np.allclose(c.link_inertias, r * ((1.25 * ell) ** 2 + (0.4 * ell) ** 2) / 12)
    # a steel sphere: m = 7850 * 4/3 pi a^3
    a = (3 * c.masses[0] / (4 * np.pi * 7850.0)) ** (1 / 3)
    assert c.bob_inertias[0] == pytest.approx(0.4 * c.masses[0] * a * a, rel=1e-14)
    assert c.bob_inertias[-1] > c.bob_inertias[-3]  # the payload's own inertia
    lumped = RigidHardware(link_fraction=0.1, reading="lumped").chain(model)
    assert np.array_equal(lumped.masses, base.masses)
    with pytest.raises(ParameterError, match="link_fraction"):
        RigidHardware(link_fraction=0.3).chain(model)
    with pytest.raises(ParameterError, match="bobs"):
        bob_inertia(0.1, "cube")


def test_point_hardware_is_the_point_mass_model() -> None:
    model = ExperimentModel()
    c = RigidHardware(link_fraction=0.0, bobs="point", payload_inertia=False).chain(model)
    assert not c.is_rigid
    s = rigid_study(model, fractions=[0.0], variants=(("linkage", "point"),))
    ref = model.gaps_hz()
    assert np.allclose(s[("linkage", "point")]["lattice"][0], ref["lattice"], rtol=1e-12)
    assert np.allclose(s[("linkage", "point")]["finite_chain"][0], ref["finite_chain"], rtol=1e-9)


def test_lattice_edges_follow_the_closed_forms() -> None:
    """The lattice edges of the study are the diatomic closed forms of its cell; with
    whole-linkage masses, plates raise both edges (their -r c (1 - c) inertance) and steel
    bobs lower them (their rotary inertia)."""
    c = RigidHardware().chain()
    lo, hi, _ = diatomic_edges(rigid_cell(c))
    g = rigid_gaps_hz(c)["lattice"]
    assert np.allclose(g, (lo / (2 * np.pi), hi / (2 * np.pi)), rtol=1e-12)
    ref = ExperimentModel().gaps_hz()["lattice"]
    plates = rigid_gaps_hz(RigidHardware(bobs="point", payload_inertia=False).chain())
    spheres = rigid_gaps_hz(RigidHardware(link_fraction=0.0).chain())
    assert plates["lattice"][0] > ref[0] and plates["lattice"][1] > ref[1]
    assert spheres["lattice"][0] < ref[0] and spheres["lattice"][1] < ref[1]


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=SRC)
    return subprocess.run(
        [sys.executable, "-m", "pendula", *args], capture_output=True, text=True, cwd=cwd,
        env=env, timeout=300,
    )  # fmt: skip


def test_cli_reads_rigid_chain_files(tmp_path) -> None:  # type: ignore[no-untyped-def]
    c = Chain.periodic(9, [1.0, 0.25], 0.5, payload=100.0, link_masses=0.02, bob_inertias=1e-4)
    path = c.save(tmp_path / "rigid.toml")
    proc = _cli("modes", str(path), "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert np.allclose([m["omega"] for m in data["modes"]], c.modes().omega, rtol=1e-15)
    assert data["chain"]["link_masses"] == 0.02
    proc = _cli("bands", str(path), "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    gaps = json.loads(proc.stdout)["lattice_gaps"]
    assert np.allclose([gaps[0]["low_rad_s"], gaps[0]["high_rad_s"]], c.band_gaps()[0])
    proc = _cli("simulate", str(path), cwd=tmp_path)
    assert proc.returncode != 0 and "link_masses" in proc.stderr


def test_the_reports_conclusion_holds() -> None:
    """fig5r states that no variant raises the lower edge as far as the measurement: check
    it on the study the report is made of."""
    from pendula.paper.experiment_rigid import MEASURED_SHIFT, rigid_panel, shifts_summary

    sh = shifts_summary(rigid_study())
    assert max(sh["lattice low"][1], sh["finite_chain low"][1]) < MEASURED_SHIFT[0] / 2
    panel = rigid_panel()
    assert "do not bring the model's gap" in panel.text and len(panel.rows) == 5
    assert all(r.kind == "note" for r in panel.rows)  # predictions, none judged or fitted
