"""Sweeps on dask.distributed: a LocalCluster of two worker processes gives the values of a
serial loop over Chain objects; a worker killed mid-task and a driver killed with SIGKILL
(then restarted) leave a store identical, bit for bit, to an uninterrupted run, with no
chunk written twice."""

from __future__ import annotations

import logging
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pendula.sweep import SweepSpec, open_sweep, run_sweep
from pendula.sweep.metrics import register_metric
from pendula.sweep.store import read_log

SRC = str(Path(__file__).resolve().parents[1] / "src")


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster

    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
        silence_logs=logging.ERROR,
    )  # fmt: skip
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def spec(**over):
    d = {
        "base": {"ratios": {"n": 12, "mu": 0.25, "rho": 1e3}},
        "vary": {
            "mu": {"start": 0.1, "stop": 1.0, "num": 6},
            "rho": {"start": 10.0, "stop": 1e4, "num": 3, "log": True},
            "seed": [0, 1, 2, 3],
        },  # fmt: skip
        "disorder": {"mass_tol": 0.02, "length_tol": 0.01},
        "metrics": {
            "names": ["gap_lower", "gap_upper", "band_level_db", "lowest_mode"],
            "band": [1.6, 2.4],
            "unit": "Omega",
        },  # fmt: skip
    }
    d.update(over)
    return SweepSpec.from_dict(d)


def same_store(a: Path, b: Path) -> None:
    x, y = open_sweep(a).load(), open_sweep(b).load()
    assert x.attrs == y.attrs
    assert list(x.data_vars) == list(y.data_vars)
    for name in [*x.data_vars, *x.coords]:
        assert x[name].dims == y[name].dims
        assert x[name].values.tobytes() == y[name].values.tobytes(), name
        assert x[name].attrs == y[name].attrs


def chunks_once(store: Path, total: int) -> list[dict]:
    log = read_log(store)
    chunks = [e["chunk"] for e in log]
    assert sorted(chunks) == list(range(total)), "a chunk missing or written twice"
    return log


def test_local_cluster_equals_a_serial_loop_over_chains(client, tmp_path):
    from test_sweep import check_against_serial

    s = spec()
    out = tmp_path / "dask.zarr"
    r = run_sweep(s, out, scheduler=client, chunk_size=16, log=None)
    assert r.computed == r.chunks == 6 and r.workers == 2  # blocks of 1 x 3 x 4
    chunks_once(out, r.chunks)
    ds = open_sweep(out).load()
    check_against_serial(ds.isel(seed=[0, 3]), SweepSpec.from_dict({**s.to_dict(), "vary": {
        **s.vary, "seed": [0, 3]}}))  # fmt: skip
    # and, bit for bit, what one process computes chunk by chunk
    ref = tmp_path / "inline.zarr"
    run_sweep(s, ref, scheduler="inline", chunk_size=16, log=None)
    same_store(out, ref)
    assert len({e["pid"] for e in read_log(out)}) == 1  # only the driver writes


@register_metric("slow_top_tension", unit="N", replace=True)
def slow_top_tension(chain, ctx):
    time.sleep(0.02)
    return float(chain.tensions[0])


def test_a_worker_killed_mid_task_is_recovered(client, tmp_path, monkeypatch):
    import pendula.sweep.store as store_mod

    # each chunk logged (and reported) as it is written: the kill lands while tasks run
    monkeypatch.setattr(store_mod, "COMMIT_EVERY", 0.0)
    s = spec(
        metrics={"names": ["slow_top_tension", "lowest_mode"], "unit": "Omega"},
        vary={"mu": [0.2, 0.4, 0.6, 0.8], "rho": [10.0, 100.0, 1e3], "seed": [0, 1]},
    )
    before = client.run(os.getpid)
    killed: list[int] = []

    def kill_one(done, total):
        if done == 2 and not killed:
            busy = [w for w, keys in client.processing().items() if keys]
            pid = before[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    out = tmp_path / "w.zarr"
    r = run_sweep(s, out, scheduler=client, chunk_size=2, progress=kill_one, log=None)
    assert killed and r.computed == r.chunks == 12
    chunks_once(out, r.chunks)
    ref = tmp_path / "ref.zarr"
    run_sweep(s, ref, scheduler="inline", chunk_size=2, log=None)
    same_store(out, ref)
    # Dask replaced the worker (the nanny restarted it)
    client.wait_for_workers(2, timeout=60)
    after = set(client.run(os.getpid).values())
    assert killed[0] not in after and len(after) == 2


def _cli(sweep_file: Path, out: Path, *extra: str) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": SRC}
    return subprocess.Popen(
        [sys.executable, "-m", "pendula", "sweep", str(sweep_file), "--out", str(out),
         "--workers", "2", "--chunk-size", "4", "--no-dashboard", *extra],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
    )  # fmt: skip


def test_a_driver_killed_with_sigkill_resumes_to_the_same_store(tmp_path):
    sweep_file = tmp_path / "s.toml"
    sweep_file.write_text(
        "[base]\nratios = { n = 60, mu = 0.25, rho = 1000.0 }\n"
        "[vary]\nmu = { start = 0.05, stop = 1.0, num = 40 }\n"
        "rho = { start = 1.0, stop = 1e4, num = 5, log = true }\nseed = [0, 1]\n"
        "[disorder]\nmass_tol = 0.02\nlength_tol = 0.01\n"
        '[metrics]\nnames = ["gap_lower", "gap_upper", "band_level_db", "lowest_mode"]\n'
        'band = [1.6, 2.4]\nunit = "Omega"\n'
    )
    out = tmp_path / "s.zarr"
    total = 120  # 40 x 5 x 2 chains in blocks of 1 x 2 x 2: 40 x 3 chunks
    proc = _cli(sweep_file, out)
    try:
        deadline = time.monotonic() + 120
        seen = 0
        while time.monotonic() < deadline and proc.poll() is None:
            seen = len(read_log(out)) if out.exists() else 0
            if seen >= 5:
                break
            time.sleep(0.005)
        assert proc.poll() is None, "the run ended before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        # the driver's orphaned worker processes (its session) go too
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.communicate()
    first = [e["chunk"] for e in read_log(out)]
    assert 5 <= len(first) < total, len(first)
    resumed = _cli(sweep_file, out)
    stdout, stderr = resumed.communicate(timeout=180)
    assert resumed.returncode == 0, stderr.decode()
    assert f"{len(first)} of {total} chunks already done" in stdout.decode()
    log = chunks_once(out, total)
    second = [e["chunk"] for e in log[len(first) :]]
    assert not set(first) & set(second)  # the restart computed only the missing chunks
    assert len({e["run"] for e in log}) == 2
    ref = tmp_path / "ref.zarr"
    from pendula.sweep import load_sweep

    run_sweep(load_sweep(sweep_file), ref, scheduler="inline", chunk_size=4, log=None)
    same_store(out, ref)


def test_a_second_driver_on_one_store_is_refused(tmp_path):
    """Two drivers started on one store (the issue's 431 log lines for 240 chunks): the
    second is refused in one line while the first holds the lock; each chunk logged once."""
    from pendula.sweep.store import LOCK_NAME

    sweep_file = tmp_path / "s.toml"
    sweep_file.write_text(
        "[base]\nratios = { n = 80, mu = 0.25, rho = 1000.0 }\n"
        "[vary]\nmu = { start = 0.05, stop = 1.0, num = 60 }\n"
        "rho = { start = 1.0, stop = 1e4, num = 10, log = true }\n"
        '[metrics]\nnames = ["gap_lower", "gap_upper", "lowest_mode"]\nunit = "Omega"\n'
    )
    out = tmp_path / "s.zarr"
    first = _cli(sweep_file, out, "--scheduler", "inline")
    try:
        deadline = time.monotonic() + 120
        while not (out / LOCK_NAME).exists() and first.poll() is None:
            assert time.monotonic() < deadline
            time.sleep(0.01)
        assert first.poll() is None, "the first driver ended before the second started"
        second = _cli(sweep_file, out, "--scheduler", "inline")
        _, err = second.communicate(timeout=120)
        assert first.poll() is None, "the first driver ended before the second was refused"
        assert second.returncode == 2
        (line,) = err.decode().strip().splitlines()
        assert "is in use by another driver" in line and str(out / LOCK_NAME) in line
        _, err1 = first.communicate(timeout=300)
        assert first.returncode == 0, err1.decode()
    finally:
        if first.poll() is None:
            os.killpg(first.pid, signal.SIGKILL)
            first.communicate()
    chunks_once(out, 180)  # 60 x 10 chains in blocks of 1 x 4: 60 x 3 chunks
    assert not (out / LOCK_NAME).exists()
