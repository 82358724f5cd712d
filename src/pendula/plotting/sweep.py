"""Heat maps of a sweep's metrics over two of its parameters, or curves over one."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..core.errors import ParameterError
from ._common import axes

__all__ = ["plot_sweep", "REDUCTIONS", "colour_limits", "INFINITE_COLOR", "NAN_COLOR"]

REDUCTIONS = ("mean", "min", "max", "median")
_LABELS = {"mu": r"$\mu$", "kappa": r"$\kappa$", "rho": r"$\rho$", "n": "n (links)"}


def _geometric(values: Any) -> bool:
    v = np.asarray(values, dtype=float)
    if v.size < 3 or np.any(v <= 0):
        return False
    r = np.diff(np.log(v))
    return bool(np.allclose(r, r[0], rtol=1e-6) and not np.allclose(np.diff(v), np.diff(v)[0]))


#: The colour of an infinite value (for ``band_level_db``: a natural frequency inside the
#: band, the undamped level unbounded) and of NaN (no value: no gap, for the gap edges).
INFINITE_COLOR = "#d62728"
NAN_COLOR = "0.8"


def colour_limits(values: Any) -> tuple[float | None, float | None, str]:
    """``(vmin, vmax, extend)`` of a map's colour scale: the extremes of the finite values
    within Tukey's fences (1.5 interquartile ranges beyond the quartiles, a box plot's
    whiskers), so that a few outlying cells (one at -240 dB) do not squeeze the rest into
    one colour; ``extend`` marks the end beyond which cells are drawn in its end colour.

    >>> colour_limits([0.0, 1.0, 2.0])
    (0.0, 2.0, 'neither')
    >>> colour_limits([-60.0, -61.0, -62.0, -63.0, -240.0])
    (-63.0, -60.0, 'min')
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return None, None, "neither"
    q1, q3 = (float(q) for q in np.percentile(v, [25, 75]))
    fence_lo, fence_hi = q1 - 1.5 * (q3 - q1), q3 + 1.5 * (q3 - q1)
    inside = v[(v >= fence_lo) & (v <= fence_hi)]
    lo, hi = float(inside.min()), float(inside.max())
    below, above = bool(np.any(v < lo)), bool(np.any(v > hi))
    extend = {(True, True): "both", (True, False): "min", (False, True): "max"}.get(
        (below, above), "neither"
    )
    return lo, hi, extend


def _mark_infinite(ax: Any, xs: Any, ys: Any, values: np.ndarray, sampled: bool) -> None:
    """Draw the infinite cells (or points) in :data:`INFINITE_COLOR` over the map."""
    inf = np.isinf(values)
    if not inf.any():
        return
    from matplotlib.colors import ListedColormap

    if sampled:
        ax.scatter(np.asarray(xs)[inf], np.asarray(ys)[inf], s=12, color=INFINITE_COLOR)
        return
    layer = np.ma.masked_where(~inf, np.ones_like(values))
    ax.pcolormesh(xs, ys, layer, shading="nearest", cmap=ListedColormap([INFINITE_COLOR]))


def _legend_of_missing(ax: Any, values: np.ndarray, var: str) -> None:
    """A legend below the map naming what the red (infinite) and grey (NaN) cells mean."""
    from matplotlib.patches import Patch

    n_inf = int(np.sum(np.isinf(values)))
    n_nan = int(np.sum(np.isnan(values)))
    handles = []
    if n_inf:
        why = "a mode inside the band" if "level" in var else "infinite"
        handles.append(Patch(color=INFINITE_COLOR, label=f"{n_inf} infinite: {why}"))
    if n_nan:
        why = "no gap" if var.startswith("gap") else "no value (NaN)"
        handles.append(Patch(color=NAN_COLOR, label=f"{n_nan} {why}"))
    if handles:
        ax.legend(handles=handles, fontsize="small", loc="upper center",
                  bbox_to_anchor=(0.5, -0.13), ncol=len(handles))  # fmt: skip


def plot_sweep(
    ds: Any, x: str, y: str | None, var: str, ax: Any = None, reduce: str = "mean", **sel: float
) -> Any:
    """Heat map of ``ds[var]`` over the dimensions (or sampled parameters) ``x`` and ``y``;
    with ``y=None``, ``ds[var]`` against ``x`` (infinite and NaN values marked on the axis).

    Other dimensions are selected with ``sel`` (``seed=0``, nearest value) or reduced by
    ``reduce`` (over seeds: the mean map, the worst case ...). Sampled sweeps (a ``sample``
    dimension) are drawn as coloured points. Cells with an infinite value (a mode inside the
    band for ``band_level_db``) are red, NaN (no gap) grey, both counted in a legend below the
    map; the colour scale ends at Tukey's fences when a few outlying cells would squeeze the
    rest (the clipped end marked). Axes of geometric coordinates are
    logarithmic. Returns the figure.
    """
    if var not in ds.data_vars:
        raise ParameterError("--var", f"one of {', '.join(map(str, ds.data_vars))}", var)
    if reduce not in REDUCTIONS:
        raise ParameterError("--reduce", f"one of {', '.join(REDUCTIONS)}", reduce)
    names = set(map(str, ds.dims)) | {str(c) for c in ds.coords}
    for opt, name in (("--x", x), ("--y", y)):
        if name is not None and name not in names:
            raise ParameterError(opt, f"one of {', '.join(sorted(names))}", name)
    if x == y:
        raise ParameterError("--y", "a dimension other than --x", y)
    da = ds[var]
    for k, val in sel.items():
        if k not in da.dims:
            raise ParameterError("--sel", f"a dimension of {var} ({', '.join(da.dims)})", k)
        da = da.sel({k: val}, method="nearest")
    sampled = "sample" in da.dims and x not in da.dims
    keep = {"sample"} if sampled else {x} | ({y} if y is not None else set())
    rest = [d for d in da.dims if d not in keep]
    if rest:
        da = getattr(da, reduce)(dim=rest, skipna=False)
    da = da.load()
    units = da.attrs.get("units", "")
    fig, ax = axes(ax, figsize=(6.4, 4.8))
    from matplotlib import colormaps

    cmap = colormaps["viridis"].with_extremes(bad=NAN_COLOR)
    values = np.asarray(da.values, dtype=float)
    masked = np.ma.masked_invalid(values)
    if y is None:
        return _curve(ds, da, x, var, units, rest, reduce, ax, fig)
    if sampled:
        xs = np.asarray(ds[x].values, dtype=float)
        ys = np.asarray(ds[y].values, dtype=float)
    else:
        da = da.transpose(y, x)
        values = np.asarray(da.values, dtype=float)
        xs = np.asarray(ds[x].values, dtype=float)
        ys = np.asarray(ds[y].values, dtype=float)
    masked = np.ma.masked_invalid(values)
    vmin, vmax, extend = colour_limits(values)
    kw = {"cmap": cmap, "vmin": vmin, "vmax": vmax}
    if sampled:
        art = ax.scatter(xs, ys, c=masked, s=12, plotnonfinite=True, **kw)
    else:
        art = ax.pcolormesh(xs, ys, masked, shading="nearest", **kw)
    _mark_infinite(ax, xs, ys, values, sampled)
    for vals, setter in ((xs, ax.set_xscale), (ys, ax.set_yscale)):
        if _geometric(np.unique(vals)):
            setter("log")
    ax.set_xlabel(_LABELS.get(x, x))
    ax.set_ylabel(_LABELS.get(y, y))
    fig.colorbar(art, ax=ax, label=f"{var} ({units})" if units else var, extend=extend)
    title = ds.attrs.get("title", "pendula sweep")
    if rest:
        title += f"; {reduce} over {', '.join(rest)}"
    ax.set_title(title, fontsize="small")
    _legend_of_missing(ax, values, var)
    fig.tight_layout()  # room for the legend below the axes
    return fig


def _curve(
    ds: Any,
    da: Any,
    x: str,
    var: str,
    units: str,
    rest: list[str],
    reduce: str,
    ax: Any,
    fig: Any,
) -> Any:
    """``var`` against ``x``: a line over a grid axis, points over samples; the values
    that are not finite drawn as crosses on the axis."""
    xs = np.asarray(ds[x].values, dtype=float)
    vals = np.asarray(da.values, dtype=float)
    ok = np.isfinite(vals)
    order = np.argsort(xs)
    xs, vals, ok = xs[order], vals[order], ok[order]
    style = "." if "sample" in da.dims else "o-"
    ax.plot(xs[ok], vals[ok], style, color="C0", ms=4)
    base = np.nanmin(vals[ok]) if ok.any() else 0.0
    for bad, color, label in (
        (np.isinf(vals), INFINITE_COLOR, "infinite: a mode inside the band" if "level" in var
         else "infinite"),
        (np.isnan(vals), "0.45", "no gap (NaN)" if var.startswith("gap") else "no value (NaN)"),
    ):  # fmt: skip
        if bad.any():
            ax.plot(xs[bad], np.full(int(bad.sum()), base), "x", color=color,
                    label=f"{int(bad.sum())} {label}")  # fmt: skip
    if np.any(~ok):
        ax.legend(fontsize="small")
    if _geometric(np.unique(xs)):
        ax.set_xscale("log")
    ax.set_xlabel(_LABELS.get(x, x))
    ax.set_ylabel(f"{var} ({units})" if units else var)
    title = ds.attrs.get("title", "pendula sweep")
    if rest:
        title += f"; {reduce} over {', '.join(rest)}"
    ax.set_title(title, fontsize="small")
    ax.grid(True, alpha=0.3)
    return fig
