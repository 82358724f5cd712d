"""Shapers and moves of chains: the modal residual against simulations and a static
limit, the example rigging's shaped and optimised moves, damping, payload sweeps, CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pendula import Chain, Damping
from pendula.motion import (
    Shaper,
    compare_moves,
    minimum_time_move,
    participation,
    payload_sensitivity,
    plan_moves,
    residual_sway,
)
from pendula.time.excitations import PointToPoint, Sampled

BASE = PointToPoint(2.0, 0.5, 0.5)


@pytest.fixture(scope="module")
def rigging() -> Chain:
    """The example's three-link crane rigging, 100 kg payload."""
    return Chain(masses=[10.0, 5.0, 5.0], lengths=[2.0, 1.0, 1.0], payload=100.0)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_participation_static_limit(seed: int) -> None:
    """Under a constant cart acceleration a the chain hangs straight at the angle a/g, so
    the payload's static offset is L a / g: sum_k residue_k / omega_k^2 = L / g."""
    rng = np.random.default_rng(seed)
    n = 6
    c = Chain(rng.uniform(0.5, 3, n), rng.uniform(0.2, 1.5, n), payload=rng.uniform(0, 50))
    p = participation(c)
    assert np.sum(p.residues / p.omega**2) == pytest.approx(c.total_length / c.g, rel=1e-10)
    assert p.share.sum() == pytest.approx(1.0)
    assert np.all(p.share >= 0)


def test_residual_matches_linear_simulation(rigging: Chain) -> None:
    """The modal sum after the move against Newmark's simulation, every mass."""
    moves = {
        "unshaped": BASE,
        "zv": Shaper.for_chain(rigging, "zv", excitation=BASE).apply(BASE),
    }
    for mv in moves.values():
        end = mv.duration if hasattr(mv, "duration") else 0.0
        t = np.linspace(0, end + 8, 4001)
        sim = rigging.simulate(t, mv, phase_error=1e-5)
        r = residual_sway(rigging, mv, window=8.0)
        after = t >= r.end
        simulated = np.abs(sim.offsets[after]).max(axis=0)
        scale = np.abs(sim.offsets).max()
        np.testing.assert_allclose(r.peak, simulated, atol=2e-4 * scale)


def test_default_mode_selection(rigging: Chain) -> None:
    """Mode 1 carries all but 0.1 % of a step's sway; after the trapezoid mode 2 holds a
    few percent of what is left (the trapezoid already filters mode 1)."""
    assert participation(rigging).selected().tolist() == [0]
    s = Shaper.for_chain(rigging, excitation=BASE)
    assert s.modes.size == 2
    np.testing.assert_allclose(s.modes, rigging.modes().omega[:2])


def test_example_rigging_moves(rigging: Chain) -> None:
    """Issue 16: the optimised and multi-mode shaped moves leave < 1 % of the unshaped
    move's residual payload sway (linear) and < 5 % (nonlinear)."""
    res = plan_moves(rigging, 2.0, 0.5, 0.5, shapers=("zv", "zvd"), nonlinear=True)
    print()
    for row in res.rows():
        print(
            f"{row['move']:>8}: {row['duration_s']:.3f} s (penalty {row['penalty_s']:.3f} s), "
            f"residual {row['residual_percent']:.3g} % linear (modal), "
            f"{100 * row['residual_linear_sim_m'] / res.residual_simulated[0]:.3g} % linear "
            f"(simulated), {row['residual_nonlinear_percent']:.3g} % nonlinear"
        )
    assert res.names == ("unshaped", "zv", "zvd", "optimal")
    assert np.all(res.percent()[1:] < 1.0)
    assert np.all(res.percent("linear")[1:] < 1.0)
    assert np.all(res.percent("nonlinear")[1:] < 5.0)
    # the modal sum and the simulation agree on the unshaped move: plan_moves simulates at
    # simulate's default phase_error 1e-3 (about 0.1 % of the response, no cancellation
    # here); measured 4.8e-4, so 1e-2 is 10x the documented and 21x the measured error
    assert res.residual_simulated[0] == pytest.approx(res.payload_residual[0], rel=1e-2)
    # the optimal move is faster than the shaped ones, slower than the unshaped
    assert res.durations[0] < res.durations[3] < res.durations[1] < res.durations[2]
    ds = res.to_xarray()
    assert ds["residual"].shape == (4, 3)
    import matplotlib.pyplot as plt

    plt.close(res.plot())


def test_minimum_time_move_constraints(rigging: Chain) -> None:
    mv = minimum_time_move(rigging, 2.0, 0.5, 0.4, modes=[0, 1], steps=150)
    t = np.linspace(-1, mv.duration + 1, 20001)
    assert mv.distance == pytest.approx(2.0, rel=1e-9)
    assert np.abs(mv.acceleration(t)).max() <= 0.4 * (1 + 1e-9)
    assert np.abs(mv.velocity(t)).max() <= 0.5 * (1 + 1e-7)
    assert mv.velocity(t)[-1] == pytest.approx(0.0, abs=1e-9)
    assert mv.position(t)[-1] == pytest.approx(2.0)
    assert mv.duration >= PointToPoint(2.0, 0.5, 0.4).duration
    # a ZV-shaped trapezoid is one feasible sway-free move: the optimum is no slower
    zv = Shaper.for_chain(rigging, "zv", modes=[0, 1]).apply(PointToPoint(2.0, 0.5, 0.4))
    assert mv.duration <= zv.duration
    r = residual_sway(rigging, mv)
    r0 = residual_sway(rigging, PointToPoint(2.0, 0.5, 0.4))
    assert r.payload < 1e-3 * r0.payload


def test_damped_design_uses_damped_poles(rigging: Chain) -> None:
    from pendula import pole_zero_map

    d = Damping(drag=[20.0, 10.0, 40.0])
    s = Shaper.for_chain(rigging, "zv", modes=[0], damping=d)
    p = pole_zero_map(rigging, d, with_equivalent=False, zeros=False).poles
    p = p[p.imag > 0][np.argmin(p[p.imag > 0].imag)]
    assert s.zetas[0] == pytest.approx(-p.real / abs(p), rel=1e-12)
    assert s.modes[0] == pytest.approx(abs(p), rel=1e-12)
    assert s.zetas[0] > 0.01
    # in the damped simulation the damped design leaves less sway than the undamped one
    undamped = Shaper.for_chain(rigging, "zv", modes=[0])
    t = np.linspace(0, 14, 2801)
    out = []
    for sh in (s, undamped):
        mv = sh.apply(BASE)
        u = rigging.simulate(t, mv, damping=d).offsets[:, -1]
        out.append(np.abs(u[t > mv.duration]).max())
    assert out[0] < 0.5 * out[1]


def test_payload_sensitivity(rigging: Chain) -> None:
    s = Shaper.for_chain(rigging, "zvd", excitation=BASE)
    loads = np.array([50.0, 100.0, 200.0])
    sens = payload_sensitivity(rigging, s.apply(BASE), BASE, loads)
    for m, sh, un in zip(loads, sens.shaped, sens.unshaped, strict=True):
        c = rigging.with_(payload=float(m))
        assert sh == pytest.approx(residual_sway(c, s.apply(BASE), "payload").payload)
        assert un == pytest.approx(residual_sway(c, BASE, "payload").payload)
    # the 200 kg point against a simulation of the 200 kg chain
    c = rigging.with_(payload=200.0)
    mv = s.apply(BASE)
    t = np.linspace(0, mv.duration + 8, 4001)
    # ZVD leaves ~1e-5 m of a 2 m move: Newmark's error on the move shows magnified in it
    # (measured +0.71, -2.2, +0.53 % at phase_error 1e-5, 1e-6, 1e-7; rel=0.02 held by luck).
    # DOP853 at rtol 1e-10: measured 1.3e-6 (3.6e-6 at rtol 1e-12), so 5e-5 is a 14x margin.
    u = c.simulate(t, mv, method="dop853", rtol=1e-10, atol=1e-14).offsets[:, -1]
    assert np.abs(u[t >= mv.duration]).max() == pytest.approx(sens.shaped[-1], rel=5e-5)
    assert sens.ratio.max() < 0.05  # ZVD stays below 5 % over 50..200 kg
    import matplotlib.pyplot as plt

    plt.close(sens.plot())
    assert sens.to_xarray()["ratio"].shape == (3,)


def test_joystick_record_from_csv(rigging: Chain, tmp_path: Path) -> None:
    """An operator's record (position, with abrupt starts and stops) shaped by ZVD."""
    t = np.linspace(0, 8, 161)
    vel = np.where((t > 0.5) & (t < 3), 0.4, 0.0) + np.where((t > 4) & (t < 6), -0.2, 0.0)
    pos = np.concatenate(([0.0], np.cumsum((vel[1:] + vel[:-1]) / 2 * np.diff(t))))
    path = tmp_path / "joystick.csv"
    path.write_text("time,position\n" + "\n".join(f"{a},{b}" for a, b in zip(t, pos, strict=True)))
    rec = Sampled.from_csv(path)
    s = Shaper.for_chain(rigging, "zvd", excitation=rec)
    res = compare_moves(rigging, {"record": rec, "shaped": s.apply(rec)})
    # a requirement (< 1 %), not a tolerance: measured 0.156 % (modal sum and simulation)
    assert res.percent()[1] < 1.0
    assert res.percent("linear")[1] < 1.0
    assert res.position[1, -1] == pytest.approx(pos[-1], abs=1e-9)


@pytest.fixture(scope="module")
def chain_file(tmp_path_factory: pytest.TempPathFactory, rigging: Chain) -> Path:
    p = tmp_path_factory.mktemp("move") / "rigging.toml"
    rigging.save(p)
    return p


def test_cli_move_json(chain_file: Path, tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from pendula.cli.app import _register, app

    _register()
    png = tmp_path / "m.png"
    args = ["move", str(chain_file), "--shaper", "zv", "--payload-range", "50:200"]
    r = CliRunner().invoke(app, [*args, "--json", "--png", str(png)])
    assert r.exit_code == 0, r.output
    data = json.loads(r.output)
    moves = {m["move"]: m for m in data["moves"]}
    assert set(moves) == {"unshaped", "zv", "optimal"}
    assert moves["zv"]["residual_percent"] < 1 and moves["optimal"]["residual_percent"] < 1
    assert len(data["payload_sensitivity"]["payload_kg"]) == 7
    assert png.stat().st_size > 0
    # the figure exists: refused without --force, replaced with it
    r = CliRunner().invoke(app, [*args, "--png", str(png)])
    assert r.exit_code == 2 and "--force" in r.output
    gif = tmp_path / "m.gif"
    r = CliRunner().invoke(
        app, [*args, "--png", str(png), "--force", "--no-optimal", "--animate", str(gif)]
    )
    assert r.exit_code == 0, r.output
    assert "wrote" in r.output and "zv" in r.output
    from PIL import Image

    with Image.open(gif) as im:
        assert im.n_frames > 10


@pytest.mark.parametrize(
    "extra",
    [
        ["--distance", "nan"],
        ["--v-max", "-1"],
        ["--a-max", "0"],
        ["--shaper", "xyz"],
        ["--payload-range", "200:50"],
        ["--payload-range", "a:b"],
        ["--png", "out.txt"],
        ["--animate", "out.mp4"],
    ],
)
def test_cli_move_bad_inputs(chain_file: Path, tmp_path: Path, extra: list[str]) -> None:
    from typer.testing import CliRunner

    from pendula.cli.app import _register, app

    _register()
    r = CliRunner().invoke(app, ["move", str(chain_file), "--json", *extra])
    assert r.exit_code == 2, r.output
    assert "Traceback" not in r.output


def test_simultaneous_for_chain(rigging: Chain) -> None:
    conv = Shaper.for_chain(rigging, "zvd", excitation=BASE)
    sim = Shaper.for_chain(rigging, "zvd", excitation=BASE, simultaneous=True)
    assert sim.duration <= conv.duration * (1 + 2e-3)
    r0 = residual_sway(rigging, BASE).payload
    assert residual_sway(rigging, sim.apply(BASE)).payload < 1e-3 * r0
    print(f"\nsimultaneous ZVD {sim.duration:.3f} s, convolved {conv.duration:.3f} s")
