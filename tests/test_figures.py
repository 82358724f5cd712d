"""Each figure checked from the data it plots, for the defect it had (issue 23): animations
at true scale showed a still chain; simulation.png was a solid block; fig5c's legend covered
the gap bar and its shading mixed the paper's gap with the model's; tolerance.png's edge
histograms were one-pixel spikes; the pareto report linked a missing image; frf.png's line
stopped short of its axis; modes.png was a pole chart on Re s = 0; move.png's legend read
"1e+02 %"; sweep maps called a mode in the band "no value"; the explorer's boxes overflowed
its sidebar and its poles legend covered the poles."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from _figure_checks import (
    boxes_overlap,
    drawn,
    gif_frames,
    legend_box,
    points_inside,
    report_images,
)
from pendula import Chain, ToneBurst
from pendula.plotting.exaggeration import (
    VISIBLE_FRACTION,
    auto_scale,
    marker_areas,
    resolve_scale,
    scale_label,
)


@pytest.fixture(autouse=True)
def _close_figures():  # type: ignore[no-untyped-def]
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def _burst_sim(chain: Chain, omega: float = 2.2, t_end: float | None = None, cycles: int = 5):  # type: ignore[no-untyped-def]
    """A burst at ``omega`` (in Omega) of 1 mm, sampled 40 times a period."""
    f = omega * chain.omega0 / (2 * np.pi)
    t_end = t_end if t_end is not None else 4 * cycles / f
    t = np.arange(0.0, t_end, 1 / (40 * f))
    return chain.simulate(t, ToneBurst(f0=f, cycles=cycles, amplitude=1e-3)), f


# ---------------------------------------------------------------- exaggeration


@pytest.mark.parametrize("largest", [1e-9, 3.3e-5, 1e-3, 0.07, 0.149])
def test_auto_scale_puts_the_largest_displacement_near_a_tenth(largest: float) -> None:
    length = 15.0
    s = auto_scale(largest, length)
    shown = s * largest / length
    # a round factor (1, 2, 5 x 10^k) rounded down: at most the target, and above it
    # divided by 2.5 (the widest step of the 1-2-5 series, from 2 to 5)
    assert shown <= VISIBLE_FRACTION * (1 + 1e-12)
    assert shown > VISIBLE_FRACTION / 2.5
    mantissa = s / 10 ** np.floor(np.log10(s))
    assert round(mantissa, 9) in (1.0, 2.0, 5.0)


def test_scale_one_is_true_scale_and_large_motion_is_not_shrunk() -> None:
    assert auto_scale(3.0, 15.0) == 1.0 and auto_scale(0.0, 15.0) == 1.0
    assert resolve_scale(1, 1e-3, 15.0) == 1.0 and resolve_scale("auto", 1e-3, 15.0) == 1000.0
    assert scale_label(1.0) == "true scale" and scale_label(2000.0) == "motion x 2000"
    from pendula import ParameterError

    for bad in (0, -1, "big", float("nan")):
        with pytest.raises(ParameterError, match="^scale "):
            resolve_scale(bad, 1e-3, 15.0)


def test_marker_areas_are_proportional_to_the_masses() -> None:
    a = marker_areas([5.0, 5.0, 100.0])
    assert a[2] / a[0] == pytest.approx(20.0)  # the 100 kg load is 20 times the 5 kg bob
    assert marker_areas([1e-9, 1.0])[0] >= 3.0  # the lightest stays visible


# ---------------------------------------------------------------- animations


def _chain_pixels_change(frames: list[np.ndarray]) -> int:
    """The most pixels any frame differs from the first in by more than 350 (the sum of the
    three channels' differences), the clock (bottom fifth) and the title (top tenth) left
    out. A pixel the chain moves onto or off changes by the full contrast of white against
    the chain's colours (3 x (255 - 89) = 498 for the rods' grey, 435 for the bobs' blue); a
    sub-pixel shift changes a pixel's antialiased coverage by a fraction of that (each frame
    is also quantised to its own 64-colour palette), which 350 leaves out."""
    h = frames[0].shape[0]
    band = slice(h // 10, 4 * h // 5)
    return max(int((np.abs(f[band] - frames[0][band]).sum(-1) > 350).sum()) for f in frames[1:])


def test_a_millimetre_burst_is_seen_in_the_animation(tmp_path: Path) -> None:
    """Frames differ where the chain is (true scale: a still chain, pixel for pixel)."""
    chain = Chain.from_ratios(6, mu=0.25, rho=100.0)
    sim, _ = _burst_sim(chain)
    auto, true = tmp_path / "auto.gif", tmp_path / "true.gif"
    sim.animate(str(auto), every=4)
    sim.animate(str(true), every=4, scale=1)
    # 1 mm on a 6 m chain is 1/6000 of the height: under a pixel at true scale
    assert _chain_pixels_change(gif_frames(true)) == 0
    assert _chain_pixels_change(gif_frames(auto)) > 200


def test_the_animation_draws_the_motion_a_tenth_of_the_chain() -> None:
    from pendula.plotting.time import _shape, animation_scale, motion_reference

    chain = Chain.from_ratios(6, mu=0.25, rho=100.0)
    sim, _ = _burst_sim(chain)
    about, largest = motion_reference(sim)
    assert about == "rest"  # the cart moves 1 mm: it is exaggerated with the chain
    factor = animation_scale(sim)
    xs = np.array([_shape(sim, k, factor, about)[0] for k in range(sim.t.size)])
    reach = float(np.max(np.abs(xs - sim.cart_position[0])))
    length = float(np.sum(sim.lengths))
    assert reach == pytest.approx(factor * largest)
    assert VISIBLE_FRACTION / 2.5 < reach / length <= VISIBLE_FRACTION


def test_move_animation_frames_differ_and_print_the_factor(tmp_path: Path) -> None:
    from pendula.plotting.motion import animate_moves
    from pendula.time.excitations import PointToPoint

    chain = Chain.uniform(4, mass=1.0, length=0.5, payload=5.0)
    t = np.linspace(0.0, 6.0, 121)
    sims = {"unshaped": chain.simulate(t, PointToPoint(0.05, 0.5, 0.5))}
    gif = tmp_path / "m.gif"
    animate_moves(sims, str(gif), scale="auto")
    frames = gif_frames(gif)
    assert len(frames) > 10 and _chain_pixels_change(frames) > 100


def test_cli_scale_option(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from pendula.cli.app import _register, app

    _register()
    ex = Path(__file__).resolve().parents[1] / "examples" / "crane.toml"
    common = ["simulate", str(ex), "--t-end", "2", "--png", str(tmp_path / "s.png"),
              "--data", str(tmp_path / "s.nc")]  # fmt: skip
    r = CliRunner().invoke(app, [*common, "--animate", str(tmp_path / "a.gif"), "--scale", "0"])
    assert r.exit_code == 2 and "--scale must be" in r.output
    assert not (tmp_path / "s.png").exists()  # refused before any work
    r = CliRunner().invoke(app, [*common, "--animate", str(tmp_path / "a.gif")])
    assert r.exit_code == 0, r.output
    assert "motion x " in r.output or "true scale" in r.output


# ---------------------------------------------------------------- simulation.png


def test_simulation_figure_shows_the_cart_beside_the_payload_and_the_spectra() -> None:
    from pendula.plotting.history import BINS, amplitude_spectrum

    chain = Chain.from_ratios(15, mu=0.25, rho=1e3)
    sim, f0 = _burst_sim(chain, t_end=None, cycles=5)
    sim_long = chain.simulate(np.arange(0.0, 3.0, sim.t[1]), ToneBurst(f0=f0, cycles=5,
                              amplitude=1e-3))  # fmt: skip
    gaps = [(lo / (2 * np.pi), hi / (2 * np.pi)) for lo, hi in chain.band_gaps()]
    fig = sim_long.plot(spectra=True, gaps_hz=gaps, mark_hz=f0)
    ax_mass, ax_cart, ax_spec = fig.axes[:3]
    assert ax_cart.get_ylabel().startswith("cart") and "(m)" in ax_cart.get_ylabel()
    assert "(m)" in ax_mass.get_ylabel()  # the same unit
    # the response is a min/max band (a line of every sample was a solid block), covering
    # every extreme of the payload's displacement
    assert sim_long.t.size > 2 * BINS
    band = ax_mass.collections[0]
    ys = np.concatenate([p.vertices[:, 1] for p in band.get_paths()])
    payload = sim_long.positions[:, -1] - sim_long.positions[0, -1]
    assert ys.max() == pytest.approx(payload.max()) and ys.min() == pytest.approx(payload.min())
    # the spectra: the cart's peaks at the burst frequency (to the resolution 1/T), the
    # payload's is far below it there (a burst inside the gap)
    cart_line, payload_line = ax_spec.lines[0], ax_spec.lines[1]
    fx = np.asarray(cart_line.get_xdata())
    assert abs(fx[np.argmax(cart_line.get_ydata())] - f0) <= 1.0 / sim_long.t[-1]
    k = int(np.argmin(np.abs(fx - f0)))
    assert payload_line.get_ydata()[k] < cart_line.get_ydata()[k] - 40
    f, a = amplitude_spectrum(sim_long.t, sim_long.cart_position)
    np.testing.assert_allclose(cart_line.get_ydata(), 20 * np.log10(a[: fx.size] / a.max()))
    drawn(fig)
    box = legend_box(ax_spec)
    assert all(points_inside(box, ax_spec, ln) == 0 for ln in ax_spec.lines[:2])


# ---------------------------------------------------------------- fig5c


def test_fig5c_labels_the_gaps_and_keeps_the_legend_off_them() -> None:
    from pendula.paper.experiment import PAPER_MEASURED_HZ, PAPER_SIMULATED_HZ, ExperimentModel
    from pendula.paper.figures_experiment import experiment_panel

    model = ExperimentModel()
    panel = experiment_panel(points=300, model=model)
    fig = panel.figure
    ax = fig.axes[0]
    drawn(fig)
    bars = [p for p in ax.patches if p.get_label().startswith("_gap bar")]
    texts = [t.get_text() for t in ax.texts if t.get_label().startswith("_gap text")]
    assert len(bars) == 3 and len(texts) == 3
    fin = model.gaps_hz()["finite_chain"]
    spans = [(b.get_x(), b.get_x() + b.get_width()) for b in bars]
    np.testing.assert_allclose(spans, [fin, PAPER_SIMULATED_HZ, PAPER_MEASURED_HZ])
    assert texts[0].startswith("this model's") and all(t.startswith("paper's") for t in texts[1:])
    box = legend_box(ax)
    for b in bars:
        assert not boxes_overlap(box, b.get_window_extent())
    for line in ax.lines:
        assert points_inside(box, ax, line) == 0
    # focused: every level in the gap is on the axis (the gap's floor is the story), and the
    # axis does not run far below it (the -230 dB of the deep tail above 35 Hz squeezed it)
    db = np.asarray([ln.get_ydata() for ln in ax.lines if ln.get_label().startswith("mass")])
    f = ax.lines[0].get_xdata()
    in_gap = db[:, (f >= fin[0]) & (f <= fin[1])]
    bottom = ax.get_ylim()[0]
    assert bottom < in_gap.min() and bottom > in_gap.min() - 40
    assert bottom > -150


# ---------------------------------------------------------------- tolerance.png


def test_tolerance_edges_panel_orders_the_edges_of_each_gap() -> None:
    from pendula import tolerance_analysis

    chain = Chain.from_ratios(15, mu=0.25, rho=1e3)
    res = tolerance_analysis(chain, 0.02, 0.01, samples=60, band=(1.6, 2.4), unit="Omega")
    fig = res.plot()
    ax = fig.axes[1]
    bars = [p for p in ax.patches if p.get_height() < 1 and p.get_width() > 0]
    assert len(bars) == res.gap_lower.shape[1] >= 1
    for j, bar in enumerate(bars):
        lo, hi = np.median(res.gap_lower[:, j]), np.median(res.gap_upper[:, j])
        assert lo < hi
        assert bar.get_x() == pytest.approx(lo) and bar.get_x() + bar.get_width() == pytest.approx(
            hi
        )
    drawn(fig)
    box = legend_box(ax)
    assert box.y1 <= ax.get_window_extent().y0  # below the axes, off the rows
    assert all(points_inside(box, ax, ln) == 0 for ln in ax.lines)


# ---------------------------------------------------------------- frf.png, modes.png, report


def test_frf_line_covers_the_axis_and_marks_the_floor(case2: Chain) -> None:
    from pendula.plotting.frf import FLOOR

    f = np.linspace(0.1, 120.0, 1500)  # far above the top mode: below 300 dB down
    r = case2.frequency_response(f, unit="hz", output="angle")
    fig = r.plot(unit="hz")
    ax = fig.axes[0]
    line = ax.lines[0]
    y = np.asarray(line.get_ydata())
    x = np.asarray(line.get_xdata())
    assert np.isfinite(y).all()  # no gap in the line: it covers the requested range
    assert x[0] == pytest.approx(f[0]) and x[-1] == pytest.approx(f[-1])
    mag = np.abs(r.response[:, 0])
    level = 20 * np.log10(FLOOR * mag.max())
    below = mag <= FLOOR * mag.max()
    assert below.any()
    np.testing.assert_allclose(y[below], level)
    np.testing.assert_allclose(y[~below], 20 * np.log10(mag[~below]))
    floor = [t for t in ax.texts if t.get_gid() == "display floor"]
    assert len(floor) == 1 and "300 dB below the peak" in floor[0].get_text()


def test_analyze_report_links_its_images_and_draws_modes_in_hz(tmp_path: Path) -> None:
    import matplotlib.pyplot as plt

    from pendula.report.analyze import analyze

    chain = Chain.from_ratios(15, mu=0.25, rho=1e3)
    analyze(chain, out=tmp_path / "a")
    links = report_images(tmp_path / "a")
    assert {"modes.png", "frf.png"} <= set(links)
    fig = chain.modes().plot(unit="hz", kind="stem", gaps=list(chain.band_gaps()))
    ax = fig.axes[0]
    stems = ax.containers[0]
    np.testing.assert_allclose(stems.markerline.get_ydata(), chain.modes().hz)
    assert "Hz" in ax.get_ylabel() and ax.get_xlabel() == "mode number"
    md = (tmp_path / "a" / "report.md").read_text()
    assert "acceleration ratio (mass / cart)" in md and "acceleration per cart" not in md
    plt.close("all")


def test_acceleration_output_is_described_as_a_ratio(case2: Chain) -> None:
    a = case2.frequency_response([1.0], unit="Omega", output="acceleration")
    b = case2.frequency_response([1.0], unit="Omega", output="acceleration", input="acceleration")
    assert a.description == b.description == "acceleration ratio (mass / cart)"
    np.testing.assert_allclose(a.response, b.response)  # the same ratio for either input
    assert "per cart displacement" not in repr(a)
    assert case2.frequency_response([1.0], unit="Omega").description.startswith("angle per")


# ---------------------------------------------------------------- move.png


def test_move_legend_prints_percentages_plainly() -> None:
    from pendula.motion.move import plan_moves

    chain = Chain.uniform(4, mass=1.0, length=0.5, payload=5.0)
    res = plan_moves(chain, 1.0, 0.5, 0.5, shapers=("zv",), optimal=False)
    fig = res.plot()
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any("100 %" in s for s in labels)  # the unshaped move's own residual
    assert not any("e+" in s for s in labels)


# ---------------------------------------------------------------- sweep maps


def _map_dataset():  # type: ignore[no-untyped-def]
    import xarray as xr

    mu = np.linspace(0.1, 1.0, 6)
    rho = np.geomspace(1.0, 1e4, 5)
    v = -60.0 - np.arange(30.0).reshape(5, 6)  # -60 .. -89 dB
    v[0, 0] = -240.0  # one deep cell: it squeezed the rest into one colour
    v[4, 5] = np.inf  # a mode inside the band
    v[4, 4] = np.nan  # no value
    da = xr.DataArray(v, dims=("rho", "mu"), attrs={"units": "dB"})
    return xr.Dataset({"band_level_db": da}, coords={"mu": mu, "rho": rho})


def test_sweep_map_tells_infinite_from_missing_and_clips_the_scale() -> None:
    from pendula.plotting.sweep import INFINITE_COLOR, colour_limits, plot_sweep

    ds = _map_dataset()
    fig = plot_sweep(ds, "mu", "rho", "band_level_db")
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["1 infinite: a mode inside the band", "1 no value (NaN)"]
    from matplotlib.colors import to_rgba

    layer = ax.collections[1]  # the infinite cells, drawn over the map
    assert tuple(layer.cmap(0.5)) == to_rgba(INFINITE_COLOR)
    assert int(np.ma.count(layer.get_array())) == 1
    vmin, vmax, extend = colour_limits(ds["band_level_db"].values)
    # the -240 dB cell lies beyond the lower fence (quartiles about -67 and -81 dB): the
    # scale spans the other finite cells, -87 .. -61 dB (-60 is the deep cell's place,
    # -88 and -89 the NaN's and the infinite's), its low end marked as extended
    assert (vmin, vmax, extend) == (-87.0, -61.0, "min")
    assert ax.collections[0].norm.vmin == pytest.approx(vmin)
    curve = plot_sweep(ds.sel(rho=1e4), "mu", None, "band_level_db")
    texts = [t.get_text() for t in curve.axes[0].get_legend().get_texts()]
    assert texts == ["1 infinite: a mode inside the band", "1 no value (NaN)"]


# ---------------------------------------------------------------- explorer


def test_explorer_boxes_fit_the_sidebar_and_the_poles_legend_is_outside() -> None:
    pytest.importorskip("panel")
    from bokeh.models import Legend

    from pendula.explore.controls import SIDEBAR, Page

    page = Page()
    sidebar = page.main.objects[0]
    assert sidebar.width == SIDEBAR

    def outer(w) -> int:  # type: ignore[no-untyped-def]
        """The widget's width with its left and right margins."""
        m = w.margin
        if isinstance(m, int):
            return int(w.width) + 2 * m
        return int(w.width) + (2 * m[1] if len(m) == 2 else m[1] + m[3])

    for obj in sidebar.objects:
        children = getattr(obj, "objects", None)
        if children:  # a row: its boxes side by side
            assert sum(outer(c) for c in children) <= SIDEBAR
        elif getattr(obj, "width", None) is not None:
            assert outer(obj) <= SIDEBAR, type(obj).__name__
    poles = page.fig.poles
    assert any(isinstance(x, Legend) for x in poles.below)
    assert not any(isinstance(x, Legend) for x in poles.center)


def test_explorer_burst_is_exaggerated_sized_and_sampled_finely() -> None:
    pytest.importorskip("bokeh")
    from pendula.explore.figures import Figures
    from pendula.explore.motion import burst_animation

    chain = Chain.from_ratios(15, mu=0.25, rho=1e3)
    anim = burst_animation(chain, 2.2, frames=150)
    length = float(np.sum(chain.lengths))
    reach = float(np.max(np.abs(anim.x)))
    assert VISIBLE_FRACTION / 2.5 < reach / length <= VISIBLE_FRACTION and anim.scale > 1
    np.testing.assert_allclose(anim.x[:, 0], anim.scale * anim.cart)
    f_hz = anim.frequency_hz
    assert anim.t[1] - anim.t[0] <= 1 / (12 * f_hz) * (1 + 1e-9)  # 12 frames a period at least
    assert anim.sizes is not None and anim.sizes[-1] > 5 * anim.sizes[1]  # the heavy payload
    fig = Figures()
    fig.set_animation(anim)
    assert f"x {anim.scale:g}" in fig.anim.title.text
    assert fig.anim.xaxis[0].ticker.desired_num_ticks == 3


def test_explorer_scale_option_is_checked_and_passed() -> None:
    pytest.importorskip("panel")
    from typer.testing import CliRunner

    from pendula.cli.app import _register, app
    from pendula.explore.app import Explorer
    from pendula.explore.motion import burst_animation

    _register()
    r = CliRunner().invoke(app, ["explore", "--no-browser", "--scale", "-2"])
    assert r.exit_code == 2 and "--scale must be" in r.output
    assert Explorer(None, scale=1).scale == 1
    chain = Chain.from_ratios(6, mu=0.25, rho=100.0)
    anim = burst_animation(chain, 2.2, frames=40, scale=1)
    assert anim.scale == 1.0
    np.testing.assert_allclose(anim.x[:, 0], anim.cart)  # true scale: the cart's own motion
