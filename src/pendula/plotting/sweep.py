"""Heat maps of a sweep's metrics over two of its parameters, or curves over one."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..core.errors import ParameterError
from ._common import axes

__all__ = ["plot_sweep", "REDUCTIONS"]

REDUCTIONS = ("mean", "min", "max", "median")
_LABELS = {"mu": r"$\mu$", "kappa": r"$\kappa$", "rho": r"$\rho$", "n": "n (links)"}


def _geometric(values: Any) -> bool:
    v = np.asarray(values, dtype=float)
    if v.size < 3 or np.any(v <= 0):
        return False
    r = np.diff(np.log(v))
    return bool(np.allclose(r, r[0], rtol=1e-6) and not np.allclose(np.diff(v), np.diff(v)[0]))


def plot_sweep(
    ds: Any, x: str, y: str | None, var: str, ax: Any = None, reduce: str = "mean", **sel: float
) -> Any:
    """Heat map of ``ds[var]`` over the dimensions (or sampled parameters) ``x`` and ``y``;
    with ``y=None``, ``ds[var]`` against ``x`` (infinite and NaN values marked on the axis).

    Other dimensions are selected with ``sel`` (``seed=0``, nearest value) or reduced by
    ``reduce`` (over seeds: the mean map, the worst case ...). Sampled sweeps (a ``sample``
    dimension) are drawn as coloured points. Cells with an infinite value (a mode inside the
    band for ``band_level_db``) or NaN (no gap) are grey. Axes of geometric coordinates are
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

    cmap = colormaps["viridis"].with_extremes(bad="0.8")
    values = np.asarray(da.values, dtype=float)
    masked = np.ma.masked_invalid(values)
    if y is None:
        return _curve(ds, da, x, var, units, rest, reduce, ax, fig)
    if sampled:
        xs = np.asarray(ds[x].values, dtype=float)
        ys = np.asarray(ds[y].values, dtype=float)
        art = ax.scatter(xs, ys, c=masked, cmap=cmap, s=12, plotnonfinite=True)
    else:
        da = da.transpose(y, x)
        masked = np.ma.masked_invalid(np.asarray(da.values, dtype=float))
        xs = np.asarray(ds[x].values, dtype=float)
        ys = np.asarray(ds[y].values, dtype=float)
        art = ax.pcolormesh(xs, ys, masked, cmap=cmap, shading="nearest")
    for vals, setter in ((xs, ax.set_xscale), (ys, ax.set_yscale)):
        if _geometric(np.unique(vals)):
            setter("log")
    ax.set_xlabel(_LABELS.get(x, x))
    ax.set_ylabel(_LABELS.get(y, y))
    fig.colorbar(art, ax=ax, label=f"{var} ({units})" if units else var)
    bad = int(np.sum(~np.isfinite(values)))
    title = ds.attrs.get("title", "pendula sweep")
    if rest:
        title += f"; {reduce} over {', '.join(rest)}"
    if bad:
        title += f"\n{bad} grey: no value (NaN) or infinite"
    ax.set_title(title, fontsize="small")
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
    if np.any(~ok):
        ax.plot(xs[~ok], np.full(int((~ok).sum()), np.nanmin(vals) if ok.any() else 0.0), "x",
                color="C3", label="no value (NaN) or infinite")  # fmt: skip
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
