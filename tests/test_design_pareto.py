"""The isolation-budget front: every point a verified design within its own budget, the
front never rising with the budget, each point no worse than a brute-force periodic grid at
the same budget, infeasible budgets said plainly; the command's files."""

from __future__ import annotations

import itertools
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from _design_checks import fine_worst
from pendula import Chain, DesignSpec, ParameterError
from pendula.cli.pareto_cmd import PARETO_FILES
from pendula.design.pareto import ParetoFront, pareto_front

SPEC = dict(
    band=(3.0, 8.0), payload=20.0, links=(3, 4), mass_bounds=(0.3, 10.0),
    length_bounds=(0.05, 1.0), total_length=2.0, total_mass=40.0,
    damping={"joints": 0.03, "drag": 5e-4, "payload_drag": 0.012},
)  # fmt: skip
BUDGETS = [20.5, 26.0, 32.0, 40.0]  # 20.5 kg: below the lightest chain allowed (20.9 kg)


@pytest.fixture(scope="module")
def front() -> ParetoFront:
    return pareto_front(DesignSpec(**SPEC), over="total_mass", values=BUDGETS, starts=2)


def _fine_worst(spec: DesignSpec, chain: Chain) -> float:
    return fine_worst(spec, chain, 6001)[0]


def _brute_force(spec: DesignSpec, budget: float) -> float:
    """Best worst level of two-valued periodic chains within the budget (exact FRF)."""
    best = np.inf
    values = np.geomspace(*spec.mass_bounds, 6)
    for n in range(spec.links[0], spec.links[1] + 1):
        for a, b in itertools.product(values, values):
            m = np.where(np.arange(n) % 2 == 0, a, b)
            if m.sum() + spec.payload > budget:
                continue
            for kappa in (0.2, 1.0, 5.0):
                ell = np.where(np.arange(n) % 2 == 0, 1.0, kappa)
                ell = ell * spec.total_length / ell.sum()
                if ell.min() < spec.length_bounds[0] or ell.max() > spec.length_bounds[1]:
                    continue
                c = Chain(m, ell, payload=spec.payload)
                if c.sturm_count(8.0, unit="hz") != c.sturm_count(3.0, unit="hz"):
                    continue
                best = min(best, _fine_worst(spec, c))
    return best


def test_every_point_is_a_verified_design_within_its_budget(front: ParetoFront) -> None:
    spec = front.spec
    assert front.values.tolist() == BUDGETS
    assert front.designs[0] is None and np.isnan(front.worst_db[0])
    assert front.reasons[0].startswith("total_mass must be >= payload + n_min")
    for i in range(1, len(BUDGETS)):
        d = front.designs[i]
        assert d is not None and front.reasons[i] == ""
        assert d.chain.total_mass <= BUDGETS[i] * (1 + 1e-9)
        assert front.used[i] == pytest.approx(d.chain.total_mass, rel=1e-15)
        assert abs(_fine_worst(spec, d.chain) - front.worst_db[i]) < 0.1
        # the single pendulum of the design's own length and mass, independently
        single = Chain([d.chain.masses.sum()], [d.chain.total_length], payload=spec.payload)
        assert abs(_fine_worst(spec, single) - front.single_db[i]) < 0.1
        assert front.over_single_db[i] == pytest.approx(d.over_single_db, abs=1e-12)
        # each point flagged by its own single pendulum
        assert front.beats_single[i] == (front.worst_db[i] < front.single_db[i])
        assert ("no better than its single pendulum" in front.table()[i + 2]) != bool(
            front.beats_single[i]
        )
    assert not front.beats_single[0]  # the infeasible budget


def test_the_front_never_rises_and_beats_a_brute_force_grid(front: ParetoFront) -> None:
    ok = np.isfinite(front.worst_db)
    assert np.all(np.diff(front.worst_db[ok]) <= 1e-9)
    assert not front.dominated.any()
    for i in np.flatnonzero(ok):
        assert front.worst_db[i] <= _brute_force(front.spec, BUDGETS[i]) + 0.1


def test_data_plot_and_bad_budget(front: ParetoFront) -> None:
    ds = front.to_xarray()
    assert ds["worst_db"].dims == ("total_mass",) and ds["total_mass"].attrs["units"] == "kg"
    np.testing.assert_array_equal(ds["worst_db"].values, front.worst_db)
    fig = front.plot()
    assert len(fig.axes) == 1
    # the points that do not beat their single pendulum are marked, and only those
    ok = np.isfinite(front.worst_db)
    flagged = ok & ~front.beats_single
    marks = [ln for ln in fig.axes[0].lines if ln.get_label().startswith("no better")]
    assert len(marks) == int(np.any(flagged))
    if marks:
        np.testing.assert_array_equal(marks[0].get_xdata(), front.values[flagged])


def test_a_point_no_better_than_its_single_pendulum_is_marked(front: ParetoFront) -> None:
    from dataclasses import replace

    flags = np.isfinite(front.worst_db).copy()
    flags[np.flatnonzero(flags)[0]] = False  # as if the first feasible point did not beat it
    fig = replace(front, beats_single=flags).plot()
    marks = [ln for ln in fig.axes[0].lines if ln.get_label().startswith("no better")]
    assert len(marks) == 1
    expected = front.values[np.isfinite(front.worst_db) & ~flags]
    np.testing.assert_array_equal(marks[0].get_xdata(), expected)
    assert "infeasible" in front.table()[2]
    with pytest.raises(ParameterError, match="^over "):
        pareto_front(DesignSpec(**SPEC), over="height")


def test_pareto_command(tmp_path: Path) -> None:
    spec = tmp_path / "spec.toml"
    spec.write_text(
        "band = [3.0, 8.0]\npayload = 20.0\nlinks = [3, 3]\nmass_bounds = [0.3, 10.0]\n"
        "length_bounds = [0.05, 1.0]\ntotal_length = 2.0\ntotal_mass = 40.0\n"
    )
    run = [sys.executable, "-m", "pendula", "pareto", str(spec), "--over", "total_length",
           "--points", "2", "--out", "out"]  # fmt: skip
    proc = subprocess.run(run, capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    for name in PARETO_FILES:
        assert (tmp_path / "out" / name).stat().st_size > 0
    assert "| total_length (m) |" in (tmp_path / "out" / "report.md").read_text()
    from _figure_checks import report_images

    assert report_images(tmp_path / "out") == ["pareto.png", "pareto.png"]  # md, html
    bad = subprocess.run(run[:5] + ["--over", "height", "--out", "o2"], capture_output=True,
                         text=True, cwd=tmp_path)  # fmt: skip
    assert bad.returncode == 2 and bad.stderr.startswith("pendula: error: --over must be")
