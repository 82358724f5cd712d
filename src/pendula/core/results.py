"""Common behaviour of result objects: xarray export and atomic netCDF files."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .atomic import write_with
from .errors import ParameterError

__all__ = ["Result", "dataset_for_netcdf", "save_dataset"]


def dataset_for_netcdf(ds: Any) -> Any:
    """Split complex variables into ``<name>_real`` and ``<name>_imag`` (netCDF3 has no
    complex type) and make attributes netCDF-safe."""
    out = ds.copy()
    for name in list(out.data_vars):
        da = out[name]
        if np.iscomplexobj(da.values):
            out[f"{name}_real"] = da.real.assign_attrs(da.attrs)
            out[f"{name}_imag"] = da.imag.assign_attrs(da.attrs)
            out = out.drop_vars(name)
    for obj in [out, *out.variables.values()]:
        for k, val in list(obj.attrs.items()):
            if isinstance(val, bool):
                obj.attrs[k] = int(val)
            elif val is None:
                obj.attrs[k] = ""
            elif isinstance(val, (list, tuple)):
                obj.attrs[k] = np.asarray(val, dtype=float) if val else ""
    return out


def save_dataset(ds: Any, path: str | Path) -> Path:
    """Write an xarray Dataset to netCDF (``.nc``) or CSV (``.csv``) atomically."""
    p = Path(path)
    if p.suffix.lower() not in (".nc", ".csv"):
        raise ParameterError("path", "a file name ending in .nc or .csv", str(path))
    if p.suffix.lower() == ".csv":
        df = ds.to_dataframe()
        for col in df.columns:
            if np.iscomplexobj(df[col].values):
                df[f"{col}_real"] = df[col].values.real
                df[f"{col}_imag"] = df[col].values.imag
                df = df.drop(columns=col)
        return write_with(p, lambda tmp: df.to_csv(tmp))
    safe = dataset_for_netcdf(ds)
    return write_with(p, lambda tmp: safe.to_netcdf(tmp, engine="scipy"))


class Result:
    """Base class of pendula's result objects.

    Subclasses implement :meth:`to_xarray` and :meth:`plot`.
    """

    def to_xarray(self) -> Any:  # pragma: no cover - abstract
        raise NotImplementedError

    def save(self, path: str | Path) -> Path:
        """Write the result's data to ``path`` (netCDF ``.nc`` or ``.csv``), atomically."""
        return save_dataset(self.to_xarray(), path)
