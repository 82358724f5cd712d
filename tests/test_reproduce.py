"""The main job: ``pendula reproduce --quick`` regenerates every figure and the report, and
every computed value is within its tolerance of the paper's."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from pendula.paper.experiment import ExperimentModel, load_measured_frf
from pendula.paper.figures_experiment import experiment_panel
from pendula.paper.reproduce import FIGURES


def test_reproduce_quick(tmp_path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "repro"
    proc = subprocess.run(
        [sys.executable, "-m", "pendula", "reproduce", "--quick", "--out", str(out), "--json"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    summary = json.loads(proc.stdout)
    for name in FIGURES:
        assert (out / f"{name}.nc").exists(), name
        if name != "table1":
            assert (out / f"{name}.png").stat().st_size > 10_000, name
            assert (out / f"{name}.pdf").exists(), name
    md = (out / "report.md").read_text()
    html = (out / "report.html").read_text()
    rows = summary["rows"]
    assert len(rows) >= 30
    figures_with_rows = {r["figure"] for r in rows}
    assert figures_with_rows == set(FIGURES)
    for r in rows:
        assert r["statement"] in md and "<table>" in html
        assert r["ok"] in (True, None), r  # every judged statement within its tolerance
    assert summary["agree"] == summary["judged"]


def test_measured_overlay(tmp_path) -> None:  # type: ignore[no-untyped-def]
    model = ExperimentModel()
    f = np.linspace(1, 40, 50)
    h = model.frf(f).response[:, 0]
    csv = tmp_path / "measured.csv"
    np.savetxt(csv, np.c_[f, h.real, h.imag], delimiter=",", header="f_hz,re,im", comments="")
    meas = load_measured_frf(csv)
    np.testing.assert_allclose(meas.db, 20 * np.log10(np.abs(h)))
    panel = experiment_panel("fig5c", model, meas)
    labels = [line.get_label() for line in panel.figure.axes[0].lines]
    assert "measured" in labels
    csv2 = tmp_path / "db.csv"
    np.savetxt(
        csv2, np.c_[f, 20 * np.log10(np.abs(h))], delimiter=",", header="f_hz,db", comments=""
    )
    np.testing.assert_allclose(load_measured_frf(csv2).db, meas.db)


def test_experiment_gap_scales_with_length() -> None:
    a = ExperimentModel(length=0.05).gaps_hz()["finite_chain"]
    b = ExperimentModel(length=0.2).gaps_hz()["finite_chain"]
    np.testing.assert_allclose(np.array(a) / np.array(b), 2.0, rtol=1e-9)  # f ~ 1/sqrt(l)
    c = ExperimentModel(length=0.05, mass=1.0).gaps_hz()["finite_chain"]
    np.testing.assert_allclose(c, a, rtol=1e-9)  # independent of the masses
