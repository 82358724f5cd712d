"""Parameter studies of many chains on Dask, resumable, with results in Zarr.

A sweep file (:mod:`pendula.sweep.spec`) gives a base chain, the parameters to vary (a grid,
or Sobol/random samples, and disorder seeds) and the metrics (:mod:`pendula.sweep.metrics`,
a registry a user extends); :func:`run_sweep` computes them chunk by chunk on a
dask.distributed cluster into a Zarr store (:mod:`pendula.sweep.store`) that
``xarray.open_zarr`` opens as a labelled Dataset, and resumes an interrupted run.
"""

from __future__ import annotations

from .metrics import ChainBatch, Metric, MetricContext, get_metric, metric_names, register_metric
from .run import SweepRun, compute_chunk, open_sweep, run_sweep, sweep_status, verify_sweep
from .spec import SweepSpec, SweepSpecError, load_sweep
from .store import StoreCheck, StoreInUseError, SweepStoreError

__all__ = [
    "SweepSpec",
    "SweepSpecError",
    "SweepStoreError",
    "StoreInUseError",
    "StoreCheck",
    "SweepRun",
    "load_sweep",
    "run_sweep",
    "open_sweep",
    "sweep_status",
    "verify_sweep",
    "compute_chunk",
    "register_metric",
    "get_metric",
    "metric_names",
    "Metric",
    "MetricContext",
    "ChainBatch",
]
