"""The main job: ``pendula reproduce --quick`` regenerates every figure and the report, and
every computed value is within its tolerance of the paper's."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

from pendula.paper.experiment import ExperimentModel, load_measured_frf
from pendula.paper.figures_experiment import experiment_panel
from pendula.paper.reproduce import FIGURES, QUICK
from pendula.report.writer import Row, counts, headline

SRC = str(Path(__file__).resolve().parents[1] / "src")


def test_reproduce_quick(tmp_path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "repro"
    env = dict(os.environ)
    env["PYTHONPATH"] = SRC + os.pathsep + env.get("PYTHONPATH", "")
    proc = subprocess.run(
        [sys.executable, "-m", "pendula", "reproduce", "--quick", "--out", str(out), "--json"],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    summary = json.loads(proc.stdout)
    for name in FIGURES:
        assert (out / f"{name}.nc").exists(), name
        if name != "table1":
            assert (out / f"{name}.png").stat().st_size > 10_000, name
            assert not (out / f"{name}.pdf").exists(), name  # --quick: PNGs only
    md = (out / "report.md").read_text()
    html = (out / "report.html").read_text()
    rows = summary["rows"]
    assert len(rows) >= 30
    figures_with_rows = {r["figure"] for r in rows}
    assert figures_with_rows == set(FIGURES)
    for r in rows:
        assert r["statement"].replace("|", "\\|") in md and "<table>" in html
        assert r["ok"] in (True, None), r  # every judged statement within its tolerance
    assert summary["agree"] == summary["judged"] and summary["differ"] == 0
    # the experiment's link length is fitted to the 13.1 Hz edge: those rows are not counted
    fitted = [r for r in rows if r["status"] == "fitted"]
    assert {r["figure"] for r in fitted} == {"fig5c"} and summary["fitted"] == len(fitted) == 2
    assert summary["judged"] == sum(r["ok"] is not None for r in rows) - len(fitted)
    assert summary["headline"] in md and summary["headline"].startswith(
        f"{summary['agree']} of {summary['judged']} independent statements agree"
    )
    assert f"{QUICK['frf_points']} instead of" in md  # the report says the run was quick
    # every table row has exactly six cells: any '|' inside a cell is escaped
    table = [line for line in md.splitlines() if re.match(r"\| (fig\d\w|table1) \|", line)]
    assert len(table) == len(rows)
    for line in table:
        assert len(re.findall(r"(?<!\\)\|", line)) == 7, line
    # the paper column holds the paper's words where the criterion is pendula's own
    fig3d = [r for r in rows if r["figure"] == "fig3d"]
    assert {r["paper"] for r in fig3d} == {"nearly zero", "the wave reaches the payload"}
    assert {r["criterion"] for r in fig3d} == {"<= 0.01", ">= 0.1"}


def test_rows_fitted_and_headline() -> None:
    rows = [
        Row("a", "x", 1.0, 1.001, "abs", tolerance=0.01),
        Row("a", "y", 13.1, 13.1, "abs", tolerance=0.05, fitted=True),
        Row("a", "z", "nearly zero", 0.5, "max", reference=0.01),
        Row("a", "n", "-", 2.0, "note"),
        Row("a", "c", "k1 k2 < 0", -3.0, "check", holds=True, criterion="< 0"),
    ]
    assert [r.status for r in rows] == ["agrees", "fitted", "DIFFERS", "note", "agrees"]
    assert counts(rows) == {"agree": 2, "judged": 3, "fitted": 1, "differ": 1, "notes": 1}
    assert headline(rows).startswith("2 of 3 independent statements agree; 1 more agree")
    assert rows[2].criterion == "<= 0.01" and rows[0].criterion == "|pendula - 1| <= 0.01"
    assert headline([rows[3]]) == "1 values reported (none judged)."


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
