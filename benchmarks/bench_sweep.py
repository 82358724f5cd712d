"""Sweep throughput: chains per second per core for each metric (n = 40, 1000, 10^5), a
LocalCluster of 1 and 2 workers against the serial loop over Chain objects in the same run,
and the overhead per task at the default chunk size (Dask and the store against the bare
computation of the same chunks in one process).

    python benchmarks/bench_sweep.py [--quick | --smoke]

Everything runs on one thread per process (numba and BLAS), so rates are per core. Needs the
sweep extra (``pip install -e .[sweep]``: dask, distributed, zarr); without it the benchmark
is skipped with a note. ``--smoke``: tiny sweeps, chunks of 16 chains and one worker (the
same paths: compute_chunk, the inline run and run_sweep on a LocalCluster).
"""

from __future__ import annotations

import os

# one thread per process, as Dask's workers have (their nanny sets the BLAS ones too)
for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import importlib.util  # noqa: E402
import shutil  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from pendula import Chain  # noqa: E402
from pendula.sweep import SweepSpec, compute_chunk, run_sweep  # noqa: E402
from pendula.sweep.metrics import get_metric  # noqa: E402
from pendula.sweep.run import local_cluster  # noqa: E402
from pendula.sweep.store import DEFAULT_CHUNK, Blocks, block_shape, create_store  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from _bench import arguments  # noqa: E402

BAND = [1.6, 2.4]
METRICS = ["gap_lower", "gap_upper", "band_level_db", "lowest_mode"]
#: Runs of each timing; the best is kept (the machine is shared).
REPEAT = 3


def spec(n: int, nmu: int, nrho: int, names: list[str], seeds: int = 0) -> SweepSpec:
    vary: dict = {"mu": {"start": 0.1, "stop": 0.9, "num": nmu},
                  "rho": {"start": 10.0, "stop": 1e4, "num": nrho, "log": True}}  # fmt: skip
    extra = {}
    if seeds:
        vary["seed"] = list(range(seeds))
        extra["disorder"] = {"mass_tol": 0.02, "length_tol": 0.01}
    return SweepSpec(
        base={"ratios": {"n": n, "rho": 1e3}},
        vary=vary,
        metrics={"names": names, "band": BAND, "unit": "Omega"},
        **extra,
    )


def per_core_rate(s: SweepSpec, chunk: int, repeat: int = 1) -> float:
    """Chains per second of compute_chunk on this thread (chain building included)."""
    blocks = Blocks(s.shape, block_shape(s.shape, chunk))
    metrics = [get_metric(m) for m in s.metric_names]
    compute_chunk(s, blocks, 0, metrics)  # compile / load kernels
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        compute_chunk(s, blocks, min(1, blocks.count - 1), metrics)
        best = min(best, time.perf_counter() - t)
    return len(blocks.points(min(1, blocks.count - 1))) / best


def serial_loop_rate(s: SweepSpec, count: int) -> float:
    """The plain loop over Chain objects: band_gaps, a 200-point frequency response over the
    band and compute_modes(k=1), per chain."""
    pts = list(np.ndindex(*s.shape))[:count]
    f = np.linspace(*BAND, 200)
    t = time.perf_counter()
    for p in pts:
        v = s.params_at(p)
        c = Chain.from_ratios(s.nominal.n, mu=v["mu"], rho=v["rho"])
        c.band_gaps()
        c.frequency_response(f, unit="Omega", output="acceleration")
        c.modes(k=1)
    return len(pts) / (time.perf_counter() - t)


def dask_run(s: SweepSpec, workers: int, store: Path, chunk: int) -> tuple[float, float, float]:
    """On a warm LocalCluster of ``workers`` (its startup excluded, and the creation of the
    empty store too): the wall time of run_sweep, the time the workers spent computing
    (Dask's task stream), best of :data:`REPEAT`; and the startup."""
    from distributed import Client, get_task_stream

    t0 = time.perf_counter()
    cluster = local_cluster(workers, dashboard=False)  # run_sweep's own
    client = Client(cluster)
    warm = spec(s.nominal.n, 2, 2, list(s.metric_names))
    run_sweep(warm, store.with_suffix(".warm.zarr"), scheduler=client, chunk_size=2, log=None)
    startup = time.perf_counter() - t0
    wall = busy = np.inf
    for i in range(REPEAT):
        path = store if i == 0 else store.with_suffix(f".{i}.zarr")
        create_store(path, s, chunk)
        with get_task_stream(client) as ts:
            t = time.perf_counter()
            run_sweep(s, path, scheduler=client, chunk_size=chunk, log=None)
            w = time.perf_counter() - t
        b = sum(ss["stop"] - ss["start"] for task in ts.data for ss in task["startstops"]
                if ss["action"] == "compute")  # fmt: skip
        if w < wall:
            wall, busy = w, b
    client.close()
    cluster.close()
    return wall, busy, startup


def main() -> None:
    global REPEAT
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smaller sweeps (about a minute)")
    args = arguments(__doc__, ap)
    missing = [m for m in ("dask", "distributed", "zarr") if importlib.util.find_spec(m) is None]
    if missing:
        print(f"sweep benchmark: skipped ({', '.join(missing)} not installed; "
              "pip install -e '.[sweep]')")  # fmt: skip
        return
    smoke = args.smoke
    if smoke:
        REPEAT = 1
    task_chunk = 16 if smoke else DEFAULT_CHUNK  # chains per task of the sweeps below
    tmp = Path(tempfile.mkdtemp())
    try:
        print("chains per second per core (one thread; building the chains included)")
        sizes = [(40, 512), (1000, 128), (100_000, 4 if args.quick else 8)]
        if smoke:
            sizes = [(40, 16), (1000, 8)]
        print(f"{'metric':<22}" + "".join(f"{'n = ' + str(n):>14}" for n, _ in sizes))
        rows = [(m, [m], 0) for m in METRICS[1:]] + [
            ("all four", METRICS, 0),
            ("gaps, with disorder", ["gap_upper"], 4),
        ]
        for label, names, seeds in rows:
            rates = []
            for n, chunk in sizes:
                if seeds and n > 1000:
                    rates.append(float("nan"))
                    continue
                nmu = max(2, chunk // 4) if not seeds else max(2, chunk // 16)
                s = spec(n, nmu, 4, names, seeds)
                rates.append(per_core_rate(s, chunk))
            print(f"{label:<22}" + "".join(f"{r:>14.4g}" for r in rates))
        print("(gap_lower and gap_upper are computed together: one row)")

        nmu, nrho = (8, 8) if smoke else (32, 64) if args.quick else (128, 128)
        s = spec(40, nmu, nrho, METRICS)
        blocks = Blocks(s.shape, block_shape(s.shape, task_chunk))
        metrics = [get_metric(m) for m in METRICS]
        compute_chunk(s, blocks, 0, metrics)
        bare = inline = np.inf
        for i in range(REPEAT):
            t = time.perf_counter()
            for c in range(blocks.count):
                compute_chunk(s, blocks, c, metrics)
            bare = min(bare, time.perf_counter() - t)
            t = time.perf_counter()
            path = tmp / f"inline{i}.zarr"
            run_sweep(s, path, scheduler="inline", chunk_size=task_chunk, log=None)
            inline = min(inline, time.perf_counter() - t)
        serial = serial_loop_rate(s, 10 if smoke else 100 if args.quick else 300)
        default = ", the default" if task_chunk == DEFAULT_CHUNK else ""
        print(f"\nsweep of {s.size} chains (n = 40, all four metrics), {blocks.count} tasks of "
              f"{len(blocks.points(0))} chains (chunk size {task_chunk}{default})")  # fmt: skip
        print(f"  serial loop over Chain objects: {serial:10.1f} chains/s")
        print(
            f"  bare compute, one process:      {s.size / bare:10.1f} chains/s "
            f"({s.size / bare / serial:.1f}x the loop)"
        )
        print(f"  inline run (compute, new store): {s.size / inline:10.1f} chains/s")
        walls = {}
        for w in (1,) if smoke else (1, 2):
            wall, busy, startup = dask_run(s, w, tmp / f"dask{w}.zarr", task_chunk)
            walls[w] = wall
            print(
                f"  LocalCluster, {w} worker{'s' if w > 1 else ' '}:        "
                f"{s.size / wall:10.1f} chains/s ({s.size / wall / serial:.1f}x the loop; "
                f"startup {startup:.1f} s not counted)"
            )
            per = busy / blocks.count
            idle = (wall * w - busy) / blocks.count
            print(f"    tasks computing {per * 1e3:.1f} ms each; the rest of the workers' "
                  f"time, {idle * 1e3:.2f} ms per task, is overhead: {idle / per:.1%}")  # fmt: skip
        over = walls[1] / bare - 1
        print(f"  1 worker against the bare compute in one process: {over:+.1%} "
              f"({(walls[1] - bare) / blocks.count * 1e3:.2f} ms per task)")  # fmt: skip
        if 2 in walls:
            print(
                f"  scaling 1 -> 2 workers: {walls[1] / walls[2]:.2f}x "
                f"(machine: {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f})"
            )
        root = tmp / "dask1.zarr"
        size = sum(f.stat().st_size for m in METRICS for f in (root / m).iterdir()
                   if not f.name.startswith("."))  # fmt: skip
        files = sum(1 for m in METRICS for f in (root / m).iterdir() if not f.name.startswith("."))
        print(
            f"  store: {size / 1e6:.3f} MB of metric chunks for {s.size} chains x 4 metrics "
            f"({size / s.size:.1f} bytes per chain compressed, 32 raw; {files} chunk files)"
        )
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
