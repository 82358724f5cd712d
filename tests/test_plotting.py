"""Plots as a reader sees them: the numerical floor masked, many masses told apart, axes
labelled with units, animations cropped to the chain."""

from __future__ import annotations

import numpy as np
import pytest

from pendula import Chain, PointToPoint
from pendula.plotting._common import MANY, line_colors
from pendula.plotting.frf import FLOOR, masked_db


@pytest.fixture(autouse=True)
def _close_figures():  # type: ignore[no-untyped-def]
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def test_frf_plot_draws_the_floor(case2: Chain) -> None:
    Om = np.linspace(0.05, 3.5, 400)
    r = case2.frequency_response(Om, unit="Omega", output="offset")
    fig = r.plot()
    y = fig.axes[0].lines[0].get_ydata()
    mag = np.abs(r.response[:, 0])
    below = mag <= FLOOR * mag.max()  # round-off: drawn along the marked floor
    np.testing.assert_allclose(y[below], 20 * np.log10(FLOOR * mag.max()))
    np.testing.assert_allclose(y[~below], 20 * np.log10(mag[~below]))
    # masked_db itself still leaves the floor out (NaN): the plot puts it on the floor
    h = np.array([1.0, 1e-3, 1e-17, 0.0, 1e-14])
    assert np.isnan(masked_db(h)).tolist() == [False, False, True, True, False]


@pytest.mark.parametrize("unit", ["hz", "Omega", "rad/s"])
def test_frf_plot_unit(case2: Chain, unit: str) -> None:
    r = case2.frequency_response(np.linspace(1, 300, 50), unit="rad/s")
    fig = r.plot(unit=unit)
    x = fig.axes[0].lines[0].get_xdata()
    scale = {"hz": 1 / (2 * np.pi), "Omega": 1 / case2.omega0, "rad/s": 1.0}[unit]
    np.testing.assert_allclose(x, np.linspace(1, 300, 50) * scale)


def test_many_masses_get_distinct_colours_and_an_outside_legend(case2: Chain) -> None:
    r = case2.frequency_response(np.linspace(0.1, 3, 50), unit="Omega", masses="all")
    fig = r.plot()
    ax = fig.axes[0]
    colours = {tuple(np.round(np.asarray(_rgba(line.get_color())), 6)) for line in ax.lines}
    assert len(colours) == case2.n > MANY
    fig.canvas.draw()
    legend = ax.get_legend().get_window_extent()
    assert legend.x0 >= ax.get_window_extent().x1  # outside, on the right
    assert line_colors(3) == ["C0", "C1", "C2"]


def _rgba(c):  # type: ignore[no-untyped-def]
    from matplotlib.colors import to_rgba

    return to_rgba(c)


def test_simulation_plot_vocabulary() -> None:
    c = Chain.uniform(3, mass=0.2, length=0.3, payload=1.0)
    sim = c.simulate(np.linspace(0, 1, 101), phi0=0.01)
    for output, data in (
        ("angle", sim.angles),
        ("offset", sim.offsets),
        ("position", sim.positions),
        ("acceleration", sim.accelerations),
    ):
        fig = sim.plot(masses=[1, 3], quantity=output)
        lines = fig.axes[-1].lines  # the masses' axes (below the cart's, when it has one)
        np.testing.assert_allclose(lines[1].get_ydata(), data[:, 2])
        assert fig.axes[-1].get_ylabel().startswith(output)
    # the cart's own series in the same unit above, for the outputs that have one
    fig = sim.plot(masses="payload", output="acceleration")
    np.testing.assert_allclose(fig.axes[0].lines[0].get_ydata(), sim.cart_acceleration)
    fig = sim.plot(masses="payload")  # the default: displacement from the start
    np.testing.assert_allclose(
        fig.axes[-1].lines[0].get_ydata(), sim.positions[:, 2] - sim.positions[0, 2]
    )


def test_animation_is_cropped_with_units(tmp_path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    import matplotlib.pyplot as plt

    c = Chain.uniform(4, mass=0.2, length=0.25, payload=1.0)
    sim = c.simulate(
        np.linspace(0, 4, 201), PointToPoint(distance=1.0, v_max=0.5, a_max=0.5), nonlinear=True
    )
    seen = {}
    close = plt.close

    def keep(fig=None):  # type: ignore[no-untyped-def]
        if fig is not None and fig.axes:
            ax = fig.axes[0]
            seen.update(x=ax.get_xlim(), y=ax.get_ylim(), labels=(ax.get_xlabel(), ax.get_ylabel()))
        close(fig)

    monkeypatch.setattr(plt, "close", keep)
    sim.animate(str(tmp_path / "a.gif"), scale=1)  # true scale: the crop is of the true motion
    assert seen["labels"] == ("horizontal position (m)", "height (m)")
    x_all = np.concatenate((sim.positions.ravel(), sim.cart_position))
    (x0, x1), (y0, y1) = seen["x"], seen["y"]
    assert x0 <= x_all.min() and x1 >= x_all.max() and y0 <= -1.0 and y1 >= 0.0
    span = x_all.max() - x_all.min()
    assert x1 - x0 <= span + 0.1 * 1.0 + 1e-9  # cropped: margins of 5 % of the length
